//! Bad TOML track input: each mistake gives an error naming the file and,
//! where there is one, the segment; never a panic.

use bayesteer_sim::SimError;
use bayesteer_sim::track::{catalog, toml_format};

const HEAD: &str = "name = \"t\"\nwidth = 10.0\n";
const LOOP: &str = r#"
[[segment]]
type = "straight"
length = 100.0
[[segment]]
name = "far"
type = "left"
radius = 30.0
arc = 180.0
[[segment]]
type = "straight"
length = 100.0
[[segment]]
type = "left"
radius = 30.0
arc = 180.0
"#;

fn err(text: &str) -> String {
    match toml_format::parse(text, "bad.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => {
            let m = e.to_string();
            assert!(m.starts_with("bad.toml: "), "{m}");
            m
        }
    }
}

fn has(m: &str, parts: &[&str]) {
    for p in parts {
        assert!(m.contains(p), "{m:?} lacks {p:?}");
    }
}

#[test]
fn a_good_loop_loads() {
    let t = toml_format::parse(&format!("{HEAD}{LOOP}"), "good.toml").unwrap();
    assert!((t.length() - (200.0 + 60.0 * std::f64::consts::PI)).abs() < 1e-9);
}

#[test]
fn malformed_toml_names_the_line() {
    let m = err(&format!(
        "{HEAD}{LOOP}\n[[segment]]\ntype = \"left\nradius = 3\n"
    ));
    has(&m, &["line 21", "segment 5"]);
}

#[test]
fn unknown_segment_type_names_the_segment() {
    let m = err(&format!("{HEAD}{}", LOOP.replace("\"left\"", "\"lefty\"")));
    has(&m, &["segment 2 'far'", "unknown segment type 'lefty'"]);
    let m = err(&format!(
        "{HEAD}{}",
        LOOP.replacen("type = \"straight\"\n", "", 1)
    ));
    has(&m, &["segment 1", "missing `type`"]);
}

#[test]
fn zero_negative_and_non_finite_numbers_name_the_segment() {
    for (from, to, seg, what) in [
        ("radius = 30.0", "radius = 0.0", "segment 2 'far'", "radius"),
        ("radius = 30.0", "radius = -4", "segment 2 'far'", "radius"),
        ("radius = 30.0", "radius = inf", "segment 2 'far'", "radius"),
        ("radius = 30.0", "radius = nan", "segment 2 'far'", "radius"),
        ("length = 100.0", "length = 0", "segment 1", "length"),
        ("length = 100.0", "length = -100.0", "segment 1", "length"),
        ("length = 100.0", "length = -inf", "segment 1", "length"),
        ("arc = 180.0", "arc = 0.0", "segment 2 'far'", "arc"),
        ("arc = 180.0", "arc = 400.0", "segment 2 'far'", "arc"),
    ] {
        let m = err(&format!("{HEAD}{}", LOOP.replacen(from, to, 1)));
        has(&m, &[seg, what]);
    }
    let m = err(&format!("name = \"t\"\nwidth = -10.0\n{LOOP}"));
    has(&m, &["width", "positive"]);
    let m = err(&format!(
        "name = \"t\"\nwidth = 10.0\nleft = {{ side = -1 }}\n{LOOP}"
    ));
    has(&m, &["left.side"]);
}

#[test]
fn missing_width_and_name() {
    has(&err(&format!("name = \"t\"\n{LOOP}")), &["missing `width`"]);
    has(&err(&format!("width = 10.0\n{LOOP}")), &["missing `name`"]);
    has(&err(HEAD), &["no segments"]);
}

#[test]
fn unknown_fields_are_refused_with_their_segment() {
    let m = err(&format!("{HEAD}colour = \"red\"\n{LOOP}"));
    has(&m, &["line 3", "unknown field `colour`"]);
    let m = err(&format!(
        "{HEAD}{}",
        LOOP.replace(
            "arc = 180.0\n[[segment]]\ntype = \"straight\"",
            "arc = 180.0\nbank = 3\n[[segment]]\ntype = \"straight\""
        )
    ));
    has(&m, &["segment 2", "unknown field `bank`"]);
}

#[test]
fn units_are_checked_and_applied() {
    has(
        &err(&format!("{HEAD}unit = \"furlong\"\n{LOOP}")),
        &["unknown unit 'furlong'"],
    );
    let t = toml_format::parse(&format!("{HEAD}unit = \"ft\"\n{LOOP}"), "ft.toml").unwrap();
    assert!((t.width() - 3.04801).abs() < 1e-12);
}

#[test]
fn shape_keys_must_fit_the_type_and_steps_must_be_sane() {
    has(
        &err(&format!(
            "{HEAD}{}",
            LOOP.replacen("length = 100.0", "length = 100.0\nradius = 5.0", 1)
        )),
        &["segment 1", "a straight has no `radius`"],
    );
    has(
        &err(&format!(
            "{HEAD}{}",
            LOOP.replacen("arc = 180.0", "arc = 180.0\nlength = 9.0", 1)
        )),
        &["segment 2 'far'", "no `length`"],
    );
    has(
        &err(&format!(
            "{HEAD}{}",
            LOOP.replacen("arc = 180.0", "arc = 180.0\nsteps = 0", 1)
        )),
        &["segment 2 'far'", "steps"],
    );
    has(
        &err(&format!(
            "{HEAD}{}",
            LOOP.replacen(
                "arc = 180.0",
                "arc = 180.0\nend_radius = 20.0\nsteps = 1",
                1
            )
        )),
        &["segment 2 'far'", "spiral"],
    );
    // The radius must leave room for the inner edge (checked by the core).
    has(
        &err(&format!(
            "{HEAD}{}",
            LOOP.replacen("radius = 30.0", "radius = 4.0", 1)
        )),
        &["far", "half the track width"],
    );
}

#[test]
fn a_spiral_gets_one_step_per_two_metres_by_default() {
    let text = format!(
        "{HEAD}closed = false\n[[segment]]\ntype = \"left\"\nradius = 30\nend_radius = 20\narc = 90\n"
    );
    let spec = toml_format::parse_spec(&text, "s.toml").unwrap();
    // nominal length 25 * pi / 2 = 39.27 m: floor(39.27 / 2) + 1 = 20 steps.
    assert_eq!(spec.segments[0].steps, 20);
}

#[test]
fn a_closed_track_must_close_unless_it_says_open() {
    let open = LOOP.replacen("length = 100.0", "length = 90.0", 1);
    let m = err(&format!("{HEAD}{open}"));
    has(&m, &["does not close", "10.000 m", "closed = false"]);
    let t = toml_format::parse(&format!("{HEAD}closed = false\n{open}"), "open.toml").unwrap();
    assert!(!t.is_closed());
    assert!((t.closure().gap_m - 10.0).abs() < 1e-9);
}

#[test]
fn files_that_are_not_tracks_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cargo = dir.path().join("Cargo.toml");
    std::fs::write(&cargo, "[package]\nname = \"x\"\n").unwrap();
    let m = catalog::load_track(cargo.to_str().unwrap())
        .unwrap_err()
        .to_string();
    has(&m, &["Cargo.toml", "unknown field `package`"]);
    let bin = dir.path().join("junk.toml");
    std::fs::write(&bin, [0xff_u8, 0xfe, 0x00, 0x80]).unwrap();
    let m = catalog::load_track(bin.to_str().unwrap())
        .unwrap_err()
        .to_string();
    has(&m, &["junk.toml", "not UTF-8"]);
    let png = dir.path().join("map.png");
    std::fs::write(&png, b"\x89PNG").unwrap();
    let m = catalog::load_track(png.to_str().unwrap())
        .unwrap_err()
        .to_string();
    has(&m, &["map.png", "not a track file"]);
}

#[test]
fn unknown_names_list_the_project_tracks_and_the_torcs_search() {
    let e = catalog::load_track("nurburgring").unwrap_err();
    assert!(matches!(e, SimError::TrackNotFound { .. }), "{e:?}");
    has(
        &e.to_string(),
        &["nurburgring", "oakfield", "adder-pass", "torcs:NAME"],
    );
    let e = catalog::load_track("no/such/file.toml").unwrap_err();
    has(&e.to_string(), &["no/such/file.toml", "no such file"]);
    let e = catalog::load_track("  ").unwrap_err();
    assert!(matches!(e, SimError::TrackNotFound { .. }));
    // A missing file by path names the file.
    let e = toml_format::load(std::path::Path::new("/nonexistent/x.toml")).unwrap_err();
    has(&e.to_string(), &["/nonexistent/x.toml"]);
}
