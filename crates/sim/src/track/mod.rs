//! The track model: a [`TrackSpec`] (segments in the shared vocabulary) is
//! built into a [`Track`]: sub-segments, stations at most 1 m apart, the
//! closure of the loop, and the local queries the world, the LIDAR and the
//! drivers use (projection to track coordinates, edge and wall chunks).

pub mod builtin;
pub mod catalog;
mod chunks;
pub mod crossing;
pub mod hairpin;
pub mod info;
mod query;
mod segment;
mod station;
mod subsegment;
pub mod toml_format;
pub mod torcs;
pub mod variant;

pub(crate) use chunks::bounding_box;
pub use chunks::{Boundary, CHUNK_LENGTH, Chunk};
pub use query::{Projection, SRanges};
pub use segment::{Segment, Shape, SideStrips, Turn};
pub use station::{MAX_STATION_SPACING, Station};
pub use subsegment::{Pose2, SubSegment};
pub use variant::TrackVariant;

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};

/// Largest gap between the end and the start of a closed track, m, that
/// the project's own loader accepts.
pub const CLOSURE_GAP_TOLERANCE: f64 = 0.5;
/// The longest centreline a track may have, m: ten times TORCS's Spring
/// (22 km), the longest circuit of its data. A file claiming more (a
/// damaged length, an arc of a million turns) is refused instead of
/// sampled a station per metre until memory runs out.
pub const MAX_TRACK_LENGTH_M: f64 = 220_000.0;
/// Largest heading mismatch at the closure of a closed track, degrees.
pub const CLOSURE_HEADING_TOLERANCE_DEG: f64 = 1.0;

/// Everything needed to build a track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackSpec {
    /// Display name, e.g. `torcs:forza` or `oakfield`.
    pub name: String,
    /// Where the spec came from (a path or a name), used in error messages.
    pub origin: String,
    /// Main track width, m, constant.
    pub width: f64,
    /// Whether the track is a loop (laps) or open (a run from start to end).
    pub closed: bool,
    /// Friction coefficient of the main surface (1.0 when unknown).
    pub friction: f64,
    /// The segments in driving order; the first starts at the start line,
    /// heading +x, left = +y.
    pub segments: Vec<Segment>,
}

impl TrackSpec {
    /// A track written in code (tests, benches, figures): `origin` is its
    /// name and the surface grips as the default (friction 1).
    pub fn in_code(name: &str, width: f64, closed: bool, segments: Vec<Segment>) -> TrackSpec {
        TrackSpec {
            name: name.into(),
            origin: name.into(),
            width,
            closed,
            friction: 1.0,
            segments,
        }
    }

    /// A closed `stadium` of width `width_m` written in code: a straight of
    /// `straight_m` from the start line, a left half circle of radius
    /// `radius_m`, the straight back and a half circle home; `strips` on
    /// both sides.
    pub fn stadium(straight_m: f64, radius_m: f64, width_m: f64, strips: SideStrips) -> TrackSpec {
        let turn = Shape::arc(Turn::Left, radius_m, 180.0);
        let segments = [
            ("s1", Shape::straight(straight_m)),
            ("a1", turn),
            ("s2", Shape::straight(straight_m)),
            ("a2", turn),
        ];
        let segments = segments
            .into_iter()
            .map(|(name, shape)| Segment::new(name, shape, strips))
            .collect();
        TrackSpec::in_code("stadium", width_m, true, segments)
    }
}

/// How far the end of the track is from its start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Closure {
    /// Distance between the end of the last segment and the start line, m.
    pub gap_m: f64,
    /// Heading mismatch at the joint, degrees, in (-180, 180].
    pub heading_deg: f64,
}

/// A built track: sub-segments, stations and chunked boundaries.
#[derive(Debug, Clone)]
pub struct Track {
    spec: TrackSpec,
    subs: Vec<SubSegment>,
    stations: Vec<Station>,
    chunks: Vec<Chunk>,
    length: f64,
    closure: Closure,
    warnings: Vec<String>,
}

impl Track {
    /// Builds a track, checking every number of the spec. Closure is
    /// measured, not enforced: see [`Track::check_closure`].
    pub fn new(spec: TrackSpec) -> Result<Track> {
        validate(&spec)?;
        let start = Pose2 {
            x: 0.0,
            y: 0.0,
            heading: 0.0,
        };
        let (subs, end) = subsegment::expand(&spec.segments, start);
        let length: f64 = subs.iter().map(|s| s.length).sum();
        // refused before a station is sampled every metre of it
        if length.is_nan() || length > MAX_TRACK_LENGTH_M {
            return Err(SimError::track(
                &spec.origin,
                format!(
                    "the track is {length} m long: more than {MAX_TRACK_LENGTH_M} m (ten times \
                     the longest circuit raced) is not a track"
                ),
            ));
        }
        let stations = station::sample(&subs, 0.5 * spec.width);
        let dh = (end.heading - start.heading + std::f64::consts::PI)
            .rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        let closure = Closure {
            gap_m: (end.x - start.x).hypot(end.y - start.y),
            heading_deg: dh.to_degrees(),
        };
        let chunks = chunks::build(&stations);
        Ok(Track {
            spec,
            subs,
            stations,
            chunks,
            length,
            closure,
            warnings: Vec::new(),
        })
    }

    /// The track with `warnings` attached (what its file loader passed over;
    /// see [`Track::warnings`]).
    pub fn with_warnings(mut self, warnings: Vec<String>) -> Track {
        self.warnings = warnings;
        self
    }

    /// What the loader passed over in the track's file (TORCS attributes in
    /// sections the geometry does not use), one line each, for the caller
    /// to show; empty for a clean file.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Fails when a closed track's end misses its start by more than the
    /// tolerances ([`CLOSURE_GAP_TOLERANCE`], [`CLOSURE_HEADING_TOLERANCE_DEG`]).
    pub fn check_closure(&self) -> Result<()> {
        if !self.spec.closed {
            return Ok(());
        }
        let c = self.closure;
        if c.gap_m > CLOSURE_GAP_TOLERANCE || c.heading_deg.abs() > CLOSURE_HEADING_TOLERANCE_DEG {
            return Err(SimError::track(
                &self.spec.origin,
                format!(
                    "the track does not close: its end is {:.3} m from the start line \
                     (tolerance {CLOSURE_GAP_TOLERANCE} m) with a heading mismatch of \
                     {:.3} deg (tolerance {CLOSURE_HEADING_TOLERANCE_DEG} deg); fix the \
                     segments or mark the track open (closed = false)",
                    c.gap_m, c.heading_deg
                ),
            ));
        }
        Ok(())
    }

    /// The spec the track was built from.
    pub fn spec(&self) -> &TrackSpec {
        &self.spec
    }
    /// Display name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }
    /// Main track width, m.
    pub fn width(&self) -> f64 {
        self.spec.width
    }
    /// Whether the track is a loop.
    pub fn is_closed(&self) -> bool {
        self.spec.closed
    }
    /// Friction coefficient of the main surface.
    pub fn friction(&self) -> f64 {
        self.spec.friction
    }
    /// Centreline length, m (sum of the sub-segment lengths).
    pub fn length(&self) -> f64 {
        self.length
    }
    /// Closure of the loop.
    pub fn closure(&self) -> Closure {
        self.closure
    }
    /// The constant-curvature pieces, in order.
    pub fn subsegments(&self) -> &[SubSegment] {
        &self.subs
    }
    /// The stations, in order; the last is the end of the track.
    pub fn stations(&self) -> &[Station] {
        &self.stations
    }
    /// The boundary chunks (see [`Track::chunks_near`]).
    pub fn chunks(&self) -> &[Chunk] {
        &self.chunks
    }
    /// Smallest centreline radius, m (infinite for a track of straights).
    pub fn min_radius(&self) -> f64 {
        self.subs
            .iter()
            .filter(|s| s.curvature != 0.0)
            .map(|s| 1.0 / s.curvature.abs())
            .fold(f64::INFINITY, f64::min)
    }

    /// Wraps `s` into `[0, length)` on a closed track; clamps it to
    /// `[0, length]` on an open one.
    pub fn wrap_s(&self, s: f64) -> f64 {
        if self.spec.closed {
            s.rem_euclid(self.length)
        } else {
            s.clamp(0.0, self.length)
        }
    }

    /// Signed arc-length difference `to - from`, the short way round on a
    /// closed track.
    pub fn ds(&self, from: f64, to: f64) -> f64 {
        let d = to - from;
        if self.spec.closed {
            let l = self.length;
            (d + 0.5 * l).rem_euclid(l) - 0.5 * l
        } else {
            d
        }
    }

    /// The exact centreline pose at arc length `s` (wrapped or clamped).
    pub fn pose_at(&self, s: f64) -> Pose2 {
        let s = self.wrap_s(s);
        let i = self.sub_index(s);
        let sub = &self.subs[i];
        sub.pose_at((s - sub.s0).clamp(0.0, sub.length))
    }

    /// Signed curvature at arc length `s`, 1/m.
    pub fn curvature_at(&self, s: f64) -> f64 {
        self.subs[self.sub_index(self.wrap_s(s))].curvature
    }

    /// Distances from the centreline to the (left, right) walls at `s`, m.
    pub fn walls_at(&self, s: f64) -> (f64, f64) {
        let s = self.wrap_s(s);
        let sub = &self.subs[self.sub_index(s)];
        let (l, r) = sub.strips_at(s - sub.s0);
        let hw = 0.5 * self.spec.width;
        (hw + l, hw + r)
    }

    /// Index of the sub-segment holding `s` (already in range).
    pub fn sub_index(&self, s: f64) -> usize {
        match self.subs.partition_point(|sub| sub.s0 <= s) {
            0 => 0,
            i => i - 1,
        }
    }

    /// Index of the last station at or before `s` (already in range).
    pub fn station_index(&self, s: f64) -> usize {
        match self.stations.partition_point(|st| st.s <= s) {
            0 => 0,
            i => (i - 1).min(self.stations.len().saturating_sub(2)),
        }
    }
}

fn validate(spec: &TrackSpec) -> Result<()> {
    let err = |m: String| Err(SimError::track(&spec.origin, m));
    if !(spec.width.is_finite() && spec.width > 0.0) {
        return err(format!(
            "track width must be a positive number of metres, got {}",
            spec.width
        ));
    }
    if !(spec.friction.is_finite() && spec.friction > 0.0) {
        return err(format!(
            "surface friction must be positive, got {}",
            spec.friction
        ));
    }
    if spec.segments.is_empty() {
        return err("the track has no segments".into());
    }
    let pos = |v: f64| v.is_finite() && v > 0.0;
    let nonneg = |v: f64| v.is_finite() && v >= 0.0;
    for seg in &spec.segments {
        let at = |m: String| err(format!("segment '{}': {m}", seg.name));
        match seg.shape {
            Shape::Straight { length } if !pos(length) => {
                return at(format!("length must be positive and finite, got {length}"));
            }
            Shape::Arc {
                radius,
                end_radius,
                angle,
                ..
            } => {
                if !pos(radius) {
                    return at(format!("radius must be positive and finite, got {radius}"));
                }
                if !pos(end_radius) {
                    return at(format!(
                        "end radius must be positive and finite, got {end_radius}"
                    ));
                }
                if !pos(angle) {
                    return at(format!(
                        "arc angle must be positive and finite, got {angle} rad"
                    ));
                }
                if radius.min(end_radius) < 0.5 * spec.width {
                    return at(format!(
                        "radius {} m is below half the track width ({} m): the inner edge would fold",
                        radius.min(end_radius),
                        0.5 * spec.width
                    ));
                }
            }
            _ => {}
        }
        if seg.steps == 0 {
            return at("steps must be at least 1".into());
        }
        for (side, st) in [("left", &seg.left), ("right", &seg.right)] {
            for (what, v) in [
                ("border", st.border),
                ("side start width", st.side_start),
                ("side end width", st.side_end),
            ] {
                if !nonneg(v) {
                    return at(format!("{side} {what} must be zero or positive, got {v}"));
                }
            }
        }
    }
    Ok(())
}
