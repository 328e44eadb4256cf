//! Speed of the world and the LIDAR: `world_step` (one 2 ms step of the car
//! with walls, driven by a line follower at 26.8 m/s), `lidar_scan_19` and
//! `lidar_scan_1080` (one scan at poses spread along the track) and
//! `step_and_scan_19`, on TORCS's E-Track 4 (from BAYESTEER_TORCS_DIR, else
//! /work/shared/torcs; skipped when absent) and the project track
//! `oakfield`.
//!
//! Run: `cargo bench -p bayesteer-sim --bench world` (add a filter such as
//! `-- lidar_scan_1080` for one group).

use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;

use bayesteer_sim::lidar::{Lidar, LidarParams, LidarPose};
use bayesteer_sim::track::Track;
use bayesteer_sim::world::{World, WorldParams};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use line_follower::follow;

#[path = "../tests/line_follower/mod.rs"]
mod line_follower;

fn tracks() -> Vec<(String, Arc<Track>)> {
    let mut out = Vec::new();
    let dir = std::env::var("BAYESTEER_TORCS_DIR").unwrap_or_else(|_| "/work/shared/torcs".into());
    let path = format!("{dir}/tracks/road/e-track-4/e-track-4.xml");
    match bayesteer_sim::track::torcs::load(Path::new(&path)).and_then(Track::new) {
        Ok(t) => out.push(("e-track-4".to_string(), Arc::new(t))),
        Err(e) => eprintln!("skipping E-Track 4: {e}"),
    }
    match bayesteer_sim::track::catalog::load_track("oakfield") {
        Ok(t) => out.push(("oakfield".to_string(), Arc::new(t))),
        Err(e) => eprintln!("skipping oakfield: {e}"),
    }
    out
}

/// Steps once, restarting where the car is when it crashed or left.
fn drive(w: &mut World) {
    let a = follow(w, 26.82);
    let ev = w.step(a).expect("valid action");
    if ev.touching_wall || ev.off_track {
        let s = w.s();
        w.reset(s, 0.0, 0.0, 26.82).expect("on the track");
    }
}

fn poses(track: &Track, n: usize) -> Vec<LidarPose> {
    (0..n)
        .map(|i| {
            let s = track.length() * i as f64 / n as f64;
            let lat = 0.3 * track.width() * (i as f64 * 0.37).sin();
            let p = track.pose_at(s);
            let (sn, cs) = p.heading.sin_cos();
            LidarPose {
                x: p.x - lat * sn,
                y: p.y + lat * cs,
                yaw: p.heading + 0.1 * (i as f64 * 0.71).cos(),
                s,
                track_pos: 2.0 * lat / track.width(),
            }
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    for (name, track) in tracks() {
        let mut g = c.benchmark_group(format!("world/{name}"));
        g.throughput(Throughput::Elements(1));

        let mut w = World::new(Arc::clone(&track), WorldParams::default()).unwrap();
        w.reset(0.0, 0.0, 0.0, 26.82).unwrap();
        g.bench_function("world_step", |b| b.iter(|| drive(&mut w)));

        let mut w = World::new(Arc::clone(&track), WorldParams::default()).unwrap();
        w.reset(0.0, 0.0, 0.0, 26.82).unwrap();
        g.bench_function("step_and_scan_19", |b| {
            b.iter(|| {
                drive(&mut w);
                black_box(w.scan()[9]);
            })
        });

        for (label, params) in [
            ("lidar_scan_19", LidarParams::default()),
            ("lidar_scan_1080", LidarParams::uniform(1080)),
        ] {
            let mut lidar = Lidar::new(&track, params, 0).unwrap();
            let ps = poses(&track, 4096);
            let mut i = 0;
            g.bench_function(label, |b| {
                b.iter(|| {
                    i = (i + 1) % ps.len();
                    black_box(lidar.scan(&track, ps[i])[0]);
                })
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = world;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(world);
