//! Shared by the CLI integration tests: running the real binary, checking
//! its failures, and a dataset with a model of every kind made once per
//! test binary.

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::OnceLock;

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bayesteer"))
}

pub fn run(args: &[&str]) -> Output {
    bin()
        .args(args)
        .arg("-q")
        .output()
        .expect("the binary runs")
}

pub fn ok(args: &[&str]) -> String {
    let out = run(args);
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "bayesteer {args:?} failed:\n{text}");
    text
}

/// Fails with an `error:` that mentions every one of `needles`, and no panic.
pub fn fails(args: &[&str], needles: &[&str]) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "bayesteer {args:?} should fail");
    assert!(
        !err.contains("panicked"),
        "bayesteer {args:?} panicked:\n{err}"
    );
    for n in needles {
        assert!(
            err.contains(n),
            "bayesteer {args:?}: expected '{n}' in:\n{err}"
        );
    }
}

/// A dataset and a model of every kind trained on it, made once for all
/// tests.
pub struct Fixture {
    _dir: tempfile::TempDir,
    pub root: PathBuf,
}

pub fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().to_path_buf();
        let p = |f: &str| root.join(f).display().to_string();
        ok(&[
            "collect",
            "--track",
            "oakfield",
            "--speeds",
            "45",
            "--every",
            "10",
            "--out",
            &p("d.mcap"),
        ]);
        for kind in ["bnn", "dnn", "dropout", "ensemble"] {
            ok(&[
                "train",
                &p("d.mcap"),
                "--kind",
                kind,
                "--epochs",
                "3",
                "--hidden",
                "32,16",
                "--members",
                "3",
                "--dropout-rate",
                "0.2",
                "--out",
                &p(&format!("{kind}.safetensors")),
            ]);
        }
        Fixture { _dir: dir, root }
    })
}

/// `bayesteer drive --model <the fixture's model_file> --track longmere`
/// and `args`, which must succeed; its output.
pub fn drive_ok(model_file: &str, args: &[&str]) -> String {
    let model = path(model_file);
    ok(&[&["drive", "--model", &model, "--track", "longmere"], args].concat())
}

/// The same drive, which must fail with an error holding every needle.
pub fn drive_fails(model_file: &str, args: &[&str], needles: &[&str]) {
    let model = path(model_file);
    let all = [&["drive", "--model", &model, "--track", "longmere"], args].concat();
    fails(&all, needles)
}

pub fn path(f: &str) -> String {
    fixture().root.join(f).display().to_string()
}
