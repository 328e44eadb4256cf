//! Helpers shared by the `driver_*` integration tests: the PID and the MPC
//! built as `bayesteer drive` builds them.

use bayesteer_sim::driver::{
    BicycleParams, LongitudinalParams, MpcDriver, MpcParams, PidDriver, PidParams, mph,
};
use bayesteer_sim::world::WorldParams;

/// Both drivers for the car of `params`, cruising at `mph_speed`, with
/// `longitudinal` overriding the speed control when given.
pub fn drivers_for(
    params: &WorldParams,
    mph_speed: f64,
    longitudinal: Option<LongitudinalParams>,
) -> (PidDriver, MpcDriver) {
    let vehicle = BicycleParams::from_car(&params.car);
    let longitudinal = longitudinal.unwrap_or(LongitudinalParams {
        cruise_speed: mph(mph_speed),
        ..LongitudinalParams::for_car(&params.car)
    });
    let pid = PidDriver::new(PidParams {
        vehicle,
        longitudinal,
        ..PidParams::default()
    })
    .expect("pid");
    let mpc = MpcDriver::new(MpcParams {
        vehicle,
        longitudinal,
        ..MpcParams::default()
    })
    .expect("mpc");
    (pid, mpc)
}
