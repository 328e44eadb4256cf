//! One takeover: a state handed to a safety driver as a supervisor hands
//! it ([`Driver::take_over`]), driven for the check's horizon. Recovered
//! means no wall touched and never off the main track (|trackPos| <= 1).
//!
//! [`Driver::take_over`]: bayesteer_sim::driver::Driver::take_over

use std::sync::Arc;

use anyhow::{Context, Result};
use bayesteer_sim::Track;
use bayesteer_sim::driver::{Action, CarDrivers, Driver, mph};
use bayesteer_sim::world::{World, WorldParams};
use serde::{Deserialize, Serialize};

use super::{TakeoverCheckJob, TakeoverState};
use crate::expert::{ExpertKind, make_driver};

/// How one takeover went.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Recovery {
    /// On the main track, no wall touched, for the whole horizon.
    pub recovered: bool,
    /// Arc length where it first failed (left the main track or hit a
    /// wall), m.
    pub fail_s_m: Option<f64>,
    /// Seconds after the takeover it failed.
    pub fail_after_s: Option<f64>,
    /// Whether it hit a wall.
    pub crashed: bool,
    /// Largest |trackPos| reached.
    pub max_abs_track_pos: f64,
    /// Lowest speed reached, m/s (how hard it braked).
    pub min_speed_mps: f64,
    /// Ticks the MPC fell back to its PID.
    pub fallbacks: u64,
    /// Whether the MPC's first plan would have left the track, so that it
    /// drove a fixed steer first ([`Driver::first_responses`]).
    ///
    /// [`Driver::first_responses`]: bayesteer_sim::driver::Driver::first_responses
    pub first_response: bool,
}

/// Hands `state` on `track` to a fresh `kind` safety driver (planning with
/// the car of `world`) and drives `job.horizon_s`.
pub fn recover(
    track: &Arc<Track>,
    world: &WorldParams,
    kind: ExpertKind,
    job: &TakeoverCheckJob,
    state: &TakeoverState,
) -> Result<Recovery> {
    let mut driver = make_driver(kind, &world.car, mph(job.cruise_mph))?;
    recover_with(track, world, driver.as_mut(), job, state)
}

/// Hands `state` on `track` to `driver` and drives `job.horizon_s`.
pub fn recover_with(
    track: &Arc<Track>,
    world: &WorldParams,
    driver: &mut dyn Driver,
    job: &TakeoverCheckJob,
    state: &TakeoverState,
) -> Result<Recovery> {
    let cruise = mph(job.cruise_mph);
    let mut w = World::new(Arc::clone(track), world.clone())?;
    w.reset_moving(
        state.s_m,
        state.lateral_m(track),
        state.heading_error_rad,
        state.velocity(),
        state.steer,
    )
    .context("placing the car in the takeover state")?;
    let mut speed = CarDrivers::for_car(&world.car, cruise).speed_controller()?;
    let owns_speed = driver.take_over();
    let mut out = Recovery {
        recovered: true,
        fail_s_m: None,
        fail_after_s: None,
        crashed: false,
        max_abs_track_pos: 0.0,
        min_speed_mps: f64::INFINITY,
        fallbacks: 0,
        first_response: false,
    };
    while w.time() < job.horizon_s {
        let action = {
            let obs = w.observation();
            out.max_abs_track_pos = out.max_abs_track_pos.max(obs.track_pos.abs());
            out.min_speed_mps = out.min_speed_mps.min(obs.speed);
            if obs.track_pos.abs() > 1.0 && out.recovered {
                out.recovered = false;
                out.fail_s_m = Some(obs.s);
                out.fail_after_s = Some(obs.time);
            }
            let (throttle, brake) = speed.longitudinal(&obs);
            let a = driver.act(&obs);
            if owns_speed {
                a
            } else {
                Action {
                    steer: a.steer,
                    throttle,
                    brake,
                }
            }
        };
        let ev = w.step(action)?;
        if let Some(c) = ev.crash {
            out.crashed = true;
            if out.recovered {
                out.recovered = false;
                out.fail_s_m = Some(c.s);
                out.fail_after_s = Some(w.time());
            }
            break;
        }
        if !out.recovered {
            // Its failure is known; where it ends does not matter.
            break;
        }
    }
    out.fallbacks = driver.fallbacks();
    out.first_response = driver.first_responses() > 0;
    Ok(out)
}
