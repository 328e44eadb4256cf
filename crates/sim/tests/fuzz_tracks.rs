//! Fuzzing the track loaders: the project's TOML tracks and TORCS XML
//! files, damaged or random, must load or give an error, never panic.
//! `PROPTEST_CASES` sets the count (scripts/fuzz runs 100,000 per loader).

use crate::fuzz_common;

use std::path::Path;

use bayesteer_sim::track::{Track, toml_format, torcs};
use proptest::prelude::*;

use fuzz_common::{mutated, noise};

const OAKFIELD: &str = include_str!("../../../tracks/oakfield.toml");
const ADDER_PASS: &str = include_str!("../../../tracks/adder-pass.toml");
const LOCAL_INFO: &str = include_str!("fixtures/torcs/local-info.xml");

/// A TOML track from text, built: an error is fine, a panic is not.
fn toml_track(bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    if let Ok(spec) = toml_format::parse_spec(&text, "fuzz.toml") {
        let _ = Track::new(spec);
    }
}

/// A TORCS file from bytes (written to `dir`), built.
fn torcs_track(dir: &Path, bytes: &[u8]) {
    let path = dir.join("fuzz.xml");
    std::fs::write(&path, bytes).unwrap();
    if let Ok(loaded) = torcs::load_with_warnings(&path) {
        let _ = Track::new(loaded.spec);
    }
}

proptest! {
    #[test]
    fn toml_tracks_never_panic(
        bytes in prop_oneof![
            mutated(OAKFIELD.as_bytes().to_vec()),
            mutated(ADDER_PASS.as_bytes().to_vec()),
            noise(512),
        ]
    ) {
        toml_track(&bytes);
    }

    #[test]
    fn torcs_files_never_panic(
        bytes in prop_oneof![4 => mutated(LOCAL_INFO.as_bytes().to_vec()), 1 => noise(512)]
    ) {
        let dir = tempfile::tempdir().unwrap();
        torcs_track(dir.path(), &bytes);
    }
}
