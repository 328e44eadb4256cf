//! TORCS files carry more than geometry ("Local Info", "Graphic", cameras)
//! and TORCS loads them whatever those sections say: the importer reads
//! gfParm's whole unit table, and what it does not know outside the
//! sections the geometry uses is a warning, not a failure.

use std::path::{Path, PathBuf};

use bayesteer_sim::track::torcs::{self, params::Params};
use bayesteer_sim::track::{Track, catalog};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/torcs/local-info.xml")
}

#[test]
fn local_info_in_hours_loads_with_warnings_for_what_gfparm_does_not_know() {
    let loaded = torcs::load_with_warnings(&fixture()).unwrap();
    let w = &loaded.warnings;
    assert_eq!(w.len(), 2, "{w:#?}");
    let file = fixture().display().to_string();
    assert!(
        w[0].contains(&file)
            && w[0].contains("\"Local Info\"")
            && w[0].contains("\"fog density\"")
            && w[0].contains("lux"),
        "{w:#?}"
    );
    assert!(
        w[1].contains("\"Graphic\"") && w[1].contains("<attbool>"),
        "{w:#?}"
    );
    // 656.168 ft + half-circle of 50 m + 0.2 km + half-circle of 5000 cm.
    let t = Track::new(loaded.spec).unwrap();
    let expect = 656.168 * 0.304801 + 200.0 + 2.0 * std::f64::consts::PI * 50.0;
    assert!((t.length() - expect).abs() < 1e-6, "{}", t.length());
    assert!(t.check_closure().is_ok());
}

#[test]
fn the_catalog_hands_the_warnings_on_with_the_track() {
    let t = catalog::load_track(fixture().to_str().unwrap()).unwrap();
    assert_eq!(t.warnings().len(), 2, "{:#?}", t.warnings());
    let clean = catalog::load_track("oakfield").unwrap();
    assert!(clean.warnings().is_empty());
}

#[test]
fn non_geometric_units_convert_as_gfparm_converts_them() {
    let text = std::fs::read_to_string(fixture()).unwrap();
    let body = &text[text.find("<params").unwrap()..];
    let p = Params::parse(body, "local-info.xml").unwrap();
    let num = |k: &str| p.num("Local Info", k).unwrap();
    assert!((num("time of day") - 13.5 * 3600.0).abs() < 1e-9);
    assert!((num("overall rain likelyhood") - 0.3).abs() < 1e-12);
    assert!((num("altitude") - 820.0 * 0.304801).abs() < 1e-9);
    assert!((num("air pressure") - 101_300.0).abs() < 1e-6);
    assert!((num("wind speed") - 12.0 / 3.6).abs() < 1e-9);
    assert_eq!(p.num("Local Info", "fog density"), None);
}

/// The fixture with `from` replaced by `to`, loaded from a temporary file.
fn load_edited(from: &str, to: &str) -> Result<torcs::Loaded, String> {
    let text = std::fs::read_to_string(fixture()).unwrap();
    assert!(text.contains(from), "{from}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("edited.xml");
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    torcs::load_with_warnings(&p).map_err(|e| e.to_string())
}

#[test]
fn the_same_trouble_in_the_geometry_is_an_error_naming_it() {
    let e = load_edited(
        r#"<attnum name="radius" unit="m" val="50"/>"#,
        r#"<attnum name="radius" unit="furlong" val="50"/>"#,
    )
    .unwrap_err();
    assert!(
        e.contains("edited.xml")
            && e.contains("Main Track/Track Segments/t1")
            && e.contains("\"radius\"")
            && e.contains("furlong"),
        "{e}"
    );
    let e = load_edited(
        r#"<attnum name="width" unit="m" val="12"/>"#,
        r#"<attnum name="width" unit="m" val="wide"/>"#,
    )
    .unwrap_err();
    assert!(
        e.contains("\"Main Track\"") && e.contains("\"width\"") && e.contains("wide"),
        "{e}"
    );
    let e = load_edited(
        r#"<attnum name="version" val="4"/>"#,
        r#"<attnum name="version" val="4" unit="parsec"/>"#,
    )
    .unwrap_err();
    assert!(e.contains("\"Header\"") && e.contains("parsec"), "{e}");
}

#[test]
fn a_bad_value_outside_the_geometry_is_a_warning() {
    let l = load_edited(
        r#"<attnum name="timezone" val="1"/>"#,
        r#"<attnum name="timezone" val="CET"/>"#,
    )
    .unwrap();
    assert_eq!(l.warnings.len(), 3, "{:#?}", l.warnings);
    assert!(l.warnings[0].contains("\"timezone\"") && l.warnings[0].contains("CET"));
}
