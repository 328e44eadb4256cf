//! Projection of a point to track coordinates, local in arc length: only the
//! stretch within a window around a hint `s` is considered, so that a
//! self-crossing track resolves to the road the car is on.

use serde::{Deserialize, Serialize};

use super::Track;

/// A point in track coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Projection {
    /// Arc length of the nearest centreline point, m, in `[0, length)` on a
    /// closed track.
    pub s: f64,
    /// Signed lateral offset from the centreline, m (positive left).
    pub lateral: f64,
    /// Heading of the track tangent there, rad.
    pub heading: f64,
    /// Signed curvature there, 1/m.
    pub curvature: f64,
    /// Distance from the point to the nearest centreline point, m (equal to
    /// `|lateral|` unless the point is beyond an open track's end).
    pub distance: f64,
}

/// The one or two ranges of arc length a window covers (two when it wraps
/// past the start of a closed track); see [`Track::s_ranges`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SRanges {
    ranges: [(f64, f64); 2],
    count: usize,
}

impl SRanges {
    fn one(lo: f64, hi: f64) -> SRanges {
        SRanges {
            ranges: [(lo, hi), (0.0, 0.0)],
            count: 1,
        }
    }

    fn two(a: (f64, f64), b: (f64, f64)) -> SRanges {
        SRanges {
            ranges: [a, b],
            count: 2,
        }
    }

    /// The ranges `(lo, hi)`, m, in order of the window.
    pub fn as_slice(&self) -> &[(f64, f64)] {
        &self.ranges[..self.count]
    }
}

impl Track {
    /// Projects `(x, y)` onto the centreline within `window` metres of arc
    /// length either side of `s_hint`. Exact on every sub-segment; does not
    /// allocate (the world projects the car every step).
    pub fn project(&self, x: f64, y: f64, s_hint: f64, window: f64) -> Projection {
        let subs = self.subsegments();
        let mut best: Option<Projection> = None;
        for &(lo, hi) in self.s_ranges(s_hint, window).as_slice() {
            for sub in &subs[self.sub_index(lo)..] {
                if sub.s0 > hi {
                    break;
                }
                let a = (lo - sub.s0).max(0.0);
                let b = (hi - sub.s0).min(sub.length);
                if a > b {
                    continue;
                }
                let d = sub.nearest_local(x, y, a, b).clamp(a, b);
                let p = sub.pose_at(d);
                let d2 = (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y);
                if best.is_none_or(|bp| d2 < bp.distance * bp.distance) {
                    let (sn, cs) = p.heading.sin_cos();
                    best = Some(Projection {
                        s: self.wrap_s(sub.s0 + d),
                        lateral: -(x - p.x) * sn + (y - p.y) * cs,
                        heading: p.heading,
                        curvature: sub.curvature,
                        distance: d2.sqrt(),
                    });
                }
            }
        }
        // s_ranges always yields at least one non-empty range over a track
        // with at least one sub-segment, which Track::new guarantees.
        best.unwrap_or(Projection {
            s: self.wrap_s(s_hint),
            lateral: 0.0,
            heading: 0.0,
            curvature: 0.0,
            distance: f64::INFINITY,
        })
    }

    /// Projects `(x, y)` against the whole track (for a start pose or a
    /// point with no history). Ambiguous where the track crosses itself.
    pub fn project_global(&self, x: f64, y: f64) -> Projection {
        self.project(x, y, 0.5 * self.length(), self.length())
    }

    /// The ranges of arc length, inside `[0, length]`, covered by
    /// `[s_hint - window, s_hint + window]` (two ranges when it wraps).
    pub fn s_ranges(&self, s_hint: f64, window: f64) -> SRanges {
        let l = self.length();
        let w = window.max(0.0);
        if !self.is_closed() {
            return SRanges::one((s_hint - w).clamp(0.0, l), (s_hint + w).clamp(0.0, l));
        }
        if 2.0 * w >= l {
            return SRanges::one(0.0, l);
        }
        let c = self.wrap_s(s_hint);
        let (lo, hi) = (c - w, c + w);
        if lo < 0.0 {
            SRanges::two((lo + l, l), (0.0, hi))
        } else if hi > l {
            SRanges::two((lo, l), (0.0, hi - l))
        } else {
            SRanges::one(lo, hi)
        }
    }
}
