//! `mpc_solve`: one MPC solve (preview, discretisation, condensing, QP set-up
//! and clarabel's interior-point solve) on a project track, for a car on
//! the centreline of a curve, for one near the edge with the soft
//! constraints active, and for a takeover: a car handed over at 36 m/s
//! (80 mph cruise) heading for the edge, the takeover braking (the
//! time-varying model, the tyre envelope at its slip). Target: at most
//! 1 ms on one core; the takeover 500 us (issue #14).

use std::hint::black_box;

use bayesteer_sim::driver::{CarDrivers, Driver, MpcDriver, MpcParams, Observation, mph};
use bayesteer_sim::track::{Track, catalog};
use bayesteer_sim::world::WorldParams;
use criterion::{Criterion, criterion_group, criterion_main};

/// The first point of `track` with the tightest curvature.
fn tightest(track: &Track) -> f64 {
    track
        .stations()
        .iter()
        .max_by(|a, b| a.curvature.abs().total_cmp(&b.curvature.abs()))
        .map_or(0.0, |st| st.s)
}

fn obs(track: &Track, s: f64, lateral: f64, angle: f64, speed: f64) -> Observation<'_> {
    Observation {
        time: 0.0,
        s,
        lateral,
        track_pos: 2.0 * lateral / track.width(),
        angle,
        speed,
        lateral_speed: 0.1,
        yaw_rate: 0.2,
        steer: 0.1,
        scan: &[],
        track,
    }
}

fn bench(c: &mut Criterion) {
    let track = catalog::load_track("oakfield").expect("project track oakfield");
    let s = track.wrap_s(tightest(&track) - 20.0);
    let edge = 0.5 * track.width() - 0.5;
    let mut group = c.benchmark_group("mpc_solve");
    for (name, o) in [
        ("centred", obs(&track, s, 0.0, 0.0, 20.0)),
        ("near_edge", obs(&track, s, -edge, -0.15, 20.0)),
    ] {
        let mut driver = MpcDriver::new(MpcParams::default()).expect("default MPC");
        assert!(driver.solve(&o), "{:?}", driver.last_failure());
        group.bench_function(name, |b| b.iter(|| black_box(driver.solve(black_box(&o)))));
    }
    // A takeover: the first act() engages the braking plan the solve uses.
    let o = obs(&track, track.wrap_s(s - 100.0), -2.0, 0.25, 36.0);
    let drivers = CarDrivers::for_car(&WorldParams::default().car, mph(80.0));
    let mut driver = drivers.mpc().expect("MPC");
    driver.take_over();
    driver.act(&o);
    assert!(
        driver.takeover().is_active() && driver.solve(&o),
        "{:?}",
        driver.last_failure()
    );
    group.bench_function("takeover_braking", |b| {
        b.iter(|| black_box(driver.solve(black_box(&o))))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
