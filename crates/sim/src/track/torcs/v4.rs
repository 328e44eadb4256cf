//! Version 4 TORCS track files: segments under "Main Track/Track Segments",
//! side strips in "Left Side" / "Right Side" and "Left Border" /
//! "Right Border" sections (rules 2-9 of REFERENCE.md).
//!
//! Side widths carry forward: a segment's side start width is its "start
//! width", else the previous segment's end width; "width" defaults to the
//! start width and "end width" to "width", so "width" alone tapers from the
//! previous end width. The first segment's previous end width is
//! `Main Track/<side> Side/width` (its start and end widths are ignored, as in
//! TORCS). Border widths persist from segment to segment, starting from
//! `Main Track/<side> Border/width`. Barriers are graphical only (the wall
//! stands at the outer edge of the outermost strip), so they are not read.

use super::Geometry;
use super::params::Section;
use super::shape::{geometry, main_width, segment, shape_and_steps, strip_width};
use crate::error::{Result, SimError};

/// The two sides, with their section names.
const SIDES: [(&str, &str); 2] = [("Left Side", "Left Border"), ("Right Side", "Right Border")];

/// Reads the geometry of a version 4 file's "Main Track" section.
pub fn read(main: &Section, origin: &str) -> Result<Geometry> {
    let width = main_width(main, origin)?;
    let Some(list) = main.child("Track Segments") else {
        return Err(SimError::track(
            origin,
            "not a TORCS track: no \"Main Track/Track Segments\" section",
        ));
    };
    let global_step_len = main.num("profil steps length").unwrap_or(0.0);
    let main_name = "Main Track";
    // Carried state per side: previous side end width, border width.
    let mut side_end = [0.0; 2];
    let mut border = [0.0; 2];
    for (i, (side, bord)) in SIDES.iter().enumerate() {
        let get = |sect: &str| main.child(sect).and_then(|s| s.num("width"));
        side_end[i] = strip_width(
            get(side).unwrap_or(0.0),
            &format!("{side} width"),
            main_name,
            origin,
        )?;
        border[i] = strip_width(
            get(bord).unwrap_or(0.0),
            &format!("{bord} width"),
            main_name,
            origin,
        )?;
    }
    let mut segments = Vec::new();
    for seg in list.children().iter().filter(|s| s.str("type").is_some()) {
        let (shape, steps) = shape_and_steps(seg, global_step_len, origin)?;
        let mut strips = [[0.0; 3]; 2];
        for (i, (side, bord)) in SIDES.iter().enumerate() {
            let sect = seg.child(side);
            let num = |key: &str| sect.and_then(|s| s.num(key));
            let sw = num("start width").unwrap_or(side_end[i]);
            let w = num("width").unwrap_or(sw);
            let ew = num("end width").unwrap_or(w);
            let sw = strip_width(sw, &format!("{side} start width"), &seg.name, origin)?;
            let ew = strip_width(ew, &format!("{side} end width"), &seg.name, origin)?;
            side_end[i] = ew;
            if let Some(b) = seg.child(bord).and_then(|s| s.num("width")) {
                border[i] = strip_width(b, &format!("{bord} width"), &seg.name, origin)?;
            }
            strips[i] = [border[i], sw, ew];
        }
        segments.push(segment(&seg.name, shape, steps, strips));
    }
    geometry(width, segments, "Main Track/Track Segments", origin)
}
