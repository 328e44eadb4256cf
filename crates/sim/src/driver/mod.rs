//! The [`Driver`] interface shared by the expert, the safety driver, the
//! network and Python callables: an [`Observation`] in, an [`Action`] out.

pub use crate::world::{Action, Observation};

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
    /// Takeovers at which the driver's first plan would have left the
    /// track and a fixed manoeuvre was driven before planning again (the
    /// MPC's first response); 0 for a driver without one.
    fn first_responses(&self) -> u64 {
        0
    }
    /// Whether the last tick's action came from such a manoeuvre.
    fn responding(&self) -> bool {
        false
    }
    /// Whether the driver is still braking or recovering the line after
    /// [`Driver::take_over`]: a supervisor gives no wheel back meanwhile.
    fn recovering(&self) -> bool {
        false
    }
}

mod car_drivers;
mod first_response;
mod grip_bound;
mod longitudinal;
mod mpc;
mod mpc_model;
mod mpc_params;
mod mpc_qp;
mod pid;
mod takeover;
mod tick_clock;
mod vehicle;

pub use car_drivers::CarDrivers;
pub use first_response::{FirstResponseParams, FixedSteer};
pub use grip_bound::HandedCar;
pub use longitudinal::{LongitudinalParams, MPH_60, SpeedController, SpeedLimits, mph};
pub use mpc::{MpcDriver, MpcParams};
pub use pid::{PidDriver, PidParams};
pub use takeover::{SpeedPlan, Takeover, TakeoverParams};
pub use vehicle::BicycleParams;
