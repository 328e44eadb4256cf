//! The boundary geometry a LIDAR sees: for every chunk along s, the left
//! and right polylines of its target (main edges or walls) in `f64`, with
//! bounding boxes and a parry [`Polyline`] for ray casts, and the order in
//! which the chunks near the car are visited (nearest in s first, within
//! the window ahead and behind).

use rapier2d::parry::shape::Polyline;
use rapier2d::prelude::Vector;

use super::params::LidarTarget;
use crate::track::{Boundary, CHUNK_LENGTH, Track, bounding_box};
use crate::world::walls::{chunk_of, chunk_points};

/// One boundary chunk.
#[derive(Debug, Clone)]
pub(crate) struct ChunkGeom {
    /// The points, m.
    pub points: Vec<[f64; 2]>,
    /// Bounding box `[min_x, min_y, max_x, max_y]`, m.
    pub aabb: [f64; 4],
    /// The polyline relative to `centre`, for parry casts.
    pub shape: Polyline,
    /// Centre of the bounding box, m.
    pub centre: [f64; 2],
}

/// All chunks of one target, two per chunk index (left, right).
#[derive(Debug, Clone)]
pub(crate) struct Geometry {
    pub chunks: Vec<ChunkGeom>,
    count: usize,
    closed: bool,
    ahead: usize,
    behind: usize,
}

impl Geometry {
    pub(crate) fn new(track: &Track, target: LidarTarget, ahead_m: f64, behind_m: f64) -> Self {
        let (l, r) = match target {
            LidarTarget::Edges => (Boundary::LeftEdge, Boundary::RightEdge),
            LidarTarget::Walls => (Boundary::LeftWall, Boundary::RightWall),
        };
        let count = track.chunk_count();
        let mut chunks = Vec::with_capacity(2 * count);
        for i in 0..count {
            for b in [l, r] {
                chunks.push(chunk_geom(chunk_points(track, b, i)));
            }
        }
        let k = |m: f64| (m / CHUNK_LENGTH).ceil() as usize + 1;
        Geometry {
            chunks,
            count,
            closed: track.is_closed(),
            ahead: k(ahead_m),
            behind: k(behind_m),
        }
    }

    /// Fills `out` with the chunk indices (into `chunks`) to visit for a car
    /// at arc length `s`: nearest chunk along s first, alternating ahead and
    /// behind.
    pub(crate) fn visit_order(&self, track: &Track, s: f64, out: &mut Vec<u32>) {
        out.clear();
        let n = self.count;
        if n == 0 {
            return;
        }
        let c = chunk_of(track, s);
        let push = |out: &mut Vec<u32>, i: usize| {
            out.push(2 * i as u32);
            out.push(2 * i as u32 + 1);
        };
        push(out, c);
        let limit = if self.closed { n - 1 } else { usize::MAX };
        let mut used = 0;
        for k in 1..=self.ahead.max(self.behind) {
            if k <= self.ahead && used < limit {
                if self.closed {
                    push(out, (c + k) % n);
                    used += 1;
                } else if c + k < n {
                    push(out, c + k);
                }
            }
            if k <= self.behind && used < limit {
                if self.closed {
                    push(out, (c + n - k % n) % n);
                    used += 1;
                } else if k <= c {
                    push(out, c - k);
                }
            }
        }
    }
}

fn chunk_geom(points: Vec<[f64; 2]>) -> ChunkGeom {
    let aabb = bounding_box(&points);
    let centre = [0.5 * (aabb[0] + aabb[2]), 0.5 * (aabb[1] + aabb[3])];
    let verts: Vec<Vector> = points
        .iter()
        .map(|p| Vector::new((p[0] - centre[0]) as f32, (p[1] - centre[1]) as f32))
        .collect();
    ChunkGeom {
        shape: Polyline::new(verts, None),
        points,
        aabb,
        centre,
    }
}

/// Distance from `(x, y)` to the box, m (0 inside).
pub(crate) fn aabb_distance(b: &[f64; 4], x: f64, y: f64) -> f64 {
    let dx = (b[0] - x).max(x - b[2]).max(0.0);
    let dy = (b[1] - y).max(y - b[3]).max(0.0);
    dx.hypot(dy)
}

/// Squared distance from `(x, y)` to the box, m^2 (0 inside).
pub(crate) fn aabb_distance2(b: &[f64; 4], x: f64, y: f64) -> f64 {
    let dx = (b[0] - x).max(x - b[2]).max(0.0);
    let dy = (b[1] - y).max(y - b[3]).max(0.0);
    dx * dx + dy * dy
}

/// Whether the ray from `(x, y)` along `(dx, dy)` meets the box within
/// `t_max` (slab test).
pub(crate) fn ray_meets_aabb(b: &[f64; 4], x: f64, y: f64, dx: f64, dy: f64, t_max: f64) -> bool {
    let (mut t0, mut t1) = (0.0f64, t_max);
    for (o, d, lo, hi) in [(x, dx, b[0], b[2]), (y, dy, b[1], b[3])] {
        if d.abs() < 1e-300 {
            if o < lo || o > hi {
                return false;
            }
        } else {
            let inv = 1.0 / d;
            let (mut a, mut c) = ((lo - o) * inv, (hi - o) * inv);
            if a > c {
                std::mem::swap(&mut a, &mut c);
            }
            t0 = t0.max(a);
            t1 = t1.min(c);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}
