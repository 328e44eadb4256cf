//! Version 3 TORCS track files (a-speedway, e-track-5): segments under
//! "Main Track/segments", side strips as flat attributes (rule 10 of
//! REFERENCE.md).
//!
//! Main Track's "rside width" / "lside width" and "rborder width" /
//! "lborder width" start the carried widths. Per segment, "rside start
//! width" defaults to the previous end width and "rside end width" to the
//! start width (likewise `lside`); "rborder width" / "lborder width" persist
//! into the following segments. Barriers (Main Track only) are graphical.

use super::Geometry;
use super::params::Section;
use super::shape::{geometry, main_width, segment, shape_and_steps, strip_width};
use crate::error::{Result, SimError};

/// Attribute prefixes of the two sides: left, right.
const PREFIXES: [&str; 2] = ["l", "r"];

/// Reads the geometry of a version 3 file's "Main Track" section.
pub fn read(main: &Section, origin: &str) -> Result<Geometry> {
    let width = main_width(main, origin)?;
    let Some(list) = main.child("segments") else {
        return Err(SimError::track(
            origin,
            "not a TORCS track: no \"Main Track/segments\" (version 3) section",
        ));
    };
    let global_step_len = main.num("profil steps length").unwrap_or(0.0);
    let mut side_end = [0.0; 2];
    let mut border = [0.0; 2];
    for (i, p) in PREFIXES.iter().enumerate() {
        let key = format!("{p}side width");
        side_end[i] = strip_width(main.num(&key).unwrap_or(0.0), &key, "Main Track", origin)?;
        let key = format!("{p}border width");
        border[i] = strip_width(main.num(&key).unwrap_or(0.0), &key, "Main Track", origin)?;
    }
    let mut segments = Vec::new();
    for seg in list.children().iter().filter(|s| s.str("type").is_some()) {
        let (shape, steps) = shape_and_steps(seg, global_step_len, origin)?;
        let mut strips = [[0.0; 3]; 2];
        for (i, p) in PREFIXES.iter().enumerate() {
            let start_key = format!("{p}side start width");
            let end_key = format!("{p}side end width");
            let sw = strip_width(
                seg.num(&start_key).unwrap_or(side_end[i]),
                &start_key,
                &seg.name,
                origin,
            )?;
            let ew = strip_width(seg.num(&end_key).unwrap_or(sw), &end_key, &seg.name, origin)?;
            side_end[i] = ew;
            let border_key = format!("{p}border width");
            if let Some(b) = seg.num(&border_key) {
                border[i] = strip_width(b, &border_key, &seg.name, origin)?;
            }
            strips[i] = [border[i], sw, ew];
        }
        segments.push(segment(&seg.name, shape, steps, strips));
    }
    geometry(width, segments, "Main Track/segments", origin)
}
