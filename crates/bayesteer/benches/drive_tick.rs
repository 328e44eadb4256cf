//! `drive_tick_n30`: one closed-loop tick of `bayesteer drive` (scan, 30 MC
//! samples of the paper-shaped BNN, supervisor, speed control, step) on
//! E-Track 4 (from BAYESTEER_TORCS_DIR or ../shared/torcs; a project track
//! when neither has it). Real time at 500 Hz is 2 ms per tick.
//!
//! `drive_tick_n30_manual`: the same tick with the MPC safety driver at the
//! wheel (a `std:0` trigger hands over on the first tick and never back:
//! the BNN still predicts for the supervisor, the MPC solves its QP) and
//! every tick written to drive.mcap, as a supervised drive in manual does.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bayesteer::drive::{DriveJob, DriveSession, TickStatus};
use bayesteer_bnn::{Kind, Model, ModelMetadata, TrainConfig, paper_layer_sizes, train};
use bayesteer_sim::lidar::LidarParams;
use bayesteer_supervisor::{SupervisorConfig, Trigger};
use criterion::{Criterion, criterion_group, criterion_main};

fn etrack4() -> String {
    let rel = "tracks/road/e-track-4/e-track-4.xml";
    let dirs = [
        std::env::var("BAYESTEER_TORCS_DIR").ok().map(PathBuf::from),
        Some(PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/torcs"
        ))),
    ];
    for d in dirs.into_iter().flatten() {
        let p = d.join(rel);
        if p.is_file() {
            return p.display().to_string();
        }
    }
    eprintln!("E-Track 4 not found; benchmarking on the project track longmere");
    "longmere".into()
}

/// A paper-shaped BNN trained for one epoch on synthetic scans: its speed
/// is what counts here, not its driving.
fn model() -> (Model, ModelMetadata) {
    let rows = 512;
    let inputs: Vec<f32> = (0..rows * 19)
        .map(|i| ((i * 37 % 200) as f32) * 0.5)
        .collect();
    let targets: Vec<f32> = (0..rows).map(|i| ((i % 21) as f32 - 10.0) * 0.01).collect();
    let cfg = TrainConfig {
        epochs: 1,
        ..TrainConfig::default()
    };
    let (m, h) = train(
        &inputs,
        19,
        &targets,
        Kind::Bnn,
        &paper_layer_sizes(19),
        &cfg,
        &mut |_| true,
    )
    .expect("training the bench model");
    let sensor = serde_json::to_value(LidarParams::default()).expect("sensor JSON");
    let meta = ModelMetadata::from_training(&cfg, &h, sensor);
    (m, meta)
}

fn bench(c: &mut Criterion) {
    let (model, meta) = model();
    let job = DriveJob {
        track: etrack4(),
        supervisor: SupervisorConfig {
            trigger: Trigger::Never,
            ..SupervisorConfig::default()
        },
        samples: 30,
        ..DriveJob::default()
    };
    let new = |job: &DriveJob| DriveSession::new(job, &model, &meta).expect("a drive session");
    let run = |job: &DriveJob, iters: u64| {
        let mut session = new(job);
        let mut total = Duration::ZERO;
        for _ in 0..iters {
            let t = Instant::now();
            let status = session.tick().expect("a tick");
            total += t.elapsed();
            if status == TickStatus::Done {
                session = new(job);
            }
        }
        total
    };
    c.bench_function("drive_tick_n30", |b| {
        b.iter_custom(|iters| run(&job, iters))
    });
    let dir = tempfile::tempdir().expect("a temporary folder");
    let manual = DriveJob {
        supervisor: SupervisorConfig {
            trigger: Trigger::Std { threshold: 0.0 },
            on_ticks: 1,
            off_ticks: u32::MAX,
            ..SupervisorConfig::default()
        },
        out: Some(dir.path().join("drive")),
        log_every: 1,
        force: true,
        ..job.clone()
    };
    c.bench_function("drive_tick_n30_manual", |b| {
        b.iter_custom(|iters| run(&manual, iters))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
