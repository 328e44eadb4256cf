//! [`WorldParams`]: the step, the car, the LIDAR, the seed and the windows
//! along s that keep walls and projection local.

use serde::{Deserialize, Serialize};

use crate::car::CarParams;
use crate::error::{Result, SimError};
use crate::lidar::LidarParams;

/// Configuration of a [`crate::world::World`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorldParams {
    /// Physics step, s (0.002, TORCS's).
    pub dt: f64,
    /// The car.
    pub car: CarParams,
    /// The range finders.
    pub lidar: LidarParams,
    /// Seed of every random draw in the world (the LIDAR noise).
    pub seed: u64,
    /// Arc length either side of the car whose walls are colliders, m (40).
    pub wall_window: f64,
    /// Arc length either side of the last position searched when projecting
    /// the car onto the track, m (5; the car moves at most 0.2 m a step).
    pub projection_window: f64,
    /// rapier solver iterations (substeps) per step (1: the car is a single
    /// body whose only contacts are walls, and every contact is a crash).
    pub solver_iterations: usize,
}

impl Default for WorldParams {
    fn default() -> Self {
        WorldParams {
            dt: 0.002,
            car: CarParams::default(),
            lidar: LidarParams::default(),
            seed: 0,
            wall_window: 40.0,
            projection_window: 5.0,
            solver_iterations: 1,
        }
    }
}

impl WorldParams {
    /// Checks the world's own numbers and those of the car and the LIDAR.
    pub fn validate(&self) -> Result<()> {
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 0.05) {
            return Err(SimError::param(
                "WorldParams.dt",
                format!("must be in (0, 0.05] s, got {}", self.dt),
            ));
        }
        for (name, v) in [
            ("wall_window", self.wall_window),
            ("projection_window", self.projection_window),
        ] {
            if !(v.is_finite() && v >= 5.0) {
                return Err(SimError::param(
                    format!("WorldParams.{name}"),
                    format!("must be a finite distance of at least 5 m, got {v}"),
                ));
            }
        }
        if !(1..=16).contains(&self.solver_iterations) {
            return Err(SimError::param(
                "WorldParams.solver_iterations",
                format!("must be in 1..=16, got {}", self.solver_iterations),
            ));
        }
        self.car.validate()?;
        self.lidar.validate()
    }
}
