//! Broken sensors and failing tracks through the real binary: a NaN beam
//! hands over on its own tick, the network alone holds its last command
//! through it (or fails when told to), bad fault specs are refused, and
//! `eval` names tracks that do not load and keeps the rows of drives that
//! fail.

use crate::cli_common;

use cli_common::{drive_ok, fails, fixture, path};

/// The rows of a ticks.csv as (time, manual), its columns found by name.
fn time_and_manual(csv: &str) -> Vec<(f64, bool)> {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (time, manual) = (col("time_s"), col("manual"));
    csv.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[time].parse().unwrap(), c[manual] == "1")
        })
        .collect()
}

#[test]
fn a_nan_beam_hands_over_on_its_first_tick_with_reason_sensor() {
    let text = drive_ok(
        "bnn.safetensors",
        &[
            // A trigger the barely trained net never fires, so only the sensor
            // can hand over.
            "--trigger",
            "std:100",
            "--samples",
            "5",
            "--time-limit",
            "2",
            "--fault",
            "nan:9@1",
            "--out",
            &path("nan9"),
        ],
    );
    assert!(text.contains("handovers"), "{text}");
    let dir = fixture().root.join("nan9");
    let report = report("nan9");
    assert_eq!(report["crashed"], false, "{report}");
    // it handed over instead of holding the network's command
    assert!(report.get("held_command_ticks").is_none(), "{report}");
    let first = &report["handovers"][0];
    assert_eq!(first["reason"]["kind"], "sensor", "{report}");
    assert_eq!(first["reason"]["fault"]["fault"], "non_finite", "{report}");
    assert_eq!(first["reason"]["fault"]["beam"], 9, "{report}");
    assert_eq!(
        first["end_tick"],
        serde_json::Value::Null,
        "the beam stays broken"
    );
    let rows = time_and_manual(&std::fs::read_to_string(dir.join("ticks.csv")).unwrap());
    let k = rows.iter().position(|r| r.0 >= 1.0).unwrap();
    assert!(!rows[k - 1].1, "autonomous before the fault");
    assert!(
        rows[k..].iter().all(|r| r.1),
        "manual from the fault's first tick on"
    );
    assert_eq!(first["start_tick"], k as u64);
}

/// The report.json of the fixture's drive folder `folder`.
fn report(folder: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(fixture().root.join(folder).join("report.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Column `name` of a ticks.csv, as text.
fn column(csv: &str, name: &str) -> Vec<String> {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let c = header.iter().position(|h| *h == name).unwrap();
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').nth(c).unwrap().to_string())
        .collect()
}

#[test]
fn the_network_alone_holds_its_last_command_through_an_unreadable_scan() {
    drive_ok(
        "dnn.safetensors",
        &[
            "--trigger",
            "never",
            "--time-limit",
            "2",
            "--fault",
            "nan:9@1",
            "--out",
            &path("alone_nan9"),
        ],
    );
    let dir = fixture().root.join("alone_nan9");
    let held = report("alone_nan9");
    let csv = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let time: Vec<f64> = column(&csv, "time_s")
        .iter()
        .map(|v| v.parse().unwrap())
        .collect();
    let steer = column(&csv, "steer");
    let std = column(&csv, "std");
    let k = time.iter().position(|&t| t >= 1.0).unwrap();
    let n = (time.len() - k) as u64;
    assert!(n > 100, "{n} ticks after the fault");
    assert_eq!(held["held_command_ticks"], n, "{held}");
    assert_eq!(held["handover_count"], 0, "{held}");
    assert!(
        steer[k..].iter().all(|v| *v == steer[k - 1]),
        "the command before the fault is held"
    );
    assert_ne!(
        steer[k - 1],
        steer[0],
        "the network steered before the fault"
    );
    assert!(
        std[k..].iter().all(|v| v == "NaN"),
        "held ticks measured nothing"
    );
    assert!(std[k - 1] != "NaN");
    // a clean drive of the network alone counts none (a supervised one has
    // no such field: a_nan_beam_hands_over_on_its_first_tick_with_reason_sensor)
    drive_ok(
        "dnn.safetensors",
        &[
            "--trigger",
            "never",
            "--time-limit",
            "1",
            "--out",
            &path("alone_clean"),
        ],
    );
    let clean = report("alone_clean");
    assert_eq!(clean["held_command_ticks"], 0, "{clean}");
}

#[test]
fn drive_and_eval_refuse_bad_faults() {
    let base = |fault: &'static str, out: &str| {
        vec![
            "drive",
            "--model",
            Box::leak(path("bnn.safetensors").into_boxed_str()),
            "--track",
            "longmere",
            "--fault",
            fault,
            "--out",
            Box::leak(path(out).into_boxed_str()),
        ]
    };
    fails(&base("nan:19@1", "f1"), &["beam 19", "19 beams"]);
    fails(&base("melt:9@1", "f2"), &["melt", "KIND[:VALUE]:BEAMS@T"]);
    fails(&base("nan:9", "f3"), &["start time"]);
    assert!(!fixture().root.join("f1").exists(), "nothing written");
    fails(
        &[
            "eval",
            "--model",
            &path("bnn.safetensors"),
            "--tracks",
            "longmere",
            "--fault",
            "dead:0,25@1",
            "--out",
            &path("f4"),
        ],
        &["beam 25"],
    );
    assert!(!fixture().root.join("f4").exists(), "nothing written");
}

#[test]
fn eval_names_every_track_that_does_not_load_before_driving() {
    fails(
        &[
            "eval",
            "--model",
            &path("dnn.safetensors"),
            "--tracks",
            "longmere,no-such-track,other/missing.xml",
            "--trigger",
            "never",
            "--time-limit",
            "1",
            "--out",
            &path("eval_bad"),
        ],
        &["2 of 3 tracks", "no-such-track", "other/missing.xml"],
    );
    assert!(
        !fixture().root.join("eval_bad/longmere").exists(),
        "nothing was driven"
    );
}

#[test]
fn eval_keeps_every_row_when_drives_fail_and_exits_non_zero() {
    // Told to fail on an unreadable scan, the network alone fails both
    // drives at 0.5 s.
    fails(
        &[
            "eval",
            "--model",
            &path("dnn.safetensors"),
            "--tracks",
            "longmere,kestrel-ridge",
            "--trigger",
            "never",
            "--time-limit",
            "2",
            "--fault",
            "nan:3@0.5",
            "--unreadable-scan",
            "error",
            "--out",
            &path("eval_fail"),
        ],
        &["2 of 2 drives failed", "longmere", "kestrel-ridge", "NaN"],
    );
    let table = std::fs::read_to_string(fixture().root.join("eval_fail/eval.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "{table}");
    assert!(table.contains("longmere,failed,") && table.contains("kestrel-ridge,failed,"));
    assert!(table.contains("cannot read the scan"), "{table}");
}
