//! The crate's integration tests, one module a file of this folder, built
//! as one test binary: one link, and the dependencies' generic code
//! compiled once instead of once per file. Run one file's tests with
//! its module name as the filter (`cargo test -p PACKAGE driver_laps::`).
//! Cargo.toml turns `autotests` off; `every_test_file_is_built` below
//! keeps a new file from being silently left out (tests/test_layout in
//! crates/sim).

mod cli_common;
#[path = "../../sim/tests/fuzz_common/mod.rs"]
mod fuzz_common;
mod study_common;
mod synthetic_model;

mod animate;
mod cli_calibrated;
mod cli_faults;
mod cli_kill;
mod cli_pipeline;
mod cli_replay;
mod cli_risk;
mod cli_takeover_check;
mod cli_tracks;
mod configs;
mod dagger;
mod drive_takeover;
mod foxglove_layout;
mod fuzz_configs;
mod reproduce_quick;
mod reproduce_sweep;
mod study_cells;
mod study_dagger;
mod study_risk;
mod study_tiny;
mod takeover_manoeuvre;
mod track_render;

#[path = "../../sim/tests/test_layout/mod.rs"]
mod test_layout;

#[test]
fn every_test_file_is_built() {
    // Test files with a binary of their own (Cargo.toml's `[[test]]`).
    test_layout::assert_every_test_file_is_built(env!("CARGO_MANIFEST_DIR"), &[]);
}
