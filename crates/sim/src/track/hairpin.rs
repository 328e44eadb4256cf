//! Hairpins: the bends that turn the car around, found from the track's
//! stations.
//!
//! # Definition
//!
//! A hairpin is a stretch of track where the heading turns by at least
//! [`HAIRPIN_TURN_DEG`] (135 degrees) one way within [`HAIRPIN_WINDOW_M`] of
//! arc length, the length of a 135 degree arc of radius
//! [`HAIRPIN_RADIUS_M`] (30 m), about 70.7 m. So a bend is a hairpin when it
//! turns at least as far, as tightly on average, as a 135 degree arc of
//! radius 30 m; a tight 90 degree corner is not one (radius alone would
//! count it), nor is a wide 180 degree sweep (turn alone would count it).
//! A hairpin built from several segments (a spiral, or arcs of different
//! radii) counts as one.
//!
//! Found by sliding the window along the stations (at most 1 m apart; a
//! closed track's window runs on over the start line): every window start
//! whose heading reaches 135 degrees ahead of it marks the stretch up to
//! that point; overlapping stretches merge, and each merged stretch is
//! trimmed to its turning stations (those curving the hairpin's way).

use serde::{Deserialize, Serialize};

use super::Track;

/// Least heading change of a hairpin, degrees.
pub const HAIRPIN_TURN_DEG: f64 = 135.0;
/// Largest average radius of a hairpin's turn, m.
pub const HAIRPIN_RADIUS_M: f64 = 30.0;
/// The window the turn must happen in, m: a [`HAIRPIN_TURN_DEG`] arc of
/// radius [`HAIRPIN_RADIUS_M`].
pub const HAIRPIN_WINDOW_M: f64 =
    HAIRPIN_RADIUS_M * HAIRPIN_TURN_DEG * std::f64::consts::PI / 180.0;

/// One hairpin of a track.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Hairpin {
    /// Arc length where it starts, m, in `[0, length)`.
    pub start_s: f64,
    /// Arc length where it ends, m; beyond the track length when the
    /// hairpin runs over the start line of a closed track.
    pub end_s: f64,
    /// Heading change from start to end, degrees (positive: turns left).
    pub turn_deg: f64,
    /// Smallest centreline radius inside it, m.
    pub min_radius_m: f64,
}

impl Hairpin {
    /// Whether arc length `s` lies inside the hairpin on `track`.
    pub fn contains(&self, track: &Track, s: f64) -> bool {
        let len = self.end_s - self.start_s;
        if track.is_closed() {
            (track.wrap_s(s) - self.start_s).rem_euclid(track.length()) <= len
        } else {
            (0.0..=len).contains(&(s - self.start_s))
        }
    }

    /// How far `s` lies before the hairpin's start, m (negative: after it
    /// started), the short way round on a closed track.
    pub fn distance_before(&self, track: &Track, s: f64) -> f64 {
        track.ds(s, self.start_s)
    }
}

/// Every hairpin of `track`, in order of their start (see the module doc).
pub fn hairpins(track: &Track) -> Vec<Hairpin> {
    let st = track.stations();
    if st.len() < 2 {
        return Vec::new();
    }
    let closed = track.is_closed();
    let length = track.length();
    // (s, heading, curvature), a closed track's lap repeated after its end
    // so that windows (and hairpins) run over the start line.
    let n = st.len() - 1; // the last station is the end of the track
    let total_turn = st[n].heading - st[0].heading;
    let mut pts: Vec<(f64, f64, f64)> = st.iter().map(|p| (p.s, p.heading, p.curvature)).collect();
    if closed {
        pts.pop();
        for p in st {
            pts.push((p.s + length, p.heading + total_turn, p.curvature));
        }
    }
    let starts = if closed { n } else { pts.len() };
    let need = HAIRPIN_TURN_DEG.to_radians();
    let mut out = Vec::new();
    for sign in [1.0, -1.0] {
        // Merged stretches (first, last index into pts).
        let mut spans: Vec<(usize, usize)> = Vec::new();
        for i in 0..starts {
            let (s0, h0, _) = pts[i];
            let hit = pts[i + 1..]
                .iter()
                .take_while(|p| p.0 - s0 <= HAIRPIN_WINDOW_M + 1e-9)
                .position(|p| sign * (p.1 - h0) >= need - 1e-9);
            if let Some(k) = hit {
                let j = i + 1 + k;
                match spans.last_mut() {
                    Some(last) if i <= last.1 => last.1 = last.1.max(j),
                    _ => spans.push((i, j)),
                }
            }
        }
        // A closed track's stretch over the start line and the one from it.
        if closed
            && spans.len() >= 2
            && let (Some(&(f0, _)), Some(&(_, l1))) = (spans.first(), spans.last())
            && pts[l1].0 >= pts[f0].0 + length
        {
            let (_, f1) = spans.remove(0);
            let last = spans.last_mut().expect("two spans");
            let f1s = pts[f1].0 + length;
            let j = pts
                .iter()
                .position(|p| p.0 >= f1s - 1e-9)
                .unwrap_or(pts.len() - 1);
            last.1 = last.1.max(j);
        }
        for (mut a, mut b) in spans {
            // pts[k] starts the piece up to pts[k + 1]: trim to the turning ones.
            while a < b && sign * pts[a].2 <= 0.0 {
                a += 1;
            }
            while b > a && sign * pts[b - 1].2 <= 0.0 {
                b -= 1;
            }
            let min_radius_m = pts[a..b]
                .iter()
                .filter(|p| p.2 != 0.0)
                .map(|p| 1.0 / p.2.abs())
                .fold(f64::INFINITY, f64::min);
            let (start_s, end_s) = (pts[a].0, pts[b].0);
            let (start_s, end_s) = if closed && start_s >= length {
                (start_s - length, end_s - length)
            } else {
                (start_s, end_s)
            };
            out.push(Hairpin {
                start_s,
                end_s,
                turn_deg: (pts[b].1 - pts[a].1).to_degrees(),
                min_radius_m,
            });
        }
    }
    out.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::{Segment, Shape, SideStrips, TrackSpec, Turn};

    fn straight(length: f64) -> Segment {
        Segment::new("s", Shape::straight(length), SideStrips::constant(0.0, 5.0))
    }
    fn arc(turn: Turn, radius: f64, deg: f64) -> Segment {
        let strips = SideStrips::constant(0.0, 5.0);
        Segment::new("s", Shape::arc(turn, radius, deg), strips)
    }
    fn track(closed: bool, segments: Vec<Segment>) -> Track {
        Track::new(TrackSpec::in_code("t", 10.0, closed, segments)).unwrap()
    }

    #[test]
    fn a_180_degree_bend_of_radius_20_is_one_hairpin_over_its_arc() {
        let t = track(
            false,
            vec![
                straight(200.0),
                arc(Turn::Left, 20.0, 180.0),
                straight(200.0),
            ],
        );
        let h = hairpins(&t);
        assert_eq!(h.len(), 1, "{h:?}");
        let arc_len = 20.0 * std::f64::consts::PI;
        assert!((h[0].start_s - 200.0).abs() < 1.01, "{h:?}");
        assert!((h[0].end_s - (200.0 + arc_len)).abs() < 1.01, "{h:?}");
        assert!((h[0].turn_deg - 180.0).abs() < 2.0, "{h:?}");
        assert!((h[0].min_radius_m - 20.0).abs() < 1e-9);
        assert!(h[0].contains(&t, 250.0));
        assert!(!h[0].contains(&t, 150.0));
    }

    #[test]
    fn tight_90_degree_corners_and_wide_sweeps_are_not_hairpins() {
        let t = track(
            false,
            vec![
                straight(100.0),
                arc(Turn::Right, 15.0, 90.0),
                straight(100.0),
                arc(Turn::Left, 80.0, 180.0),
                straight(100.0),
                // Two 90 degree corners 60 m apart turn 180 degrees in
                // ~107 m, beyond the window.
                arc(Turn::Right, 15.0, 90.0),
                straight(60.0),
                arc(Turn::Right, 15.0, 90.0),
                straight(100.0),
            ],
        );
        assert_eq!(hairpins(&t), Vec::new());
    }

    #[test]
    fn a_hairpin_of_several_pieces_counts_once_and_turns_right_too() {
        let t = track(
            false,
            vec![
                straight(100.0),
                arc(Turn::Right, 25.0, 70.0),
                arc(Turn::Right, 18.0, 80.0),
                straight(150.0),
                arc(Turn::Left, 28.0, 140.0),
                straight(100.0),
            ],
        );
        let h = hairpins(&t);
        assert_eq!(h.len(), 2, "{h:?}");
        assert!(h[0].turn_deg < -145.0 && h[0].turn_deg > -155.0, "{h:?}");
        assert!((h[0].min_radius_m - 18.0).abs() < 1e-9);
        assert!(h[1].turn_deg > 135.0, "{h:?}");
        assert!(h[0].end_s < h[1].start_s);
    }

    #[test]
    fn a_hairpin_over_the_start_line_of_a_loop_is_found_once() {
        // A stadium: two 180 degree ends of radius 20; the lap starts in
        // the middle of one of them.
        let t = track(
            true,
            vec![
                arc(Turn::Left, 20.0, 90.0),
                straight(300.0),
                arc(Turn::Left, 20.0, 180.0),
                straight(300.0),
                arc(Turn::Left, 20.0, 90.0),
            ],
        );
        let h = hairpins(&t);
        assert_eq!(h.len(), 2, "{h:?}");
        let over = h.iter().find(|p| p.end_s > t.length()).expect("{h:?}");
        assert!((over.turn_deg - 180.0).abs() < 2.0, "{h:?}");
        assert!(over.contains(&t, 1.0) && over.contains(&t, t.length() - 1.0));
        assert!(!over.contains(&t, 200.0));
    }
}
