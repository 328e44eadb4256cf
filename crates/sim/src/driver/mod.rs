//! The [`Driver`] interface shared by the expert, the safety driver, the
//! network and Python callables: an [`Observation`] in, an [`Action`] out.

use serde::{Deserialize, Serialize};

use crate::track::Track;

/// The controls of the car, as SCR defines them.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Action {
    /// Steering command in [-1, 1]; +1 is full left. The wheel angle is
    /// `steer * steer_lock`, rate limited.
    pub steer: f64,
    /// Throttle in [0, 1].
    pub throttle: f64,
    /// Brake in [0, 1].
    pub brake: f64,
}

/// What a driver sees at one tick: the LIDAR scan and the privileged state
/// an expert may use.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Simulated time since the last reset, s.
    pub time: f64,
    /// Arc length of the car's projection on the centreline, m.
    pub s: f64,
    /// Lateral offset of the car's centre from the centreline, m (+ left).
    pub lateral: f64,
    /// SCR `trackPos`: 2 * lateral / width; +1 at the left edge.
    pub track_pos: f64,
    /// SCR `angle`: track tangent heading minus car yaw, rad, in [-pi, pi].
    pub angle: f64,
    /// Forward speed in the car frame, m/s.
    pub speed: f64,
    /// Lateral speed in the car frame, m/s (+ left).
    pub lateral_speed: f64,
    /// Yaw rate, rad/s (+ counter-clockwise).
    pub yaw_rate: f64,
    /// The current (rate-limited) steering, in [-1, 1].
    pub steer: f64,
    /// The LIDAR ranges, m (all -1 when off the main track).
    pub scan: &'a [f32],
    /// The track, for curvature ahead and other privileged look-ups.
    pub track: &'a Track,
}

/// Anything that can drive the car.
pub trait Driver {
    /// A short name for logs and reports, e.g. `pid` or `mpc`.
    fn name(&self) -> &str;
    /// The action for this tick.
    fn act(&mut self, obs: &Observation<'_>) -> Action;
    /// Forgets any internal state (integrators, previous errors, warm
    /// starts); called when the world is reset.
    fn reset(&mut self) {}
    /// The wheel is handed to this driver mid-drive (a supervisor's switch
    /// to manual): forgets internal state as [`Driver::reset`] and, for a
    /// safety driver with a takeover mode, takes the speed too until it
    /// has recovered the line. True when the driver's throttle and brake
    /// are to be used from now on.
    fn take_over(&mut self) -> bool {
        self.reset();
        false
    }
    /// Ticks so far on which the driver could not drive as designed and
    /// a simpler fallback steered (the MPC's failed solves); 0 for a
    /// driver without a fallback.
    fn fallbacks(&self) -> u64 {
        0
    }
    /// Whether the last tick's action came from the fallback.
    fn fell_back(&self) -> bool {
        false
    }
}

mod car_drivers;
mod longitudinal;
mod mpc;
mod mpc_model;
mod mpc_qp;
mod pid;
mod takeover;
mod vehicle;

pub use car_drivers::CarDrivers;
pub use longitudinal::{GRAVITY, LongitudinalParams, MPH_60, SpeedController, SpeedLimits, mph};
pub use mpc::{MpcDriver, MpcParams};
pub use pid::{PidDriver, PidParams};
pub use takeover::{SpeedPlan, Takeover, TakeoverParams};
pub use vehicle::BicycleParams;
