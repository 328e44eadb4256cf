//! Pipelines killed mid-way (SIGKILL, as the OOM killer or a lost node
//! would): a killed collect, train, drive or study leaves nothing that
//! reads as complete, `train --resume` finishes the training to the bytes
//! of a run never stopped, and `study --resume` to the same table.

use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};

use crate::cli_common;
use crate::study_common;

use cli_common::{bin, fails, ok, path};

/// Starts `bayesteer ARGS -q`, waits until `ready()` holds, then kills it
/// (SIGKILL) and reaps it. Panics when the run ends on its own first: the
/// test would then test nothing.
fn kill_when(args: &[&str], ready: impl Fn() -> bool) {
    let mut child: Child = bin().args(args).arg("-q").spawn().expect("the binary runs");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("bayesteer {args:?} ended ({status}) before it could be killed");
        }
        if ready() {
            child.kill().unwrap();
            child.wait().unwrap();
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "bayesteer {args:?}: never ready"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A file whose name ends with `suffix` somewhere under `dir`.
fn any_file(dir: &Path, suffix: &str) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return false;
    };
    entries.flatten().any(|e| {
        let p = e.path();
        if p.is_dir() {
            any_file(&p, suffix)
        } else {
            p.to_string_lossy().ends_with(suffix)
        }
    })
}

fn train_args<'a>(data: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "train",
        data,
        "--kind",
        "bnn",
        "--epochs",
        "200",
        "--patience",
        "0",
        "--hidden",
        "64,32",
        "--out",
        out,
    ]
}

#[test]
fn a_killed_training_leaves_no_model_and_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let data = path("d.mcap");
    let whole = dir.path().join("whole.safetensors");
    ok(&train_args(&data, &s(&whole)));
    assert!(
        !dir.path().join("whole.checkpoint").exists(),
        "checkpoint left after success"
    );

    let cut = dir.path().join("cut.safetensors");
    let cut_s = s(&cut);
    let ckpt = dir.path().join("cut.checkpoint");
    let member = ckpt.join("member-0.safetensors");
    let started = std::cell::Cell::new(None::<Instant>);
    // killed a little after the first checkpoint appears, mid-training
    kill_when(&train_args(&data, &cut_s), || {
        if member.is_file() && started.get().is_none() {
            started.set(Some(Instant::now()));
        }
        started
            .get()
            .is_some_and(|t| t.elapsed() > Duration::from_millis(150))
    });
    for f in [
        "cut.safetensors",
        "cut.loss.csv",
        "cut.loss.png",
        "cut.train.json",
    ] {
        assert!(!dir.path().join(f).exists(), "a killed training left {f}");
    }
    assert!(member.is_file(), "no checkpoint after the kill");
    // not silently restarted over the checkpoint
    fails(
        &train_args(&data, &cut_s),
        &["cut.checkpoint", "--resume", "--force"],
    );
    let mut resume = train_args(&data, &cut_s);
    resume.push("--resume");
    ok(&resume);
    assert_eq!(bytes(&cut), bytes(&whole), "the resumed model differs");
    assert_eq!(
        bytes(&dir.path().join("cut.loss.csv")),
        bytes(&dir.path().join("whole.loss.csv"))
    );
    assert!(!ckpt.exists(), "checkpoint left after the resumed run");
    // a finished model is not resumed over
    fails(&resume, &["cut.safetensors", "already exists"]);
}

#[test]
fn a_killed_collect_or_drive_leaves_no_complete_output() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("d.mcap");
    kill_when(
        &[
            "collect",
            "--track",
            "longmere",
            "--speeds",
            "40,50,60,70",
            "--every",
            "1",
            "--out",
            &s(&data),
        ],
        || any_file(dir.path(), ".partial"),
    );
    assert!(!data.exists(), "a killed collect left {}", data.display());

    let out = dir.path().join("drive");
    kill_when(
        &[
            "drive",
            "--model",
            &path("bnn.safetensors"),
            "--track",
            "longmere",
            "--laps",
            "3",
            "--out",
            &s(&out),
        ],
        || any_file(&out, ".partial"),
    );
    for f in ["drive.mcap", "report.json"] {
        assert!(!out.join(f).exists(), "a killed drive left {f}");
    }
}

#[test]
fn a_killed_study_leaves_no_table_and_resumes_to_the_same_one() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("study.toml");
    let tiny = study_common::tiny(r#""longmere", "adder-pass""#, r#""bnn-alone""#, 6.0);
    std::fs::write(&config, tiny).unwrap();
    let study = |out: &Path| -> Vec<String> {
        [
            "study",
            "--config",
            &s(&config),
            "--out",
            &s(out),
            "--jobs",
            "1",
        ]
        .map(String::from)
        .to_vec()
    };
    let whole = dir.path().join("whole");
    let whole_args = study(&whole);
    ok(&whole_args.iter().map(String::as_str).collect::<Vec<_>>());

    let cut = dir.path().join("cut");
    let cut_args = study(&cut);
    let cut_args: Vec<&str> = cut_args.iter().map(String::as_str).collect();
    // killed once the first cell is finished, before the last
    kill_when(&cut_args, || any_file(&cut.join("cells"), "report.json"));
    for f in ["results.csv", "results.json", "README.md"] {
        assert!(!cut.join(f).exists(), "a killed study left {f}");
    }
    let mut resume = cut_args.clone();
    resume.push("--resume");
    ok(&resume);
    assert_eq!(
        bytes(&cut.join("results.csv")),
        bytes(&whole.join("results.csv"))
    );
}
