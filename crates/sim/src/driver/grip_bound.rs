//! The grip bound of a handed-over car: whether any driver at all could
//! keep it on the main track. Shared by the takeover check (which flags
//! such states) and the takeover tests (which ask the safety drivers to
//! recover every state the bound does not rule out).

use crate::car::{CarParams, GRAVITY};
use crate::track::Track;

/// A car as a supervisor hands it over, in track terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandedCar {
    /// Arc length, m.
    pub s_m: f64,
    /// Lateral offset from the centreline, m (+ left).
    pub lateral_m: f64,
    /// Heading relative to the track, rad (+ left).
    pub heading_error_rad: f64,
    /// Forward speed, m/s.
    pub speed_mps: f64,
    /// Lateral (sideslip) speed in the body frame, m/s (+ left).
    pub lateral_speed_mps: f64,
}

impl HandedCar {
    /// The grip the bound is taken against: the car's tyre friction on
    /// the track's surface times g, m/s^2.
    pub fn grip_mps2(car: &CarParams, track: &Track) -> f64 {
        car.tire_friction * track.friction() * GRAVITY
    }

    /// Whether no driver could keep the car on the main track: its
    /// velocity towards the edge it heads for, `v_n = v sin(psi)` (`psi`
    /// the heading error plus the sideslip `v_y / v`), cannot be brought
    /// to zero within the room to that edge even with all of the grip
    /// `grip_mps2` (mu g, m/s^2) pushing against it from the first
    /// instant, plus the help of the curve when the edge is its inside
    /// (the track turning towards the car at `v^2 |kappa|`): `v_n^2 / (2
    /// (mu g + help)) > room`. A necessary condition only (it ignores the
    /// time the steering and the tyres take to build the force), so a
    /// state it flags is beyond any driver, and one it does not flag may
    /// still be.
    pub fn beyond_grip(&self, track: &Track, grip_mps2: f64) -> bool {
        self.stopping(track, grip_mps2)
            .is_some_and(|(needed, room)| needed > room)
    }

    /// The share of the room to the edge the car heads for that
    /// [`HandedCar::beyond_grip`]'s stop needs, `v_n^2 / (2 (mu g + help))
    /// / room`: 0 for a car parallel to the track, above 1 beyond grip
    /// (infinite with no room left). How close a state is to the bound;
    /// the driver must also build the force, which the bound does not
    /// count, so the states no driver saves gather below 1, not only above.
    pub fn room_needed(&self, track: &Track, grip_mps2: f64) -> f64 {
        match self.stopping(track, grip_mps2) {
            None => 0.0,
            Some((needed, room)) if room > 0.0 => needed / room,
            Some(_) => f64::INFINITY,
        }
    }

    /// (distance the stop needs, room to the edge), m; none for a car
    /// parallel to the track.
    fn stopping(&self, track: &Track, grip_mps2: f64) -> Option<(f64, f64)> {
        let v = self.speed_mps.abs().max(1e-6);
        let psi = self.heading_error_rad + (self.lateral_speed_mps / v).atan();
        let v_n = v * psi.sin();
        if v_n.abs() < 1e-9 {
            return None;
        }
        let side = v_n.signum();
        let room = 0.5 * track.width() - self.lateral_m * side;
        let kappa = track.curvature_at(self.s_m);
        let help = if kappa * side > 0.0 {
            v * v * kappa.abs()
        } else {
            0.0
        };
        Some((v_n * v_n / (2.0 * (grip_mps2 + help)), room))
    }
}
