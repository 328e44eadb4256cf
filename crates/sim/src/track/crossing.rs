//! Detecting whether a track crosses itself (non-local edge intersections).
//!
//! A track crosses itself where its road runs over (or under) another
//! stretch of itself, as TORCS's Wheel 2 does at its bridge. The test looks
//! at the **main edges** (the left and right borders of the asphalt, as
//! polylines through the stations), not at the walls: two stretches of road
//! that run side by side may well have overlapping run-off areas without the
//! road itself overlapping, and the walls would report that as a crossing.
//! Two pieces of edge count as a crossing only when they are far apart in
//! arc length (more than [`CrossingParams::local_window`]), so neighbouring
//! pieces that share an end point, and the joint of a closed track, do not.
//!
//! Pieces are binned into a uniform grid and only pairs sharing a cell are
//! tested, so Spring's 22 km (some 44 000 pieces) takes milliseconds.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::Track;

/// Settings of the self-crossing test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrossingParams {
    /// Pieces closer than this many track widths of arc length are
    /// neighbours, never a crossing.
    pub local_window_widths: f64,
    /// Smallest neighbourhood in arc length, m, whatever the width.
    pub min_local_window_m: f64,
    /// Side of a grid cell, m.
    pub cell_m: f64,
}

impl Default for CrossingParams {
    fn default() -> Self {
        CrossingParams {
            local_window_widths: 3.0,
            min_local_window_m: 10.0,
            cell_m: 8.0,
        }
    }
}

impl CrossingParams {
    /// Arc-length neighbourhood, m, for a track of main width `width` m.
    pub fn local_window(&self, width: f64) -> f64 {
        (self.local_window_widths * width).max(self.min_local_window_m)
    }
}

/// One place where two pieces of main edge, far apart in arc length, meet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// Arc length of the first piece, m (the smaller of the two).
    pub s_a: f64,
    /// Arc length of the second piece, m.
    pub s_b: f64,
    /// x of the intersection, m.
    pub x: f64,
    /// y of the intersection, m.
    pub y: f64,
}

/// Whether the main edges of `track` cross anywhere away from each other
/// in arc length (default [`CrossingParams`]).
pub fn is_self_crossing(track: &Track) -> bool {
    !crossings(track, &CrossingParams::default()).is_empty()
}

struct Piece {
    a: [f64; 2],
    b: [f64; 2],
    s: f64,
}

/// Every intersection of two main-edge pieces that are more than the local
/// window apart in arc length, ordered by `s_a` then `s_b`.
pub fn crossings(track: &Track, params: &CrossingParams) -> Vec<Crossing> {
    let st = track.stations();
    let mut pieces = Vec::with_capacity(2 * st.len());
    for left in [true, false] {
        for w in st.windows(2) {
            let off = |s: &super::Station| if left { s.left_edge } else { -s.right_edge };
            let (ax, ay) = w[0].offset_point(off(&w[0]));
            let (bx, by) = w[1].offset_point(off(&w[1]));
            pieces.push(Piece {
                a: [ax, ay],
                b: [bx, by],
                s: 0.5 * (w[0].s + w[1].s),
            });
        }
    }
    let cell = params.cell_m.max(1e-3);
    let key = |v: f64| (v / cell).floor() as i64;
    let mut grid: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
    for (i, p) in pieces.iter().enumerate() {
        let (x0, x1) = (key(p.a[0].min(p.b[0])), key(p.a[0].max(p.b[0])));
        let (y0, y1) = (key(p.a[1].min(p.b[1])), key(p.a[1].max(p.b[1])));
        for cx in x0..=x1 {
            for cy in y0..=y1 {
                grid.entry((cx, cy)).or_default().push(i as u32);
            }
        }
    }
    let window = params.local_window(track.width());
    let mut out = Vec::new();
    for (&(cx, cy), ids) in &grid {
        for (k, &i) in ids.iter().enumerate() {
            let p = &pieces[i as usize];
            for &j in &ids[k + 1..] {
                let q = &pieces[j as usize];
                if track.ds(p.s, q.s).abs() <= window {
                    continue;
                }
                let Some((x, y)) = intersect(p, q) else {
                    continue;
                };
                // Count each intersection once: in the cell that holds it.
                if key(x) != cx || key(y) != cy {
                    continue;
                }
                let (s_a, s_b) = if p.s <= q.s { (p.s, q.s) } else { (q.s, p.s) };
                out.push(Crossing { s_a, s_b, x, y });
            }
        }
    }
    out.sort_by(|u, v| u.s_a.total_cmp(&v.s_a).then(u.s_b.total_cmp(&v.s_b)));
    out
}

/// The intersection point of two segments, if they meet. Each piece is
/// taken half-open (its start point in, its end point out), so a crossing
/// exactly at a station is counted once, not once per adjacent piece;
/// parallel pieces are taken not to cross.
fn intersect(p: &Piece, q: &Piece) -> Option<(f64, f64)> {
    let r = [p.b[0] - p.a[0], p.b[1] - p.a[1]];
    let s = [q.b[0] - q.a[0], q.b[1] - q.a[1]];
    let den = r[0] * s[1] - r[1] * s[0];
    if den.abs() < 1e-12 {
        return None;
    }
    let w = [q.a[0] - p.a[0], q.a[1] - p.a[1]];
    let t = (w[0] * s[1] - w[1] * s[0]) / den;
    let u = (w[0] * r[1] - w[1] * r[0]) / den;
    ((0.0..1.0).contains(&t) && (0.0..1.0).contains(&u))
        .then(|| (p.a[0] + t * r[0], p.a[1] + t * r[1]))
}
