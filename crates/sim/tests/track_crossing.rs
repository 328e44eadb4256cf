//! Self-crossing detection: a loop over its own straight crosses, a
//! stadium and the project tracks do not, TORCS's Wheel 2 does at its
//! bridge and Forza does not.

use std::path::PathBuf;

use bayesteer_sim::track::{
    Segment, Shape, SideStrips, Track, TrackSpec, Turn, crossing, info::TrackInfo, torcs,
};

fn track(closed: bool, shapes: Vec<Shape>) -> Track {
    let seg = |shape| Segment::new("s", shape, SideStrips::constant(1.0, 2.0));
    let segments = shapes.into_iter().map(seg).collect();
    Track::new(TrackSpec::in_code("t", 10.0, closed, segments)).unwrap()
}

fn left(r: f64, deg: f64) -> Shape {
    Shape::arc(Turn::Left, r, deg)
}

#[test]
fn a_loop_over_its_own_straight_crosses_it() {
    // Straight east, 270 degrees left round (100, 30), then south across
    // the first straight at x = 70.
    let t = track(
        false,
        vec![
            Shape::straight(100.0),
            left(30.0, 270.0),
            Shape::straight(100.0),
        ],
    );
    let x = crossing::crossings(&t, &Default::default());
    // Two edges over two edges: four intersections, all near (70, 0).
    assert_eq!(x.len(), 4, "{x:?}");
    for c in &x {
        assert!(
            (c.x - 70.0).abs() <= 5.0 + 1e-9 && c.y.abs() <= 5.0 + 1e-9,
            "{c:?}"
        );
        assert!(c.s_a < 100.0 && c.s_b > 100.0 + 30.0 * 1.5 * std::f64::consts::PI);
    }
    assert!(crossing::is_self_crossing(&t));
    assert!(TrackInfo::of(&t).self_crossing);
}

#[test]
fn a_stadium_does_not_cross_nor_does_its_closure_joint() {
    let t = track(
        true,
        vec![
            Shape::straight(100.0),
            left(20.0, 180.0),
            Shape::straight(100.0),
            left(20.0, 180.0),
        ],
    );
    assert!(!crossing::is_self_crossing(&t));
    // A tight hairpin (radius just over half the width) is still local.
    let t = track(
        false,
        vec![
            Shape::straight(50.0),
            left(5.5, 180.0),
            Shape::straight(50.0),
        ],
    );
    assert!(!crossing::is_self_crossing(&t));
}

#[test]
fn the_local_window_is_what_separates_neighbours_from_crossings() {
    let t = track(
        false,
        vec![
            Shape::straight(100.0),
            left(30.0, 270.0),
            Shape::straight(100.0),
        ],
    );
    // With a window longer than the loop, the crossing counts as local.
    let wide = crossing::CrossingParams {
        local_window_widths: 100.0,
        ..Default::default()
    };
    assert!(crossing::crossings(&t, &wide).is_empty());
    assert_eq!(crossing::CrossingParams::default().local_window(12.0), 36.0);
}

/// The TORCS data folder, or `None` (with a note) when it is missing and
/// not required.
fn torcs_dir() -> Option<PathBuf> {
    let dir = std::env::var_os(torcs::TORCS_DIR_ENV).map(PathBuf::from);
    match dir {
        Some(d) if d.join("tracks").is_dir() => Some(d),
        _ if std::env::var("BAYESTEER_REQUIRE_TORCS").as_deref() == Ok("1") => {
            panic!(
                "BAYESTEER_REQUIRE_TORCS=1 but {} holds no TORCS data",
                torcs::TORCS_DIR_ENV
            )
        }
        _ => {
            eprintln!(
                "skipped: set {} to a TORCS data folder",
                torcs::TORCS_DIR_ENV
            );
            None
        }
    }
}

fn torcs_track(dir: &std::path::Path, name: &str) -> Track {
    let path = dir.join(format!("tracks/road/{name}/{name}.xml"));
    Track::new(torcs::load(&path).unwrap()).unwrap()
}

#[test]
fn wheel_2_crosses_itself_at_the_bridge_and_forza_does_not() {
    let Some(dir) = torcs_dir() else { return };
    let wheel = torcs_track(&dir, "wheel-2");
    let x = crossing::crossings(&wheel, &Default::default());
    assert!(!x.is_empty());
    // REFERENCE.md: the bridge is around s = 2381 m over s = 4947 m.
    for c in &x {
        assert!(
            (c.s_a - 2381.0).abs() < 40.0 && (c.s_b - 4947.0).abs() < 40.0,
            "{c:?}"
        );
    }
    for name in ["forza", "e-track-4", "e-track-6", "spring"] {
        let t = torcs_track(&dir, name);
        assert!(!crossing::is_self_crossing(&t), "{name}");
    }
}
