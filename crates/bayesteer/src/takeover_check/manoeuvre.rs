//! The manoeuvre search: was a state a safety driver failed from
//! recoverable at all? A takeover check that only counts failures cannot
//! tell a driver that fails from a state no driver could save. For each
//! failed state this searches a small family of manoeuvres: a fixed steer
//! (full right to full left by [`STEER_STEP`]) and brake ([`BRAKES`]) held
//! for [`HOLDS_S`], then the PID safety driver in takeover mode, which must
//! keep the car on the main track for the check's horizon, as the drivers
//! must. A manoeuvre found shows the state recoverable, so the driver is
//! at fault there; none found is no proof that the state is lost (the
//! family is small), only that these simple ones do not save it.

use std::sync::Arc;

use anyhow::Result;
use bayesteer_sim::Track;
use bayesteer_sim::driver::{Action, CarDrivers, Driver, Observation, PidDriver, mph};
use bayesteer_sim::world::WorldParams;
use serde::{Deserialize, Serialize};

use super::recovery::recover_with;
use super::{TakeoverCheckJob, TakeoverState};

/// How long the fixed steer and brake are held, s, shortest first.
pub const HOLDS_S: [f64; 5] = [0.3, 0.6, 1.0, 1.5, 2.0];
/// The brake commands tried, least first.
pub const BRAKES: [f64; 5] = [0.0, 0.2, 0.4, 0.7, 1.0];
/// The steering commands tried: -1 to 1 by this step.
pub const STEER_STEP: f64 = 0.1;

/// A fixed steer and brake, then the PID safety driver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Manoeuvre {
    /// Steering command held, -1..1 (+1 full left).
    pub steer: f64,
    /// Brake command held, 0..1 (no throttle).
    pub brake: f64,
    /// Seconds it is held before the PID takes over.
    pub hold_s: f64,
}

impl std::fmt::Display for Manoeuvre {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "steer {:+.1} brake {:.1} for {:.1} s",
            self.steer, self.brake, self.hold_s
        )
    }
}

/// The manoeuvre as a driver.
struct ManoeuvreDriver {
    m: Manoeuvre,
    then: PidDriver,
}

impl Driver for ManoeuvreDriver {
    fn name(&self) -> &str {
        "manoeuvre"
    }

    fn act(&mut self, obs: &Observation<'_>) -> Action {
        if obs.time < self.m.hold_s {
            Action {
                steer: self.m.steer,
                throttle: 0.0,
                brake: self.m.brake,
            }
        } else {
            self.then.act(obs)
        }
    }

    fn take_over(&mut self) -> bool {
        self.then.take_over();
        true
    }
}

/// Every manoeuvre in the order searched: shortest hold, least brake, then
/// steer from full right to full left.
pub fn family() -> Vec<Manoeuvre> {
    let steps = (2.0 / STEER_STEP).round() as usize;
    let mut out = Vec::new();
    for &hold_s in &HOLDS_S {
        for &brake in &BRAKES {
            for k in 0..=steps {
                let steer = -1.0 + k as f64 * STEER_STEP;
                out.push(Manoeuvre {
                    steer,
                    brake,
                    hold_s,
                });
            }
        }
    }
    out
}

/// The first manoeuvre of [`family`] that keeps the car handed over in
/// `state` on the main track for `job.horizon_s`, if any.
pub fn search(
    track: &Arc<Track>,
    world: &WorldParams,
    job: &TakeoverCheckJob,
    state: &TakeoverState,
) -> Result<Option<Manoeuvre>> {
    let drivers = CarDrivers::for_car(&world.car, mph(job.cruise_mph));
    for m in family() {
        let mut driver = ManoeuvreDriver {
            m,
            then: drivers.pid()?,
        };
        if recover_with(track, world, &mut driver, job, state)?.recovered {
            return Ok(Some(m));
        }
    }
    Ok(None)
}
