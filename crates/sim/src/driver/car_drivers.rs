//! [`CarDrivers`]: the one place that builds the drivers of a car. The PID,
//! the MPC and the shared speed controller all plan with the car the world
//! holds (its mass, axles, cornering stiffnesses, steering limits and tire
//! friction), never with the default car, at one cruise speed.

use crate::car::CarParams;
use crate::error::Result;

use super::longitudinal::{LongitudinalParams, SpeedController};
use super::mpc::{MpcDriver, MpcParams};
use super::pid::{PidDriver, PidParams};
use super::vehicle::BicycleParams;

/// The planning parameters shared by every driver of one car.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarDrivers {
    /// The car as the lateral controllers model it.
    pub vehicle: BicycleParams,
    /// Speed control (cruise speed and the car's tire friction).
    pub longitudinal: LongitudinalParams,
}

impl CarDrivers {
    /// The drivers of `car` cruising at `cruise_speed` m/s, every other
    /// setting at its default.
    pub fn for_car(car: &CarParams, cruise_speed: f64) -> Self {
        CarDrivers {
            vehicle: BicycleParams::from_car(car),
            longitudinal: LongitudinalParams {
                cruise_speed,
                ..LongitudinalParams::for_car(car)
            },
        }
    }

    /// The same drivers with other speed control.
    pub fn with_longitudinal(self, longitudinal: LongitudinalParams) -> Self {
        CarDrivers {
            longitudinal,
            ..self
        }
    }

    /// `base` (the PID's gains) planning with this car.
    pub fn pid_params_from(&self, base: PidParams) -> PidParams {
        PidParams {
            vehicle: self.vehicle,
            longitudinal: self.longitudinal,
            ..base
        }
    }

    /// `base` (the MPC's settings) planning with this car.
    pub fn mpc_params_from(&self, base: MpcParams) -> MpcParams {
        MpcParams {
            vehicle: self.vehicle,
            longitudinal: self.longitudinal,
            ..base
        }
    }

    /// The expert PID with its default gains.
    pub fn pid(&self) -> Result<PidDriver> {
        PidDriver::new(self.pid_params_from(PidParams::default()))
    }

    /// The MPC safety driver with its default settings.
    pub fn mpc(&self) -> Result<MpcDriver> {
        MpcDriver::new(self.mpc_params_from(MpcParams::default()))
    }

    /// The shared speed controller (for drives steered by the network or a
    /// Python policy).
    pub fn speed_controller(&self) -> Result<SpeedController> {
        SpeedController::new(self.longitudinal)
    }
}
