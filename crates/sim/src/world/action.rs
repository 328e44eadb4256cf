//! [`Action`]: the controls a driver gives the world each tick (SCR's
//! action space; [`super::World::step`] refuses anything out of range).

use serde::{Deserialize, Serialize};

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
