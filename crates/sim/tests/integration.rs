//! The crate's integration tests, one module a file of this folder, built
//! as one test binary: one link, and the dependencies' generic code
//! compiled once instead of once per file. Run one file's tests with
//! its module name as the filter (`cargo test -p PACKAGE driver_laps::`).
//! Cargo.toml turns `autotests` off; `every_test_file_is_built` below
//! keeps a new file from being silently left out (tests/test_layout in
//! crates/sim).

mod driver_common;
mod fuzz_common;
mod line_follower;

mod car_dynamics;
mod driver_car_grip;
mod driver_first_response;
mod driver_laps;
mod driver_takeover;
mod driver_takeover_envelope;
mod driver_toy_loop;
mod driver_tyre_envelope;
mod driver_units;
mod fuzz_tracks;
mod lidar_scan;
mod torcs_bad_input;
mod torcs_format;
mod torcs_import;
mod torcs_lenient;
mod track_core;
mod track_crossing;
mod track_files;
mod track_hairpins;
mod track_info;
mod track_toml_errors;
mod world_determinism;
mod world_physics;

#[path = "test_layout/mod.rs"]
mod test_layout;

#[test]
fn every_test_file_is_built() {
    // Test files with a binary of their own (Cargo.toml's `[[test]]`).
    test_layout::assert_every_test_file_is_built(env!("CARGO_MANIFEST_DIR"), &[]);
}
