//! What every log shows of the track: its main edges and walls as
//! Foxglove line strips.

use bayesteer_log::TrackLine;
use bayesteer_sim::Track;
use bayesteer_sim::track::Boundary;

/// The four boundaries of `track` as whole polylines (edges grey, walls
/// dark red).
pub fn track_lines(track: &Track) -> Vec<TrackLine> {
    Boundary::ALL
        .iter()
        .map(|&b| {
            let points = track
                .stations()
                .iter()
                .map(|st| {
                    let (x, y) = st.offset_point(b.offset(st));
                    [x, y]
                })
                .collect();
            let (name, color) = match b {
                Boundary::LeftEdge => ("left_edge", [0.85, 0.85, 0.85, 1.0]),
                Boundary::RightEdge => ("right_edge", [0.85, 0.85, 0.85, 1.0]),
                Boundary::LeftWall => ("left_wall", [0.7, 0.15, 0.15, 1.0]),
                Boundary::RightWall => ("right_wall", [0.7, 0.15, 0.15, 1.0]),
            };
            TrackLine {
                name: name.into(),
                points,
                color,
                thickness: if b.is_wall() { 0.6 } else { 0.3 },
                closed: false,
            }
        })
        .collect()
}
