//! The car world: [`World`] owns a rapier2d pipeline with the car as a
//! dynamic body (top view, no gravity, a 4.52 x 1.94 m box with CCD) and
//! the walls near the car as static polylines (module `walls`); every step it
//! applies the bicycle model's tire forces ([`crate::car`]), integrates,
//! and reports crashes, off-track time, laps and progress ([`StepEvents`]).
//!
//! # Action space
//! SCR's: `steer` in [-1, 1] (+1 full left) times the steer lock, rate
//! limited; `throttle` and `brake` in [0, 1]. Anything else is an error.
//!
//! # Observation
//! [`World::observation`]: the LIDAR scan and the state an expert may use.
//!
//! # Episode end
//! The world never ends an episode itself: a crash, leaving the track, a
//! lap or the end of an open track are events the caller acts on.
//!
//! Same seed and actions give bit-identical trajectories: a reset builds a
//! fresh physics pipeline, and every step is a pure function of the state.

mod action;
mod events;
mod observation;
mod params;
mod progress;
mod reset_moving;
pub(crate) mod walls;

pub use action::Action;
pub use events::{Crash, Lap, StepEvents};
pub use observation::Observation;
pub use params::WorldParams;
pub use progress::LAP_TOLERANCE;
pub use reset_moving::{MAX_RESET_LATERAL_SPEED, MAX_RESET_YAW_RATE};
pub use walls::FOLD_LIMIT;

use std::sync::Arc;

use rapier2d::prelude::{
    ColliderBuilder, ColliderHandle, MassProperties, PhysicsWorld, RigidBodyBuilder,
    RigidBodyHandle, Vector,
};

use crate::car::{self, BodyVelocity, Controls};
use crate::error::{Result, SimError};
use crate::lidar::{Lidar, LidarPose};
use crate::track::{Boundary, Projection, Track};
use progress::Progress;
use walls::{COLLIDER_FRICTION, Walls, chunk_of};

/// A contact closer than this counts as touching the wall, m.
pub const CONTACT_DISTANCE: f64 = 0.01;

/// The car's pose in track coordinates (the track's x, y).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CarPose {
    /// x of the centre of gravity, m.
    pub x: f64,
    /// y of the centre of gravity, m.
    pub y: f64,
    /// Yaw, rad, counter-clockwise from +x (wrapped to [-pi, pi]).
    pub yaw: f64,
}

/// The body's state read back from rapier once per step.
#[derive(Debug, Clone, Copy, Default)]
struct Cached {
    pose: CarPose,
    cos: f64,
    sin: f64,
    vx: f64,
    vy: f64,
    r: f64,
}

/// A car on a track.
pub struct World {
    cached: Cached,
    track: Arc<Track>,
    params: WorldParams,
    phys: PhysicsWorld,
    body: RigidBodyHandle,
    car_collider: ColliderHandle,
    walls: Walls,
    lidar: Lidar,
    /// Current steering, normalised to [-1, 1].
    steer: f64,
    time: f64,
    steps: u64,
    proj: Projection,
    progress: Progress,
    touching: bool,
    crashes: u32,
    last_crash: Option<Crash>,
    off_track: bool,
    reached_end: bool,
    scan_fresh: bool,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("track", &self.track.name())
            .field("time", &self.time)
            .field("pose", &self.pose())
            .field("s", &self.proj.s)
            .finish_non_exhaustive()
    }
}

impl World {
    /// Builds a world on `track` with the car at the start line, at rest.
    pub fn new(track: impl Into<Arc<Track>>, params: WorldParams) -> Result<World> {
        params.validate()?;
        let track = track.into();
        let lidar = Lidar::new(&track, params.lidar.clone(), lidar_seed(params.seed))?;
        let mut w = World {
            cached: Cached::default(),
            phys: PhysicsWorld::default(),
            body: RigidBodyHandle::invalid(),
            car_collider: ColliderHandle::invalid(),
            walls: Walls::new(params.wall_window),
            lidar,
            steer: 0.0,
            time: 0.0,
            steps: 0,
            proj: track.project(0.0, 0.0, 0.0, 1.0),
            progress: Progress::default(),
            touching: false,
            crashes: 0,
            last_crash: None,
            off_track: false,
            reached_end: false,
            scan_fresh: false,
            track,
            params,
        };
        w.reset(0.0, 0.0, 0.0, 0.0)?;
        Ok(w)
    }

    /// Puts the car at arc length `s` (m), `lateral` metres left of the
    /// centreline, yawed `heading_error` rad left of the track tangent,
    /// moving forward at `speed` m/s, with straight wheels; clears time,
    /// laps and crash state. Fails when the pose is not on the main track.
    pub fn reset(&mut self, s: f64, lateral: f64, heading_error: f64, speed: f64) -> Result<()> {
        let t = &self.track;
        let bad = |what: &str, m: String| Err(SimError::param(format!("World::reset {what}"), m));
        if !s.is_finite() || (!t.is_closed() && !(0.0..=t.length()).contains(&s)) {
            return bad(
                "s",
                format!("{s} m is not on the track (length {:.3} m)", t.length()),
            );
        }
        let half = 0.5 * t.width();
        if !(lateral.is_finite() && lateral.abs() <= half) {
            return bad(
                "lateral",
                format!("{lateral} m is outside the main track (half width {half} m)"),
            );
        }
        if !(heading_error.is_finite() && heading_error.abs() <= std::f64::consts::PI) {
            return bad(
                "heading_error",
                format!("must be a finite angle in [-pi, pi] rad, got {heading_error}"),
            );
        }
        if !(speed.is_finite() && (0.0..=150.0).contains(&speed)) {
            return bad("speed", format!("must be in [0, 150] m/s, got {speed}"));
        }
        let s = t.wrap_s(s);
        let p = t.pose_at(s);
        let (sn, cs) = p.heading.sin_cos();
        let (x, y) = (p.x - lateral * sn, p.y + lateral * cs);
        let yaw = p.heading + heading_error;

        let mut phys = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        phys.integration_parameters.dt = self.params.dt as f32;
        let c = &self.params.car;
        let (sy, cy) = yaw.sin_cos();
        let rb = RigidBodyBuilder::dynamic()
            .translation(Vector::ZERO)
            .rotation(wrap_angle(yaw) as f32)
            .linvel(Vector::new((speed * cy) as f32, (speed * sy) as f32))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                c.mass as f32,
                c.yaw_inertia as f32,
            ))
            .ccd_enabled(true)
            .can_sleep(false)
            .build();
        let body = phys.insert_body(rb);
        let col = ColliderBuilder::cuboid((0.5 * c.length) as f32, (0.5 * c.width) as f32)
            .density(0.0)
            .friction(COLLIDER_FRICTION)
            .restitution(0.0)
            .build();
        self.car_collider = phys.insert_collider(col, Some(body));
        self.body = body;
        self.phys = phys;
        self.phys.integration_parameters.num_solver_iterations = self.params.solver_iterations;
        self.walls = Walls::new(self.params.wall_window);
        let track = Arc::clone(&self.track);
        self.walls
            .rebuild(&mut self.phys, &track, chunk_of(&track, s), [x, y]);

        self.read_body();
        self.proj = track.project(x, y, s, 1.0);
        self.progress = Progress::reset(self.proj.s);
        self.steer = 0.0;
        self.time = 0.0;
        self.steps = 0;
        self.touching = false;
        self.crashes = 0;
        self.last_crash = None;
        self.off_track = self.track_pos().abs() > 1.0;
        self.reached_end = false;
        self.scan_fresh = false;
        Ok(())
    }

    /// Restarts the LIDAR noise from `seed` (as a new world with this seed
    /// would have it).
    pub fn reseed(&mut self, seed: u64) {
        self.params.seed = seed;
        self.lidar.reseed(lidar_seed(seed));
    }

    /// Advances one step of [`WorldParams::dt`] under `action`.
    pub fn step(&mut self, action: Action) -> Result<StepEvents> {
        check_action(&action)?;
        let dt = self.params.dt;
        let c = &self.params.car;
        let max_d = c.steer_rate * dt / c.steer_lock;
        self.steer =
            (self.steer + (action.steer - self.steer).clamp(-max_d, max_d)).clamp(-1.0, 1.0);

        let before = self.cached;
        let vel = self.velocity();
        let speed_before = vel.u.hypot(vel.v);
        let controls = Controls {
            wheel_angle: self.steer * c.steer_lock,
            throttle: action.throttle,
            brake: action.brake,
        };
        let f = car::forces(c, vel, controls, self.track.friction());
        let (sy, cy) = (before.sin, before.cos);
        let fw = Vector::new(
            (cy * f.fx - sy * f.fy) as f32,
            (sy * f.fx + cy * f.fy) as f32,
        );

        // Keep the walls near the car; rebuilding moves the origin to it.
        let track = Arc::clone(&self.track);
        let chunk = chunk_of(&track, self.proj.s);
        if self.walls.needs_rebuild(chunk) {
            let origin = [before.pose.x, before.pose.y];
            if let Some(b) = self.phys.bodies.get_mut(self.body) {
                b.set_translation(Vector::ZERO, true);
            }
            self.walls.rebuild(&mut self.phys, &track, chunk, origin);
        }
        if let Some(b) = self.phys.bodies.get_mut(self.body) {
            b.reset_forces(false);
            b.reset_torques(false);
            b.add_force(fw, true);
            b.add_torque(f.mz as f32, true);
        }
        self.phys.step();
        self.read_body();
        self.time += dt;
        self.steps += 1;
        self.scan_fresh = false;

        let after = self.pose();
        self.proj = track.project(after.x, after.y, self.proj.s, self.params.projection_window);
        let mut ev = StepEvents::default();
        let off = self.track_pos().abs() > 1.0;
        ev.off_track = off;
        ev.left_track = off && !self.off_track;
        self.off_track = off;
        let path = (after.x - before.pose.x).hypot(after.y - before.pose.y);
        let up = self
            .progress
            .update(&track, self.proj.s, self.time, path, off, dt);
        ev.crossed_line = up.crossed_line;
        ev.lap = up.lap.map(|(time, distance)| Lap {
            number: self.progress.laps,
            time,
            distance,
        });
        if !track.is_closed() && !self.reached_end && self.proj.s >= track.length() - 1e-6 {
            self.reached_end = true;
            ev.reached_end = true;
        }
        let contact = self.wall_contact();
        ev.touching_wall = contact.is_some();
        if let Some(left) = contact
            && !self.touching
        {
            let crash = Crash {
                s: self.proj.s,
                speed: speed_before,
                time: self.time,
                left,
            };
            self.crashes += 1;
            self.last_crash = Some(crash);
            ev.crash = Some(crash);
        }
        self.touching = contact.is_some();
        Ok(ev)
    }

    /// Which wall the car touches (`Some(true)` for the left), if any.
    fn wall_contact(&self) -> Option<bool> {
        for &(h, b) in self.walls.handles() {
            if let Some(pair) = self.phys.narrow_phase.contact_pair(self.car_collider, h) {
                let pushed = pair.total_impulse_magnitude() > 0.0;
                let close = pair
                    .find_deepest_contact()
                    .is_some_and(|(_, c)| (c.dist as f64) <= CONTACT_DISTANCE);
                if pushed || close {
                    return Some(b == Boundary::LeftWall);
                }
            }
        }
        None
    }

    /// Computes the LIDAR scan for the current pose (once per step) and
    /// returns it, m.
    pub fn scan(&mut self) -> &[f32] {
        if !self.scan_fresh {
            let p = self.pose();
            let pose = LidarPose {
                x: p.x,
                y: p.y,
                yaw: p.yaw,
                s: self.proj.s,
                track_pos: self.track_pos(),
            };
            self.lidar.scan(&self.track, pose);
            self.scan_fresh = true;
        }
        self.lidar.readings()
    }

    /// What a driver sees now (scans first if the scan is stale).
    pub fn observation(&mut self) -> Observation<'_> {
        self.scan();
        let v = self.velocity();
        Observation {
            time: self.time,
            s: self.proj.s,
            lateral: self.proj.lateral,
            track_pos: self.track_pos(),
            angle: self.angle(),
            speed: v.u,
            lateral_speed: v.v,
            yaw_rate: v.r,
            steer: self.steer,
            scan: self.lidar.readings(),
            track: &self.track,
        }
    }

    /// Reads the body's pose and velocity from rapier into the cache.
    fn read_body(&mut self) {
        let o = self.walls.origin();
        if let Some(b) = self.phys.bodies.get(self.body) {
            let t = b.translation();
            let rot = b.rotation();
            let (c, s) = (rot.cos() as f64, rot.sin() as f64);
            let v = b.linvel();
            self.cached = Cached {
                pose: CarPose {
                    x: o[0] + t.x as f64,
                    y: o[1] + t.y as f64,
                    yaw: s.atan2(c),
                },
                cos: c,
                sin: s,
                vx: v.x as f64,
                vy: v.y as f64,
                r: b.angvel() as f64,
            };
        }
    }

    /// The car's pose in track coordinates.
    pub fn pose(&self) -> CarPose {
        self.cached.pose
    }

    /// The car's velocity in its own frame.
    pub fn velocity(&self) -> BodyVelocity {
        let c = &self.cached;
        BodyVelocity {
            u: c.cos * c.vx + c.sin * c.vy,
            v: -c.sin * c.vx + c.cos * c.vy,
            r: c.r,
        }
    }

    /// The car's velocity in track coordinates, m/s.
    pub fn world_velocity(&self) -> (f64, f64) {
        (self.cached.vx, self.cached.vy)
    }

    /// Speed over ground, m/s.
    pub fn speed(&self) -> f64 {
        let (vx, vy) = self.world_velocity();
        vx.hypot(vy)
    }

    /// The car's projection on the centreline.
    pub fn projection(&self) -> Projection {
        self.proj
    }
    /// Arc length of the car, m.
    pub fn s(&self) -> f64 {
        self.proj.s
    }
    /// Lateral offset from the centreline, m (+ left).
    pub fn lateral(&self) -> f64 {
        self.proj.lateral
    }
    /// SCR trackPos: 2 * lateral / width.
    pub fn track_pos(&self) -> f64 {
        2.0 * self.proj.lateral / self.track.width()
    }
    /// SCR angle: track tangent minus car yaw, rad, in [-pi, pi].
    pub fn angle(&self) -> f64 {
        wrap_angle(self.proj.heading - self.pose().yaw)
    }
    /// Current steering in [-1, 1] (after the rate limit).
    pub fn steer(&self) -> f64 {
        self.steer
    }
    /// Simulated time since the reset, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps since the reset.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Completed laps.
    pub fn laps(&self) -> u32 {
        self.progress.laps
    }
    /// Time of the last completed lap, s.
    pub fn last_lap_time(&self) -> Option<f64> {
        self.progress.last_lap_time
    }
    /// Distance driven in the last completed lap, m.
    pub fn last_lap_distance(&self) -> Option<f64> {
        self.progress.last_lap_distance
    }
    /// Net arc length travelled forward since the reset, m.
    pub fn progress(&self) -> f64 {
        self.progress.progress
    }
    /// Path length driven since the reset, m.
    pub fn distance(&self) -> f64 {
        self.progress.distance
    }
    /// Time spent off the main track since the reset, s.
    pub fn time_off_track(&self) -> f64 {
        self.progress.time_off_track
    }
    /// Whether the car is off the main track now.
    pub fn is_off_track(&self) -> bool {
        self.off_track
    }
    /// Whether the car has touched a wall since the reset.
    pub fn crashed(&self) -> bool {
        self.crashes > 0
    }
    /// Number of separate wall contacts since the reset.
    pub fn crash_count(&self) -> u32 {
        self.crashes
    }
    /// The last wall contact.
    pub fn last_crash(&self) -> Option<Crash> {
        self.last_crash
    }
    /// Whether the car touches a wall now.
    pub fn touching_wall(&self) -> bool {
        self.touching
    }
    /// The track.
    pub fn track(&self) -> &Arc<Track> {
        &self.track
    }
    /// The configuration.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }
    /// The LIDAR.
    pub fn lidar(&self) -> &Lidar {
        &self.lidar
    }

    /// The dynamic state as bytes (body pose and velocity as rapier holds
    /// them, physics origin, steering, time, s), for reproducibility checks.
    pub fn state_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(96);
        if let Some(b) = self.phys.bodies.get(self.body) {
            let t = b.translation();
            let v = b.linvel();
            for f in [t.x, t.y, b.rotation().angle(), v.x, v.y, b.angvel()] {
                out.extend_from_slice(&f.to_le_bytes());
            }
        }
        let o = self.walls.origin();
        for f in [
            o[0],
            o[1],
            self.steer,
            self.time,
            self.proj.s,
            self.proj.lateral,
        ] {
            out.extend_from_slice(&f.to_le_bytes());
        }
        out
    }
}

fn check_action(a: &Action) -> Result<()> {
    for (name, v, lo) in [
        ("steer", a.steer, -1.0),
        ("throttle", a.throttle, 0.0),
        ("brake", a.brake, 0.0),
    ] {
        if !v.is_finite() {
            return Err(SimError::InvalidAction(format!(
                "{name} is not finite ({v})"
            )));
        }
        if !(lo..=1.0).contains(&v) {
            return Err(SimError::InvalidAction(format!(
                "{name} = {v} is outside [{lo}, 1]"
            )));
        }
    }
    Ok(())
}

/// The LIDAR's seed, derived from the world's (a fixed tag mixed in, so
/// that other components seeded from the same world seed draw differently).
fn lidar_seed(seed: u64) -> u64 {
    seed ^ 0x4c49_4441_525f_4e5a
}

/// Wraps an angle to [-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI;
    if w == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        w
    }
}
