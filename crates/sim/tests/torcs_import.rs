//! The TORCS importer against the values TORCS 1.3.7 itself computes
//! (../shared/torcs/REFERENCE.md), for all fourteen reference tracks.
//!
//! The data folder comes from BAYESTEER_TORCS_DIR, else the system folders,
//! else the repository's tracks/torcs/, which holds the paper's five tracks:
//! those are checked everywhere, the others (the ovals) where the data
//! folder has them. A BAYESTEER_TORCS_DIR without TORCS data skips the tests
//! (with a message), unless BAYESTEER_REQUIRE_TORCS=1, when they fail.

use std::path::PathBuf;

use bayesteer_sim::track::Track;
use bayesteer_sim::track::torcs;

/// One row of REFERENCE.md's table.
struct Reference {
    track: &'static str,
    subsegs: usize,
    length: f64,
    width: f64,
    wall: (f64, f64),
    min_r: f64,
    gap: f64,
}

const fn r(
    track: &'static str,
    subsegs: usize,
    length: f64,
    width: f64,
    wall: (f64, f64),
    min_r: f64,
    gap: f64,
) -> Reference {
    Reference {
        track,
        subsegs,
        length,
        width,
        wall,
        min_r,
        gap,
    }
}

/// REFERENCE.md's table: track, subsegs, length m, width m, wall m, minR m, gap m.
#[rustfmt::skip]
const REFERENCE: [Reference; 14] = [
    r("road/forza", 1509, 5784.10, 11.0, (15.0, 69.0), 16.5, 0.150),
    r("road/e-track-4", 709, 7041.68, 15.0, (28.0, 52.0), 70.0, 0.008),
    r("road/e-track-6", 481, 4441.29, 13.0, (35.0, 65.0), 33.3, 0.007),
    r("road/wheel-2", 1200, 6205.46, 12.0, (17.0, 82.0), 15.0, 0.260),
    r("road/spring", 2956, 22129.77, 12.0, (15.0, 49.0), 20.0, 0.012),
    r("oval/a-speedway", 244, 1908.32, 25.0, (34.0, 43.0), 100.0, 0.001),
    r("oval/b-speedway", 410, 3999.12, 30.0, (39.0, 46.0), 300.0, 0.000),
    r("oval/c-speedway", 336, 3294.40, 30.0, (39.0, 46.0), 300.0, 0.004),
    r("oval/d-speedway", 349, 3427.43, 30.0, (39.0, 46.0), 300.0, 0.002),
    r("oval/e-speedway", 420, 4103.84, 30.0, (39.0, 46.0), 300.0, 0.000),
    r("oval/e-track-5", 335, 1621.73, 20.0, (28.0, 28.0), 100.0, 0.001),
    r("oval/f-speedway", 380, 3703.83, 30.0, (39.0, 46.0), 300.0, 0.001),
    r("oval/g-speedway", 306, 2977.60, 30.0, (39.0, 46.0), 250.0, 0.002),
    r("oval/michigan", 248, 2311.79, 18.0, (33.0, 33.0), 119.8, 0.007),
];

/// The TORCS data folder, or `None` (after printing why) when the tests
/// should skip; panics when BAYESTEER_REQUIRE_TORCS=1 and there is none.
fn data() -> Option<PathBuf> {
    let dir = torcs::data_dir().filter(|d| d.join("tracks").is_dir());
    if dir.is_none() {
        if std::env::var("BAYESTEER_REQUIRE_TORCS").is_ok_and(|v| v == "1") {
            panic!("BAYESTEER_REQUIRE_TORCS=1 but no TORCS data folder (set BAYESTEER_TORCS_DIR)");
        }
        eprintln!("skipping: no TORCS data (set BAYESTEER_TORCS_DIR)");
    }
    dir
}

/// The tracks the repository ships (tracks/torcs/): found everywhere.
const SHIPPED: [&str; 5] = [
    "road/forza",
    "road/e-track-4",
    "road/e-track-6",
    "road/wheel-2",
    "road/spring",
];

/// Whether the reference track is to be checked: shipped, or in the data
/// folder.
fn available(track: &str) -> bool {
    SHIPPED.contains(&track) || torcs::resolve(track).is_ok()
}

fn build(name: &str) -> Track {
    let path = torcs::resolve(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    let spec = torcs::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(spec.name, format!("torcs:{name}"));
    assert!(spec.closed);
    Track::new(spec).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn every_reference_track_matches_torcs() {
    if data().is_none() {
        return;
    }
    let mut failures = Vec::new();
    for rf in REFERENCE.iter().filter(|rf| available(rf.track)) {
        let t = build(rf.track);
        let mut check = |ok: bool, what: String| {
            if !ok {
                failures.push(format!("{}: {what}", rf.track));
            }
        };
        let n = t.subsegments().len();
        check(
            n == rf.subsegs,
            format!("{n} sub-segments, TORCS {}", rf.subsegs),
        );
        let l = t.length();
        check(
            (l - rf.length).abs() <= 0.1,
            format!("length {l:.3} m, TORCS {}", rf.length),
        );
        check(
            t.width() == rf.width,
            format!("width {}, TORCS {}", t.width(), rf.width),
        );
        let mr = t.min_radius();
        check(
            (mr - rf.min_r).abs() <= 0.1,
            format!("min radius {mr:.3} m, TORCS {}", rf.min_r),
        );
        let gap = t.closure().gap_m;
        check(
            (gap - rf.gap).abs() <= 0.05,
            format!("closure gap {gap:.4} m, TORCS {}", rf.gap),
        );
        let walls = t.stations().iter().map(|s| s.left_wall + s.right_wall);
        let (lo, hi) = walls.fold((f64::INFINITY, 0.0_f64), |(a, b), w| (a.min(w), b.max(w)));
        check(
            (lo - rf.wall.0).abs() <= 0.5 && (hi - rf.wall.1).abs() <= 0.5,
            format!(
                "wall-to-wall {lo:.2}-{hi:.2} m, TORCS {}-{}",
                rf.wall.0, rf.wall.1
            ),
        );
        eprintln!(
            "{:16} subsegs {n:5} length {l:9.3} min R {mr:7.2} gap {gap:.4} walls {lo:.2}-{hi:.2}",
            rf.track
        );
        assert!(t.check_closure().is_ok(), "{}: closure", rf.track);
    }
    assert!(failures.is_empty(), "mismatches:\n{}", failures.join("\n"));
}

#[test]
fn e_track_4_road_friction_comes_from_its_surface() {
    if data().is_none() {
        return;
    }
    let t = build("road/e-track-4");
    assert_eq!(t.friction(), 1.1);
}

#[test]
fn names_resolve_with_and_without_category() {
    let Some(dir) = data() else {
        return;
    };
    let bare = torcs::resolve("forza").unwrap();
    assert_eq!(bare, torcs::resolve("road/forza").unwrap());
    assert_eq!(bare, dir.join("tracks/road/forza/forza.xml"));
    let all = torcs::installed();
    for rf in REFERENCE.iter().filter(|rf| available(rf.track)) {
        let (cat, name) = rf.track.split_once('/').unwrap();
        assert!(
            all.iter().any(|e| e.category == cat && e.name == name),
            "{} not listed",
            rf.track
        );
    }
}
