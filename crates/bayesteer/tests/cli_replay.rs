//! `bayesteer replay`: a drive logged sparsely, driven again from its
//! job.json at every tick, is the same drive (the same report and ticks,
//! a log with every tick); bad jobs and a replay into the
//! drive's own folder are refused by name.

use crate::cli_common;

use cli_common::{drive_ok, fails, fixture, ok, path};

fn read(folder: &str, file: &str) -> String {
    std::fs::read_to_string(fixture().root.join(folder).join(file)).unwrap()
}

#[test]
fn a_replay_at_every_tick_is_the_same_drive_as_its_sparse_log() {
    drive_ok(
        "bnn.safetensors",
        &[
            // low enough for the barely trained net to hand over and back
            "--trigger",
            "std:0.02",
            "--on",
            "10",
            "--off",
            "10",
            "--samples",
            "5",
            "--time-limit",
            "6",
            "--log-every",
            "50",
            "--out",
            &path("sparse"),
        ],
    );
    let job = path("sparse/job.json");
    ok(&["replay", &job, "--out", &path("dense")]);
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&read("sparse", "report.json")).unwrap(),
        serde_json::from_str(&read("dense", "report.json")).unwrap(),
    );
    assert_eq!(a, b, "the replay drove differently");
    assert!(
        a["handover_count"].as_u64().unwrap() > 0,
        "no handover to compare: {a}"
    );
    // `drive` keeps every tick in ticks.csv whatever its log rate: tick
    // for tick the same drive
    assert_eq!(read("sparse", "ticks.csv"), read("dense", "ticks.csv"));
    let size = |f: &str| std::fs::metadata(fixture().root.join(f)).unwrap().len();
    assert!(size("dense/drive.mcap") > 5 * size("sparse/drive.mcap"));
    // the replay keeps what it replays, and is not overwritten itself
    fails(
        &["replay", &job, "--out", &path("sparse")],
        &["folder of the drive being replayed"],
    );
    fails(&["replay", &job, "--out", &path("dense")], &["exists"]);
}

#[test]
fn a_file_that_is_not_a_drive_job_is_refused_by_name() {
    let bad = path("not-a-job.json");
    std::fs::write(&bad, "{\"model\": 3}").unwrap();
    fails(
        &["replay", &bad, "--out", &path("nowhere")],
        &["not-a-job.json", "not the job.json of a drive"],
    );
    fails(
        &["replay", &path("missing.json"), "--out", &path("nowhere")],
        &["missing.json"],
    );
    assert!(!fixture().root.join("nowhere").exists());
}
