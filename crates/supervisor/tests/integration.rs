//! The crate's integration tests, one module a file of this folder, built
//! as one test binary: one link, and the dependencies' generic code
//! compiled once instead of once per file. Run one file's tests with
//! its module name as the filter (`cargo test -p PACKAGE driver_laps::`).
//! Cargo.toml turns `autotests` off; `every_test_file_is_built` below
//! keeps a new file from being silently left out (tests/test_layout in
//! crates/sim).

mod metrics;
mod properties;
mod scripted;
mod sensor_scripted;
mod trigger_parse;

#[path = "../../sim/tests/test_layout/mod.rs"]
mod test_layout;

#[test]
fn every_test_file_is_built() {
    // Test files with a binary of their own (Cargo.toml's `[[test]]`).
    test_layout::assert_every_test_file_is_built(env!("CARGO_MANIFEST_DIR"), &["no_alloc"]);
}
