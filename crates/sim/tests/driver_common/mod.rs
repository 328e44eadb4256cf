//! Helpers shared by the `driver_*` integration tests: the PID and the MPC
//! built as `bayesteer drive` builds them ([`CarDrivers::for_car`]).

use bayesteer_sim::driver::{CarDrivers, LongitudinalParams, MpcDriver, PidDriver, mph};
use bayesteer_sim::world::WorldParams;

/// Both drivers for the car of `params`, cruising at `mph_speed`, with
/// `longitudinal` overriding the speed control when given.
pub fn drivers_for(
    params: &WorldParams,
    mph_speed: f64,
    longitudinal: Option<LongitudinalParams>,
) -> (PidDriver, MpcDriver) {
    let mut drivers = CarDrivers::for_car(&params.car, mph(mph_speed));
    if let Some(l) = longitudinal {
        drivers = drivers.with_longitudinal(l);
    }
    (drivers.pid().expect("pid"), drivers.mpc().expect("mpc"))
}

/// How a takeover went.
#[derive(Debug, Clone, Copy)]
pub struct TakeoverRun {
    /// Arc length of a wall contact, if any.
    pub crash: Option<f64>,
    /// Time off the main track, s.
    pub off_track: f64,
    /// Largest |trackPos| reached (shown in failure messages, via Debug).
    #[allow(dead_code)]
    pub max_track_pos: f64,
}

impl TakeoverRun {
    /// On the main track throughout, no wall touched.
    pub fn stayed_on(&self) -> bool {
        self.crash.is_none() && self.off_track == 0.0
    }
}

/// Puts the car at `(s, lateral, heading error, speed)` on `track` (in a
/// world of `params`) and lets `driver` drive for `seconds`: handed the
/// wheel as a supervisor hands it (`Driver::take_over`) when `take_over`,
/// as at a world reset otherwise.
pub fn run_takeover(
    track: &std::sync::Arc<bayesteer_sim::track::Track>,
    params: &WorldParams,
    driver: &mut dyn bayesteer_sim::driver::Driver,
    (s, lateral, heading, speed): (f64, f64, f64, f64),
    seconds: f64,
    take_over: bool,
) -> TakeoverRun {
    use bayesteer_sim::world::World;
    let mut w = World::new(std::sync::Arc::clone(track), params.clone()).expect("world");
    w.reset(s, lateral, heading, speed).expect("reset");
    if take_over {
        driver.take_over();
    } else {
        driver.reset();
    }
    let mut max_tp: f64 = 0.0;
    while w.time() < seconds {
        let action = {
            let obs = w.observation();
            max_tp = max_tp.max(obs.track_pos.abs());
            driver.act(&obs)
        };
        let ev = w.step(action).expect("the driver's action is in range");
        if let Some(c) = ev.crash {
            return TakeoverRun {
                crash: Some(c.s),
                off_track: w.time_off_track(),
                max_track_pos: max_tp,
            };
        }
    }
    TakeoverRun {
        crash: None,
        off_track: w.time_off_track(),
        max_track_pos: max_tp,
    }
}
