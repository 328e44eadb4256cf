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

mod driver_common;

use std::sync::Arc;

use bayesteer_sim::driver::{CarDrivers, MpcDriver, MpcParams, mph};
use bayesteer_sim::track::catalog;
use bayesteer_sim::world::WorldParams;
use driver_common::run_takeover;

/// (s m, trackPos, heading error rad, speed m/s) on oakfield's straight.
const STATES: [(f64, f64, f64, f64); 2] = [
    (60.046, -0.1263, -0.1234, 30.601),
    (120.035, -0.2796, -0.2529, 36.689),
];

fn mpc(params: MpcParams) -> MpcDriver {
    let drivers = CarDrivers::for_car(&WorldParams::default().car, mph(80.0));
    MpcDriver::new(drivers.mpc_params_from(params)).expect("mpc")
}

#[test]
fn the_mpc_recovers_within_its_tyres_and_spins_without_them() {
    let track = Arc::new(catalog::load_track("oakfield").expect("oakfield"));
    let half = 0.5 * track.width();
    let params = WorldParams::default();
    let mut without = Vec::new();
    for &(s, tp, heading, speed) in &STATES {
        let state = (s, tp * half, heading, speed);
        let run = run_takeover(
            &track,
            &params,
            &mut mpc(MpcParams::default()),
            state,
            10.0,
            true,
        );
        assert!(
            run.stayed_on(),
            "from {state:?} the MPC left the track: {run:?}"
        );
        let linear = MpcParams {
            tangent_tyres: false,
            front_slip_factor: 1e3,
            rear_slip_factor: 1e3,
            ..MpcParams::default()
        };
        let run = run_takeover(&track, &params, &mut mpc(linear), state, 10.0, true);
        if !run.stayed_on() {
            without.push(state);
        }
    }
    assert!(
        !without.is_empty(),
        "the MPC without its tyre envelope stayed on from every state: the check cannot fail"
    );
}
