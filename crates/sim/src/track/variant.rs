//! Track variants for data that covers more shapes than one track has: the
//! same centreline with the main track's width scaled, and the mirror image
//! (left turns become right turns).
//!
//! A variant is applied to a [`TrackSpec`], so it works for any track, the
//! project's or TORCS's:
//!
//! - **width scale** `k`: the main width becomes `k * width`; the centreline
//!   does not move, both edges move out (or in) by `(k - 1) * width / 2`,
//!   and the strips beyond them (border, side) keep their widths, so the
//!   walls move with the edges.
//! - **mirror**: every arc turns the other way and the left and right strips
//!   swap, i.e. the track reflected in its start line's axis (`y -> -y`).
//!   The SCR sensor's beams are symmetric about the car's axis, so on the
//!   mirrored track beam `i` reads what beam `n - 1 - i` read on the
//!   original, and the steering changes sign: [`mirror_scan`] and
//!   [`mirror_steer`] turn a sample of one into a sample of the other.
//!
//! A variant's name is the base name with a suffix, e.g.
//! `torcs:forza [width x1.4, mirrored]`; [`TrackVariant::base_name`] gives
//! the base back, so a study can tell which real track a model saw.

use serde::{Deserialize, Serialize};

use super::{Shape, TrackSpec, Turn};
use crate::error::{Result, SimError};

/// A shape change of a track: width scale and mirror image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackVariant {
    /// Factor on the main track's width, > 0 and finite (1 keeps it).
    pub width_scale: f64,
    /// Reflect the track left-right.
    pub mirrored: bool,
}

impl Default for TrackVariant {
    fn default() -> Self {
        TrackVariant {
            width_scale: 1.0,
            mirrored: false,
        }
    }
}

/// The marker that opens a variant's suffix in a track name.
const SUFFIX_OPEN: &str = " [";

impl TrackVariant {
    /// Whether the variant changes nothing.
    pub fn is_identity(&self) -> bool {
        self.width_scale == 1.0 && !self.mirrored
    }

    /// Checks the width scale: finite and positive.
    pub fn validate(&self) -> Result<()> {
        if !(self.width_scale.is_finite() && self.width_scale > 0.0) {
            return Err(SimError::param(
                "width_scale",
                format!("must be a finite number > 0, got {}", self.width_scale),
            ));
        }
        Ok(())
    }

    /// The suffix this variant adds to a track's name (empty for the
    /// identity), e.g. ` [width x1.4, mirrored]`.
    pub fn suffix(&self) -> String {
        let mut parts = Vec::new();
        if self.width_scale != 1.0 {
            parts.push(format!("width x{}", self.width_scale));
        }
        if self.mirrored {
            parts.push("mirrored".to_string());
        }
        if parts.is_empty() {
            String::new()
        } else {
            format!("{SUFFIX_OPEN}{}]", parts.join(", "))
        }
    }

    /// The name of the track a variant's name was made from.
    pub fn base_name(name: &str) -> &str {
        match name.find(SUFFIX_OPEN) {
            Some(i) if name.ends_with(']') => &name[..i],
            _ => name,
        }
    }

    /// The spec of the variant of `spec`. The result is checked when it is
    /// built into a [`super::Track`] (a width scale that puts an edge past
    /// the centre of a tight arc is refused there, naming the segment).
    pub fn apply(&self, spec: &TrackSpec) -> Result<TrackSpec> {
        self.validate()?;
        let mut out = spec.clone();
        out.width *= self.width_scale;
        if self.mirrored {
            for seg in &mut out.segments {
                if let Shape::Arc { turn, .. } = &mut seg.shape {
                    *turn = match *turn {
                        Turn::Left => Turn::Right,
                        Turn::Right => Turn::Left,
                    };
                }
                std::mem::swap(&mut seg.left, &mut seg.right);
            }
        }
        out.name = format!("{}{}", spec.name, self.suffix());
        Ok(out)
    }
}

/// The scan the car would read on the mirrored track: the beams in reverse
/// order (the SCR angles are symmetric about the car's axis).
pub fn mirror_scan(scan: &[f32]) -> Vec<f32> {
    scan.iter().rev().copied().collect()
}

/// The steering on the mirrored track: the same magnitude, the other way.
pub fn mirror_steer(steer: f64) -> f64 {
    -steer
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::{Track, builtin};

    fn variant(width_scale: f64, mirrored: bool) -> TrackVariant {
        TrackVariant {
            width_scale,
            mirrored,
        }
    }

    #[test]
    fn width_scaling_keeps_the_centreline_and_moves_both_edges() {
        let spec = builtin::load("oakfield").unwrap().spec().clone();
        let a = Track::new(spec.clone()).unwrap();
        let b = Track::new(variant(1.4, false).apply(&spec).unwrap()).unwrap();
        assert_eq!(a.stations().len(), b.stations().len());
        let grow = 0.5 * (1.4 - 1.0) * spec.width;
        for (p, q) in a.stations().iter().zip(b.stations()) {
            assert_eq!((p.s, p.x, p.y, p.heading), (q.s, q.x, q.y, q.heading));
            assert!((q.left_edge - p.left_edge - grow).abs() < 1e-9);
            assert!((q.right_edge - p.right_edge - grow).abs() < 1e-9);
            assert!((q.left_wall - p.left_wall - grow).abs() < 1e-9);
        }
    }

    #[test]
    fn mirroring_reflects_the_track_and_twice_is_the_identity() {
        let spec = builtin::load("adder-pass").unwrap().spec().clone();
        let m = variant(1.0, true);
        let once = m.apply(&spec).unwrap();
        let a = Track::new(spec.clone()).unwrap();
        let b = Track::new(once.clone()).unwrap();
        for (p, q) in a.stations().iter().zip(b.stations()) {
            assert!((p.x - q.x).abs() < 1e-9 && (p.y + q.y).abs() < 1e-9);
            assert!((p.curvature + q.curvature).abs() < 1e-12);
            assert_eq!((p.left_wall, p.right_wall), (q.right_wall, q.left_wall));
        }
        let mut twice = m.apply(&once).unwrap();
        assert_eq!(twice.segments, spec.segments);
        assert_eq!(TrackVariant::base_name(&twice.name), spec.name);
        twice.name = spec.name.clone();
        assert_eq!(twice, spec);
    }

    #[test]
    fn names_carry_the_variant_and_give_the_base_back() {
        let spec = builtin::load("oakfield").unwrap().spec().clone();
        let v = variant(0.8, true).apply(&spec).unwrap();
        assert_eq!(v.name, "oakfield [width x0.8, mirrored]");
        assert_eq!(TrackVariant::base_name(&v.name), "oakfield");
        assert_eq!(TrackVariant::base_name("torcs:forza"), "torcs:forza");
        assert_eq!(variant(1.0, false).apply(&spec).unwrap(), spec);
    }

    #[test]
    fn a_bad_width_scale_is_refused_naming_it() {
        let spec = builtin::load("oakfield").unwrap().spec().clone();
        for k in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = variant(k, false).apply(&spec).unwrap_err().to_string();
            assert!(e.contains("width_scale"), "{k}: {e}");
        }
    }

    #[test]
    fn mirrored_scans_and_steering_flip() {
        assert_eq!(mirror_scan(&[1.0, 2.0, 3.0]), vec![3.0, 2.0, 1.0]);
        assert_eq!(mirror_steer(0.25), -0.25);
    }
}
