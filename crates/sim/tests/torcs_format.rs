//! The TORCS format rules on small hand-written files: side widths carried
//! forward and tapering, borders persisting, version 3 flat attributes,
//! sub-step counts, first duplicate wins, units, entities, names, friction.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use bayesteer_sim::track::torcs;
use bayesteer_sim::track::{Shape, SideStrips, Track, Turn};

fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn load(body: &str) -> bayesteer_sim::TrackSpec {
    let dir = tempfile::tempdir().unwrap();
    torcs::load(&write(dir.path(), "mini.xml", body)).unwrap()
}

fn v4(main: &str, segments: &str) -> String {
    format!(
        r#"<params name="t"><section name="Header"><attnum name="version" val="4"/></section>
<section name="Main Track"><attnum name="width" val="10"/>{main}
<section name="Track Segments">{segments}</section></section></params>"#
    )
}

#[test]
fn side_widths_carry_forward_and_width_alone_tapers() {
    let main = r#"<section name="Left Side"><attnum name="width" val="5"/><attnum name="start width" val="99"/></section>
                  <section name="Right Border"><attnum name="width" val="1"/></section>"#;
    let segs = r#"
      <section name="a"><attstr name="type" val="str"/><attnum name="lg" val="100"/></section>
      <section name="b"><attstr name="type" val="str"/><attnum name="lg" val="100"/>
        <section name="Left Side"><attnum name="width" val="2"/></section>
        <section name="Right Side"><attnum name="start width" val="3"/><attnum name="end width" val="6"/></section>
        <section name="Left Border"><attnum name="width" val="0.5"/></section></section>
      <section name="c"><attstr name="type" val="str"/><attnum name="lg" val="100"/>
        <section name="Right Border"><attnum name="width" val="0"/></section></section>"#;
    let spec = load(&v4(main, segs));
    let s: Vec<(SideStrips, SideStrips)> =
        spec.segments.iter().map(|g| (g.left, g.right)).collect();
    // a: the Main Track side width is the first previous end width.
    assert_eq!(
        s[0].0,
        SideStrips {
            border: 0.0,
            side_start: 5.0,
            side_end: 5.0
        }
    );
    assert_eq!(
        s[0].1,
        SideStrips {
            border: 1.0,
            side_start: 0.0,
            side_end: 0.0
        }
    );
    // b: "width" alone tapers from the previous end (5 -> 2).
    assert_eq!(
        s[1].0,
        SideStrips {
            border: 0.5,
            side_start: 5.0,
            side_end: 2.0
        }
    );
    assert_eq!(
        s[1].1,
        SideStrips {
            border: 1.0,
            side_start: 3.0,
            side_end: 6.0
        }
    );
    // c: everything carried, the right border switched off.
    assert_eq!(
        s[2].0,
        SideStrips {
            border: 0.5,
            side_start: 2.0,
            side_end: 2.0
        }
    );
    assert_eq!(
        s[2].1,
        SideStrips {
            border: 0.0,
            side_start: 6.0,
            side_end: 6.0
        }
    );
}

#[test]
fn version_3_flat_side_attributes() {
    let body = r#"<params><section name="Header"><attnum name="version" val="3"/></section>
<section name="Main Track"><attnum name="width" val="20"/>
  <attnum name="rside width" val="3"/><attnum name="lside width" val="15"/><attnum name="lborder width" val="1"/>
  <section name="segments">
    <section name="s1"><attstr name="type" val="str"/><attnum name="lg" val="100"/><attnum name="lside end width" val="6"/></section>
    <section name="s2"><attstr name="type" val="lft"/><attnum name="radius" val="100"/><attnum name="arc" val="180" unit="deg"/>
      <attnum name="rside start width" val="4"/></section>
  </section></section></params>"#;
    let spec = load(body);
    assert_eq!(spec.width, 20.0);
    let (a, b) = (&spec.segments[0], &spec.segments[1]);
    assert_eq!(
        a.left,
        SideStrips {
            border: 1.0,
            side_start: 15.0,
            side_end: 6.0
        }
    );
    assert_eq!(
        a.right,
        SideStrips {
            border: 0.0,
            side_start: 3.0,
            side_end: 3.0
        }
    );
    assert_eq!(
        b.left,
        SideStrips {
            border: 1.0,
            side_start: 6.0,
            side_end: 6.0
        }
    );
    assert_eq!(
        b.right,
        SideStrips {
            border: 0.0,
            side_start: 4.0,
            side_end: 4.0
        }
    );
}

#[test]
fn sub_step_counts_follow_profil_rules() {
    let main = r#"<attnum name="profil steps length" val="30"/>"#;
    let segs = r#"
      <section name="global"><attstr name="type" val="str"/><attnum name="lg" val="100"/></section>
      <section name="own"><attstr name="type" val="str"/><attnum name="lg" val="100"/><attnum name="profil steps length" val="7"/></section>
      <section name="fixed"><attstr name="type" val="str"/><attnum name="lg" val="100"/><attnum name="profil steps" val="4"/></section>
      <section name="linear"><attstr name="type" val="str"/><attnum name="lg" val="100"/><attstr name="profil" val="linear"/></section>
      <section name="spiral"><attstr name="type" val="rgt"/><attnum name="radius" val="100"/>
        <attnum name="end radius" val="50"/><attnum name="arc" val="90" unit="deg"/><attnum name="profil steps" val="3"/></section>"#;
    let spec = load(&v4(main, segs));
    let steps: Vec<u32> = spec.segments.iter().map(|s| s.steps).collect();
    assert_eq!(steps, [4, 15, 4, 1, 3]);
    let t = Track::new(spec).unwrap();
    assert_eq!(t.subsegments().len(), 4 + 15 + 4 + 1 + 3);
    // The spiral: radii 100, 75, 50 with one shared length turning 90 deg.
    let spiral = &t.subsegments()[24..];
    let l = (PI / 2.0) / (1.0 / 100.0 + 1.0 / 75.0 + 1.0 / 50.0);
    for (sub, r) in spiral.iter().zip([100.0, 75.0, 50.0]) {
        assert!((sub.length - l).abs() < 1e-9);
        assert!((sub.curvature + 1.0 / r).abs() < 1e-12);
    }
}

#[test]
fn first_duplicate_wins_and_units_convert() {
    let segs = r#"<section name="x"><attstr name="type" val="lft"/><attstr name="type" val="rgt"/>
        <attnum name="radius" val="200" unit="ft"/><attnum name="radius" val="1"/>
        <attnum name="arc" val="0.5" unit="rad"/><attnum name="arc" val="90" unit="deg"/>
        <section name="Left Side"><attnum name="width" val="150" unit="cm"/></section></section>
      <section name="y"><attstr name="type" val="str"/><attnum name="lg" val="0.25" unit="km"/>
        <section name="Left Side"><attnum name="width" val="500" unit="mm"/></section></section>"#;
    let spec = load(&v4("", segs));
    assert_eq!(
        spec.segments[0].shape,
        Shape::Arc {
            turn: Turn::Left,
            radius: 200.0 * 0.304801,
            end_radius: 200.0 * 0.304801,
            angle: 0.5
        }
    );
    assert_eq!(spec.segments[0].left.side_end, 1.5);
    assert_eq!(spec.segments[1].shape, Shape::Straight { length: 250.0 });
    assert_eq!(spec.segments[1].left.side_end, 0.5);
}

#[test]
fn entities_are_spliced_relative_to_the_file_and_undeclared_ones_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let inc = dir.path().join("inc");
    std::fs::create_dir_all(&inc).unwrap();
    write(
        &inc,
        "surf.xml",
        r#"<?xml version="1.0"?>
<section name="tarmac"><attnum name="friction" val="1.3"/></section>"#,
    );
    let body = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE params SYSTEM "params.dtd" [
<!-- shared -->
<!ENTITY surf SYSTEM "inc/surf.xml">
<!ENTITY lost SYSTEM "inc/missing.xml">
]>
<params name="R&amp;D">
<section name="Surfaces">&surf;&lost;</section>
<section name="Objects">&default-objects;</section>
{}
</params>"#,
        v4(r#"<attstr name="surface" val="tarmac"/>"#, r#"<section name="a"><attstr name="type" val="str"/><attnum name="lg" val="10"/></section>"#)
            .trim_start_matches(r#"<params name="t">"#)
            .trim_end_matches("</params>")
    );
    let spec = torcs::load(&write(dir.path(), "ent.xml", &body)).unwrap();
    assert_eq!(spec.friction, 1.3);
    assert_eq!(spec.name, "ent");
    assert!(spec.closed);
}

#[test]
fn unknown_surface_friction_is_one() {
    let spec = load(&v4(
        r#"<attstr name="surface" val="no-such-surface-anywhere"/>"#,
        r#"<section name="a"><attstr name="type" val="str"/><attnum name="lg" val="10"/></section>"#,
    ));
    assert_eq!(spec.friction, 1.0);
}

#[test]
fn a_file_in_a_torcs_layout_is_named_by_category_and_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("tracks").join("dirt").join("mud");
    std::fs::create_dir_all(&d).unwrap();
    let seg = r#"<section name="a"><attstr name="type" val="str"/><attnum name="lg" val="10"/></section>"#;
    let path = write(&d, "mud.xml", &v4("", seg));
    assert_eq!(torcs::load(&path).unwrap().name, "torcs:dirt/mud");
    assert_eq!(torcs::resolve_in(dir.path(), "mud").unwrap(), path);
    let listed = torcs::installed_in(dir.path());
    assert_eq!(listed.len(), 1);
    assert_eq!(
        (listed[0].category.as_str(), listed[0].name.as_str()),
        ("dirt", "mud")
    );
    assert_eq!(listed[0].full_name(), "torcs:dirt/mud");
}
