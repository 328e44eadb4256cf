//! The track's walls as rapier2d colliders, local in arc length: only the
//! wall chunks within a window of the car's s are in the physics world, as
//! one static polyline collider per side, rebuilt whenever the car enters
//! another chunk. Rebuilding also moves the physics origin to the car, so
//! rapier's `f32` coordinates stay small on a track kilometres across.
//!
//! Far-away walls never take part, so on a self-crossing track (Wheel 2's
//! bridge) the car cannot touch the walls of the other level.
//!
//! Wall polylines are the track's wall chunks with one fix: on the inner
//! side of a corner tighter than the wall offset, the offset curve would
//! fold back on itself (a swallowtail); there the wall offset is clamped to
//! [`FOLD_LIMIT`] times the local radius, so the wall hugs the corner's
//! centre instead of crossing itself.

use rapier2d::prelude::{ColliderBuilder, ColliderHandle, PhysicsWorld, Vector};

use crate::track::{Boundary, CHUNK_LENGTH, Track};

/// Coulomb friction coefficient of the car's and the walls' colliders
/// (dimensionless; rapier combines the two by their average).
pub const COLLIDER_FRICTION: f32 = 0.3;

/// Largest inner wall offset as a fraction of the local centreline radius.
pub const FOLD_LIMIT: f64 = 0.95;

/// The points of chunk `index` of `boundary`, with inner wall offsets
/// clamped where they would fold (edges are returned as the track has
/// them).
pub(crate) fn chunk_points(track: &Track, boundary: Boundary, index: usize) -> Vec<[f64; 2]> {
    let chunk = track.chunk(boundary, index);
    if !boundary.is_wall() {
        return chunk.points.clone();
    }
    let stations = track.stations();
    let sign = if boundary == Boundary::LeftWall {
        1.0
    } else {
        -1.0
    };
    chunk
        .points
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let st = &stations[(chunk.first_station + j).min(stations.len() - 1)];
            // Curvature towards this side: positive when this side is inside.
            let k = st.curvature * sign;
            let off = boundary.offset(st).abs();
            if k > 0.0 && off * k > FOLD_LIMIT {
                let edge = if sign > 0.0 {
                    st.left_edge
                } else {
                    st.right_edge
                };
                let o = (FOLD_LIMIT / k).max(edge.min(off));
                let (x, y) = st.offset_point(sign * o);
                [x, y]
            } else {
                *p
            }
        })
        .collect()
}

/// Index along s of the chunk holding `s` (wrapped or clamped).
pub(crate) fn chunk_of(track: &Track, s: f64) -> usize {
    let n = track.chunk_count();
    let chunks = &track.chunks()[..n];
    let s = track.wrap_s(s);
    chunks
        .partition_point(|c| c.s1 <= s)
        .min(n.saturating_sub(1))
}

/// The chunk indices within `half` chunks of `centre`, in order along s
/// (wrapping on a closed track, clipped on an open one); every chunk once.
pub(crate) fn window(track: &Track, centre: usize, half: usize) -> Vec<usize> {
    let n = track.chunk_count();
    if track.is_closed() {
        // A window wider than the track (half up to usize::MAX) is all of it.
        if half.saturating_mul(2).saturating_add(1) >= n {
            return (0..n).collect();
        }
        (0..=2 * half)
            .map(|k| (centre + n + k - half) % n)
            .collect()
    } else {
        let lo = centre.saturating_sub(half);
        let hi = centre.saturating_add(half).min(n - 1);
        (lo..=hi).collect()
    }
}

/// The active wall colliders.
#[derive(Debug)]
pub(crate) struct Walls {
    /// Half window in chunks.
    half: usize,
    /// The chunk the window is centred on.
    centre: usize,
    /// Physics origin in track coordinates, m.
    origin: [f64; 2],
    /// The colliders of the left and right wall, with their side.
    handles: Vec<(ColliderHandle, Boundary)>,
}

impl Walls {
    /// An empty set that covers `window_m` metres either side of the car.
    pub(crate) fn new(window_m: f64) -> Walls {
        Walls {
            half: (window_m / CHUNK_LENGTH).ceil().max(1.0) as usize,
            centre: usize::MAX,
            origin: [0.0, 0.0],
            handles: Vec::new(),
        }
    }

    /// The physics origin, m.
    pub(crate) fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// The handles of the wall colliders now in the world.
    pub(crate) fn handles(&self) -> &[(ColliderHandle, Boundary)] {
        &self.handles
    }

    /// Whether the window must move for a car at chunk `chunk`.
    pub(crate) fn needs_rebuild(&self, chunk: usize) -> bool {
        chunk != self.centre
    }

    /// Replaces the wall colliders by those around `chunk`, with the
    /// physics origin at `origin` (track coordinates, m).
    pub(crate) fn rebuild(
        &mut self,
        world: &mut PhysicsWorld,
        track: &Track,
        chunk: usize,
        origin: [f64; 2],
    ) {
        for (h, _) in self.handles.drain(..) {
            world.remove_collider(h);
        }
        self.centre = chunk;
        self.origin = origin;
        let ids = window(track, chunk, self.half);
        let closed_loop = track.is_closed() && ids.len() == track.chunk_count();
        for b in [Boundary::LeftWall, Boundary::RightWall] {
            let mut pts: Vec<Vector> = Vec::new();
            for &i in &ids {
                for p in chunk_points(track, b, i) {
                    let v = Vector::new((p[0] - origin[0]) as f32, (p[1] - origin[1]) as f32);
                    if pts.last().is_none_or(|l| l.distance_squared(v) > 1e-8) {
                        pts.push(v);
                    }
                }
            }
            if closed_loop && let Some(&first) = pts.first() {
                pts.push(first);
            }
            if pts.len() < 2 {
                continue;
            }
            let collider = ColliderBuilder::polyline(pts, None)
                .friction(COLLIDER_FRICTION)
                .restitution(0.0)
                .build();
            self.handles
                .push((world.insert_collider(collider, None), b));
        }
    }
}
