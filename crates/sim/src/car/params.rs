//! [`CarParams`]: every number of the car, with units, defaulting to TORCS's
//! car1-trb1 (the SCR car, ../shared/torcs/REFERENCE.md), and their checks.
//!
//! Figures that REFERENCE.md does not give are derived here and documented
//! on their field: yaw inertia, cornering stiffnesses, the engine force and
//! power limits, brake force and rolling resistance.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};

/// Standard gravity, m/s^2.
pub const GRAVITY: f64 = 9.81;

/// The car's physical parameters. Top view: the body is a rectangle with
/// the centre of gravity (CG) at its centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CarParams {
    /// Mass, kg (car1-trb1: 1150).
    pub mass: f64,
    /// Yaw moment of inertia about the CG, kg m^2. Default `m * a * b` =
    /// 1150 * 1.22 * 1.42 = 1992.3, the usual "dynamic index 1" estimate
    /// for a road car (a uniform 4.52 x 1.94 m slab would give 2318).
    pub yaw_inertia: f64,
    /// Distance from the CG to the front axle, m (1.22).
    pub cg_to_front: f64,
    /// Distance from the CG to the rear axle, m (1.42).
    pub cg_to_rear: f64,
    /// Body length, m (4.52).
    pub length: f64,
    /// Body width, m (1.94).
    pub width: f64,
    /// Front wheel angle at full steering command, rad (21 deg = 0.3665).
    pub steer_lock: f64,
    /// Largest rate of change of the front wheel angle, rad/s (360 deg/s).
    pub steer_rate: f64,
    /// Tire friction coefficient (1.6); multiplied by the track surface's.
    pub tire_friction: f64,
    /// Front axle cornering stiffness (both tires), N/rad. Default 100 000:
    /// about 16.5 per radian of the static front load (6068 N), a stiff
    /// road tire; with the rear's it makes the car mildly understeer.
    pub cornering_front: f64,
    /// Rear axle cornering stiffness (both tires), N/rad. Default 110 000:
    /// about 21 per radian of the static rear load (5214 N), so the rear
    /// saturates after the front (stable understeer, gradient about
    /// 0.0013 rad per m/s^2).
    pub cornering_rear: f64,
    /// Largest drive force at the rear wheels, N. Default 7245: the
    /// 483 N m peak torque through an overall first-gear ratio of 5.5
    /// (gearbox times final drive), 90 % driveline efficiency and a 0.33 m
    /// wheel radius: 483 * 5.5 * 0.9 / 0.33.
    pub max_drive_force: f64,
    /// Largest power at the wheels, W; above `max_drive_power /
    /// max_drive_force` (41 m/s) the drive force falls as power / speed.
    /// Default 300 000: 483 N m at 8000 rpm is 405 kW at the crank; less
    /// driveline losses and the torque curve's fall-off across a shift band
    /// this leaves about 300 kW, which gives a top speed near 90 m/s.
    pub max_drive_power: f64,
    /// Largest total brake force, N (16 000: about 1.4 g, below the
    /// friction limit of the default tires).
    pub max_brake_force: f64,
    /// Share of the brake force on the front axle, 0..1 (0.6).
    pub brake_front_share: f64,
    /// Drag coefficient (0.35).
    pub drag_coefficient: f64,
    /// Frontal area, m^2 (1.92).
    pub frontal_area: f64,
    /// Air density, kg/m^3 (1.2).
    pub air_density: f64,
    /// Rolling resistance coefficient, force per unit of weight (0.015).
    pub rolling_resistance: f64,
    /// Speed below which slip angles use this speed as the longitudinal
    /// speed, and brakes and rolling resistance fade linearly to zero, m/s
    /// (1.0). Keeps the model sound at standstill.
    pub low_speed: f64,
}

impl Default for CarParams {
    fn default() -> Self {
        CarParams {
            mass: 1150.0,
            yaw_inertia: 1150.0 * 1.22 * 1.42,
            cg_to_front: 1.22,
            cg_to_rear: 1.42,
            length: 4.52,
            width: 1.94,
            steer_lock: 0.3665,
            steer_rate: std::f64::consts::TAU,
            tire_friction: 1.6,
            cornering_front: 100_000.0,
            cornering_rear: 110_000.0,
            max_drive_force: 483.0 * 5.5 * 0.9 / 0.33,
            max_drive_power: 300_000.0,
            max_brake_force: 16_000.0,
            brake_front_share: 0.6,
            drag_coefficient: 0.35,
            frontal_area: 1.92,
            air_density: 1.2,
            rolling_resistance: 0.015,
            low_speed: 1.0,
        }
    }
}

impl CarParams {
    /// Wheelbase, m.
    pub fn wheelbase(&self) -> f64 {
        self.cg_to_front + self.cg_to_rear
    }

    /// Static (front, rear) axle loads, N.
    pub fn axle_loads(&self) -> (f64, f64) {
        let w = self.mass * GRAVITY;
        let l = self.wheelbase();
        (w * self.cg_to_rear / l, w * self.cg_to_front / l)
    }

    /// Drag force factor `0.5 * rho * Cd * A`, N / (m/s)^2.
    pub fn drag_factor(&self) -> f64 {
        0.5 * self.air_density * self.drag_coefficient * self.frontal_area
    }

    /// Checks every number: finite, and positive where physics needs it.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("mass", self.mass, "kg"),
            ("yaw_inertia", self.yaw_inertia, "kg m^2"),
            ("cg_to_front", self.cg_to_front, "m"),
            ("cg_to_rear", self.cg_to_rear, "m"),
            ("length", self.length, "m"),
            ("width", self.width, "m"),
            ("steer_lock", self.steer_lock, "rad"),
            ("steer_rate", self.steer_rate, "rad/s"),
            ("tire_friction", self.tire_friction, ""),
            ("cornering_front", self.cornering_front, "N/rad"),
            ("cornering_rear", self.cornering_rear, "N/rad"),
            ("low_speed", self.low_speed, "m/s"),
        ];
        for (name, v, unit) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimError::param(
                    format!("CarParams.{name}"),
                    format!("must be a positive finite number ({unit}), got {v}"),
                ));
            }
        }
        let non_negative = [
            ("max_drive_force", self.max_drive_force, "N"),
            ("max_drive_power", self.max_drive_power, "W"),
            ("max_brake_force", self.max_brake_force, "N"),
            ("drag_coefficient", self.drag_coefficient, ""),
            ("frontal_area", self.frontal_area, "m^2"),
            ("air_density", self.air_density, "kg/m^3"),
            ("rolling_resistance", self.rolling_resistance, ""),
        ];
        for (name, v, unit) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::param(
                    format!("CarParams.{name}"),
                    format!("must be zero or a positive finite number ({unit}), got {v}"),
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.brake_front_share) {
            return Err(SimError::param(
                "CarParams.brake_front_share",
                format!("must be in [0, 1], got {}", self.brake_front_share),
            ));
        }
        if self.steer_lock >= std::f64::consts::FRAC_PI_2 {
            return Err(SimError::param(
                "CarParams.steer_lock",
                format!("must be below pi/2 rad, got {}", self.steer_lock),
            ));
        }
        if self.wheelbase() > self.length {
            return Err(SimError::param(
                "CarParams.cg_to_front + cg_to_rear",
                format!(
                    "the wheelbase ({} m) is longer than the body ({} m)",
                    self.wheelbase(),
                    self.length
                ),
            ));
        }
        Ok(())
    }
}
