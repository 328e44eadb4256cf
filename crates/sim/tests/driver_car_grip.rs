//! A non-default car: 70 % of the default tyre grip (a wet track, worn
//! tyres). Its safety driver is built for it ([`CarDrivers::for_car`] on
//! the world's car), so at a takeover it brakes to the lower speed the
//! corner allows that car and keeps it on the track. The same MPC built
//! for the default car, handed the same states in the same low-grip car,
//! plans with grip the tyres do not have and leaves the track from some:
//! the check can fail.
//!
//! Measured: at 80 mph cruise the MPC planning with the car's own grip
//! failed from 4 of the 24 states when this test was written (all before
//! adder-pass's 13 m hairpins); with the tyre envelope in the MPC's model
//! and traction control on the rear tyres' own grip it fails from none,
//! the one planning with the default grip from 14. The test holds the
//! first to none and the second to some.
//!
//! [`CarDrivers::for_car`]: bayesteer_sim::driver::CarDrivers::for_car

use crate::driver_common;

use std::sync::Arc;

use bayesteer_sim::driver::{CarDrivers, mph};
use bayesteer_sim::track::{Track, builtin, catalog};
use bayesteer_sim::world::WorldParams;
use driver_common::{drivers_for, run_takeover};

const GRIP: f64 = 0.7;
const CRUISE_MPH: f64 = 80.0;

/// Takeover states 60 m and 20 m before each of the track's three
/// tightest corners, centred and aligned, at the speed the *default* car's
/// speed controller drives there.
fn states(track: &Track) -> Vec<(f64, f64, f64, f64)> {
    let speed = CarDrivers::for_car(&WorldParams::default().car, mph(CRUISE_MPH))
        .speed_controller()
        .expect("speed controller");
    let cruise = speed.params().cruise_speed;
    let mut subs: Vec<_> = track.subsegments().iter().collect();
    subs.sort_by(|a, b| b.curvature.abs().total_cmp(&a.curvature.abs()));
    let mut out = Vec::new();
    for sub in subs.iter().take(3) {
        for back in [60.0, 20.0] {
            let s = track.wrap_s(sub.s0 - back);
            out.push((s, 0.0, 0.0, speed.target_speed(track, s, cruise)));
        }
    }
    out
}

#[test]
fn a_low_grip_car_is_driven_with_its_own_grip() {
    let mut low = WorldParams::default();
    low.car.tire_friction *= GRIP;
    let (mut own, mut wrong) = (Vec::new(), Vec::new());
    for name in builtin::names() {
        let track = Arc::new(catalog::load_track(name).expect(name));
        for st in states(&track) {
            let mut mpc = drivers_for(&low, CRUISE_MPH, None).1;
            let run = run_takeover(&track, &low, &mut mpc, st, 10.0, true);
            if !run.stayed_on() {
                own.push(format!("{name} from {st:.2?}: {run:?}"));
            }
            let mut mpc = drivers_for(&WorldParams::default(), CRUISE_MPH, None).1;
            let run = run_takeover(&track, &low, &mut mpc, st, 10.0, true);
            if !run.stayed_on() {
                wrong.push(format!("{name} from {st:.2?}: {run:?}"));
            }
        }
    }
    println!("own grip: {} failures {own:#?}", own.len());
    println!("default grip: {} failures {wrong:#?}", wrong.len());
    assert!(
        own.is_empty(),
        "planning with the car's own grip failed: {own:#?}"
    );
    assert!(
        !wrong.is_empty(),
        "planning with the default grip never failed: the check cannot fail"
    );
}
