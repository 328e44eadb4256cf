//! Stations: the track sampled along its centreline at most
//! [`MAX_STATION_SPACING`] apart, each exact on its sub-segment.

use serde::{Deserialize, Serialize};

use super::subsegment::SubSegment;

/// Largest distance between consecutive stations, m.
pub const MAX_STATION_SPACING: f64 = 1.0;

/// One sample of the track. Lateral offsets are measured from the
/// centreline along the left normal `(-sin heading, cos heading)`; the
/// `right_*` values are distances to the right, so positive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Station {
    /// Arc length from the start line, m.
    pub s: f64,
    /// Centreline x, m.
    pub x: f64,
    /// Centreline y, m.
    pub y: f64,
    /// Heading of the driving direction, rad (continuous, not wrapped).
    pub heading: f64,
    /// Signed curvature, 1/m (positive turns left).
    pub curvature: f64,
    /// Distance from the centreline to the left main edge, m.
    pub left_edge: f64,
    /// Distance from the centreline to the right main edge, m.
    pub right_edge: f64,
    /// Distance from the centreline to the left wall, m.
    pub left_wall: f64,
    /// Distance from the centreline to the right wall, m.
    pub right_wall: f64,
    /// Index of the sub-segment the station starts (or lies on).
    pub sub: u32,
}

impl Station {
    /// The left unit normal `(-sin h, cos h)`.
    pub fn normal(&self) -> (f64, f64) {
        let (s, c) = self.heading.sin_cos();
        (-s, c)
    }

    /// The point at lateral offset `offset` (m, positive left).
    pub fn offset_point(&self, offset: f64) -> (f64, f64) {
        let (nx, ny) = self.normal();
        (self.x + offset * nx, self.y + offset * ny)
    }
}

/// Samples `subs` into stations; the last station is the end of the last
/// sub-segment.
pub(crate) fn sample(subs: &[SubSegment], half_width: f64) -> Vec<Station> {
    let mut out = Vec::new();
    for (i, sub) in subs.iter().enumerate() {
        let n = (sub.length / MAX_STATION_SPACING).ceil().max(1.0) as usize;
        for j in 0..n {
            let d = sub.length * j as f64 / n as f64;
            out.push(station_at(sub, i, d, half_width));
        }
    }
    if let Some(last) = subs.last() {
        out.push(station_at(last, subs.len() - 1, last.length, half_width));
    }
    out
}

fn station_at(sub: &SubSegment, i: usize, d: f64, half_width: f64) -> Station {
    let p = sub.pose_at(d);
    let (l, r) = sub.strips_at(d);
    Station {
        s: sub.s0 + d,
        x: p.x,
        y: p.y,
        heading: p.heading,
        curvature: sub.curvature,
        left_edge: half_width,
        right_edge: half_width,
        left_wall: half_width + l,
        right_wall: half_width + r,
        sub: i as u32,
    }
}
