//! An SCR-style line follower with curvature feed-forward: the simplest
//! driver that gets round a track, for the world's tests and bench (shared
//! by `tests/world_physics.rs` and `benches/world.rs`).

use bayesteer_sim::driver::Action;
use bayesteer_sim::world::World;

/// Steers back to the centreline and onto the curve 5 m ahead, and holds
/// `target` m/s with full throttle or brake scaled by the speed error.
pub fn follow(w: &World, target: f64) -> Action {
    let lock = w.params().car.steer_lock;
    let k = w.track().curvature_at(w.s() + 5.0);
    let steer = (w.angle() - 0.3 * w.track_pos() + 2.64 * k) / lock;
    let e = target - w.velocity().u;
    Action {
        steer: steer.clamp(-1.0, 1.0),
        throttle: e.clamp(0.0, 1.0),
        brake: (-e).clamp(0.0, 1.0),
    }
}
