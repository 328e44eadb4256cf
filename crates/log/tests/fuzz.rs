//! Fuzzing the MCAP readers through their public API: datasets and drive
//! logs, damaged or random, read by `read_dataset` (strict) and
//! `read_dataset_recover` (keeps what is whole) give data or an error,
//! never a panic. `PROPTEST_CASES` sets the count.

use crate::common;
use crate::fuzz_common;

use std::sync::OnceLock;

use bayesteer_log::{LogKind, LogParams, read_dataset, read_dataset_recover};
use proptest::prelude::*;

use fuzz_common::{mutated, noise};

/// A small dataset log and a small drive log, as bytes, made once.
fn seeds() -> &'static (Vec<u8>, Vec<u8>) {
    static S: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    S.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let read = |kind: LogKind, name: &str| {
            let p = common::write_log(&dir.path().join(name), kind, 40, &LogParams::default());
            std::fs::read(p).unwrap()
        };
        (
            read(LogKind::Dataset, "d.mcap"),
            read(LogKind::Drive, "r.mcap"),
        )
    })
}

fn read_both(bytes: &[u8]) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fuzz.mcap");
    std::fs::write(&path, bytes).unwrap();
    let paths = [path];
    let _ = read_dataset(&paths);
    let _ = read_dataset_recover(&paths);
}

proptest! {
    #[test]
    fn damaged_logs_never_panic(
        bytes in prop_oneof![
            4 => mutated(seeds().0.clone()),
            4 => mutated(seeds().1.clone()),
            1 => noise(1024),
        ]
    ) {
        read_both(&bytes);
    }
}
