//! [`BicycleParams`]: the linear single-track (bicycle) model the drivers
//! plan with: mass, yaw inertia, axle positions, axle cornering stiffnesses
//! and the steering limits. The default is the world's default car
//! ([`CarParams::default`], TORCS's car1-trb1); [`BicycleParams::from_car`]
//! takes any other car's numbers.

use serde::{Deserialize, Serialize};

use crate::car::CarParams;
use crate::error::{Result, SimError};

/// The car as the controllers model it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BicycleParams {
    /// Mass, kg.
    pub mass: f64,
    /// Yaw moment of inertia about the centre of gravity, kg m^2.
    pub yaw_inertia: f64,
    /// Distance from the centre of gravity to the front axle, m.
    pub cg_to_front: f64,
    /// Distance from the centre of gravity to the rear axle, m.
    pub cg_to_rear: f64,
    /// Cornering stiffness of the front axle (both tires), N/rad.
    pub cornering_front: f64,
    /// Cornering stiffness of the rear axle (both tires), N/rad.
    pub cornering_rear: f64,
    /// Wheel angle at steer = 1, rad.
    pub steer_lock: f64,
    /// Largest rate of change of the wheel angle, rad/s.
    pub steer_rate: f64,
}

impl Default for BicycleParams {
    fn default() -> Self {
        BicycleParams::from_car(&CarParams::default())
    }
}

impl BicycleParams {
    /// The numbers of `car` that the linear model uses.
    pub fn from_car(car: &CarParams) -> Self {
        BicycleParams {
            mass: car.mass,
            yaw_inertia: car.yaw_inertia,
            cg_to_front: car.cg_to_front,
            cg_to_rear: car.cg_to_rear,
            cornering_front: car.cornering_front,
            cornering_rear: car.cornering_rear,
            steer_lock: car.steer_lock,
            steer_rate: car.steer_rate,
        }
    }

    /// Wheelbase, m.
    pub fn wheelbase(&self) -> f64 {
        self.cg_to_front + self.cg_to_rear
    }

    /// Understeer gradient, rad per (m/s^2) of lateral acceleration: the
    /// steady-state wheel angle on a curve of curvature `k` at speed `v` is
    /// `L k + K v^2 k`.
    pub fn understeer_gradient(&self) -> f64 {
        let (a, b) = (self.cg_to_front, self.cg_to_rear);
        let (cf, cr) = (self.cornering_front, self.cornering_rear);
        self.mass * (b * cr - a * cf) / (self.wheelbase() * cf * cr)
    }

    /// Steady-state wheel angle, rad, for curvature `k` (1/m) at speed `v` (m/s).
    pub fn steady_state_wheel_angle(&self, k: f64, v: f64) -> f64 {
        (self.wheelbase() + self.understeer_gradient() * v * v) * k
    }

    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("mass", self.mass),
            ("yaw_inertia", self.yaw_inertia),
            ("cg_to_front", self.cg_to_front),
            ("cg_to_rear", self.cg_to_rear),
            ("cornering_front", self.cornering_front),
            ("cornering_rear", self.cornering_rear),
            ("steer_lock", self.steer_lock),
            ("steer_rate", self.steer_rate),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimError::param(
                    format!("BicycleParams.{name}"),
                    format!("must be positive and finite, got {v}"),
                ));
            }
        }
        Ok(())
    }
}
