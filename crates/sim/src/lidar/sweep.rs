//! The fast scan: one angular sweep over the nearby boundary segments in
//! the car's frame. Beams are sorted by a pseudo-angle (monotone in the true
//! angle, no trigonometry); each chunk is first culled by its distance and
//! by the beams its bounding box spans that still have a farther best hit;
//! its segments are then binned to the beams they span, and only those
//! beams are intersected. Work is shared between beams, so 1080 beams cost
//! little more than the segments' transforms.

use super::geometry::{Geometry, aabb_distance2};

/// Beams per bin of the running "farthest best hit" maxima.
const BIN: usize = 16;
/// Chunks spanning at most this many beams are intersected beam by beam
/// without binning their segments.
const BRUTE_BEAMS: usize = 4;
/// Slack on pseudo-angle comparisons (the exact test decides).
const EPS: f64 = 1e-9;

/// Pseudo-angle of direction `(x, y)`, in (-2, 2], monotone in
/// `atan2(y, x)`; the branch cut is the negative x axis.
#[inline]
pub(crate) fn pseudo_angle(x: f64, y: f64) -> f64 {
    let d = x.abs() + y.abs();
    if d == 0.0 {
        return 0.0;
    }
    let q = y / d;
    if x >= 0.0 {
        q
    } else if y >= 0.0 {
        2.0 - q
    } else {
        -2.0 - q
    }
}

/// The beams, sorted by angle, and the sweep's scratch buffers.
#[derive(Debug, Clone)]
pub(crate) struct Sweep {
    /// Beam indices in sorted order.
    pub order: Vec<usize>,
    /// Sorted pseudo-angles.
    pa: Vec<f64>,
    /// Sorted car-frame unit directions.
    dir: Vec<(f64, f64)>,
    /// Best hit per sorted beam, m.
    pub best: Vec<f64>,
    /// Maximum of `best` per bin.
    bin_max: Vec<f64>,
    /// Chunk points in the car frame (scratch).
    local: Vec<(f64, f64)>,
    /// Whether every beam points into the car's front half-plane (then
    /// boxes wholly behind the car are skipped).
    front_only: bool,
}

impl Sweep {
    /// Prepares a sweep for beams at `angles` (rad, car frame).
    pub(crate) fn new(angles: &[f64]) -> Sweep {
        let mut order: Vec<usize> = (0..angles.len()).collect();
        let dirs: Vec<(f64, f64)> = angles.iter().map(|a| (a.cos(), a.sin())).collect();
        let key = |i: usize| pseudo_angle(dirs[i].0, dirs[i].1);
        order.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
        Sweep {
            pa: order.iter().map(|&i| key(i)).collect(),
            dir: order.iter().map(|&i| dirs[i]).collect(),
            best: vec![0.0; angles.len()],
            bin_max: vec![0.0; angles.len().div_ceil(BIN)],
            local: Vec::new(),
            front_only: dirs.iter().all(|d| d.0 >= 0.0),
            order,
        }
    }

    /// Sweeps from `(x, y)` with heading `yaw` (rad) over the chunks in
    /// `visit`; afterwards `best` (sorted order) holds each beam's first hit
    /// or `range`.
    pub(crate) fn run(
        &mut self,
        geom: &Geometry,
        visit: &[u32],
        x: f64,
        y: f64,
        yaw: f64,
        range: f64,
    ) {
        let n = self.best.len();
        self.best.fill(range);
        self.bin_max.fill(range);
        let mut global_max = range;
        let (sy, cy) = yaw.sin_cos();
        let to_local = |px: f64, py: f64| {
            let (dx, dy) = (px - x, py - y);
            (cy * dx + sy * dy, -sy * dx + cy * dy)
        };
        for &ci in visit {
            let c = &geom.chunks[ci as usize];
            let b = &c.aabb;
            if self.front_only {
                // Largest forward coordinate over the box (linear in x, y).
                let fx = cy * (if cy > 0.0 { b[2] } else { b[0] } - x);
                let fy = sy * (if sy > 0.0 { b[3] } else { b[1] } - y);
                if fx + fy < 0.0 {
                    continue;
                }
            }
            let d2 = aabb_distance2(b, x, y);
            if d2 >= global_max * global_max {
                continue;
            }
            let dmin = d2.sqrt();
            // Beams the bounding box spans.
            let (j0, j1) = if dmin == 0.0 {
                (0, n)
            } else {
                let corners = [
                    to_local(b[0], b[1]),
                    to_local(b[2], b[1]),
                    to_local(b[2], b[3]),
                    to_local(b[0], b[3]),
                ];
                if crosses_cut_box(&corners) {
                    (0, n)
                } else {
                    let mut lo = f64::INFINITY;
                    let mut hi = f64::NEG_INFINITY;
                    for &(px, py) in &corners {
                        let a = pseudo_angle(px, py);
                        lo = lo.min(a);
                        hi = hi.max(a);
                    }
                    (
                        self.pa.partition_point(|&a| a < lo - EPS),
                        self.pa.partition_point(|&a| a <= hi + EPS),
                    )
                }
            };
            if j0 >= j1 || !self.best[j0..j1].iter().any(|&b| b > dmin) {
                continue;
            }
            if j1 - j0 <= BRUTE_BEAMS {
                // Few beams: walk the points in the world frame once per
                // beam, intersecting only where the point crosses the beam's
                // line (a sign change of the cross product).
                for j in j0..j1 {
                    if self.best[j] <= dmin {
                        continue;
                    }
                    let (lc, ls) = self.dir[j];
                    let d = (cy * lc - sy * ls, sy * lc + cy * ls);
                    let mut bj = self.best[j];
                    let mut prev = (c.points[0][0] - x, c.points[0][1] - y);
                    let mut side = d.0 * prev.1 - d.1 * prev.0 >= 0.0;
                    for p in &c.points[1..] {
                        let q = (p[0] - x, p[1] - y);
                        let sq = d.0 * q.1 - d.1 * q.0 >= 0.0;
                        if sq != side
                            && let Some(t) = hit(d, prev, q)
                            && t < bj
                        {
                            bj = t;
                        }
                        side = sq;
                        prev = q;
                    }
                    self.best[j] = bj;
                }
            } else {
                self.local.clear();
                self.local
                    .extend(c.points.iter().map(|p| to_local(p[0], p[1])));
                let mut pa_prev = pseudo_angle(self.local[0].0, self.local[0].1);
                for k in 1..self.local.len() {
                    let (p, q) = (self.local[k - 1], self.local[k]);
                    let pa_q = pseudo_angle(q.0, q.1);
                    let (lo, hi) = if pa_prev <= pa_q {
                        (pa_prev, pa_q)
                    } else {
                        (pa_q, pa_prev)
                    };
                    pa_prev = pa_q;
                    if crosses_cut(p, q) {
                        let a = self.pa.partition_point(|&a| a < hi - EPS);
                        self.intersect_range(a, n, p, q);
                        let b = self.pa.partition_point(|&a| a <= lo + EPS);
                        self.intersect_range(0, b, p, q);
                    } else {
                        let a = self.pa[j0..j1].partition_point(|&a| a < lo - EPS) + j0;
                        let b = self.pa[j0..j1].partition_point(|&a| a <= hi + EPS) + j0;
                        self.intersect_range(a, b, p, q);
                    }
                }
            }
            // Refresh the bins the chunk touched and the global maximum.
            for bin in j0 / BIN..j1.div_ceil(BIN) {
                let hi = ((bin + 1) * BIN).min(n);
                self.bin_max[bin] = self.best[bin * BIN..hi]
                    .iter()
                    .fold(0.0f64, |m, &b| m.max(b));
            }
            global_max = self.bin_max.iter().fold(0.0f64, |m, &b| m.max(b));
        }
    }

    #[inline]
    fn intersect_range(&mut self, a: usize, b: usize, p: (f64, f64), q: (f64, f64)) {
        for j in a..b {
            if let Some(t) = hit(self.dir[j], p, q)
                && t < self.best[j]
            {
                self.best[j] = t;
            }
        }
    }
}

/// Distance along the unit ray from the origin in direction `d` to the
/// segment `p`-`q`, if they meet.
#[inline]
fn hit(d: (f64, f64), p: (f64, f64), q: (f64, f64)) -> Option<f64> {
    let e = (q.0 - p.0, q.1 - p.1);
    let denom = d.0 * e.1 - d.1 * e.0;
    if denom == 0.0 {
        return None;
    }
    let nu = p.0 * d.1 - p.1 * d.0; // p x d
    let u = nu / denom;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let t = (p.0 * e.1 - p.1 * e.0) / denom; // (p x e) / (d x e)
    (t >= 0.0).then_some(t)
}

/// Whether the segment `p`-`q` crosses the negative x axis (the branch cut
/// of [`pseudo_angle`]).
#[inline]
fn crosses_cut(p: (f64, f64), q: (f64, f64)) -> bool {
    if (p.1 >= 0.0) == (q.1 >= 0.0) {
        return false;
    }
    let x0 = p.0 + (q.0 - p.0) * p.1 / (p.1 - q.1);
    x0 < 0.0
}

/// Whether a box (its corners in the car frame, in order) meets the
/// negative x axis.
fn crosses_cut_box(c: &[(f64, f64); 4]) -> bool {
    (0..4).any(|i| crosses_cut(c[i], c[(i + 1) % 4]) || (c[i].1 == 0.0 && c[i].0 < 0.0))
}
