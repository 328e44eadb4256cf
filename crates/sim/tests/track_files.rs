//! The project's own tracks and the worked example of tracks/README.md:
//! each loads by name, closes, does not cross itself and has the character
//! its role asks for.

use std::path::PathBuf;

use bayesteer_sim::track::{builtin, catalog, crossing, info::TrackInfo, toml_format};

fn tracks_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tracks")
}

#[test]
fn every_project_track_loads_closes_and_does_not_cross() {
    let names = builtin::names();
    assert!(names.len() >= 4, "{names:?}");
    for name in names {
        let t = catalog::load_track(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(t.name(), name);
        assert!(t.is_closed(), "{name}");
        let c = t.closure();
        assert!(c.gap_m < 1e-3, "{name}: gap {} m", c.gap_m);
        assert!(c.heading_deg.abs() < 1e-6, "{name}: {} deg", c.heading_deg);
        let x = crossing::crossings(&t, &Default::default());
        assert!(
            x.is_empty(),
            "{name} crosses itself: {:?}",
            &x[..x.len().min(3)]
        );
        let info = TrackInfo::of(&t);
        assert!(!info.self_crossing);
        assert_eq!(info.subsegments, t.subsegments().len());
    }
}

#[test]
fn the_training_track_is_a_road_course_like_forza() {
    let t = catalog::load_track("oakfield").unwrap();
    assert!((11.0..=13.0).contains(&t.width()), "{}", t.width());
    assert!((2500.0..=4000.0).contains(&t.length()), "{}", t.length());
    // Fast and medium curves, no hairpin; both directions of turn.
    let r = t.min_radius();
    assert!((30.0..=80.0).contains(&r), "{r}");
    let k: Vec<f64> = t.subsegments().iter().map(|s| s.curvature).collect();
    assert!(k.iter().any(|&k| k > 0.0) && k.iter().any(|&k| k < 0.0));
    assert!(k.iter().any(|&k| k != 0.0 && 1.0 / k.abs() >= 150.0));
}

#[test]
fn test_tracks_rise_in_difficulty_to_hairpins_of_15_m_or_less() {
    let tests = &builtin::names()[1..];
    let radii: Vec<f64> = tests
        .iter()
        .map(|n| catalog::load_track(n).unwrap().min_radius())
        .collect();
    for w in radii.windows(2) {
        assert!(
            w[1] < w[0],
            "smallest radii do not fall: {tests:?} {radii:?}"
        );
    }
    let hardest = catalog::load_track(tests[tests.len() - 1]).unwrap();
    assert!(hardest.min_radius() <= 15.0, "{}", hardest.min_radius());
    // At least two real hairpins: 150 degrees or more at radius <= 15 m.
    let hairpins = hardest
        .spec()
        .segments
        .iter()
        .filter(|s| match s.shape {
            bayesteer_sim::track::Shape::Arc { radius, angle, .. } => {
                radius <= 15.0 && angle.to_degrees() >= 150.0
            }
            _ => false,
        })
        .count();
    assert!(hairpins >= 2, "{hairpins}");
}

#[test]
fn every_toml_file_in_tracks_is_built_in_and_identical() {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(tracks_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
            let text = std::fs::read_to_string(&path).unwrap();
            assert_eq!(builtin::source(&stem), Some(text.as_str()), "{stem}");
            // The file loads by path too, with the same geometry.
            let by_path = catalog::load_track(path.to_str().unwrap()).unwrap();
            let by_name = catalog::load_track(&stem).unwrap();
            assert_eq!(by_path.length(), by_name.length());
            found.push(stem);
        }
    }
    found.sort();
    let mut names: Vec<String> = builtin::names().iter().map(|s| s.to_string()).collect();
    names.sort();
    assert_eq!(found, names);
}

#[test]
fn the_worked_example_in_the_readme_loads_and_closes() {
    let readme = std::fs::read_to_string(tracks_dir().join("README.md")).unwrap();
    let start = readme.find("```toml\n").expect("a ```toml block") + 8;
    let len = readme[start..].find("```").unwrap();
    let t = toml_format::parse(&readme[start..start + len], "README example").unwrap();
    assert_eq!(t.name(), "example-stadium");
    assert!(t.closure().gap_m < 1e-3);
    assert!((t.length() - 1271.17).abs() < 0.01, "{}", t.length());
    // The spiral got its 20 steps; the override widened one side only.
    let spiral = t.subsegments().iter().filter(|s| s.segment == 7).count();
    assert_eq!(spiral, 20);
    let turn = &t.spec().segments[1];
    assert_eq!(turn.right.side_start, 10.0);
    assert_eq!(turn.left.side_start, 4.0);
}

#[test]
fn catalog_lists_the_project_tracks_first() {
    let list = catalog::list();
    let names: Vec<&str> = list.iter().take(4).map(|e| e.name.as_str()).collect();
    assert_eq!(names, builtin::names());
    assert!(
        list[..4]
            .iter()
            .all(|e| e.kind == catalog::TrackKind::Project)
    );
}
