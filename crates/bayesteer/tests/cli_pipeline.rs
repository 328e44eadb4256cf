//! collect -> train -> drive -> eval through the real binary on a project
//! track, and the bad inputs each command must refuse with a clear message
//! and a failing exit code (never a panic, never a lost file).

use crate::cli_common;

use std::path::Path;

use cli_common::{drive_fails, drive_ok, fails, fixture, ok, path};

#[test]
fn collect_train_drive_eval_produce_every_file() {
    let root = &fixture().root;
    for f in [
        "d.mcap",
        "bnn.safetensors",
        "bnn.loss.csv",
        "bnn.loss.png",
        "bnn.train.json",
    ] {
        assert!(root.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(root.join("bnn.loss.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "a header and three epochs:\n{csv}");
    let text = drive_ok(
        "bnn.safetensors",
        &[
            "--trigger",
            "never",
            "--samples",
            "5",
            "--time-limit",
            "3",
            "--out",
            &path("run"),
        ],
    );
    assert!(text.contains("handovers"), "{text}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("run/report.json")).unwrap())
            .unwrap();
    assert_eq!(report["track"], "longmere");
    assert_eq!(report["handover_count"], 0, "never does not hand over");
    assert!(report["ticks"].as_u64().unwrap() > 1000);
    for f in ["drive.mcap", "ticks.csv", "job.json"] {
        assert!(root.join("run").join(f).is_file(), "{f} missing");
    }
    ok(&[
        "eval",
        "--model",
        &path("dnn.safetensors"),
        "--tracks",
        "longmere,kestrel-ridge",
        "--trigger",
        "never",
        "--time-limit",
        "2",
        "--out",
        &path("eval"),
    ]);
    let table = std::fs::read_to_string(root.join("eval/eval.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "{table}");
    assert!(table.contains("kestrel-ridge"));
}

/// The BNN's moments agree with Monte Carlo (20,000 samples) on real scans:
/// the fixture BNN's own training scans of oakfield. Not exactly (the
/// propagation takes a layer's units as independent): the stated
/// tolerances are what a trigger on either std can live with.
#[test]
fn moments_agree_with_monte_carlo_on_real_scans() {
    let (model, _) = bayesteer_bnn::Model::load(Path::new(&path("bnn.safetensors"))).unwrap();
    let a = bayesteer_bnn::moments_agreement(&model, 100, 20_000, 0).unwrap();
    eprintln!("{a:?}");
    assert_eq!((a.scans, a.samples), (100, 20_000));
    let [m50, m90, _] = a.mean_error_in_std;
    assert!(
        m50 < 0.2 && m90 < 0.5,
        "mean error in MC stds: {:?}",
        a.mean_error_in_std
    );
    let [r10, r50, r90] = a.std_ratio;
    assert!(
        (0.8..1.25).contains(&r50) && r10 > 0.5 && r90 < 1.5,
        "std ratio: {:?}",
        a.std_ratio
    );
    assert!(
        a.std_correlation > 0.8,
        "std correlation {}",
        a.std_correlation
    );
    // the DNN has no moments
    let (dnn, _) = bayesteer_bnn::Model::load(Path::new(&path("dnn.safetensors"))).unwrap();
    let e = bayesteer_bnn::moments_agreement(&dnn, 10, 100, 0).unwrap_err();
    assert!(e.to_string().contains("BNN"), "{e}");
}

/// ticks.csv holds each estimator's own signals where it gives them: the
/// ensemble's disagreement, the BNN's mutual information, and with
/// `--novelty` the scan's novelty; NaN elsewhere.
#[test]
fn ticks_csv_holds_the_signals_of_the_estimator() {
    let column = |out: &str, name: &str| -> Vec<f64> {
        let csv = std::fs::read_to_string(Path::new(out).join("ticks.csv")).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let i = header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}"));
        lines
            .map(|l| l.split(',').nth(i).unwrap().parse::<f64>().unwrap())
            .collect()
    };
    let finite = |v: &[f64]| !v.is_empty() && v.iter().all(|x| x.is_finite());
    let nan = |v: &[f64]| !v.is_empty() && v.iter().all(|x| x.is_nan());
    let (ens, bnn) = (path("sig-ensemble"), path("sig-bnn"));
    drive_ok(
        "ensemble.safetensors",
        &["--time-limit", "0.5", "--novelty", "--out", &ens],
    );
    drive_ok("bnn.safetensors", &["--time-limit", "0.5", "--out", &bnn]);
    assert!(finite(&column(&ens, "disagreement")));
    assert!(nan(&column(&ens, "mutual_information")));
    assert!(finite(&column(&ens, "novelty_mahalanobis")));
    assert!(column(&ens, "novelty_knn").iter().all(|v| *v >= 0.0));
    assert!(nan(&column(&bnn, "disagreement")));
    assert!(column(&bnn, "mutual_information").iter().all(|v| *v > 0.0));
    assert!(
        nan(&column(&bnn, "novelty_mahalanobis")),
        "no novelty unless asked"
    );
}

/// Every estimator drives under the paper's supervisor: MC dropout and the
/// ensemble through their samples, the BNN's moments without any.
#[test]
fn every_estimator_drives_and_the_report_says_what_it_sampled() {
    let drive = |model: &str, extra: &[&str], out: &str| {
        let mut args = vec![
            "drive",
            "--model",
            model,
            "--track",
            "longmere",
            "--samples",
            "6",
            "--time-limit",
            "1",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        ok(&args);
        let text = std::fs::read_to_string(Path::new(out).join("report.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()
    };
    let r = drive(
        &path("bnn.safetensors"),
        &["--estimator", "moments"],
        &path("mom"),
    );
    assert_eq!(r["samples"], 0, "moments draw no samples");
    assert!(r["mean_std"].as_f64().unwrap() > 0.0, "{r}");
    let job = std::fs::read_to_string(Path::new(&path("mom")).join("job.json")).unwrap();
    assert!(job.contains("\"estimator\": \"moments\""), "{job}");
    let r = drive(&path("ensemble.safetensors"), &[], &path("ens"));
    assert_eq!(
        (r["model_kind"].as_str(), r["samples"].as_u64()),
        (Some("ensemble"), Some(3))
    );
    assert!(r["mean_std"].as_f64().unwrap() > 0.0, "{r}");
    let r = drive(&path("dropout.safetensors"), &[], &path("drop"));
    assert_eq!(
        (r["model_kind"].as_str(), r["samples"].as_u64()),
        (Some("dropout"), Some(6))
    );
    assert!(r["mean_std"].as_f64().unwrap() > 0.0, "{r}");
    drive_fails(
        "ensemble.safetensors",
        &["--estimator", "moments", "--out", &path("bad_mom")],
        &["moments", "ensemble"],
    );
    fails(
        &[
            "train",
            &path("d.mcap"),
            "--kind",
            "gp",
            "--out",
            &path("gp.safetensors"),
        ],
        &["gp", "ensemble"],
    );
}

#[test]
fn same_seed_same_report() {
    let drive = |out: &str, extra: &[&str]| {
        let folder = path(out);
        let args = [
            &[
                "--samples",
                "8",
                "--time-limit",
                "2",
                "--seed",
                "7",
                "--out",
                &folder,
            ][..],
            extra,
        ]
        .concat();
        drive_ok("bnn.safetensors", &args);
        std::fs::read_to_string(Path::new(&path(out)).join("report.json")).unwrap()
    };
    let (a, b) = (drive("seed_a", &[]), drive("seed_b", &[]));
    let strip = |s: &str| {
        s.replace("seed_a", "X")
            .replace("seed_b", "X")
            .replace("seed_c", "X")
    };
    assert_eq!(strip(&a), strip(&b));
    // without the per-tick record (drives of hours): the same drive, no
    // ticks.csv
    let c = drive("seed_c", &["--no-ticks"]);
    assert_eq!(strip(&a), strip(&c));
    let dir = Path::new(&path("seed_c")).to_path_buf();
    assert!(!dir.join("ticks.csv").exists());
    assert!(dir.join("drive.mcap").is_file());
    assert!(Path::new(&path("seed_a")).join("ticks.csv").is_file());
}

/// The mean |trackPos| `collect` printed for its one run.
fn mean_track_pos(text: &str) -> f64 {
    let tail = text
        .split("mean |trackPos| ")
        .nth(1)
        .expect("a run summary line");
    tail.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn perturbation_runs_record_recoveries_off_the_racing_line() {
    let args = |out: &str, perturb: bool| {
        let mut v = vec![
            "collect", "--track", "oakfield", "--speeds", "45", "--every", "10", "--seed", "2",
        ];
        if perturb {
            v.push("--perturb");
        }
        v.extend(["--out", Box::leak(path(out).into_boxed_str())]);
        v
    };
    let clean = mean_track_pos(&ok(&args("clean.mcap", false)));
    let nudged = mean_track_pos(&ok(&args("nudged.mcap", true)));
    assert!(
        nudged > 2.0 * clean,
        "nudges must push the car off the line: {nudged} vs {clean}"
    );
    // The perturbed dataset trains like any other.
    ok(&[
        "train",
        &path("nudged.mcap"),
        "--kind",
        "dnn",
        "--epochs",
        "1",
        "--hidden",
        "8",
        "--out",
        &path("nudged.safetensors"),
    ]);
}

#[test]
fn dagger_perturb_nudges_its_laps_and_is_refused_beside_a_config() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dagger");
    let out = out.to_str().unwrap();
    let run = [
        "dagger",
        "--track",
        "oakfield",
        "--iterations",
        "2",
        "--kind",
        "dnn",
    ];
    let small = [
        "--hidden", "8", "--epochs", "2", "--speeds", "50", "--every", "20",
    ];
    ok(&[&run[..], &small[..], &["--perturb", "--out", out][..]].concat());
    let job: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("dagger/job.json")).unwrap())
            .unwrap();
    let perturb = &job["collect"]["perturb"];
    assert!(perturb["max_steer"].as_f64().unwrap() > 0.0, "{job}");
    let table = std::fs::read_to_string(dir.path().join("dagger/dagger.csv")).unwrap();
    assert_eq!(
        table.lines().count(),
        3,
        "a header and two iterations: {table}"
    );
    // A config holds the whole job: the flag is not applied on top of it.
    fails(
        &["dagger", "--config", "job.toml", "--perturb", "--out", out],
        &["--perturb"],
    );
}

#[test]
fn outputs_are_never_overwritten_without_force() {
    let before = std::fs::read(path("d.mcap")).unwrap();
    fails(
        &[
            "collect",
            "--track",
            "oakfield",
            "--speeds",
            "40",
            "--out",
            &path("d.mcap"),
        ],
        &["already exists", "--force"],
    );
    fails(
        &[
            "train",
            &path("d.mcap"),
            "--epochs",
            "1",
            "--out",
            &path("bnn.safetensors"),
        ],
        &["already exists"],
    );
    assert_eq!(
        before,
        std::fs::read(path("d.mcap")).unwrap(),
        "the dataset is untouched"
    );
}

#[test]
fn collect_refuses_bad_input() {
    let out = path("never.mcap");
    fails(
        &["collect", "--track", "nowhere", "--out", &out],
        &["nowhere"],
    );
    fails(
        &[
            "collect", "--track", "oakfield", "--speeds", "0", "--out", &out,
        ],
        &["speed 0"],
    );
    fails(
        &[
            "collect", "--track", "oakfield", "--speeds", "130", "--out", &out,
        ],
        &["130", "120"],
    );
    fails(
        &[
            "collect", "--track", "oakfield", "--driver", "human", "--out", &out,
        ],
        &["human"],
    );
    fails(
        &[
            "collect",
            "--track",
            "oakfield",
            "--out",
            "/nonexistent-folder/x/d.mcap",
        ],
        &["nonexistent-folder"],
    );
    assert!(!Path::new(&out).exists());
}

#[test]
fn train_refuses_bad_input() {
    let junk = path("junk.mcap");
    std::fs::write(&junk, b"this is not an mcap file").unwrap();
    fails(
        &["train", &junk, "--out", &path("x.safetensors")],
        &["junk.mcap", "MCAP"],
    );
    fails(
        &[
            "train",
            &path("missing.mcap"),
            "--out",
            &path("x.safetensors"),
        ],
        &["missing.mcap"],
    );
    fails(
        &[
            "train",
            &path("d.mcap"),
            "--batch-size",
            "0",
            "--out",
            &path("x.safetensors"),
        ],
        &["batch_size"],
    );
    fails(
        &[
            "train",
            &path("d.mcap"),
            "--kl-weight",
            "0",
            "--out",
            &path("x.safetensors"),
        ],
        &["kl_weight"],
    );
    assert!(!Path::new(&path("x.safetensors")).exists());
}

#[test]
fn drive_refuses_bad_input() {
    let m = path("bnn.safetensors");
    let base = |extra: &[&str]| {
        let mut v = vec!["drive", "--model", &m, "--track", "longmere", "--out"];
        v.push(Box::leak(path("bad_run").into_boxed_str()));
        v.extend_from_slice(extra);
        v.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let check = |extra: &[&str], needles: &[&str]| {
        let args = base(extra);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        fails(&refs, needles);
    };
    check(&["--trigger", "cov:abc"], &["cov:abc"]);
    check(&["--trigger", "cov:-1"], &["cov:-1"]);
    check(&["--on", "0"], &["on_ticks"]);
    check(&["--samples", "1"], &["sample"]);
    let not_model = path("not_a_model.safetensors");
    std::fs::write(&not_model, b"{}").unwrap();
    fails(
        &[
            "drive",
            "--model",
            &not_model,
            "--track",
            "longmere",
            "--out",
            &path("bad_run"),
        ],
        &["not_a_model.safetensors"],
    );
    drive_fails(
        "dnn.safetensors",
        &["--out", &path("bad_run")],
        &["DNN", "never"],
    );
    // The model's sensor configuration is used; an explicit one must match.
    let same = path("same_lidar.toml");
    std::fs::write(&same, "").unwrap();
    let other = path("other_lidar.toml");
    std::fs::write(&other, "noise = true\n").unwrap();
    ok(&[
        "drive",
        "--model",
        &m,
        "--track",
        "longmere",
        "--trigger",
        "never",
        "--samples",
        "2",
        "--time-limit",
        "0.5",
        "--lidar",
        &same,
        "--out",
        &path("lidar_same"),
    ]);
    fails(
        &[
            "drive",
            "--model",
            &m,
            "--track",
            "longmere",
            "--lidar",
            &other,
            "--out",
            &path("lidar_other"),
        ],
        &["sensor configuration", "differs"],
    );
}

/// In JSON (the protobuf form of the same channels is checked against these
/// schemas by tests/test_mcap_logs.py).
#[test]
fn a_drive_log_carries_the_drive_channels_with_their_schemas() {
    let out = path("logged");
    drive_ok(
        "bnn.safetensors",
        &[
            "--samples",
            "8",
            "--time-limit",
            "6",
            "--seed",
            "7",
            "--log-encoding",
            "json",
            "--out",
            &out,
        ],
    );
    let bytes = std::fs::read(Path::new(&out).join("drive.mcap")).unwrap();
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let mut errors = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let want = match m.channel.topic.as_str() {
            "/uncertainty" => Some(bayesteer::drive::UNCERTAINTY.schema),
            "/handover" => Some(bayesteer::drive::HANDOVER.schema),
            _ => None,
        };
        if let Some(want) = want {
            assert_eq!(schema.name, want.name);
            assert_eq!(schema.data.as_ref(), want.text.as_bytes());
            let schema: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
            let msg: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            errors.extend(bayesteer_log::schema_violations(
                &schema,
                &msg,
                &m.channel.topic,
            ));
        }
        *counts.entry(m.channel.topic.clone()).or_default() += 1;
    }
    assert!(errors.is_empty(), "{errors:#?}");
    assert_eq!(counts["/uncertainty"], counts["/scan"], "{counts:?}");
    // This drive hands over (the fixture's BNN is barely trained), and each
    // handover is also a line on /log.
    let handovers = counts.get("/handover").copied().unwrap_or(0);
    assert!(handovers >= 1, "{counts:?}");
    assert_eq!(counts["/log"], handovers, "{counts:?}");
}
