//! Dataset logs round-trip through `LogWriter` and `read_dataset`, and
//! every way a file can be wrong is a clear error.

use crate::common;

use std::collections::BTreeMap;

use bayesteer_log::LogError;
use bayesteer_log::{
    LogKind, LogParams, LogWriter, partial_path, read_dataset, read_dataset_recover,
};
use common::{angles, metadata, sample, sensor, write_log, write_ticks};

#[test]
fn a_dataset_round_trips_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_log(
        &dir.path().join("a.mcap"),
        LogKind::Dataset,
        700,
        &LogParams {
            chunk_size: 4096,
            ..Default::default()
        },
    );
    assert!(
        !partial_path(&path).exists(),
        "the .partial is renamed away"
    );
    let ds = read_dataset(std::slice::from_ref(&path)).unwrap();
    let n = angles().len();
    assert_eq!(ds.n_inputs, n);
    assert_eq!(ds.rows(), 700);
    assert_eq!(ds.inputs.len(), 700 * n);
    assert_eq!(ds.sensor, sensor());
    for i in [0u64, 1, 350, 699] {
        let (ranges, steer) = sample(i, n);
        let row = &ds.inputs[i as usize * n..(i as usize + 1) * n];
        assert_eq!(row, &ranges[..], "row {i}");
        assert_eq!(ds.targets[i as usize], steer as f32, "target {i}");
    }
    let f = &ds.rows_per_file[0];
    assert_eq!((f.rows, f.truncation.clone()), (700, None));
    assert_eq!(f.metadata.track, "test:circle");
    assert_eq!(f.metadata.seed, 42);
    assert_eq!(f.metadata.extra["speeds"], "40");
}

#[test]
fn several_files_concatenate_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let p = LogParams::default();
    let a = write_log(&dir.path().join("a.mcap"), LogKind::Dataset, 30, &p);
    let b = write_log(&dir.path().join("b.mcap"), LogKind::Dataset, 20, &p);
    let ds = read_dataset(&[a.clone(), b.clone()]).unwrap();
    assert_eq!(ds.rows(), 50);
    assert_eq!(ds.rows_per_file[0].path, a);
    assert_eq!(ds.rows_per_file[1].rows, 20);
    assert_eq!(ds.targets[30], sample(0, 19).1 as f32);
}

#[test]
fn files_that_disagree_on_the_sensor_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_log(
        &dir.path().join("a.mcap"),
        LogKind::Dataset,
        10,
        &LogParams::default(),
    );
    let b = dir.path().join("b.mcap");
    let other = serde_json::json!({"beams": 19, "range": 100.0});
    let mut w = LogWriter::create(
        &b,
        &metadata(LogKind::Dataset, other),
        false,
        &LogParams::default(),
    )
    .unwrap();
    write_ticks(&mut w, 0..10);
    w.finish().unwrap();
    let e = read_dataset(&[a, b]).unwrap_err().to_string();
    assert!(e.contains("b.mcap") && e.contains("a.mcap"), "{e}");
    assert!(e.contains("sensor configuration differs"), "{e}");
}

#[test]
fn an_existing_file_is_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_log(
        &dir.path().join("a.mcap"),
        LogKind::Dataset,
        5,
        &LogParams::default(),
    );
    let meta = metadata(LogKind::Dataset, sensor());
    let e = LogWriter::create(&path, &meta, false, &LogParams::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("a.mcap") && e.contains("already exists"), "{e}");
    let mut w = LogWriter::create(&path, &meta, true, &LogParams::default()).unwrap();
    write_ticks(&mut w, 0..3);
    w.finish().unwrap();
    assert_eq!(read_dataset(&[path]).unwrap().rows(), 3);
}

#[test]
fn a_missing_or_unwritable_folder_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let meta = metadata(LogKind::Dataset, sensor());
    let missing = dir.path().join("nope").join("a.mcap");
    let e = LogWriter::create(&missing, &meta, false, &LogParams::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("does not exist") && e.contains("nope"), "{e}");
    let e = LogWriter::create(dir.path(), &meta, true, &LogParams::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("is a folder"), "{e}");
    // /proc is never writable, root or not.
    let e = LogWriter::create(
        std::path::Path::new("/proc/bayesteer.mcap"),
        &meta,
        false,
        &LogParams::default(),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        e.contains("cannot create") && e.contains("bayesteer.mcap.partial"),
        "{e}"
    );
}

#[test]
fn dropping_without_finish_leaves_only_the_partial() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.mcap");
    let mut w = LogWriter::create(
        &path,
        &metadata(LogKind::Dataset, sensor()),
        false,
        &LogParams {
            chunk_size: 2048,
            ..Default::default()
        },
    )
    .unwrap();
    write_ticks(&mut w, 0..200);
    drop(w);
    assert!(!path.exists());
    let partial = partial_path(&path);
    assert!(partial.exists());
    let e = read_dataset(std::slice::from_ref(&path))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("a.mcap.partial does") && e.contains("did not finish"),
        "{e}"
    );
    let e = read_dataset(std::slice::from_ref(&partial))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("truncated") && e.contains("complete samples"),
        "{e}"
    );
    let ds = read_dataset_recover(&[partial]).unwrap();
    let cut = ds.rows_per_file[0].truncation.clone().unwrap();
    assert!(cut.truncated);
    assert!(ds.rows() > 0 && ds.rows() < 200, "{} rows", ds.rows());
    assert_eq!(cut.samples, ds.rows());
    // What was recovered is the start of what was written.
    for i in 0..ds.rows() {
        assert_eq!(ds.targets[i], sample(i as u64, 19).1 as f32);
    }
    // A new run does not silently overwrite what could still be recovered.
    let meta = metadata(LogKind::Dataset, sensor());
    let e = LogWriter::create(&path, &meta, false, &LogParams::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("unfinished run") && e.contains("a.mcap.partial"),
        "{e}"
    );
    let w = LogWriter::create(&path, &meta, true, &LogParams::default()).unwrap();
    w.finish().unwrap();
    assert!(path.exists() && !partial_path(&path).exists());
}

#[test]
fn a_drive_log_is_not_a_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_log(
        &dir.path().join("d.mcap"),
        LogKind::Drive,
        5,
        &LogParams::default(),
    );
    let e = read_dataset(&[path]).unwrap_err().to_string();
    assert!(e.contains("d.mcap") && e.contains("drive log"), "{e}");
}

#[test]
fn a_file_that_is_not_mcap_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("notes.mcap");
    std::fs::write(
        &path,
        b"just some text, long enough to not be a magic prefix",
    )
    .unwrap();
    let e = read_dataset(std::slice::from_ref(&path)).unwrap_err();
    assert!(matches!(e, LogError::Log { .. }));
    let e = e.to_string();
    assert!(
        e.contains("notes.mcap") && e.contains("not an MCAP file"),
        "{e}"
    );
    std::fs::write(&path, b"").unwrap();
    let e = read_dataset(&[path]).unwrap_err().to_string();
    assert!(e.contains("empty"), "{e}");
    let e = read_dataset(&[]).unwrap_err().to_string();
    assert!(e.contains("no dataset file"), "{e}");
}

#[test]
fn mcap_that_is_not_ours_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("foreign.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    let ch = w
        .add_channel(0, "/chatter", "json", &BTreeMap::new())
        .unwrap();
    w.write_to_known_channel(
        &mcap::records::MessageHeader {
            channel_id: ch,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        },
        b"{}",
    )
    .unwrap();
    w.finish().unwrap();
    drop(w);
    let e = read_dataset(&[path]).unwrap_err().to_string();
    assert!(
        e.contains("foreign.mcap") && e.contains("not a bayesteer log"),
        "{e}"
    );
}

#[test]
fn a_log_without_ticks_has_no_samples() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_log(
        &dir.path().join("e.mcap"),
        LogKind::Dataset,
        0,
        &LogParams::default(),
    );
    let e = read_dataset(&[path]).unwrap_err().to_string();
    assert!(e.contains("e.mcap") && e.contains("no samples"), "{e}");
}

#[test]
fn bad_ticks_are_refused_with_the_field_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut w = LogWriter::create(
        &dir.path().join("a.mcap"),
        &metadata(LogKind::Dataset, sensor()),
        false,
        &LogParams::default(),
    )
    .unwrap();
    write_ticks(&mut w, 5..6);
    let angles = angles();
    let ranges = vec![1.0f32; angles.len()];
    let mut command = bayesteer_log::CommandRecord::default();
    let e = w
        .write_tick(&tick(&angles, 10_000_000, &ranges, &command))
        .unwrap_err();
    assert!(e.to_string().contains("time_ns"), "{e}");
    command.steer = 1.5;
    let e = w
        .write_tick(&tick(&angles, 20_000_000, &ranges, &command))
        .unwrap_err();
    assert!(e.to_string().contains("CommandRecord.steer"), "{e}");
    command.steer = 0.0;
    let e = w
        .write_tick(&tick(&angles, 20_000_000, &ranges[..3], &command))
        .unwrap_err();
    assert!(e.to_string().contains("beam angles"), "{e}");
    let mut nan = ranges.clone();
    nan[4] = f32::NAN;
    let e = w
        .write_tick(&tick(&angles, 20_000_000, &nan, &command))
        .unwrap_err();
    assert!(e.to_string().contains("range 4"), "{e}");
    w.write_tick(&tick(&angles, 20_000_000, &ranges, &command))
        .unwrap();
    w.finish().unwrap();
}

fn tick<'a>(
    angles: &'a [f32],
    time_ns: u64,
    ranges: &'a [f32],
    command: &'a bayesteer_log::CommandRecord,
) -> bayesteer_log::TickRecord<'a> {
    bayesteer_log::TickRecord {
        time_ns,
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
        beam_angles: angles,
        ranges,
        command,
    }
}
