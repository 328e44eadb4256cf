//! The track core: exact sampling of straights, arcs and spirals, closure,
//! local projection and boundary chunks.

use bayesteer_sim::track::{Boundary, Segment, Shape, SideStrips, Track, TrackSpec, Turn};
use std::f64::consts::{FRAC_PI_2, PI};

fn seg(name: &str, shape: Shape) -> Segment {
    Segment {
        right: SideStrips::constant(0.0, 3.0),
        ..Segment::new(name, shape, SideStrips::constant(1.0, 2.0))
    }
}

fn arc(turn: Turn, r: f64, deg: f64) -> Shape {
    Shape::arc(turn, r, deg)
}

fn stadium() -> Track {
    let segments = vec![
        seg("s1", Shape::straight(100.0)),
        seg("a1", arc(Turn::Left, 40.0, 180.0)),
        seg("s2", Shape::straight(100.0)),
        seg("a2", arc(Turn::Left, 40.0, 180.0)),
    ];
    Track::new(TrackSpec::in_code("stadium", 10.0, true, segments)).unwrap()
}

#[test]
fn stadium_length_and_closure_are_exact() {
    let t = stadium();
    let expected = 200.0 + 2.0 * PI * 40.0;
    assert!((t.length() - expected).abs() < 1e-9, "{}", t.length());
    assert!(t.closure().gap_m < 1e-9);
    assert!(t.closure().heading_deg.abs() < 1e-9);
    t.check_closure().unwrap();
    assert!((t.min_radius() - 40.0).abs() < 1e-12);
    // Stations at most 1 m apart and exactly on the geometry.
    let st = t.stations();
    for w in st.windows(2) {
        assert!(w[1].s - w[0].s <= 1.0 + 1e-12);
    }
    for s in st.iter().filter(|s| s.s > 100.0 && s.s < 100.0 + PI * 40.0) {
        let r = (s.x - 100.0).hypot(s.y - 40.0);
        assert!((r - 40.0).abs() < 1e-9);
    }
    assert!((st[0].left_wall - 8.0).abs() < 1e-12 && (st[0].right_wall - 8.0).abs() < 1e-12);
}

#[test]
fn projection_is_exact_on_arcs_and_straights() {
    let t = stadium();
    // A point 3 m left of the centreline, a quarter into the first arc.
    let s = 100.0 + 40.0 * FRAC_PI_2 * 0.5;
    let p = t.pose_at(s);
    let (x, y) = (p.x - 3.0 * p.heading.sin(), p.y + 3.0 * p.heading.cos());
    let pr = t.project(x, y, s + 5.0, 30.0);
    assert!((pr.s - s).abs() < 1e-9, "{pr:?}");
    assert!((pr.lateral - 3.0).abs() < 1e-9);
    let pr = t.project(50.0, -2.5, 40.0, 30.0);
    assert!((pr.s - 50.0).abs() < 1e-12 && (pr.lateral + 2.5).abs() < 1e-12);
}

#[test]
fn projection_stays_in_its_window() {
    let t = stadium();
    // A point on the back straight, projected with a hint on the front
    // straight and a small window, stays on the front straight.
    let pr = t.project(50.0, 80.0, 50.0, 20.0);
    assert!((pr.s - 50.0).abs() < 1e-9);
    assert!((pr.lateral - 80.0).abs() < 1e-9);
    // Wraps around the start line of a closed track.
    let pr = t.project(-1.0, 0.0, 1.0, 10.0);
    assert!((pr.s - (t.length() - 1.0)).abs() < 1e-3, "{pr:?}");
}

#[test]
fn spirals_turn_exactly_their_angle_with_equal_steps() {
    let mut s = seg(
        "sp",
        Shape::Arc {
            turn: Turn::Right,
            radius: 100.0,
            end_radius: 50.0,
            angle: FRAC_PI_2,
        },
    );
    s.steps = 5;
    let t = Track::new(TrackSpec::in_code("spiral", 10.0, false, vec![s])).unwrap();
    let subs = t.subsegments();
    assert_eq!(subs.len(), 5);
    let turned: f64 = subs.iter().map(|s| s.length * s.curvature).sum();
    assert!((turned + FRAC_PI_2).abs() < 1e-12);
    let l = FRAC_PI_2
        / [100.0, 87.5, 75.0, 62.5, 50.0]
            .iter()
            .map(|r| 1.0 / r)
            .sum::<f64>();
    for s in subs {
        assert!((s.length - l).abs() < 1e-12);
    }
    assert!((t.pose_at(t.length()).heading + FRAC_PI_2).abs() < 1e-12);
}

#[test]
fn chunks_cover_the_boundaries_near_s() {
    let t = stadium();
    let n = t.chunk_count();
    assert!(n >= 2);
    let near = t.chunks_near(1.0, 30.0, 30.0);
    assert_eq!(near[0], 0);
    assert!(
        near.contains(&(n - 1)),
        "wraps behind the start line: {near:?}"
    );
    let c = t.chunk(Boundary::LeftEdge, 0);
    assert!((c.points[0][1] - 5.0).abs() < 1e-12);
    let c = t.chunk(Boundary::RightWall, 0);
    assert!((c.points[0][1] + 8.0).abs() < 1e-12);
    // Consecutive chunks share their end points.
    let (a, b) = (
        t.chunk(Boundary::LeftWall, 0),
        t.chunk(Boundary::LeftWall, 1),
    );
    assert_eq!(a.points.last(), b.points.first());
}

#[test]
fn bad_numbers_name_the_segment() {
    let mut spec = stadium().spec().clone();
    spec.segments[2].shape = Shape::Straight { length: -3.0 };
    let e = Track::new(spec.clone()).unwrap_err().to_string();
    assert!(e.contains("segment 's2'") && e.contains("length"), "{e}");
    spec.segments[2].shape = arc(Turn::Left, f64::NAN, 10.0);
    let e = Track::new(spec).unwrap_err().to_string();
    assert!(e.contains("s2") && e.contains("radius"), "{e}");
}

#[test]
fn a_track_too_long_to_be_one_is_refused_before_it_is_sampled() {
    // found by the 100,000-case fuzzing: a damaged length (or an arc of a
    // million turns) made the loader sample a station per metre until the
    // machine ran out of memory
    let mut spec = stadium().spec().clone();
    spec.segments[2].shape = Shape::Straight { length: 1e12 };
    let e = Track::new(spec.clone()).unwrap_err().to_string();
    assert!(e.contains("long") && e.contains("220000"), "{e}");
    spec.segments[2].shape = arc(Turn::Left, 50.0, 1e7);
    let e = Track::new(spec).unwrap_err().to_string();
    assert!(e.contains("is not a track"), "{e}");
}
