//! The project's own tracks from tracks/, embedded in the binary with
//! `include_str!` so that an installed `bayesteer` (or the Python module)
//! finds them without the source tree.

use super::Track;
use super::toml_format;
use crate::error::{Result, SimError};

/// (name, TOML text) of every project track, in order of difficulty: the
/// training track first, then the test tracks from easy to hard.
const TRACKS: [(&str, &str); 4] = [
    ("oakfield", include_str!("../../../../tracks/oakfield.toml")),
    ("longmere", include_str!("../../../../tracks/longmere.toml")),
    (
        "kestrel-ridge",
        include_str!("../../../../tracks/kestrel-ridge.toml"),
    ),
    (
        "adder-pass",
        include_str!("../../../../tracks/adder-pass.toml"),
    ),
];

/// Names of the project tracks, training track first, then the test tracks
/// in rising difficulty.
pub fn names() -> Vec<&'static str> {
    TRACKS.iter().map(|(n, _)| *n).collect()
}

/// The TOML text of project track `name`, if there is one.
pub fn source(name: &str) -> Option<&'static str> {
    TRACKS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// Where a project track's text came from, as shown in messages.
pub fn origin(name: &str) -> String {
    format!("tracks/{name}.toml (built in)")
}

/// Builds project track `name` (closure checked).
pub fn load(name: &str) -> Result<Track> {
    let text = source(name).ok_or_else(|| SimError::TrackNotFound {
        name: name.to_string(),
        hint: format!("project tracks: {}", names().join(", ")),
    })?;
    toml_format::parse(text, &origin(name))
}
