//! The car: [`CarParams`] (TORCS's car1-trb1 by default) and the dynamic
//! bicycle model that turns the car's velocity, the steering wheel angle,
//! throttle and brake into body-frame forces and a yaw moment.
//!
//! The model is a pure function of the state: the world applies its output
//! to a rapier2d body every step, and rapier integrates and resolves
//! contacts.

mod bicycle;
mod params;
mod tire;

pub use bicycle::{BodyForces, BodyVelocity, Controls, forces, steady_state_radius};
pub use params::{CarParams, GRAVITY};
pub use tire::{lateral_force, slip_angle};
