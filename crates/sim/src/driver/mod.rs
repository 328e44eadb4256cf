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
}

mod longitudinal;
mod mpc;
mod mpc_model;
mod mpc_qp;
mod pid;
mod vehicle;

pub use longitudinal::{LongitudinalParams, MPH_60, SpeedController, mph};
pub use mpc::{MpcDriver, MpcParams};
pub use pid::{PidDriver, PidParams};
pub use vehicle::BicycleParams;
