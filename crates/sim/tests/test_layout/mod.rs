//! A check every crate's tests/integration.rs runs: each `tests/*.rs` file
//! is a module of that one test binary or has a binary of its own, so that
//! no test file is left unbuilt (Cargo.toml turns `autotests` off).

use std::path::Path;

/// Panics naming the first file of `manifest_dir/tests` that is neither
/// `mod NAME;` in tests/integration.rs nor in `own_binary`.
pub fn assert_every_test_file_is_built(manifest_dir: &str, own_binary: &[&str]) {
    let here = Path::new(manifest_dir).join("tests");
    let root = std::fs::read_to_string(here.join("integration.rs")).unwrap();
    for entry in std::fs::read_dir(&here).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "rs") {
            continue;
        }
        let stem = path.file_stem().unwrap().to_str().unwrap();
        if stem == "integration" || own_binary.contains(&stem) {
            continue;
        }
        assert!(
            root.lines().any(|l| l == format!("mod {stem};")),
            "tests/{stem}.rs is not a module of tests/integration.rs: cargo would not build it"
        );
    }
}
