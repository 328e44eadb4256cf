//! The TORCS importer against the figures TORCS 1.3.7's own track loader
//! computes (tests/fixtures/torcs/native-figures.txt, a copy of
//! ../shared/torcs/native-figures.txt: all 38 tracks of Debian's
//! torcs-data, road, oval and dirt), for every TORCS track installed in the
//! data folder.
//!
//! The data folder comes from BAYESTEER_TORCS_DIR, else the system folders,
//! else the repository's tracks/torcs/, which holds the paper's five tracks:
//! those are checked everywhere, the others (the ovals) where the data
//! folder has them. A BAYESTEER_TORCS_DIR without TORCS data skips the tests
//! (with a message), unless BAYESTEER_REQUIRE_TORCS=1, when they fail.

use std::path::PathBuf;

use bayesteer_sim::track::Track;
use bayesteer_sim::track::torcs;

/// One line of native-figures.txt.
#[derive(Debug)]
struct Reference {
    track: String,
    subsegs: usize,
    length: f64,
    width: f64,
    wall: (f64, f64),
    min_r: f64,
    gap: f64,
}

/// Parses native-figures.txt: `cat/name Title... vN nseg=.. length=..
/// width=.. wall[min,max]=a,b minR=.. gap=.. ...`.
fn references() -> Vec<Reference> {
    let text = include_str!("fixtures/torcs/native-figures.txt");
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let track = line.split_whitespace().next().unwrap().to_string();
            let field = |key: &str| -> &str {
                let at = line
                    .find(&format!(" {key}="))
                    .unwrap_or_else(|| panic!("{track}: no {key}"));
                line[at + key.len() + 2..]
                    .split_whitespace()
                    .next()
                    .unwrap()
            };
            let num = |key: &str| -> f64 {
                field(key)
                    .parse()
                    .unwrap_or_else(|e| panic!("{track}: {key}: {e}"))
            };
            let (lo, hi) = field("wall[min,max]").split_once(',').unwrap();
            Reference {
                subsegs: field("nseg").parse().unwrap(),
                length: num("length"),
                width: num("width"),
                wall: (lo.parse().unwrap(), hi.parse().unwrap()),
                min_r: num("minR"),
                gap: num("gap"),
                track,
            }
        })
        .collect()
}

#[test]
fn the_figures_cover_all_38_tracks_of_torcs_data() {
    let refs = references();
    assert_eq!(refs.len(), 38);
    for cat in ["road", "oval", "dirt"] {
        assert!(refs.iter().any(|r| r.track.starts_with(&format!("{cat}/"))));
    }
}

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

fn build(name: &str) -> Track {
    let path = torcs::resolve(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    let spec = torcs::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(spec.name, format!("torcs:{name}"));
    assert!(spec.closed);
    Track::new(spec).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn every_installed_track_matches_torcs() {
    if data().is_none() {
        return;
    }
    let refs = references();
    let installed = torcs::installed();
    assert!(!installed.is_empty(), "a TORCS data folder without tracks");
    let mut failures = Vec::new();
    let mut compared = 0;
    for entry in &installed {
        let name = format!("{}/{}", entry.category, entry.name);
        let t = build(&name);
        let Some(rf) = refs.iter().find(|r| r.track == name) else {
            eprintln!("{name:18} loads; TORCS's figures do not list it");
            continue;
        };
        compared += 1;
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
            "{:18} subsegs {n:5} length {l:9.3} min R {mr:7.2} gap {gap:.4} walls {lo:.2}-{hi:.2}",
            rf.track
        );
        check(t.check_closure().is_ok(), "does not close".into());
    }
    eprintln!(
        "{compared} of {} installed tracks compared with TORCS's figures",
        installed.len()
    );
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
    for e in &all {
        let by_name = torcs::resolve(&format!("{}/{}", e.category, e.name)).unwrap();
        assert_eq!(by_name, e.path);
    }
    for shipped in SHIPPED {
        assert!(
            all.iter()
                .any(|e| format!("{}/{}", e.category, e.name) == shipped),
            "{shipped} not listed"
        );
    }
}
