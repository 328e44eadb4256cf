//! Safety drivers taking over mid-track: a supervisor hands the wheel over
//! wherever the network has put the car, not at the start line. From
//! states a network leaves (20 m/s, 0.5 m off the centreline, heading 0.1
//! rad off the tangent, at curve entries of every project track and, with
//! TORCS, of Spring) the safety driver must keep the car on the track.
//!
//! Both drivers do. The MPC used to spin the car from a few of them: under
//! full throttle (the cruise speed is above the speed at takeover) its
//! brisk heading correction saturated the rear tyres, which its linear
//! model cannot see (first seen in `bayesteer reproduce --tracks torcs` on
//! Spring at s = 10512 m). The shared speed controller's traction control
//! (`LongitudinalParams::traction_control`) fixed it, and the tyre
//! envelope in the MPC's model (tangent tyres, bounded slip angles) now
//! catches the slide even without it; the last test shows the MPC with
//! neither (linear tyres, no traction control) still spins, so the check
//! here can fail.

use crate::driver_common;

use std::sync::Arc;

use bayesteer_sim::driver::{
    CarDrivers, Driver, LongitudinalParams, MpcDriver, MpcParams, PidDriver, mph,
};
use bayesteer_sim::track::{Track, builtin, catalog};
use bayesteer_sim::world::{World, WorldParams};
use driver_common::drivers_for;

/// A takeover state: (s, lateral offset, heading error, speed).
type State = (f64, f64, f64, f64);

/// Drives `driver` for `seconds` from the state; the arc length of a
/// crash, if any, and the time off the main track.
fn take_over(
    track: &Arc<Track>,
    driver: &mut dyn Driver,
    (s, lateral, heading, speed): State,
    seconds: f64,
) -> (Option<f64>, f64) {
    let mut w = World::new(Arc::clone(track), WorldParams::default()).expect("world");
    w.reset(s, lateral, heading, speed).expect("reset");
    driver.reset();
    while w.time() < seconds {
        let action = {
            let obs = w.observation();
            driver.act(&obs)
        };
        let ev = w.step(action).expect("the driver's action is in range");
        if let Some(c) = ev.crash {
            return (Some(c.s), w.time_off_track());
        }
    }
    (None, w.time_off_track())
}

/// Both drivers as `bayesteer drive` builds them, cruising at 60 mph.
fn drivers() -> (PidDriver, MpcDriver) {
    drivers_for(&WorldParams::default(), 60.0, None)
}

/// Curve entries: where the curvature ahead grows past 1/80 m.
fn curve_entries(track: &Track, n: usize) -> Vec<f64> {
    let mut out = Vec::new();
    let mut s = 0.0;
    let mut was_straight = true;
    while s < track.length() && out.len() < n {
        let k = track.curvature_at(s + 20.0).abs();
        if was_straight && k > 1.0 / 80.0 {
            out.push(s);
            was_straight = false;
        } else if k < 1.0 / 200.0 {
            was_straight = true;
        }
        s += 2.0;
    }
    out
}

/// Runs `driver` from every state; the failures, as messages (and a line
/// per state on stdout).
fn failures(track: &Arc<Track>, driver: &mut dyn Driver, states: &[State]) -> Vec<String> {
    let mut bad = Vec::new();
    for &st in states {
        let (crash, off) = take_over(track, driver, st, 6.0);
        println!(
            "{} {} from {st:?}: crash {crash:?}, {off:.2} s off track",
            track.name(),
            driver.name()
        );
        if crash.is_some() || off > 0.0 {
            bad.push(format!(
                "{} {} from {st:?}: crash at {crash:?}, {off:.2} s off track",
                track.name(),
                driver.name()
            ));
        }
    }
    bad
}

/// Four takeover states at each of the first `n` curve entries.
fn states(track: &Track, n: usize) -> Vec<State> {
    let mut v = Vec::new();
    for s in curve_entries(track, n) {
        for (lat, head) in [(0.5, 0.1), (-0.5, -0.1), (0.5, -0.1), (-0.5, 0.1)] {
            v.push((s, lat, head, 20.0));
        }
    }
    v
}

/// The project tracks and, when `BAYESTEER_TORCS_DIR` is set, Spring (with
/// the state of the first spin), each with its takeover states.
fn cases() -> Vec<(Arc<Track>, Vec<State>)> {
    let mut out: Vec<(Arc<Track>, Vec<State>)> = builtin::names()
        .into_iter()
        .map(|n| {
            let t = Arc::new(catalog::load_track(n).expect("project track"));
            let st = states(&t, 4);
            (t, st)
        })
        .collect();
    if std::env::var_os("BAYESTEER_TORCS_DIR").is_some_and(|v| !v.is_empty()) {
        let t = Arc::new(catalog::load_track("torcs:spring").expect("torcs:spring"));
        let mut st = vec![(10505.0, 0.5, 0.1, 20.0)];
        st.extend(states(&t, 12));
        out.push((t, st));
    } else {
        assert!(
            std::env::var("BAYESTEER_REQUIRE_TORCS").map_or(true, |v| v != "1"),
            "BAYESTEER_REQUIRE_TORCS=1 but BAYESTEER_TORCS_DIR is not set"
        );
        eprintln!("BAYESTEER_TORCS_DIR not set: Spring skipped");
    }
    out
}

#[test]
fn pid_takes_over_everywhere() {
    let (mut pid, _) = drivers();
    let bad: Vec<String> = cases()
        .iter()
        .flat_map(|(t, st)| failures(t, &mut pid, st))
        .collect();
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn mpc_takes_over_everywhere() {
    let (_, mut mpc) = drivers();
    let bad: Vec<String> = cases()
        .iter()
        .flat_map(|(t, st)| failures(t, &mut mpc, st))
        .collect();
    assert!(bad.is_empty(), "{bad:#?}");
}

/// Without traction control and without its tyre envelope the MPC leaves
/// the track (or crashes) from some of the same states: the states are
/// hard enough to tell.
#[test]
fn without_traction_control_or_tyre_envelope_the_mpc_fails_somewhere() {
    let params = WorldParams::default();
    let longitudinal = LongitudinalParams {
        cruise_speed: mph(60.0),
        traction_control: false,
        ..LongitudinalParams::for_car(&params.car)
    };
    let drivers = CarDrivers::for_car(&params.car, mph(60.0)).with_longitudinal(longitudinal);
    let mut mpc = MpcDriver::new(drivers.mpc_params_from(MpcParams {
        tangent_tyres: false,
        front_slip_factor: 1e3,
        rear_slip_factor: 1e3,
        yaw_rate_factor: 0.0,
        ..MpcParams::default()
    }))
    .expect("mpc");
    let bad: Vec<String> = cases()
        .iter()
        .flat_map(|(t, st)| failures(t, &mut mpc, st))
        .collect();
    assert!(
        !bad.is_empty(),
        "the takeover states no longer test anything"
    );
}

/// `recovering()` is what vetoes a hand-back: true from `take_over` while
/// the driver brakes and recovers the line, false once it has, and false
/// after `reset` or without a takeover.
#[test]
fn a_driver_reports_recovering_from_its_takeover_until_it_has_recovered() {
    let track = Arc::new(builtin::load("longmere").expect("longmere"));
    let (mut pid, mut mpc) = drivers();
    for driver in [&mut pid as &mut dyn Driver, &mut mpc] {
        driver.reset();
        assert!(!driver.recovering(), "{}: no takeover yet", driver.name());
        let mut w = World::new(Arc::clone(&track), WorldParams::default()).expect("world");
        // half the half width off, heading away from the line, above the
        // 60 mph cruise
        w.reset(100.0, 0.25 * track.width(), 0.1, mph(66.0))
            .expect("reset");
        assert!(driver.take_over(), "{}", driver.name());
        assert!(
            driver.recovering(),
            "{}: recovering from the takeover",
            driver.name()
        );
        let mut recovered_at = None;
        while w.time() < 10.0 {
            let action = driver.act(&w.observation());
            let ev = w.step(action).expect("an action in range");
            assert!(ev.crash.is_none(), "{}: crashed", driver.name());
            match (recovered_at, driver.recovering()) {
                (None, false) => recovered_at = Some(w.time()),
                (Some(t), true) => panic!("{}: recovering again after {t} s", driver.name()),
                _ => {}
            }
        }
        let t = recovered_at.unwrap_or_else(|| panic!("{}: never recovered", driver.name()));
        assert!(t > 0.1, "{}: recovered at once ({t} s)", driver.name());
        assert!(driver.take_over() && driver.recovering());
        driver.reset();
        assert!(
            !driver.recovering(),
            "{}: reset ends the takeover",
            driver.name()
        );
    }
}
