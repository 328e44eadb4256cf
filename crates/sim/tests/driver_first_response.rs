//! The MPC's first response to a takeover. Handed a car at 39 m/s (80 mph
//! cruise plus 10 %) on oakfield's straights, 0.32-0.43 of the half width
//! left of the centre and heading 0.23-0.25 rad further left (two of
//! `bayesteer takeover-check`'s states at 80 mph on a validation track),
//! the MPC's plan, whose tyres are straight lines at their present slip,
//! ramped the wheel in too gently and the car left the track 0.6 s after
//! the takeover; the manoeuvre search found full right lock for 0.3 s,
//! then a driver, saves both. The MPC now checks its first plan on a model
//! whose tyres saturate and steers a fixed angle for the shortest hold that
//! model says saves the car: from these states it stays on the track, and
//! with the check off it still leaves it, so the test can fail.

use crate::driver_common;

use std::sync::Arc;

use bayesteer_sim::driver::{CarDrivers, Driver, FirstResponseParams, MpcDriver, MpcParams, mph};
use bayesteer_sim::track::catalog;
use bayesteer_sim::world::WorldParams;
use driver_common::{TakeoverRun, run_takeover};

/// (s m, trackPos, heading error rad, speed m/s) on oakfield.
const STATES: [(f64, f64, f64, f64); 2] = [
    (1398.111, 0.4307, 0.2304, 38.758),
    (2993.792, 0.3182, 0.2514, 39.340),
];

/// The MPC handed the car at each of [`STATES`] for 10 s, 80 mph cruise,
/// the first response as `first_response` says; the runs and whether
/// each made a first response.
fn runs(first_response: FirstResponseParams) -> Vec<(TakeoverRun, u64)> {
    let track = Arc::new(catalog::load_track("oakfield").expect("oakfield"));
    let half = 0.5 * track.width();
    let params = WorldParams::default();
    let drivers = CarDrivers::for_car(&params.car, mph(80.0));
    STATES
        .iter()
        .map(|&(s, tp, heading, speed)| {
            let settings = MpcParams {
                first_response,
                ..MpcParams::default()
            };
            let mut mpc = MpcDriver::new(drivers.mpc_params_from(settings)).expect("mpc");
            let run = run_takeover(
                &track,
                &params,
                &mut mpc,
                (s, tp * half, heading, speed),
                10.0,
                true,
            );
            (run, mpc.first_responses())
        })
        .collect()
}

#[test]
fn a_fixed_steer_saves_what_the_first_plan_would_lose() {
    for (i, (run, responses)) in runs(FirstResponseParams::default()).into_iter().enumerate() {
        assert!(
            run.stayed_on(),
            "state {i}: the MPC left the track: {run:?}"
        );
        assert_eq!(responses, 1, "state {i}: the first plan was not replaced");
    }
    let off = FirstResponseParams {
        enabled: false,
        ..FirstResponseParams::default()
    };
    for (i, (run, responses)) in runs(off).into_iter().enumerate() {
        assert!(
            !run.stayed_on(),
            "state {i}: without the first response the MPC stayed on too: the check cannot fail ({run:?})"
        );
        assert_eq!(responses, 0);
    }
}

/// A supervisor's tick log marks the ticks the fixed steer drove: the
/// driver says so from the first tick after the takeover until the hold
/// its check chose is over, and never again in that takeover.
#[test]
fn the_response_is_marked_on_the_ticks_it_drives() {
    use bayesteer_sim::world::World;
    let track = Arc::new(catalog::load_track("oakfield").expect("oakfield"));
    let params = WorldParams::default();
    let drivers = CarDrivers::for_car(&params.car, mph(80.0));
    let mut mpc = MpcDriver::new(drivers.mpc_params_from(MpcParams::default())).expect("mpc");
    let (s, tp, heading, speed) = STATES[0];
    let mut w = World::new(Arc::clone(&track), params.clone()).expect("world");
    w.reset(s, tp * 0.5 * track.width(), heading, speed)
        .expect("reset");
    assert!(!mpc.responding(), "no takeover yet");
    mpc.take_over();
    let mut marked = Vec::new();
    while w.time() < 2.0 {
        let action = mpc.act(&w.observation());
        marked.push(mpc.responding());
        w.step(action).expect("step");
    }
    let hold = marked.iter().take_while(|&&m| m).count();
    assert!(marked[0], "the first tick is the response's");
    assert!(
        marked[hold..].iter().all(|&m| !m),
        "marked again after the hold"
    );
    let held_s = hold as f64 * params.dt;
    assert!(
        (0.1 - 1e-9..=0.5 + 1e-9).contains(&held_s),
        "held {held_s} s, outside the check's holds"
    );
    assert_eq!(mpc.first_responses(), 1);
}
