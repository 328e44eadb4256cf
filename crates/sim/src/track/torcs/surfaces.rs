//! The friction of a track's main surface: Main Track's "surface" looked up
//! among the track file's own surfaces (`Surfaces/<name>`, or
//! `Surfaces/List/<name>` in version 3 files, which includes the
//! `surfaces.xml` pulled in through the `&default-surfaces;` entity), else in
//! `data/tracks/surfaces.xml` of the TORCS data folder; 1.0 when the surface
//! or its "friction" is not found.

use std::path::Path;

use super::params::{Params, Section};
use crate::error::{Result, SimError};

/// Friction used when the main surface or its friction is unknown.
pub const DEFAULT_FRICTION: f64 = 1.0;

/// The friction coefficient of the main surface of a track whose parameter
/// tree is `tree` (`main` its "Main Track" section), with `data_dir` the
/// TORCS data folder if any. A friction that is not positive and finite is
/// an error naming the surface.
pub fn main_friction(
    tree: &Params,
    main: &Section,
    data_dir: Option<&Path>,
    origin: &str,
) -> Result<f64> {
    let Some(name) = main.str("surface") else {
        return Ok(DEFAULT_FRICTION);
    };
    if let Some(f) = lookup(tree, name) {
        return check(f, name, origin);
    }
    if let Some(dir) = data_dir {
        let file = dir.join("data").join("tracks").join("surfaces.xml");
        if let Some(shared) = read_fragment(&file)
            && let Some(f) = lookup(&shared, name)
        {
            return check(f, name, &file.display().to_string());
        }
    }
    Ok(DEFAULT_FRICTION)
}

/// "friction" of the surface `name` in `tree`, searching the places TORCS
/// files keep surfaces.
fn lookup(tree: &Params, name: &str) -> Option<f64> {
    ["Surfaces", "Surfaces/List", ""]
        .iter()
        .filter_map(|base| tree.section(base).and_then(|s| s.child(name)))
        .find_map(|s| s.num("friction"))
}

fn check(f: f64, name: &str, origin: &str) -> Result<f64> {
    if f.is_finite() && f > 0.0 {
        Ok(f)
    } else {
        Err(SimError::track(
            origin,
            format!("surface \"{name}\": \"friction\" must be positive and finite, got {f}"),
        ))
    }
}

/// A `surfaces.xml`-style file: a list of sections without a root element.
/// `None` when it cannot be read or parsed (the friction then defaults).
fn read_fragment(file: &Path) -> Option<Params> {
    let text = super::read_text(file).ok()?;
    let dir = file.parent().unwrap_or(Path::new("."));
    let origin = file.display().to_string();
    let body = super::entities::resolve(&text, dir, &origin).ok()?;
    let body = body.trim_start_matches('\u{feff}').trim_start();
    let body = match body.strip_prefix("<?xml") {
        Some(rest) => rest.split_once("?>").map_or("", |(_, b)| b),
        None => body,
    };
    Params::parse(&format!("<params>{body}</params>"), &origin).ok()
}
