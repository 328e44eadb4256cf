//! `bayesteer tracks ...` run as a person would: the built binary, its
//! output, its files and its exit codes.

use std::path::PathBuf;
use std::process::{Command, Output};

const KEYS: [&str; 8] = [
    "closure_gap_m",
    "closure_heading_deg",
    "length_m",
    "min_radius_m",
    "name",
    "self_crossing",
    "subsegments",
    "width_m",
];

fn bayesteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bayesteer"))
        .args(args)
        .env_remove("BAYESTEER_LOG")
        .output()
        .expect("run bayesteer")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn list_shows_the_project_tracks_with_length_and_width() {
    let out = bayesteer(&["tracks", "list"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(s.starts_with("NAME"), "{s}");
    for name in ["oakfield", "longmere", "kestrel-ridge", "adder-pass"] {
        let line = s
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("{s}"));
        let cols: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(cols[1], "project", "{line}");
        let length: f64 = cols[2].parse().unwrap();
        let width: f64 = cols[3].parse().unwrap();
        assert!(length > 2000.0 && (10.0..=16.0).contains(&width), "{line}");
    }
    let out = bayesteer(&["tracks", "list", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v[0]["name"], "oakfield");
    assert!(v[0]["length_m"].as_f64().unwrap() > 3000.0);
}

#[test]
fn info_json_has_exactly_the_track_info_keys() {
    let out = bayesteer(&["tracks", "info", "adder-pass", "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(keys, KEYS);
    assert_eq!(v["name"], "adder-pass");
    assert_eq!(v["self_crossing"], false);
    assert!(v["min_radius_m"].as_f64().unwrap() <= 15.0);
    assert!(v["closure_gap_m"].as_f64().unwrap() < 1e-3);
    // The plain form prints the same keys, one per line.
    let out = bayesteer(&["tracks", "info", "oakfield"]);
    let s = text(&out.stdout);
    for k in KEYS {
        assert!(s.lines().any(|l| l.starts_with(k)), "{k} missing in {s}");
    }
}

#[test]
fn info_reads_a_track_file_by_path() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("open.toml");
    std::fs::write(
        &p,
        "name = \"open\"\nwidth = 8\nclosed = false\n[[segment]]\ntype = \"straight\"\nlength = 50\n",
    )
    .unwrap();
    let out = bayesteer(&["tracks", "info", p.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["length_m"], 50.0);
    assert!(v["min_radius_m"].is_null());
}

#[test]
fn render_writes_a_png_and_refuses_to_overwrite_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("map.png");
    let p = out_path.to_str().unwrap();
    let out = bayesteer(&[
        "tracks",
        "render",
        "kestrel-ridge",
        "--out",
        p,
        "--size",
        "400",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let png = std::fs::read(&out_path).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // A file of the user's is left alone without --force.
    std::fs::write(&out_path, b"my notes").unwrap();
    let out = bayesteer(&["tracks", "render", "kestrel-ridge", "--out", p]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("already exists") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read(&out_path).unwrap(), b"my notes");
    let out = bayesteer(&[
        "-q",
        "tracks",
        "render",
        "kestrel-ridge",
        "--out",
        p,
        "--force",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(&std::fs::read(&out_path).unwrap()[1..4], b"PNG");
    assert!(out.stderr.is_empty(), "-q printed {}", text(&out.stderr));
}

#[test]
fn unknown_tracks_and_bad_files_fail_with_the_error_chain() {
    let out = bayesteer(&["tracks", "info", "no-such-track"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.starts_with("error: cannot load track 'no-such-track'"),
        "{err}"
    );
    assert!(
        err.contains("caused by: track not found") && err.contains("oakfield"),
        "{err}"
    );
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(
        &p,
        "name = \"b\"\nwidth = 10\n[[segment]]\ntype = \"zigzag\"\n",
    )
    .unwrap();
    let png = dir.path().join("x.png");
    let out = bayesteer(&[
        "tracks",
        "render",
        p.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("segment 1") && err.contains("zigzag"),
        "{err}"
    );
    assert!(!png.exists());
    // Usage errors are clap's (exit code 2), with help on offer.
    let out = bayesteer(&["tracks", "info"]);
    assert_eq!(out.status.code(), Some(2));
    let out = bayesteer(&["tracks", "--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    assert!(help.contains("list") && help.contains("info") && help.contains("render"));
}

/// The TORCS data folder from BAYESTEER_TORCS_DIR, or `None` when missing
/// and not required by BAYESTEER_REQUIRE_TORCS=1.
fn torcs_dir() -> Option<PathBuf> {
    match std::env::var_os("BAYESTEER_TORCS_DIR").map(PathBuf::from) {
        Some(d) if d.join("tracks").is_dir() => Some(d),
        _ if std::env::var("BAYESTEER_REQUIRE_TORCS").as_deref() == Ok("1") => {
            panic!("BAYESTEER_REQUIRE_TORCS=1 but BAYESTEER_TORCS_DIR holds no TORCS data")
        }
        _ => {
            eprintln!("skipped: set BAYESTEER_TORCS_DIR to a TORCS data folder");
            None
        }
    }
}

fn with_torcs(dir: &PathBuf, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bayesteer"))
        .args(args)
        .env("BAYESTEER_TORCS_DIR", dir)
        .output()
        .unwrap()
}

#[test]
fn torcs_wheel_2_is_reported_as_self_crossing() {
    let Some(dir) = torcs_dir() else { return };
    let out = with_torcs(&dir, &["tracks", "info", "torcs:wheel-2", "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["self_crossing"], true);
    assert_eq!(v["subsegments"], 1200);
    let out = with_torcs(&dir, &["tracks", "info", "torcs:road/forza", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["self_crossing"], false);
    let out = with_torcs(&dir, &["tracks", "list"]);
    assert!(text(&out.stdout).contains("torcs:road/wheel-2"));
    // A bare TORCS name is not a project track, but the error says what to type.
    let out = with_torcs(&dir, &["tracks", "info", "forza"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("did you mean torcs:forza?"));
}
