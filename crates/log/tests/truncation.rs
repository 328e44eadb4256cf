//! A dataset cut off anywhere is reported with the byte of the cut and the
//! complete samples before it, recovery keeps exactly those, and no byte
//! sequence makes the reader panic.

use crate::common;

use bayesteer_log::{LogKind, LogParams, read_dataset, read_dataset_recover};
use common::{sample, truncated_copy, write_log};
use proptest::prelude::*;

fn small_chunks() -> LogParams {
    LogParams {
        chunk_size: 3000,
        ..Default::default()
    }
}

#[test]
fn every_cut_is_reported_and_recovery_keeps_a_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let full = write_log(
        &dir.path().join("full.mcap"),
        LogKind::Dataset,
        400,
        &small_chunks(),
    );
    let len = std::fs::metadata(&full).unwrap().len() as usize;
    let cut_path = dir.path().join("cut.mcap");
    let mut recovered_some = 0;
    for frac in [0.05, 0.2, 0.37, 0.5, 0.73, 0.9, 0.97] {
        let at = (len as f64 * frac) as usize;
        truncated_copy(&full, &cut_path, at);
        let e = read_dataset(std::slice::from_ref(&cut_path))
            .unwrap_err()
            .to_string();
        assert!(e.contains("cut.mcap"), "{e}");
        assert!(e.contains("truncated"), "cut at {at}: {e}");
        assert!(
            e.contains(&format!("ends at byte {at}")),
            "cut at {at}: {e}"
        );
        assert!(e.contains("complete samples"), "cut at {at}: {e}");
        match read_dataset_recover(std::slice::from_ref(&cut_path)) {
            Ok(ds) => {
                recovered_some += 1;
                let t = ds.rows_per_file[0].truncation.clone().unwrap();
                assert_eq!(t.file_len as usize, at);
                assert!(t.valid_up_to as usize <= at);
                assert_eq!(t.samples, ds.rows());
                assert!(ds.rows() <= 400);
                if frac <= 0.5 {
                    assert!(ds.rows() < 400, "cut at {at} of {len}");
                }
                assert!(
                    e.contains(&format!("{} complete samples", ds.rows())),
                    "{e}"
                );
                for i in 0..ds.rows() {
                    assert_eq!(ds.targets[i], sample(i as u64, 19).1 as f32, "row {i}");
                }
            }
            Err(r) => {
                let r = r.to_string();
                assert!(r.contains("nothing to recover"), "cut at {at}: {r}");
            }
        }
    }
    assert!(
        recovered_some >= 5,
        "only {recovered_some} cuts recovered anything"
    );
}

#[test]
fn a_cut_in_the_summary_keeps_every_sample() {
    let dir = tempfile::tempdir().unwrap();
    let full = write_log(
        &dir.path().join("full.mcap"),
        LogKind::Dataset,
        100,
        &small_chunks(),
    );
    let len = std::fs::metadata(&full).unwrap().len() as usize;
    let cut_path = dir.path().join("cut.mcap");
    truncated_copy(&full, &cut_path, len - 20);
    let ds = read_dataset_recover(&[cut_path]).unwrap();
    assert_eq!(ds.rows(), 100);
    assert!(ds.rows_per_file[0].truncation.is_some());
}

#[test]
fn a_cut_before_the_metadata_has_nothing_to_recover() {
    let dir = tempfile::tempdir().unwrap();
    let full = write_log(
        &dir.path().join("full.mcap"),
        LogKind::Dataset,
        10,
        &small_chunks(),
    );
    let cut_path = dir.path().join("cut.mcap");
    for at in [3, 8, 20] {
        truncated_copy(&full, &cut_path, at);
        let e = read_dataset_recover(std::slice::from_ref(&cut_path))
            .unwrap_err()
            .to_string();
        assert!(e.contains("nothing to recover"), "cut at {at}: {e}");
    }
}

#[test]
fn a_flipped_byte_is_damage_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let full = write_log(
        &dir.path().join("full.mcap"),
        LogKind::Dataset,
        200,
        &small_chunks(),
    );
    let bytes = std::fs::read(&full).unwrap();
    let bad = dir.path().join("bad.mcap");
    for at in (9..bytes.len()).step_by(bytes.len() / 37) {
        let mut b = bytes.clone();
        b[at] ^= 0x5a;
        std::fs::write(&bad, &b).unwrap();
        // Either an error or (a flip in an unchecked spot) a dataset; the
        // data section CRC catches flips in the records.
        if let Ok(ds) = read_dataset(std::slice::from_ref(&bad)) {
            assert!(ds.rows() <= 200);
        }
        let _ = read_dataset_recover(std::slice::from_ref(&bad));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600),
                                with_magic in any::<bool>()) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("random.mcap");
        let mut data = Vec::new();
        if with_magic {
            data.extend_from_slice(mcap::MAGIC);
        }
        data.extend_from_slice(&bytes);
        std::fs::write(&path, &data).unwrap();
        prop_assert!(read_dataset(std::slice::from_ref(&path)).is_err());
        prop_assert!(read_dataset_recover(std::slice::from_ref(&path)).is_err());
    }

    #[test]
    fn any_truncation_is_an_error_or_a_prefix(frac in 0.0f64..1.0) {
        let dir = tempfile::tempdir().unwrap();
        let full = write_log(&dir.path().join("f.mcap"), LogKind::Dataset, 60, &small_chunks());
        let len = std::fs::metadata(&full).unwrap().len() as usize;
        let at = ((len as f64) * frac) as usize;
        let cut = dir.path().join("c.mcap");
        truncated_copy(&full, &cut, at);
        prop_assert!(read_dataset(std::slice::from_ref(&cut)).is_err());
        if let Ok(ds) = read_dataset_recover(std::slice::from_ref(&cut)) {
            prop_assert!(ds.rows() <= 60);
            for i in 0..ds.rows() {
                prop_assert_eq!(ds.targets[i], sample(i as u64, 19).1 as f32);
            }
        }
    }
}
