//! One TORCS segment's centreline shape and sub-step count, shared by the
//! version 3 and version 4 readers (rules 3-5 of REFERENCE.md).
//!
//! `str` has length `lg`; `lft` / `rgt` have `radius`, `end radius` (default:
//! `radius`) and `arc`. The sub-step count follows TORCS: a `profil` other
//! than "spline" gives one step; else `profil steps` (default 1), and when
//! that is 1, `floor(L / s) + 1` with `s` the segment's `profil steps length`,
//! else Main Track's, when `s > 0`. TORCS computes this in 32-bit floats, and
//! so does [`sub_steps`], so that counts match exactly.

use super::Geometry;
use super::params::Section;
use crate::error::{Result, SimError};
use crate::track::{Segment, Shape, SideStrips, Turn};

/// Most sub-steps one segment may be cut into (a guard against a tiny
/// `profil steps length`).
pub const MAX_SUB_STEPS: u32 = 100_000;

/// The shape of the segment `seg` (which has a `type`), and its sub-step
/// count given Main Track's `profil steps length` (0 when absent).
pub fn shape_and_steps(seg: &Section, global_step_len: f64, origin: &str) -> Result<(Shape, u32)> {
    let err = |m: String| SimError::track(origin, format!("segment '{}': {m}", seg.name));
    let positive = |key: &str, v: Option<f64>| -> Result<f64> {
        match v {
            None => Err(err(format!("has no \"{key}\""))),
            Some(v) if v.is_finite() && v > 0.0 => Ok(v),
            Some(v) => Err(err(format!(
                "\"{key}\" must be positive and finite, got {v}"
            ))),
        }
    };
    let kind = seg.str("type").unwrap_or("");
    let (shape, nominal_f32) = match kind {
        "str" => {
            let length = positive("lg", seg.num("lg"))?;
            (Shape::Straight { length }, length as f32)
        }
        "lft" | "rgt" => {
            let radius = positive("radius", seg.num("radius"))?;
            let end_radius = match seg.num("end radius") {
                None => radius,
                v => positive("end radius", v)?,
            };
            let angle = positive("arc", seg.num("arc"))?;
            let turn = if kind == "lft" {
                Turn::Left
            } else {
                Turn::Right
            };
            let l32 = (radius as f32 + end_radius as f32) / 2.0 * angle as f32;
            (
                Shape::Arc {
                    turn,
                    radius,
                    end_radius,
                    angle,
                },
                l32,
            )
        }
        other => {
            return Err(err(format!(
                "unknown segment type \"{other}\" (expected str, lft or rgt)"
            )));
        }
    };
    let steps = sub_steps(seg, nominal_f32, global_step_len).map_err(err)?;
    Ok((shape, steps))
}

/// The sub-step count of `seg` with nominal length `length` (f32, as TORCS
/// holds it); the error is the message without the segment.
fn sub_steps(seg: &Section, length: f32, global_step_len: f64) -> Result<u32, String> {
    if seg.str("profil").is_some_and(|p| p != "spline") {
        return Ok(1);
    }
    let steps = match seg.num("profil steps") {
        None => 1,
        Some(v) if v.is_finite() && v >= 1.0 && v < f64::from(MAX_SUB_STEPS) + 1.0 => v as u32,
        Some(v) => {
            return Err(format!(
                "\"profil steps\" must be a whole number from 1 to {MAX_SUB_STEPS}, got {v}"
            ));
        }
    };
    if steps != 1 {
        return Ok(steps);
    }
    let step_len = seg.num("profil steps length").unwrap_or(global_step_len);
    if !step_len.is_finite() || step_len < 0.0 {
        return Err(format!(
            "\"profil steps length\" must be zero or positive, got {step_len}"
        ));
    }
    if step_len == 0.0 {
        return Ok(1);
    }
    let n = (length / step_len as f32).floor() + 1.0;
    if n > MAX_SUB_STEPS as f32 {
        return Err(format!(
            "\"profil steps length\" {step_len} m cuts the segment into more than \
             {MAX_SUB_STEPS} sub-steps"
        ));
    }
    Ok(n as u32)
}

/// A strip width read from a file: finite, and below zero meaning no strip
/// (TORCS builds a strip only where its width is above 0).
pub fn strip_width(v: f64, what: &str, seg: &str, origin: &str) -> Result<f64> {
    if v.is_finite() {
        Ok(v.max(0.0))
    } else {
        Err(SimError::track(
            origin,
            format!("segment '{seg}': {what} must be a finite number of metres, got {v}"),
        ))
    }
}

/// The main track width: "width" of Main Track, 15 m when absent (as in
/// TORCS), which must be positive and finite.
pub fn main_width(main: &Section, origin: &str) -> Result<f64> {
    match main.num("width") {
        None => Ok(15.0),
        Some(w) if w.is_finite() && w > 0.0 => Ok(w),
        Some(w) => Err(SimError::track(
            origin,
            format!(
                "section \"{}\": \"width\" must be positive and finite, got {w}",
                main.path
            ),
        )),
    }
}

/// The segment `name` of `shape` in `steps` sub-steps with its left and
/// right strips (border, side width at the start and at the end).
pub fn segment(name: &str, shape: Shape, steps: u32, strips: [[f64; 3]; 2]) -> Segment {
    let side = |[border, side_start, side_end]: [f64; 3]| SideStrips {
        border,
        side_start,
        side_end,
    };
    Segment {
        name: name.to_string(),
        shape,
        steps,
        left: side(strips[0]),
        right: side(strips[1]),
    }
}

/// The geometry read from the segment list `list`, refused when none of
/// its segments had a type.
pub fn geometry(width: f64, segments: Vec<Segment>, list: &str, origin: &str) -> Result<Geometry> {
    if segments.is_empty() {
        return Err(SimError::track(
            origin,
            format!("\"{list}\" holds no segment with a type"),
        ));
    }
    Ok(Geometry { width, segments })
}
