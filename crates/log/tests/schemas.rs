//! The Foxglove schemas we embed are the official ones byte for byte, every
//! message we write follows its channel's schema (checked here with the
//! crate's JSON Schema subset; tests/test_mcap_logs.py checks the same with
//! the full `jsonschema` package and the official Python MCAP reader), and
//! a channel of the caller's own is registered with its schema.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use bayesteer_log::{
    LogKind, LogParams, LogWriter, SchemaDef, Topic, foxglove::LogLevel, schema_violations, schemas,
};
use common::{metadata, sensor, write_ticks};
use serde_json::Value;

fn shared_schemas() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/foxglove-schemas");
    if dir.is_dir() {
        Some(dir)
    } else if std::env::var("BAYESTEER_REQUIRE_TORCS").as_deref() == Ok("1") {
        panic!("{} is missing and BAYESTEER_REQUIRE_TORCS=1", dir.display());
    } else {
        eprintln!("skipped: {} is missing", dir.display());
        None
    }
}

#[test]
fn embedded_foxglove_schemas_are_the_official_files() {
    let Some(dir) = shared_schemas() else { return };
    for (file, def) in schemas::FOXGLOVE {
        let official = std::fs::read_to_string(dir.join(file)).unwrap();
        assert_eq!(
            def.text, official,
            "{file} differs from the official schema"
        );
    }
}

/// A new drive log at `path`.
fn drive_writer(path: &Path, params: &LogParams) -> LogWriter {
    LogWriter::create(path, &metadata(LogKind::Drive, sensor()), false, params).unwrap()
}

/// A channel of the caller's own, as a drive log adds `/uncertainty`.
const READING: Topic = Topic {
    name: "/reading",
    schema: SchemaDef {
        name: "test.Reading",
        text: r#"{"title": "test.Reading", "type": "object", "additionalProperties": false,
            "required": ["tick", "value"],
            "properties": {"tick": {"type": "integer", "minimum": 0},
                           "value": {"type": ["number", "null"]}}}"#,
    },
};

#[derive(serde::Serialize)]
struct Reading {
    tick: u64,
    value: f64,
}

#[test]
fn every_message_follows_its_channel_schema() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drive.mcap");
    let mut w = drive_writer(
        &path,
        &LogParams {
            rays_every: 3,
            ..Default::default()
        },
    );
    w.write_track(&[bayesteer_log::TrackLine {
        name: "wall_left".into(),
        points: vec![[0.0, 0.0], [5.0, 1.0]],
        color: [0.5, 0.5, 0.5, 1.0],
        thickness: 0.3,
        closed: false,
    }])
    .unwrap();
    write_ticks(&mut w, 0..20);
    for tick in 0..3u64 {
        let reading = Reading {
            tick,
            value: [0.5, f64::NAN, f64::INFINITY][tick as usize],
        };
        w.write_message(READING, tick * 2_000_000, &reading)
            .unwrap();
    }
    w.write_log(5_000_000, LogLevel::Warning, "drive", "off track")
        .unwrap();
    w.finish().unwrap();

    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: BTreeMap<String, String> = summary
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "jsonschema");
            assert_eq!(c.message_encoding, "json");
            (c.topic.clone(), schema.name.clone())
        })
        .collect();
    let expect = [
        ("/command", "bayesteer.Command"),
        ("/log", "foxglove.Log"),
        ("/rays", "foxglove.SceneUpdate"),
        ("/reading", "test.Reading"),
        ("/scan", "foxglove.LaserScan"),
        ("/tf", "foxglove.FrameTransform"),
        ("/track", "foxglove.SceneUpdate"),
    ];
    let want: BTreeMap<String, String> = expect
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    assert_eq!(topics, want);
    assert!(
        !summary.chunk_indexes.is_empty(),
        "the log is chunked and indexed"
    );

    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut errors: Vec<String> = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let schema: Value = serde_json::from_slice(&schema.data).unwrap();
        let msg: Value = serde_json::from_slice(&m.data).unwrap();
        errors.extend(schema_violations(&schema, &msg, &m.channel.topic));
        if m.channel.topic == "/reading" && msg["tick"] != 0 {
            assert!(msg["value"].is_null(), "non-finite value is null: {msg}");
        }
        if m.channel.topic == "/scan" {
            let ts = &msg["timestamp"];
            let ns = ts["sec"].as_u64().unwrap() * 1_000_000_000 + ts["nsec"].as_u64().unwrap();
            assert_eq!(ns, m.log_time, "timestamp is the log time");
            assert_eq!(msg["frame_id"], "car");
        }
        *counts.entry(m.channel.topic.to_string()).or_default() += 1;
    }
    assert!(errors.is_empty(), "{errors:#?}");
    assert_eq!(counts["/scan"], 20);
    assert_eq!(counts["/tf"], 20);
    assert_eq!(counts["/command"], 20);
    assert_eq!(counts["/rays"], 7);
    assert_eq!(counts["/track"], 1);
    assert_eq!(counts["/reading"], 3);
    assert_eq!(counts["/log"], 1);
    let meta = &summary.metadata_indexes;
    assert_eq!(meta.len(), 1);
    let rec = mcap::read::metadata(&bytes, &meta[0]).unwrap();
    assert_eq!(rec.name, "bayesteer");
    assert_eq!(rec.metadata["kind"], "drive");
    assert_eq!(
        serde_json::from_str::<Value>(&rec.metadata["sensor"]).unwrap(),
        sensor()
    );
}

#[test]
fn a_topic_keeps_the_schema_it_was_registered_with() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drive.mcap");
    let mut w = drive_writer(&path, &LogParams::default());
    let reading = Reading {
        tick: 0,
        value: 1.0,
    };
    w.write_message(READING, 0, &reading).unwrap();
    let other = Topic {
        schema: SchemaDef {
            name: "test.Other",
            ..READING.schema
        },
        ..READING
    };
    let e = w.write_message(other, 1, &reading).unwrap_err().to_string();
    assert!(
        e.contains("/reading") && e.contains("test.Reading") && e.contains("test.Other"),
        "{e}"
    );
}
