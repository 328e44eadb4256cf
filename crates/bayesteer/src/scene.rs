//! What every log shows of the track: its main edges and walls as
//! Foxglove line strips, simplified to within [`LINE_TOLERANCE_M`] of the
//! stations (a straight is two points, not one per metre).

use bayesteer_log::TrackLine;
use bayesteer_sim::Track;
use bayesteer_sim::track::Boundary;

/// How far a drawn track line may leave the boundary it draws, m: a tenth
/// of the thinnest line's width, invisible in Foxglove.
pub const LINE_TOLERANCE_M: f64 = 0.03;

/// The four boundaries of `track` as whole polylines (edges grey, walls
/// dark red).
pub fn track_lines(track: &Track) -> Vec<TrackLine> {
    Boundary::ALL
        .iter()
        .map(|&b| {
            let points: Vec<[f64; 2]> = track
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
                points: simplify(&points, LINE_TOLERANCE_M),
                color,
                thickness: if b.is_wall() { 0.6 } else { 0.3 },
                closed: false,
            }
        })
        .collect()
}

/// Douglas-Peucker: the fewest of `points` (the first and last always)
/// such that every dropped point is within `tolerance` of the segment
/// that replaces it.
fn simplify(points: &[[f64; 2]], tolerance: f64) -> Vec<[f64; 2]> {
    if points.len() < 3 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut spans = vec![(0, points.len() - 1)];
    while let Some((a, b)) = spans.pop() {
        let far = (a + 1..b)
            .map(|i| (i, distance_to_segment(points[i], points[a], points[b])))
            .max_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((i, d)) = far
            && d > tolerance
        {
            keep[i] = true;
            spans.push((a, i));
            spans.push((i, b));
        }
    }
    points
        .iter()
        .zip(&keep)
        .filter_map(|(p, &k)| k.then_some(*p))
        .collect()
}

fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use bayesteer_sim::track::catalog::load_track;

    #[test]
    fn drawn_lines_stay_within_the_tolerance_of_every_station_with_far_fewer_points() {
        let track = load_track("oakfield").unwrap();
        let lines = track_lines(&track);
        for (line, &b) in lines.iter().zip(Boundary::ALL.iter()) {
            let stations = track.stations();
            assert!(
                line.points.len() * 3 < stations.len(),
                "{}: {} of {} points",
                line.name,
                line.points.len(),
                stations.len()
            );
            assert_eq!(line.points.len(), {
                let mut s = line.points.clone();
                s.dedup();
                s.len()
            });
            for st in stations {
                let (x, y) = st.offset_point(b.offset(st));
                let d = line
                    .points
                    .windows(2)
                    .map(|w| distance_to_segment([x, y], w[0], w[1]))
                    .fold(f64::INFINITY, f64::min);
                assert!(d <= LINE_TOLERANCE_M + 1e-9, "{}: {d} m off", line.name);
            }
        }
    }

    #[test]
    fn a_straight_is_its_two_ends_and_a_corner_is_kept() {
        let line: Vec<[f64; 2]> = (0..=10).map(|i| [f64::from(i), 0.0]).collect();
        assert_eq!(simplify(&line, 0.01), vec![[0.0, 0.0], [10.0, 0.0]]);
        let mut bent = line.clone();
        bent.extend((1..=5).map(|i| [10.0, f64::from(i)]));
        assert_eq!(
            simplify(&bent, 0.01),
            vec![[0.0, 0.0], [10.0, 0.0], [10.0, 5.0]]
        );
    }
}
