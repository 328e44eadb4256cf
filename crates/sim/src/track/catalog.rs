//! Resolving a track name (a project track, `torcs:NAME`, or a path) to a
//! [`crate::track::Track`], and listing what is available.
//!
//! A name is tried in this order:
//! 1. `torcs:NAME` or `torcs:CATEGORY/NAME`: a TORCS track in the data folder
//!    ([`torcs::data_dir`]: `BAYESTEER_TORCS_DIR`, else the system folders,
//!    else the repository's `tracks/torcs/` with the paper's five tracks);
//! 2. a project track (`oakfield`, ...; see [`builtin::names`]);
//! 3. a path to a `.toml` (bayesteer) or `.xml` (TORCS) file.
//!
//! Project and TOML tracks must close ([`Track::check_closure`]). TORCS
//! tracks are taken as TORCS builds them: nothing closes their loop, so
//! their gap (up to 0.26 m on Wheel 2) is reported, not enforced.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{Track, builtin, toml_format, torcs};
use crate::error::{Result, SimError};

/// Where a listed track comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrackKind {
    /// One of the project's own tracks, built into the binary.
    Project,
    /// A TORCS track found in the TORCS data folder.
    Torcs,
}

/// One track that [`load_track`] can load by name.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrackEntry {
    /// The name to pass to [`load_track`], e.g. `oakfield` or
    /// `torcs:road/forza`.
    pub name: String,
    /// Project or TORCS.
    pub kind: TrackKind,
    /// The XML file of a TORCS track; `None` for a built-in project track.
    pub path: Option<std::path::PathBuf>,
}

/// The project tracks (training track first, then the test tracks by
/// rising difficulty), then the installed TORCS tracks by category and name.
pub fn list() -> Vec<TrackEntry> {
    let mut out: Vec<TrackEntry> = builtin::names()
        .into_iter()
        .map(|n| TrackEntry {
            name: n.to_string(),
            kind: TrackKind::Project,
            path: None,
        })
        .collect();
    out.extend(torcs::installed().into_iter().map(|e| TrackEntry {
        name: e.full_name(),
        kind: TrackKind::Torcs,
        path: Some(e.path),
    }));
    out
}

/// Loads a track by project name, `torcs:` name, or path (see the module
/// doc). Unknown names give [`SimError::TrackNotFound`] listing the project
/// tracks and where TORCS tracks were looked for. What a TORCS file's loader
/// passed over is in [`Track::warnings`].
pub fn load_track(name_or_path: &str) -> Result<Track> {
    let name = name_or_path.trim();
    if name.is_empty() {
        return Err(SimError::TrackNotFound {
            name: String::new(),
            hint: not_found_hint(""),
        });
    }
    if let Some(rest) = name.strip_prefix("torcs:") {
        let path = torcs::resolve(rest)?;
        return load_torcs(&path);
    }
    if builtin::source(name).is_some() {
        return builtin::load(name);
    }
    let path = Path::new(name);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let looks_like_path = ext.is_some() || name.contains('/') || name.contains('\\');
    if !path.exists() {
        let hint = if looks_like_path {
            format!("no such file; {}", not_found_hint(name))
        } else {
            not_found_hint(name)
        };
        return Err(SimError::TrackNotFound {
            name: name.to_string(),
            hint,
        });
    }
    match ext.as_deref() {
        Some("toml") => toml_format::load(path),
        Some("xml") => load_torcs(path),
        _ => Err(SimError::track(
            name,
            "not a track file: expected a .toml (bayesteer) or .xml (TORCS) track file",
        )),
    }
}

/// A TORCS file as a track carrying the loader's warnings.
fn load_torcs(path: &Path) -> Result<Track> {
    let loaded = torcs::load_with_warnings(path)?;
    Ok(Track::new(loaded.spec)?.with_warnings(loaded.warnings))
}

/// What to say when `name` is not found: the project tracks, where TORCS
/// was looked for, and a `torcs:` suggestion when one matches.
fn not_found_hint(name: &str) -> String {
    let mut hint = format!(
        "project tracks: {}; TORCS tracks are named torcs:NAME or torcs:CATEGORY/NAME",
        builtin::names().join(", ")
    );
    match torcs::data_dir() {
        Some(dir) => {
            let n = torcs::installed().len();
            hint.push_str(&format!(" ({n} found in {})", dir.display()));
            if !name.is_empty() && !name.contains('/') && torcs::resolve(name).is_ok() {
                hint.push_str(&format!("; did you mean torcs:{name}?"));
            }
        }
        None => hint.push_str(&format!(
            " (no TORCS data found: set {} or install torcs-data; looked in {})",
            torcs::TORCS_DIR_ENV,
            torcs::DEFAULT_TORCS_DIRS
                .iter()
                .chain(std::iter::once(&torcs::BUNDLED_TORCS_DIR))
                .copied()
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
    hint.push_str("; or give the path of a .toml or .xml track file");
    hint
}
