//! The summary figures of a track (`bayesteer tracks info`).

use serde::{Deserialize, Serialize};

use super::Track;
use super::crossing;

/// What `bayesteer tracks info` prints; the JSON keys are exactly these
/// field names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackInfo {
    /// Display name, e.g. `oakfield` or `torcs:forza`.
    pub name: String,
    /// Centreline length, m.
    pub length_m: f64,
    /// Main track width, m.
    pub width_m: f64,
    /// Number of constant-curvature sub-segments.
    pub subsegments: usize,
    /// Smallest centreline radius, m; `None` (JSON `null`) for a track of
    /// straights only.
    pub min_radius_m: Option<f64>,
    /// Distance between the end of the last segment and the start line, m.
    pub closure_gap_m: f64,
    /// Heading mismatch at the closure, degrees.
    pub closure_heading_deg: f64,
    /// Whether the main edges cross each other away from the start/end
    /// joint (see [`crossing`]).
    pub self_crossing: bool,
}

impl TrackInfo {
    /// The figures of `track` (runs the self-crossing detection).
    pub fn of(track: &Track) -> TrackInfo {
        let r = track.min_radius();
        TrackInfo {
            name: track.name().to_string(),
            length_m: track.length(),
            width_m: track.width(),
            subsegments: track.subsegments().len(),
            min_radius_m: r.is_finite().then_some(r),
            closure_gap_m: track.closure().gap_m,
            closure_heading_deg: track.closure().heading_deg,
            self_crossing: crossing::is_self_crossing(track),
        }
    }
}
