//! The Foxglove schemas we embed are the official ones byte for byte, and
//! every message we write follows its channel's schema (checked here with a
//! small JSON Schema subset; tests/test_mcap_logs.py checks the same with
//! the full `jsonschema` package and the official Python MCAP reader).

mod log_common;

use std::collections::BTreeMap;
use std::path::PathBuf;

use bayesteer_sim::log::{
    HandoverRecord, LogKind, LogParams, LogWriter, UncertaintyRecord, foxglove::LogLevel, schemas,
};
use log_common::{metadata, sensor, write_ticks};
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

/// Checks `v` against the subset of JSON Schema our schemas use.
fn check(schema: &Value, v: &Value, at: &str, errors: &mut Vec<String>) {
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        let ok = types.iter().any(|t| match *t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "number" => v.is_number(),
            "integer" => v.is_i64() || v.is_u64(),
            "boolean" => v.is_boolean(),
            "null" => v.is_null(),
            _ => false,
        });
        if !ok {
            errors.push(format!("{at}: {v} is not of type {t}"));
            return;
        }
    }
    if let (Some(min), Some(x)) = (schema.get("minimum").and_then(Value::as_f64), v.as_f64())
        && x < min
    {
        errors.push(format!("{at}: {x} < minimum {min}"));
    }
    if let (Some(max), Some(x)) = (schema.get("maximum").and_then(Value::as_f64), v.as_f64())
        && x > max
    {
        errors.push(format!("{at}: {x} > maximum {max}"));
    }
    if let Some(Value::Array(options)) = schema.get("oneOf") {
        let n = options.iter().filter(|o| o.get("const") == Some(v)).count();
        if n != 1 {
            errors.push(format!("{at}: {v} matches {n} of oneOf"));
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            check(items, x, &format!("{at}[{i}]"), errors);
        }
    }
    if let Some(obj) = v.as_object() {
        let props = schema.get("properties").and_then(Value::as_object);
        for key in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
            .filter_map(Value::as_str)
        {
            if !obj.contains_key(key) {
                errors.push(format!("{at}: missing required `{key}`"));
            }
        }
        for (k, x) in obj {
            match props.and_then(|p| p.get(k)) {
                Some(s) => check(s, x, &format!("{at}.{k}"), errors),
                None if schema.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    errors.push(format!("{at}: unexpected `{k}`"))
                }
                None => {}
            }
        }
    }
}

#[test]
fn every_message_follows_its_channel_schema() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drive.mcap");
    let mut w = LogWriter::create(
        &path,
        &metadata(LogKind::Drive, sensor()),
        false,
        &LogParams {
            rays_every: 3,
            ..Default::default()
        },
    )
    .unwrap();
    w.write_track(&[bayesteer_sim::log::TrackLine {
        name: "wall_left".into(),
        points: vec![[0.0, 0.0], [5.0, 1.0]],
        color: [0.5, 0.5, 0.5, 1.0],
        thickness: 0.3,
        closed: false,
    }])
    .unwrap();
    write_ticks(&mut w, 0..20);
    for (tick, cov) in [(0u64, 3.5), (1, f64::NAN), (2, f64::INFINITY)] {
        let u = UncertaintyRecord {
            tick,
            mean: 0.1,
            std: 0.35,
            cov,
            odd_count: 2,
            odd_total: 2 + tick,
            mode: "autonomous".into(),
        };
        w.write_uncertainty(tick * 2_000_000, &u).unwrap();
    }
    let h = HandoverRecord {
        tick: 2,
        s: 0.1,
        from: "autonomous".into(),
        to: "manual".into(),
        reason: "|cov| > 3 for 50 ticks".into(),
    };
    w.write_handover(4_000_000, &h).unwrap();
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
        ("/handover", "bayesteer.Handover"),
        ("/log", "foxglove.Log"),
        ("/rays", "foxglove.SceneUpdate"),
        ("/scan", "foxglove.LaserScan"),
        ("/tf", "foxglove.FrameTransform"),
        ("/track", "foxglove.SceneUpdate"),
        ("/uncertainty", "bayesteer.Uncertainty"),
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
    let mut errors = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let schema: Value = serde_json::from_slice(&schema.data).unwrap();
        let msg: Value = serde_json::from_slice(&m.data).unwrap();
        check(&schema, &msg, &m.channel.topic, &mut errors);
        if m.channel.topic == "/uncertainty" && msg["tick"] != 0 {
            assert!(msg["cov"].is_null(), "non-finite cov is null: {msg}");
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
    assert_eq!(counts["/uncertainty"], 3);
    assert_eq!(counts["/handover"], 1);
    assert_eq!(counts["/log"], 2);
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
fn the_subset_checker_catches_what_it_checks() {
    let schema: Value = serde_json::from_str(schemas::LOG.text).unwrap();
    let mut errors = Vec::new();
    let bad = serde_json::json!({"timestamp": {"sec": -1, "nsec": 0}, "level": 9,
        "message": "m", "name": "n", "file": "f"});
    check(&schema, &bad, "log", &mut errors);
    assert_eq!(errors.len(), 3, "{errors:#?}");
}
