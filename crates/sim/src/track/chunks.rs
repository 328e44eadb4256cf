//! The track's boundaries (main edges and walls) as polylines cut into
//! chunks of about [`CHUNK_LENGTH`] metres of arc length, each with its
//! bounding box, so that ray casts and colliders only see the stretch of
//! track near the car. Consecutive chunks share their end points.

use serde::{Deserialize, Serialize};

use super::{Station, Track};

/// Arc length covered by one chunk, m.
pub const CHUNK_LENGTH: f64 = 20.0;

/// Which boundary a chunk belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Boundary {
    /// The left edge of the main track (SCR's `track` sensors stop here).
    LeftEdge,
    /// The right edge of the main track.
    RightEdge,
    /// The left wall (outer edge of the outermost left strip).
    LeftWall,
    /// The right wall.
    RightWall,
}

impl Boundary {
    /// All four, in storage order.
    pub const ALL: [Boundary; 4] = [
        Boundary::LeftEdge,
        Boundary::RightEdge,
        Boundary::LeftWall,
        Boundary::RightWall,
    ];

    /// Lateral offset of this boundary at a station, m (positive left).
    pub fn offset(self, st: &Station) -> f64 {
        match self {
            Boundary::LeftEdge => st.left_edge,
            Boundary::RightEdge => -st.right_edge,
            Boundary::LeftWall => st.left_wall,
            Boundary::RightWall => -st.right_wall,
        }
    }

    /// Whether this is a wall (rather than a main edge).
    pub fn is_wall(self) -> bool {
        matches!(self, Boundary::LeftWall | Boundary::RightWall)
    }
}

/// A piece of one boundary polyline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chunk {
    /// The boundary this piece belongs to.
    pub boundary: Boundary,
    /// Index of this chunk along s (the same for all four boundaries).
    pub index: usize,
    /// Arc length of the first point, m.
    pub s0: f64,
    /// Arc length of the last point, m.
    pub s1: f64,
    /// Index of the station of the first point.
    pub first_station: usize,
    /// The points, x and y in m; at least two.
    pub points: Vec<[f64; 2]>,
    /// Bounding box `[min_x, min_y, max_x, max_y]`, m.
    pub aabb: [f64; 4],
}

/// Bounding box `[min_x, min_y, max_x, max_y]` of `points`, m (inverted,
/// +-infinity, when there are none).
pub(crate) fn bounding_box(points: &[[f64; 2]]) -> [f64; 4] {
    let mut aabb = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in points {
        aabb[0] = aabb[0].min(p[0]);
        aabb[1] = aabb[1].min(p[1]);
        aabb[2] = aabb[2].max(p[0]);
        aabb[3] = aabb[3].max(p[1]);
    }
    aabb
}

/// Cuts the four boundaries of `stations` into chunks; chunks are stored
/// boundary by boundary, each boundary's in order of s.
pub(crate) fn build(stations: &[Station]) -> Vec<Chunk> {
    let mut cuts = vec![0usize];
    let mut next = CHUNK_LENGTH;
    for (i, st) in stations.iter().enumerate().skip(1) {
        if st.s >= next && i + 1 < stations.len() {
            cuts.push(i);
            next = st.s + CHUNK_LENGTH;
        }
    }
    let last = stations.len().saturating_sub(1);
    cuts.push(last);
    let mut out = Vec::new();
    for b in Boundary::ALL {
        for (index, w) in cuts.windows(2).enumerate() {
            let (i0, i1) = (w[0], w[1]);
            let points: Vec<[f64; 2]> = stations[i0..=i1]
                .iter()
                .map(|st| {
                    let (x, y) = st.offset_point(b.offset(st));
                    [x, y]
                })
                .collect();
            let aabb = bounding_box(&points);
            out.push(Chunk {
                boundary: b,
                index,
                s0: stations[i0].s,
                s1: stations[i1].s,
                first_station: i0,
                points,
                aabb,
            });
        }
    }
    out
}

impl Track {
    /// Number of chunks along s (per boundary).
    pub fn chunk_count(&self) -> usize {
        self.chunks().len() / Boundary::ALL.len()
    }

    /// The chunk of `boundary` with index `index` along s.
    pub fn chunk(&self, boundary: Boundary, index: usize) -> &Chunk {
        let n = self.chunk_count();
        let b = Boundary::ALL
            .iter()
            .position(|&x| x == boundary)
            .unwrap_or(0);
        &self.chunks()[b * n + index]
    }

    /// Indices along s of the chunks that overlap
    /// `[s - behind, s + ahead]`, nearest to `s` first, wrapping on a
    /// closed track.
    pub fn chunks_near(&self, s: f64, behind: f64, ahead: f64) -> Vec<usize> {
        let n = self.chunk_count();
        if n == 0 {
            return Vec::new();
        }
        let first = &self.chunks()[..n];
        let mut hits: Vec<(f64, usize)> = Vec::new();
        let window = 0.5 * (behind.max(0.0) + ahead.max(0.0));
        let centre = s + 0.5 * (ahead.max(0.0) - behind.max(0.0));
        for &(lo, hi) in self.s_ranges(centre, window).as_slice() {
            let start = first.partition_point(|c| c.s1 < lo);
            for c in &first[start..] {
                if c.s0 > hi {
                    break;
                }
                let mid = 0.5 * (c.s0 + c.s1);
                hits.push((self.ds(s, mid).abs(), c.index));
            }
        }
        hits.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        hits.dedup_by_key(|h| h.1);
        let mut seen = vec![false; n];
        hits.into_iter()
            .filter_map(|(_, i)| (!std::mem::replace(&mut seen[i], true)).then_some(i))
            .collect()
    }
}
