//! Helpers shared by the `log_*` integration tests: a synthetic dataset
//! writer and a few file utilities.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use bayesteer_log::{
    CommandRecord, LogKind, LogMetadata, LogParams, LogWriter, TickRecord, TrackLine,
};

/// SCR's default beam angles, rad.
pub fn angles() -> Vec<f32> {
    [
        -90f32, -75., -60., -45., -30., -20., -15., -10., -5., 0., 5., 10., 15., 20., 30., 45.,
        60., 75., 90.,
    ]
    .iter()
    .map(|a| a.to_radians())
    .collect()
}

/// Metadata of a test log.
pub fn metadata(kind: LogKind, sensor: serde_json::Value) -> LogMetadata {
    LogMetadata {
        kind,
        sensor,
        car: serde_json::json!({"mass": 1150.0}),
        track: "test:circle".into(),
        seed: 42,
        program_version: "test".into(),
        extra: BTreeMap::from([("speeds".to_string(), "40".to_string())]),
    }
}

/// The default test sensor.
pub fn sensor() -> serde_json::Value {
    serde_json::json!({"beams": 19, "range": 200.0})
}

/// Ranges and steer of tick `i` (deterministic, varied).
pub fn sample(i: u64, n: usize) -> (Vec<f32>, f64) {
    let ranges = (0..n)
        .map(|k| 5.0 + ((i as f32) * 0.37 + k as f32 * 1.3).sin().abs() * 100.0)
        .collect();
    let steer = ((i as f64) * 0.01).sin() * 0.8;
    (ranges, steer)
}

/// Writes `ticks` ticks of a dataset (or drive) log to `path` and finishes.
pub fn write_log(path: &Path, kind: LogKind, ticks: u64, params: &LogParams) -> PathBuf {
    let mut w = LogWriter::create(path, &metadata(kind, sensor()), false, params).unwrap();
    w.write_track(&[TrackLine {
        name: "edge_left".into(),
        points: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]],
        color: [1.0, 1.0, 1.0, 1.0],
        thickness: 0.2,
        closed: true,
    }])
    .unwrap();
    write_ticks(&mut w, 0..ticks);
    w.finish().unwrap().path
}

/// Writes ticks `range` to `w`.
pub fn write_ticks(w: &mut LogWriter, range: std::ops::Range<u64>) {
    let angles = angles();
    let mut command = CommandRecord {
        driver: "pid".into(),
        ..Default::default()
    };
    for i in range {
        let (ranges, steer) = sample(i, angles.len());
        command.tick = i;
        command.steer = steer;
        command.s = i as f64 * 0.05;
        w.write_tick(&TickRecord {
            time_ns: i * 2_000_000,
            x: i as f64 * 0.05,
            y: 0.0,
            yaw: 0.1,
            beam_angles: &angles,
            ranges: &ranges,
            command: &command,
        })
        .unwrap();
    }
}

/// Copies the first `len` bytes of `src` to `dst`.
pub fn truncated_copy(src: &Path, dst: &Path, len: usize) {
    let bytes = std::fs::read(src).unwrap();
    std::fs::write(dst, &bytes[..len]).unwrap();
}
