//! [`World::reset_moving`]: a world reset to a state a drive left, with
//! the car in motion (sideslip, yaw rate, wheel angle), as a supervisor
//! hands it to a safety driver.

use rapier2d::prelude::Vector;

use super::World;
use crate::car::BodyVelocity;
use crate::error::{Result, SimError};

/// Largest lateral (sideslip) speed [`World::reset_moving`] accepts, m/s.
pub const MAX_RESET_LATERAL_SPEED: f64 = 50.0;
/// Largest yaw rate [`World::reset_moving`] accepts, rad/s.
pub const MAX_RESET_YAW_RATE: f64 = 10.0;

impl World {
    /// As [`World::reset`], with the car in motion as a drive left it: its
    /// body-frame `velocity` (forward, lateral, yaw rate) and its wheels at
    /// `steer` in [-1, 1]. This is the state a supervisor hands over, so a
    /// safety driver can be tried from it. Fails naming the value that is
    /// off the track or not finite.
    pub fn reset_moving(
        &mut self,
        s: f64,
        lateral: f64,
        heading_error: f64,
        velocity: BodyVelocity,
        steer: f64,
    ) -> Result<()> {
        let bad =
            |what: &str, m: String| Err(SimError::param(format!("World::reset_moving {what}"), m));
        let BodyVelocity { u, v, r } = velocity;
        if !(v.is_finite() && v.abs() <= MAX_RESET_LATERAL_SPEED) {
            return bad(
                "lateral speed",
                format!("must be finite and within +-{MAX_RESET_LATERAL_SPEED} m/s, got {v}"),
            );
        }
        if !(r.is_finite() && r.abs() <= MAX_RESET_YAW_RATE) {
            return bad(
                "yaw rate",
                format!("must be finite and within +-{MAX_RESET_YAW_RATE} rad/s, got {r}"),
            );
        }
        if !(steer.is_finite() && steer.abs() <= 1.0) {
            return bad("steer", format!("must be in [-1, 1], got {steer}"));
        }
        self.reset(s, lateral, heading_error, u)?;
        let (c, sn) = (self.cached.cos, self.cached.sin);
        if let Some(b) = self.phys.bodies.get_mut(self.body) {
            b.set_linvel(
                Vector::new((u * c - v * sn) as f32, (u * sn + v * c) as f32),
                true,
            );
            b.set_angvel(r as f32, true);
        }
        self.steer = steer;
        self.read_body();
        Ok(())
    }
}
