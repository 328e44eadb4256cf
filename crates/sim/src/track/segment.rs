//! The vocabulary tracks are written in, shared by the project's TOML format
//! and the TORCS importer: straights and arcs (with spirals from a radius to
//! an end radius), each with the strips beyond the main track on either side.

use serde::{Deserialize, Serialize};

/// Which way an arc turns, seen in the driving direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Turn {
    /// Counter-clockwise seen from above (TORCS `lft`).
    Left,
    /// Clockwise seen from above (TORCS `rgt`).
    Right,
}

impl Turn {
    /// +1 for left, -1 for right: the sign of the curvature.
    pub fn sign(self) -> f64 {
        match self {
            Turn::Left => 1.0,
            Turn::Right => -1.0,
        }
    }
}

/// The centreline shape of one segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// A straight of `length` metres.
    Straight {
        /// Length along the centreline, m.
        length: f64,
    },
    /// An arc of the centreline; a spiral when `end_radius != radius`.
    Arc {
        /// Direction of the turn.
        turn: Turn,
        /// Centreline radius at the start, m.
        radius: f64,
        /// Centreline radius at the end, m (equal to `radius` for a circle).
        end_radius: f64,
        /// Total turning angle, rad, positive.
        angle: f64,
    },
}

impl Shape {
    /// A straight of `length_m` metres.
    pub fn straight(length_m: f64) -> Shape {
        Shape::Straight { length: length_m }
    }

    /// A circular arc of radius `radius_m` turning `angle_deg` degrees.
    pub fn arc(turn: Turn, radius_m: f64, angle_deg: f64) -> Shape {
        Shape::Arc {
            turn,
            radius: radius_m,
            end_radius: radius_m,
            angle: angle_deg.to_radians(),
        }
    }

    /// Nominal centreline length, m: `length`, or `(R0 + R1) / 2 * angle`
    /// for an arc (a TORCS spiral's built length differs, see
    /// [`crate::track::SubSegment`]).
    pub fn nominal_length(&self) -> f64 {
        match *self {
            Shape::Straight { length } => length,
            Shape::Arc {
                radius,
                end_radius,
                angle,
                ..
            } => 0.5 * (radius + end_radius) * angle,
        }
    }
}

/// The strips beyond one main-track edge of a segment, in metres, from the
/// main edge outwards: the border (kerb), then the side. The wall stands at
/// the outer edge of the outermost strip.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SideStrips {
    /// Border width, m, constant over the segment.
    pub border: f64,
    /// Side width at the segment's start, m.
    pub side_start: f64,
    /// Side width at the segment's end, m (varies linearly in between:
    /// linearly in turned angle on arcs).
    pub side_end: f64,
}

impl SideStrips {
    /// Constant strips: a border and a side of fixed widths.
    pub fn constant(border: f64, side: f64) -> Self {
        SideStrips {
            border,
            side_start: side,
            side_end: side,
        }
    }

    /// Offset of the wall beyond the main edge at fraction `f` (0..1) of the
    /// segment, m.
    pub fn wall_beyond_edge(&self, f: f64) -> f64 {
        self.border + self.side_start + (self.side_end - self.side_start) * f
    }
}

/// One segment of a track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// The segment's name in its file (or its 1-based index), for messages.
    pub name: String,
    /// Centreline shape.
    pub shape: Shape,
    /// Number of sub-steps the segment is cut into (TORCS `profil steps`);
    /// at least 1. A spiral's sub-steps have radii spaced linearly from
    /// `radius` to `end_radius`.
    pub steps: u32,
    /// Strips beyond the left main edge.
    pub left: SideStrips,
    /// Strips beyond the right main edge.
    pub right: SideStrips,
}

impl Segment {
    /// A segment of one sub-step with the same strips on both sides, as a
    /// track written in code has.
    pub fn new(name: &str, shape: Shape, strips: SideStrips) -> Segment {
        Segment {
            name: name.into(),
            shape,
            steps: 1,
            left: strips,
            right: strips,
        }
    }
}
