//! [`Observation`]: what the world shows a driver at one tick
//! ([`super::World::observation`]).

use crate::track::Track;

/// What a driver sees at one tick: the LIDAR scan and the privileged state
/// an expert may use.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Simulated time since the last reset, s.
    pub time: f64,
    /// Arc length of the car's projection on the centreline, m.
    pub s: f64,
    /// Lateral offset of the car's centre from the centreline, m (+ left).
    pub lateral: f64,
    /// SCR `trackPos`: 2 * lateral / width; +1 at the left edge.
    pub track_pos: f64,
    /// SCR `angle`: track tangent heading minus car yaw, rad, in [-pi, pi].
    pub angle: f64,
    /// Forward speed in the car frame, m/s.
    pub speed: f64,
    /// Lateral speed in the car frame, m/s (+ left).
    pub lateral_speed: f64,
    /// Yaw rate, rad/s (+ counter-clockwise).
    pub yaw_rate: f64,
    /// The current (rate-limited) steering, in [-1, 1].
    pub steer: f64,
    /// The LIDAR ranges, m (all -1 when off the main track).
    pub scan: &'a [f32],
    /// The track, for curvature ahead and other privileged look-ups.
    pub track: &'a Track,
}
