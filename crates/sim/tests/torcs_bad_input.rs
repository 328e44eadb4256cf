//! Bad TORCS input: every malformed file or unknown name gives an error
//! naming the file and, where there is one, the segment, and never a panic.

use std::path::{Path, PathBuf};

use bayesteer_sim::SimError;
use bayesteer_sim::track::torcs;

/// Writes `body` as `name` in `dir` and returns its path.
fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

/// A version 4 track file whose Main Track holds `main` and whose segment
/// list holds `segments`.
fn v4(main: &str, segments: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<params name="t" type="trackdef">
  <section name="Header"><attnum name="version" val="4"/></section>
  <section name="Main Track">
    {main}
    <section name="Track Segments">{segments}</section>
  </section>
</params>"#
    )
}

/// Loads `body` from a temporary file and returns the error text, which
/// must name the file.
fn load_err(body: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "bad.xml", body);
    let e = torcs::load(&path).expect_err("the file should be rejected");
    let msg = e.to_string();
    assert!(
        msg.contains(&path.display().to_string()),
        "error does not name the file: {msg}"
    );
    msg
}

const STR_OK: &str =
    r#"<section name="s0"><attstr name="type" val="str"/><attnum name="lg" val="100"/></section>"#;
const WIDTH: &str = r#"<attnum name="width" val="12" unit="m"/>"#;

fn seg(name: &str, inner: &str) -> String {
    format!(r#"<section name="{name}">{inner}</section>"#)
}

#[test]
fn malformed_xml() {
    let msg = load_err(
        r#"<params><section name="Main Track"><attnum name="width" val="1"></section></params>"#,
    );
    assert!(msg.contains("malformed XML"), "{msg}");
}

#[test]
fn unterminated_doctype() {
    let msg =
        load_err(r#"<?xml version="1.0"?><!DOCTYPE params [ <!ENTITY a SYSTEM "a.xml"> <params/>"#);
    assert!(msg.contains("DOCTYPE"), "{msg}");
}

#[test]
fn unknown_segment_type() {
    let s = seg(
        "twisty",
        r#"<attstr name="type" val="zigzag"/><attnum name="lg" val="10"/>"#,
    );
    let msg = load_err(&v4(WIDTH, &format!("{STR_OK}{s}")));
    assert!(msg.contains("'twisty'") && msg.contains("zigzag"), "{msg}");
}

#[test]
fn zero_negative_and_non_finite_lengths_and_radii() {
    let cases = [
        (
            r#"<attstr name="type" val="str"/><attnum name="lg" val="0"/>"#,
            "lg",
        ),
        (
            r#"<attstr name="type" val="str"/><attnum name="lg" val="-5"/>"#,
            "lg",
        ),
        (
            r#"<attstr name="type" val="str"/><attnum name="lg" val="nan"/>"#,
            "lg",
        ),
        (r#"<attstr name="type" val="str"/>"#, "lg"),
        (
            r#"<attstr name="type" val="lft"/><attnum name="radius" val="0"/><attnum name="arc" val="90" unit="deg"/>"#,
            "radius",
        ),
        (
            r#"<attstr name="type" val="rgt"/><attnum name="radius" val="-40"/><attnum name="arc" val="90" unit="deg"/>"#,
            "radius",
        ),
        (
            r#"<attstr name="type" val="lft"/><attnum name="radius" val="nan"/><attnum name="arc" val="90" unit="deg"/>"#,
            "radius",
        ),
        (
            r#"<attstr name="type" val="lft"/><attnum name="radius" val="50"/><attnum name="end radius" val="inf"/><attnum name="arc" val="90" unit="deg"/>"#,
            "end radius",
        ),
        (
            r#"<attstr name="type" val="lft"/><attnum name="radius" val="50"/><attnum name="arc" val="0" unit="deg"/>"#,
            "arc",
        ),
        (
            r#"<attstr name="type" val="lft"/><attnum name="radius" val="50"/>"#,
            "arc",
        ),
    ];
    for (inner, key) in cases {
        let msg = load_err(&v4(WIDTH, &format!("{STR_OK}{}", seg("bad one", inner))));
        assert!(
            msg.contains("'bad one'") && msg.contains(&format!("\"{key}\"")),
            "{inner}: {msg}"
        );
    }
}

#[test]
fn non_finite_side_width_names_the_segment() {
    let s = seg(
        "kerb",
        r#"<attstr name="type" val="str"/><attnum name="lg" val="10"/>
           <section name="Left Side"><attnum name="width" val="nan"/></section>"#,
    );
    let msg = load_err(&v4(WIDTH, &format!("{STR_OK}{s}")));
    assert!(msg.contains("'kerb'") && msg.contains("Left Side"), "{msg}");
}

#[test]
fn a_missing_width_is_fifteen_metres_as_in_torcs_but_a_bad_one_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "nowidth.xml", &v4("", STR_OK));
    assert_eq!(torcs::load(&path).unwrap().width, 15.0);
    for w in ["0", "-3", "nan"] {
        let main = format!(r#"<attnum name="width" val="{w}"/>"#);
        let msg = load_err(&v4(&main, STR_OK));
        assert!(
            msg.contains("Main Track") && msg.contains("\"width\""),
            "{w}: {msg}"
        );
    }
}

#[test]
fn unknown_unit_names_section_and_attribute() {
    let s = seg(
        "long one",
        r#"<attstr name="type" val="str"/><attnum name="lg" val="3" unit="furlong"/>"#,
    );
    let msg = load_err(&v4(WIDTH, &s));
    assert!(
        msg.contains("Main Track/Track Segments/long one")
            && msg.contains("\"lg\"")
            && msg.contains("furlong"),
        "{msg}"
    );
}

#[test]
fn a_number_that_is_not_one() {
    let s = seg(
        "s",
        r#"<attstr name="type" val="str"/><attnum name="lg" val="long"/>"#,
    );
    let msg = load_err(&v4(WIDTH, &s));
    assert!(
        msg.contains("\"lg\"") && msg.contains("not a number"),
        "{msg}"
    );
}

#[test]
fn an_xml_file_that_is_not_a_track() {
    let msg = load_err(
        r#"<?xml version="1.0"?><params name="car"><section name="Engine"><attnum name="inertia" val="0.2"/></section></params>"#,
    );
    assert!(
        msg.contains("not a TORCS track") && msg.contains("Main Track"),
        "{msg}"
    );
    let msg = load_err(
        r#"<params><section name="Main Track"><attnum name="width" val="10"/></section></params>"#,
    );
    assert!(msg.contains("Track Segments"), "{msg}");
    let msg = load_err(&v4(
        WIDTH,
        r#"<section name="note"><attnum name="lg" val="10"/></section>"#,
    ));
    assert!(msg.contains("no segment"), "{msg}");
}

#[test]
fn a_missing_file_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("absent.xml");
    let e = torcs::load(&path).unwrap_err();
    assert!(matches!(e, SimError::Io { .. }), "{e}");
    assert!(e.to_string().contains("absent.xml"), "{e}");
}

#[test]
fn names_not_found_or_ambiguous() {
    let dir = tempfile::tempdir().unwrap();
    for cat in ["road", "oval"] {
        let d = dir.path().join("tracks").join(cat).join("twin");
        std::fs::create_dir_all(&d).unwrap();
        write(&d, "twin.xml", &v4(WIDTH, STR_OK));
    }
    let e = torcs::resolve_in(dir.path(), "nowhere").unwrap_err();
    assert!(matches!(e, SimError::TrackNotFound { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("torcs:nowhere") && msg.contains(&dir.path().display().to_string()),
        "{msg}"
    );
    let msg = torcs::resolve_in(dir.path(), "road/nowhere")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("road/nowhere"), "{msg}");
    let msg = torcs::resolve_in(dir.path(), "twin")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("ambiguous")
            && msg.contains("torcs:oval/twin")
            && msg.contains("torcs:road/twin"),
        "{msg}"
    );
    assert!(torcs::resolve_in(dir.path(), "road/twin").is_ok());
    for bad in ["", "..", "a/b/c", "../x"] {
        assert!(torcs::resolve_in(dir.path(), bad).is_err(), "{bad:?}");
    }
}
