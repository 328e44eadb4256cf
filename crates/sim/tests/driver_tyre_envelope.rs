//! The MPC within its tyres' envelope. Handed a car at 30-37 m/s (80 mph
//! cruise) with a heading error of 0.12-0.25 rad on a straight, the MPC
//! with the linear tyre model steered into a growing oscillation and spun
//! the car (from 70-76 % of `bayesteer takeover-check`'s states on the
//! project tracks, failing 2-3 s after the takeover): its model promised
//! yaw from slip the saturated tyres did not give, and a restoring force
//! from a rear axle that was sliding. The model now starts from the
//! tangent of the tyre law at the present slip and bounds both axles'
//! slip angles; from these states (two of oakfield's takeover-check
//! states, a validation track) it recovers the line, and without the
//! envelope (linear tyres, no slip bounds) it still leaves the track from
//! the first (the second it now survives thanks to the traction control
//! on the rear tyres' own grip), so the test can fail.
//!
//! The envelope's yaw-rate side: handed a car at 37 m/s 0.3 rad off the
//! track's heading just before kestrel-ridge's tightest corner (a state of
//! the envelope test, a validation track), the MPC bounding only the slip
//! angles turned the car faster than its path could follow and slid off;
//! with the planned yaw rate bounded by what the grip turns the path at it
//! stays on.

use crate::driver_common;

use std::sync::Arc;

use bayesteer_sim::driver::{CarDrivers, MpcDriver, MpcParams, mph};
use bayesteer_sim::track::{Track, catalog};
use bayesteer_sim::world::WorldParams;
use driver_common::{TakeoverRun, run_takeover};

/// (s m, trackPos, heading error rad, speed m/s) on oakfield's straight.
const STATES: [(f64, f64, f64, f64); 2] = [
    (60.046, -0.1263, -0.1234, 30.601),
    (120.035, -0.2796, -0.2529, 36.689),
];

/// The MPC of `settings` (80 mph cruise, the default car) handed the car
/// at `state` (s m, lateral m, heading error rad, speed m/s) on `track`,
/// in takeover mode, for 10 s.
fn take_over(track: &Arc<Track>, settings: MpcParams, state: (f64, f64, f64, f64)) -> TakeoverRun {
    let params = WorldParams::default();
    let drivers = CarDrivers::for_car(&params.car, mph(80.0));
    let mut mpc = MpcDriver::new(drivers.mpc_params_from(settings)).expect("mpc");
    run_takeover(track, &params, &mut mpc, state, 10.0, true)
}

#[test]
fn the_mpc_recovers_within_its_tyres_and_spins_without_them() {
    let track = Arc::new(catalog::load_track("oakfield").expect("oakfield"));
    let half = 0.5 * track.width();
    let mut without = Vec::new();
    for &(s, tp, heading, speed) in &STATES {
        let state = (s, tp * half, heading, speed);
        let run = take_over(&track, MpcParams::default(), state);
        assert!(
            run.stayed_on(),
            "from {state:?} the MPC left the track: {run:?}"
        );
        let linear = MpcParams {
            tangent_tyres: false,
            front_slip_factor: 1e3,
            rear_slip_factor: 1e3,
            yaw_rate_factor: 0.0,
            ..MpcParams::default()
        };
        if !take_over(&track, linear, state).stayed_on() {
            without.push(state);
        }
    }
    assert!(
        !without.is_empty(),
        "the MPC without its tyre envelope stayed on from every state: the check cannot fail"
    );
}

#[test]
fn the_yaw_rate_bound_keeps_a_fast_car_from_sliding_off() {
    let track = Arc::new(catalog::load_track("kestrel-ridge").expect("kestrel-ridge"));
    let state = (2235.08, 0.0, -0.30, 37.43);
    let run = take_over(&track, MpcParams::default(), state);
    assert!(run.stayed_on(), "with the yaw-rate bound: {run:?}");
    let unbounded = MpcParams {
        yaw_rate_factor: 0.0,
        ..MpcParams::default()
    };
    let run = take_over(&track, unbounded, state);
    assert!(
        !run.stayed_on(),
        "without the yaw-rate bound the MPC stayed on too: the check cannot fail ({run:?})"
    );
}
