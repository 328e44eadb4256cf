//! Which grid a study's track belongs to. The project keeps its test
//! tracks sacred: parameters of the networks, estimators and triggers are
//! chosen on the **validation** grid only (the project's own tracks and
//! TORCS's ovals), never on the **test** grid (the paper's E-Track 4,
//! E-Track 6, Wheel 2, Spring, and every other TORCS road or dirt track,
//! and any track file given by path, which nobody here has vetted). The
//! study reports the two grids apart so a reader can see that a choice was
//! made on one and measured on the other.

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// A grid of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Grid {
    /// Tracks to choose parameters on.
    Validation,
    /// Tracks to measure on, never to choose on.
    Test,
}

impl Grid {
    /// Both grids, validation first.
    pub const ALL: [Grid; 2] = [Grid::Validation, Grid::Test];

    /// `validation` or `test`.
    pub fn as_str(self) -> &'static str {
        match self {
            Grid::Validation => "validation",
            Grid::Test => "test",
        }
    }

    /// The grid of a track as a study names it (`oakfield`,
    /// `torcs:michigan`, `torcs:oval/michigan`, a path).
    pub fn of(track: &str) -> Grid {
        let name = track.trim();
        if let Some(rest) = name.strip_prefix("torcs:") {
            let oval = rest.starts_with("oval/")
                || bayesteer_sim::track::torcs::resolve(rest)
                    .ok()
                    .is_some_and(|p| in_category(&p, "oval"));
            return if oval { Grid::Validation } else { Grid::Test };
        }
        if bayesteer_sim::track::builtin::source(name).is_some() {
            Grid::Validation
        } else {
            Grid::Test
        }
    }
}

/// Whether a TORCS track file sits in `category` (`.../oval/NAME/NAME.xml`).
fn in_category(path: &Path, category: &str) -> bool {
    path.parent()
        .and_then(Path::parent)
        .and_then(Path::file_name)
        .is_some_and(|c| c == category)
}

impl fmt::Display for Grid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_tracks_and_ovals_validate_road_tracks_and_paths_test() {
        assert_eq!(Grid::of("oakfield"), Grid::Validation);
        assert_eq!(Grid::of("adder-pass"), Grid::Validation);
        assert_eq!(Grid::of("torcs:oval/michigan"), Grid::Validation);
        assert_eq!(Grid::of("torcs:road/spring"), Grid::Test);
        assert_eq!(Grid::of("torcs:e-track-4"), Grid::Test);
        assert_eq!(Grid::of("tracks/mine.toml"), Grid::Test);
        assert!(in_category(
            Path::new("/d/tracks/oval/michigan/michigan.xml"),
            "oval"
        ));
        assert!(!in_category(
            Path::new("/d/tracks/road/forza/forza.xml"),
            "oval"
        ));
    }
}
