//! The Foxglove layout shipped in `docs/foxglove/bayesteer.json` against
//! the log of a real drive: every topic a panel names is a channel the
//! drive writes, with a schema that panel draws (the 3D panel: scene
//! updates, laser scans, transforms in frames the log's `/tf` defines; the
//! log panel: `foxglove.Log`; a plot: a numeric field of the channel's JSON
//! schema; a state transition: a field of it). A layout that names a topic,
//! a field or a frame the drive does not write shows an empty panel in
//! Foxglove without an error, so the check is here.
//!
//! The drive is logged as JSON, whose schemas name the fields; a protobuf
//! log (the default) has the same channels, schema names and field names
//! (tests/test_mcap_logs.py decodes both encodings of one drive and finds
//! the same messages), so the layout draws either.

use crate::synthetic_model;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::sync::OnceLock;

use bayesteer::drive::{DriveJob, HANDOVER, UNCERTAINTY, drive_model};
use bayesteer_supervisor::{PAPER_COV_THRESHOLD, SupervisorConfig, Trigger};
use serde_json::Value;
use synthetic_model::synthetic_bnn;

/// The layout as shipped.
const LAYOUT: &str = include_str!("../../../docs/foxglove/bayesteer.json");

/// The well-known schemas Foxglove's 3D panel draws (of those a log can
/// hold as JSON).
const THREE_D_SCHEMAS: [&str; 6] = [
    "foxglove.SceneUpdate",
    "foxglove.LaserScan",
    "foxglove.FrameTransform",
    "foxglove.FrameTransforms",
    "foxglove.PoseInFrame",
    "foxglove.PosesInFrame",
];

/// What a drive log holds, as a Foxglove panel sees it.
struct DriveLog {
    /// topic -> (schema name, JSON schema).
    channels: BTreeMap<String, (String, Value)>,
    /// Frames `/tf` defines (parents and children).
    frames: BTreeSet<String>,
    /// topic -> the frames its messages are drawn in.
    message_frames: BTreeMap<String, BTreeSet<String>>,
}

/// Frames a message is drawn in: its own `frame_id`, or its entities'.
fn frames_of(msg: &Value) -> Vec<String> {
    let own = msg
        .get("frame_id")
        .and_then(Value::as_str)
        .map(String::from);
    let entities = msg
        .get("entities")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(|e| e.get("frame_id").and_then(Value::as_str).map(String::from));
    own.into_iter().chain(entities).collect()
}

fn read_log(path: &Path) -> DriveLog {
    let bytes = std::fs::read(path).expect("drive.mcap");
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("the log has a summary");
    let mut channels = BTreeMap::new();
    for c in summary.channels.values() {
        let schema = c.schema.as_ref().expect("every channel has a schema");
        assert_eq!(
            schema.encoding, "jsonschema",
            "{}: schema encoding",
            c.topic
        );
        assert_eq!(c.message_encoding, "json", "{}: message encoding", c.topic);
        let json: Value = serde_json::from_slice(&schema.data).expect("schema JSON");
        channels.insert(c.topic.clone(), (schema.name.clone(), json));
    }
    let mut frames = BTreeSet::new();
    let mut message_frames: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("messages") {
        let m = m.expect("message");
        let msg: Value = serde_json::from_slice(&m.data).expect("message JSON");
        if m.channel.topic == "/tf" {
            for key in ["parent_frame_id", "child_frame_id"] {
                frames.insert(msg[key].as_str().expect(key).to_string());
            }
        }
        message_frames
            .entry(m.channel.topic.clone())
            .or_default()
            .extend(frames_of(&msg));
    }
    DriveLog {
        channels,
        frames,
        message_frames,
    }
}

/// One short drive of the project track oakfield with logging on, whose
/// trigger holds from the first tick so that the supervisor hands over
/// (the `/handover` channel exists only in a drive with a handover).
fn drive_log() -> &'static DriveLog {
    static LOG: OnceLock<DriveLog> = OnceLock::new();
    LOG.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        let out = dir.path().join("run");
        let job = DriveJob {
            track: "oakfield".into(),
            supervisor: SupervisorConfig {
                trigger: Trigger::Std { threshold: 0.0 },
                on_ticks: 5,
                ..SupervisorConfig::default()
            },
            samples: 5,
            time_limit_s: Some(1.0),
            out: Some(out.clone()),
            log_encoding: bayesteer_log::LogEncoding::Json,
            ..DriveJob::default()
        };
        let (model, meta) = synthetic_bnn(128, &[19, 8, 1]);
        let outcome = drive_model(&job, &model, &meta, &mut |_| {}).expect("drive");
        assert!(
            outcome.report.handover_count >= 1,
            "the drive must hand over for /handover to exist"
        );
        read_log(&out.join("drive.mcap"))
    })
}

/// The panels of a mosaic tree, in order.
fn mosaic_leaves(node: &Value, out: &mut Vec<String>, problems: &mut Vec<String>) {
    match node {
        Value::String(id) => out.push(id.clone()),
        Value::Object(split) => {
            let dir = split.get("direction").and_then(Value::as_str);
            if !matches!(dir, Some("row" | "column")) {
                problems.push(format!("layout: a split has direction {dir:?}"));
            }
            for side in ["first", "second"] {
                match split.get(side) {
                    Some(child) => mosaic_leaves(child, out, problems),
                    None => problems.push(format!("layout: a split has no `{side}`")),
                }
            }
        }
        other => problems.push(format!("layout: {other} is neither a panel nor a split")),
    }
}

/// A message path `/topic.field.sub` as (topic, field path); plain field
/// paths only (no filters, slices or modifiers).
fn split_path(path: &str) -> Result<(&str, Vec<&str>), String> {
    if !path.starts_with('/') {
        return Err(format!("`{path}` does not start with a topic"));
    }
    if path.contains(['[', '{', '@', '"']) {
        return Err(format!("`{path}`: this check reads plain field paths only"));
    }
    let mut parts = path.split('.');
    let topic = parts.next().unwrap_or_default();
    Ok((topic, parts.collect()))
}

/// The JSON schema of `field` (a path of property names) in `schema`.
fn field_schema<'a>(schema: &'a Value, field: &[&str]) -> Option<&'a Value> {
    field
        .iter()
        .try_fold(schema, |s, name| s.get("properties")?.get(*name))
}

/// Whether a JSON schema admits numbers (possibly also `null`).
fn is_numeric(schema: &Value) -> bool {
    let numeric = |t: &Value| matches!(t.as_str(), Some("number" | "integer"));
    match schema.get("type") {
        Some(Value::Array(types)) => types.iter().any(numeric),
        Some(t) => numeric(t),
        None => false,
    }
}

impl DriveLog {
    fn schema_of(&self, panel: &str, topic: &str) -> Result<&(String, Value), String> {
        self.channels
            .get(topic)
            .ok_or_else(|| format!("{panel}: `{topic}` is not a channel of the drive log"))
    }

    /// A message path of a plot (numeric) or a state transition (any).
    fn check_path(&self, panel: &str, path: &str, numeric: bool) -> Result<(), String> {
        let (topic, field) = split_path(path).map_err(|e| format!("{panel}: {e}"))?;
        let (name, schema) = self.schema_of(panel, topic)?;
        if field.is_empty() {
            return Err(format!("{panel}: `{path}` names no field of {name}"));
        }
        let Some(f) = field_schema(schema, &field) else {
            return Err(format!(
                "{panel}: {name} has no field `{}`",
                field.join(".")
            ));
        };
        if numeric && !is_numeric(f) {
            return Err(format!("{panel}: `{path}` is not a number in {name}"));
        }
        Ok(())
    }

    fn check_3d(&self, panel: &str, config: &Value, problems: &mut Vec<String>) {
        let follow = config["followTf"].as_str().unwrap_or_default();
        if !self.frames.contains(follow) {
            problems.push(format!(
                "{panel}: display frame `{follow}` is not a frame of /tf {:?}",
                self.frames
            ));
        }
        let transforms = config["transforms"].as_object().into_iter().flatten();
        for key in transforms.map(|(k, _)| k) {
            let frame = key.strip_prefix("frame:").unwrap_or(key);
            if !self.frames.contains(frame) {
                problems.push(format!("{panel}: transform `{key}` is not a frame of /tf"));
            }
        }
        let topics = config["topics"].as_object().into_iter().flatten();
        for topic in topics.map(|(k, _)| k) {
            match self.schema_of(panel, topic) {
                Err(e) => problems.push(e),
                Ok((name, _)) if !THREE_D_SCHEMAS.contains(&name.as_str()) => {
                    problems.push(format!("{panel}: `{topic}` is {name}, not drawn in 3D"));
                }
                Ok(_) => {
                    let drawn_in = self.message_frames.get(topic).into_iter().flatten();
                    for frame in drawn_in.filter(|f| !self.frames.contains(*f)) {
                        problems.push(format!(
                            "{panel}: `{topic}` is drawn in frame `{frame}`, which /tf does not define"
                        ));
                    }
                }
            }
        }
    }
}

/// Everything in `layout` that Foxglove could not show from `log`.
fn problems(layout: &Value, log: &DriveLog) -> Vec<String> {
    let mut problems = Vec::new();
    for key in [
        "configById",
        "globalVariables",
        "userNodes",
        "playbackConfig",
    ] {
        if !layout[key].is_object() {
            problems.push(format!("`{key}` is not an object"));
        }
    }
    let mut leaves = Vec::new();
    mosaic_leaves(&layout["layout"], &mut leaves, &mut problems);
    let placed: BTreeSet<&str> = leaves.iter().map(String::as_str).collect();
    if placed.len() != leaves.len() {
        problems.push(format!("layout: a panel is placed twice in {leaves:?}"));
    }
    let configs = layout["configById"]
        .as_object()
        .cloned()
        .unwrap_or_default();
    let configured: BTreeSet<&str> = configs.keys().map(String::as_str).collect();
    for id in placed.symmetric_difference(&configured) {
        problems.push(format!("`{id}` is placed or configured, not both"));
    }
    for (id, config) in &configs {
        let kind = id.split('!').next().unwrap_or_default();
        let mut check = |r: Result<(), String>| problems.extend(r.err());
        match kind {
            "3D" => log.check_3d(id, config, &mut problems),
            "Plot" | "StateTransitions" => {
                let paths = config["paths"].as_array().cloned().unwrap_or_default();
                if paths.is_empty() {
                    check(Err(format!("{id}: no paths")));
                }
                for p in paths {
                    let value = p["value"].as_str().unwrap_or_default();
                    // A number in a plot is a reference line, not a path.
                    if kind == "Plot" && value.parse::<f64>().is_ok() {
                        continue;
                    }
                    check(log.check_path(id, value, kind == "Plot"));
                }
            }
            "RawMessages" => {
                let path = config["topicPath"].as_str().unwrap_or_default();
                check(split_path(path).map_err(|e| format!("{id}: {e}")).and_then(
                    |(topic, field)| match field.is_empty() {
                        true => log.schema_of(id, topic).map(|_| ()),
                        false => log.check_path(id, path, false),
                    },
                ));
            }
            "RosOut" => {
                let topic = config["topicToRender"].as_str().unwrap_or_default();
                check(log.schema_of(id, topic).and_then(|(name, _)| {
                    (name == "foxglove.Log")
                        .then_some(())
                        .ok_or_else(|| format!("{id}: `{topic}` is {name}, not foxglove.Log"))
                }));
            }
            other => check(Err(format!("{id}: no check for panel type `{other}`"))),
        }
    }
    problems
}

fn layout() -> Value {
    serde_json::from_str(LAYOUT).expect("docs/foxglove/bayesteer.json is JSON")
}

/// The message paths and reference lines of every panel of `kind`.
fn paths_of(layout: &Value, kind: &str) -> Vec<String> {
    let configs = layout["configById"].as_object().unwrap();
    configs
        .iter()
        .filter(|(id, _)| id.starts_with(&format!("{kind}!")))
        .flat_map(|(_, c)| c["paths"].as_array().cloned().unwrap_or_default())
        .map(|p| p["value"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn every_topic_the_layout_names_is_a_drive_channel_its_panel_draws() {
    let problems = problems(&layout(), drive_log());
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn the_layout_shows_the_papers_view_of_a_drive() {
    let layout = layout();
    let log = drive_log();
    let configs = layout["configById"].as_object().unwrap();
    let (_, three_d) = configs
        .iter()
        .find(|(id, _)| id.starts_with("3D!"))
        .unwrap();
    let schema = |topic: &str| log.channels[topic].0.as_str();
    let shown: BTreeMap<&str, &str> = three_d["topics"]
        .as_object()
        .unwrap()
        .keys()
        .map(|t| (t.as_str(), schema(t)))
        .collect();
    for (topic, want) in [
        (bayesteer_log::TRACK.name, "foxglove.SceneUpdate"),
        (bayesteer_log::RAYS.name, "foxglove.SceneUpdate"),
        (bayesteer_log::SCAN.name, "foxglove.LaserScan"),
        (bayesteer_log::TF.name, "foxglove.FrameTransform"),
    ] {
        assert_eq!(shown.get(topic), Some(&want), "3D panel: {topic}");
    }
    assert_eq!(three_d["followTf"], bayesteer_log::CAR_FRAME);

    let plotted = paths_of(&layout, "Plot");
    let u = UNCERTAINTY.name;
    for want in [
        format!("{}.steer", bayesteer_log::COMMAND.name),
        format!("{u}.mean"),
        format!("{u}.std"),
        format!("{u}.cov"),
        format!("{u}.odd_count"),
        format!("{u}.odd_total"),
    ] {
        assert!(
            plotted.contains(&want),
            "{want} is not plotted: {plotted:?}"
        );
    }
    // The threshold lines are in the CoV's plot, at the paper's threshold.
    let cov_plot = configs
        .values()
        .find(|c| {
            c["paths"]
                .as_array()
                .is_some_and(|p| p.iter().any(|p| p["value"] == format!("{u}.cov")))
        })
        .unwrap();
    let lines: Vec<f64> = cov_plot["paths"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["value"].as_str()?.parse().ok())
        .collect();
    assert_eq!(lines, [PAPER_COV_THRESHOLD, -PAPER_COV_THRESHOLD]);

    let states = paths_of(&layout, "StateTransitions");
    assert!(states.contains(&format!("{u}.mode")), "{states:?}");
    assert!(
        states
            .iter()
            .any(|p| p.starts_with(&format!("{}.", HANDOVER.name))),
        "handovers are not shown: {states:?}"
    );
    let logs: Vec<&Value> = configs
        .iter()
        .filter(|(id, _)| id.starts_with("RosOut!"))
        .map(|(_, c)| &c["topicToRender"])
        .collect();
    assert_eq!(logs, [bayesteer_log::LOG.name]);
}

#[test]
fn a_layout_naming_what_the_drive_does_not_write_is_caught() {
    let log = drive_log();
    let mut bad = layout();
    let configs = bad["configById"].as_object_mut().unwrap();
    configs["Plot!std"]["paths"][0]["value"] = "/uncertainty.spread".into();
    configs["Plot!odd"]["paths"][0]["value"] = "/uncertainty.mode".into();
    configs["StateTransitions!mode"]["paths"][0]["value"] = "/supervisor.mode".into();
    configs["RosOut!log"]["topicToRender"] = "/handover".into();
    configs["3D!car"]["followTf"] = "base_link".into();
    configs["3D!car"]["topics"]["/command"] = serde_json::json!({"visible": true});
    configs.insert("Plot!lost".into(), serde_json::json!({"paths": []}));
    let found = problems(&bad, log);
    for want in [
        "has no field `spread`",
        "`/uncertainty.mode` is not a number",
        "`/supervisor` is not a channel",
        "`/handover` is bayesteer.Handover, not foxglove.Log",
        "display frame `base_link`",
        "`/command` is bayesteer.Command, not drawn in 3D",
        "`Plot!lost` is placed or configured, not both",
    ] {
        assert!(
            found.iter().any(|p| p.contains(want)),
            "`{want}` not reported in {found:#?}"
        );
    }
    assert_eq!(found.len(), 8, "{found:#?}");
}
