//! The Foxglove schemas we embed are the official ones byte for byte, every
//! message we write follows its channel's schema (checked here with the
//! crate's JSON Schema subset; tests/test_mcap_logs.py checks the same with
//! the full `jsonschema` package and the official Python MCAP reader), and
//! a channel of the caller's own is registered with its schema.

use crate::common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use bayesteer_log::encoding::{LogMessage, described_messages, encode_prost};
use bayesteer_log::{
    LogEncoding, LogKind, LogParams, LogWriter, ProtoField, ProtoSchema, ProtoType, SchemaDef,
    Topic, foxglove::LogLevel, schema_violations, schemas,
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
        proto: ProtoSchema::Fields(&READING_FIELDS),
    },
};

const READING_FIELDS: [ProtoField; 2] = [
    ProtoField::new("tick", 1, ProtoType::Uint64),
    ProtoField::new("value", 2, ProtoType::Double),
];

#[derive(serde::Serialize, Clone, PartialEq, prost::Message)]
struct Reading {
    #[prost(uint64, tag = "1")]
    tick: u64,
    #[prost(double, tag = "2")]
    value: f64,
}

impl LogMessage for Reading {
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> bayesteer_log::Result<()> {
        encode_prost(self, buf)
    }
}

/// Writes every kind of message bayesteer logs (and one channel of the
/// caller's own) to `path` in `encoding`.
fn write_every_channel(path: &Path, encoding: LogEncoding) {
    let mut w = drive_writer(
        path,
        &LogParams {
            rays_every: 3,
            encoding,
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
}

const EXPECTED_TOPICS: [(&str, &str); 7] = [
    ("/command", "bayesteer.Command"),
    ("/log", "foxglove.Log"),
    ("/rays", "foxglove.SceneUpdate"),
    ("/reading", "test.Reading"),
    ("/scan", "foxglove.LaserScan"),
    ("/tf", "foxglove.FrameTransform"),
    ("/track", "foxglove.SceneUpdate"),
];

/// Topic -> schema name of the log, checking every channel's encodings.
fn topics(summary: &mcap::Summary, encoding: LogEncoding) -> BTreeMap<String, String> {
    summary
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, encoding.schema_encoding());
            assert_eq!(c.message_encoding, encoding.message_encoding());
            (c.topic.clone(), schema.name.clone())
        })
        .collect()
}

fn expected_topics() -> BTreeMap<String, String> {
    EXPECTED_TOPICS
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
}

#[test]
fn a_protobuf_log_carries_descriptors_and_decodable_messages() {
    use prost::Message as _;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drive.mcap");
    write_every_channel(&path, LogEncoding::Protobuf);
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(topics(&summary, LogEncoding::Protobuf), expected_topics());
    for c in summary.channels.values() {
        let schema = c.schema.as_ref().unwrap();
        let names = described_messages(&schema.data).unwrap();
        assert!(names.contains(&schema.name), "{}: {names:?}", c.topic);
    }
    let mut scans = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        match m.channel.topic.as_str() {
            "/scan" => {
                let scan = foxglove::messages::LaserScan::decode(&m.data[..]).unwrap();
                assert_eq!(scan.frame_id, "car");
                let ts = scan.timestamp.unwrap();
                let ns = u64::from(ts.sec()) * 1_000_000_000 + u64::from(ts.nsec());
                assert_eq!(ns, m.log_time, "timestamp is the log time");
                scans += 1;
            }
            "/command" => {
                bayesteer_log::CommandRecord::decode(&m.data[..]).unwrap();
            }
            "/reading" => {
                let r = Reading::decode(&m.data[..]).unwrap();
                assert_eq!(
                    r.value.is_finite(),
                    r.tick == 0,
                    "non-finite values kept: {r:?}"
                );
            }
            _ => {}
        }
    }
    assert_eq!(scans, 20);
    let json = dir.path().join("drive-json.mcap");
    write_every_channel(&json, LogEncoding::Json);
    let (small, large) = (
        bytes.len(),
        std::fs::metadata(&json).unwrap().len() as usize,
    );
    assert!(small < large, "protobuf {small} bytes, json {large} bytes");
}

#[test]
fn every_message_follows_its_channel_schema() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drive.mcap");
    write_every_channel(&path, LogEncoding::Json);

    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(topics(&summary, LogEncoding::Json), expected_topics());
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
