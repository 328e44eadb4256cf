//! The learned failure predictor end to end: `train-risk` rolls the
//! network out on its training track, the classifier it stores ranks the
//! held-out ticks above chance, a drive with `risk:H[:ALPHA]` resolves it
//! to the probability threshold of the stored validation ticks, and what
//! cannot be answered is refused naming the problem.

use crate::cli_common;

use std::path::Path;
use std::sync::OnceLock;

use bayesteer_bnn::{Model, RiskScratch};
use cli_common::{drive_fails, fails, ok, path};

/// The fixture's BNN with a predictor, trained once: 45 mph on oakfield
/// (the model's training track), the default five starts. The fixture's
/// network is trained for 3 epochs only and leaves the expert's steering
/// by 0.1 nearly everywhere: a tolerance of 0.3 and a horizon of 0.5 s
/// leave ticks of both classes.
fn risk_model() -> &'static str {
    static DONE: OnceLock<String> = OnceLock::new();
    DONE.get_or_init(|| {
        let out = path("bnn-risk.safetensors");
        let text = ok(&[
            "train-risk",
            "--model",
            &path("bnn.safetensors"),
            "--out",
            &out,
            "--speeds",
            "45",
            "--every",
            "10",
            "--epochs",
            "15",
            "--tolerance",
            "0.3",
            "--horizon",
            "0.5",
        ]);
        assert!(text.contains("test AUC"), "{text}");
        out
    })
}

#[test]
fn the_predictor_beats_chance_on_held_out_ticks_and_drives() {
    let file = risk_model();
    let (model, meta) = Model::load(Path::new(file)).unwrap();
    let p = meta.risk.as_ref().expect("the file holds the predictor");
    assert_eq!(
        p.tracks,
        ["oakfield"],
        "rollouts on the training track only"
    );
    assert!(
        p.rows.positive_share > 0.0 && p.rows.positive_share < 1.0,
        "{:?}",
        p.rows
    );
    let auc = p.auc_test.expect("both classes among the test ticks");
    assert!(auc > 0.6, "test AUC {auc}: no better than chance");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path("bnn-risk.risk.json")).unwrap())
            .unwrap();
    assert_eq!(report["auc_test"].as_f64(), Some(auc));
    assert!(!report["runs"].as_array().unwrap().is_empty());
    // The network itself is untouched: the same tensors, the same
    // prediction.
    let (orig, _) = Model::load(Path::new(&path("bnn.safetensors"))).unwrap();
    let x = vec![10.0f32; model.n_inputs()];
    let a = orig
        .predictor_with(3, Default::default())
        .unwrap()
        .predict(&x, 10)
        .unwrap();
    let b = model
        .predictor_with(3, Default::default())
        .unwrap()
        .predict(&x, 10)
        .unwrap();
    assert_eq!(a.samples, b.samples);
    // A probability for any scan, in [0, 1].
    let pr = p
        .probability(&x, 0.1, 0.01, &mut RiskScratch::default())
        .unwrap();
    assert!((0.0..=1.0).contains(&pr), "{pr}");

    let report = drive_report(file, "risk:0.5:0.05", "20", "risk-drive");
    let want = format!("riskp:{}", p.threshold(0.05).unwrap());
    assert_eq!(report["trigger"], want, "{report}");
    assert!(report["ticks"].as_u64().unwrap() > 0);

    // `spread`: the std quantile of the rollouts' well-driven validation
    // ticks, which the file stores sorted; a smaller alpha, a higher std.
    let spreads = &p.sorted_spread;
    assert!(!spreads.is_empty() && spreads.windows(2).all(|w| w[0] <= w[1]));
    assert!(
        spreads.len() < p.rows.val,
        "only the ticks with no failure ahead"
    );
    let (lo, hi) = (
        p.spread_threshold(0.5).unwrap(),
        p.spread_threshold(0.1).unwrap(),
    );
    assert!(lo <= hi && hi <= spreads[spreads.len() - 1], "{lo} {hi}");
    let beyond = spreads.iter().filter(|&&v| v > lo).count() as f64 / spreads.len() as f64;
    assert!(beyond <= 0.5 + 1.0 / spreads.len() as f64, "{beyond}");
    let report = drive_report(file, "any(spread:0.5,risk:0.5:0.05)", "2", "spread-drive");
    let want = format!("any(std:{lo},riskp:{})", p.threshold(0.05).unwrap());
    assert_eq!(report["trigger"], want, "{report}");
}

/// Drives `file` on longmere with `trigger` for `seconds` into the test
/// folder `name`; its report.json.
fn drive_report(file: &str, trigger: &str, seconds: &str, name: &str) -> serde_json::Value {
    drive_with(file, &["--trigger", trigger], seconds, name)
}

/// As [`drive_report`], with the supervisor's flags `flags`.
fn drive_with(file: &str, flags: &[&str], seconds: &str, name: &str) -> serde_json::Value {
    let out = path(name);
    let head = ["drive", "--model", file, "--track", "longmere"];
    let tail = ["--time-limit", seconds, "--out", &out];
    ok(&[&head[..], flags, &tail[..]].concat());
    serde_json::from_str(&std::fs::read_to_string(Path::new(&out).join("report.json")).unwrap())
        .unwrap()
}

#[test]
fn risk_refuses_what_it_cannot_answer() {
    let file = risk_model();
    // No predictor in the file.
    drive_fails(
        "bnn.safetensors",
        &[
            "--trigger",
            "risk:1",
            "--time-limit",
            "1",
            "--out",
            &path("x1"),
        ],
        &["holds no failure predictor", "train-risk"],
    );
    drive_fails(
        "bnn.safetensors",
        &[
            "--trigger",
            "any(std:0.5,riskp:0.5)",
            "--time-limit",
            "1",
            "--out",
            &path("x2"),
        ],
        &["holds no failure predictor"],
    );
    let out = path("x3");
    let drive = |args: &[&str], needles: &[&str]| {
        let all = [
            &[
                "drive",
                "--model",
                file,
                "--track",
                "longmere",
                "--time-limit",
                "1",
                "--out",
                &out,
            ],
            args,
        ]
        .concat();
        fails(&all, needles);
    };
    drive(&["--trigger", "risk:2"], &["looks 0.5 s ahead", "risk:0.5"]);
    drive(
        &["--trigger", "risk:0.5", "--samples", "10"],
        &["30 samples", "10"],
    );
    drive(
        &["--trigger", "risk:0.5", "--estimator", "moments"],
        &["`mc`", "`moments`"],
    );
    drive(&["--trigger", "risk:0.5:0.00001"], &["alpha", "below 1 /"]);
    drive(&["--trigger", "risk:0"], &["horizon"]);
    // train-risk: the model itself as output, an existing output, bad
    // settings, a missing model.
    let model = path("bnn.safetensors");
    fails(
        &["train-risk", "--model", &model, "--out", &model],
        &["is the model itself"],
    );
    fails(
        &["train-risk", "--model", &model, "--out", file],
        &["bnn-risk.safetensors", "already exists"],
    );
    let fresh = path("never-written.safetensors");
    for (args, says) in [
        (&["--horizon", "0"][..], "horizon_s"),
        (&["--tolerance=-1"][..], "tolerance"),
        (&["--beta", "1"][..], "beta"),
        (&["--speeds", "500"][..], "speeds_mph"),
        (&["--epochs", "0"][..], "classifier.epochs"),
    ] {
        fails(
            &[&["train-risk", "--model", &model, "--out", &fresh], args].concat(),
            &[says],
        );
    }
    fails(
        &[
            "train-risk",
            "--model",
            &path("nope.safetensors"),
            "--out",
            &fresh,
        ],
        &["nope.safetensors"],
    );
    assert!(!Path::new(&fresh).exists(), "a failed run writes nothing");
}

/// A DNN has no spread, but a failure predictor reads its scan: it is
/// supervised by `risk` and still refused any spread trigger.
#[test]
fn a_dnn_is_supervised_by_its_failure_predictor() {
    let out = path("dnn-risk.safetensors");
    ok(&[
        "train-risk",
        "--model",
        &path("dnn.safetensors"),
        "--out",
        &out,
        "--speeds",
        "45",
        "--every",
        "10",
        "--epochs",
        "10",
        "--tolerance",
        "0.3",
        "--horizon",
        "0.5",
    ]);
    let (_, meta) = Model::load(Path::new(&out)).unwrap();
    let p = meta.risk.expect("the DNN's file holds a predictor");
    assert_eq!(p.samples, 1, "a DNN gives one sample per tick");
    let report = drive_report(&out, "risk:0.5:0.1", "5", "dnn-risk-drive");
    assert_eq!(
        report["trigger"],
        format!("riskp:{}", p.threshold(0.1).unwrap())
    );
    fails(
        &[
            "drive",
            "--model",
            &out,
            "--track",
            "longmere",
            "--trigger",
            "any(std:0.1,risk:0.5:0.1)",
            "--time-limit",
            "1",
            "--out",
            &path("dnn-x"),
        ],
        &["a DNN has no uncertainty", "risk:H"],
    );
}

/// `prefer(A,B)` drives A where the file holds a predictor and B where it
/// does not; `recommended` is such a trigger, and a predictor it cannot
/// read is an error, never a silent fallback.
#[test]
fn prefer_takes_the_predictor_where_the_file_holds_one() {
    let file = risk_model();
    let trigger = "prefer(any(spread:0.5,risk:0.5:0.05),calibrated:0.01)";
    let with = drive_report(file, trigger, "1", "prefer-with");
    let (model, meta) = Model::load(Path::new(file)).unwrap();
    let p = meta.risk.as_ref().unwrap();
    let want = format!(
        "any(std:{},riskp:{})",
        p.spread_threshold(0.5).unwrap(),
        p.threshold(0.05).unwrap()
    );
    assert_eq!(with["trigger"], want, "{with}");
    let plain = path("bnn.safetensors");
    let without = drive_report(&plain, trigger, "1", "prefer-without");
    let calibrated = drive_report(&plain, "calibrated:0.01", "1", "prefer-calibrated");
    assert_eq!(without["trigger"], calibrated["trigger"], "{without}");
    assert!(without["trigger"].as_str().unwrap().starts_with("std:"));
    drop(model);
    // the recommended controller: the calibration without a predictor ...
    let report = drive_with(
        &plain,
        &["--controller", "recommended"],
        "1",
        "recommended-plain",
    );
    assert_eq!(report["trigger"], calibrated["trigger"], "{report}");
    // ... and with this fixture's small predictor (0.5 s, few rows), what it
    // cannot answer is named, not passed over for the calibration
    fails(
        &[
            "drive",
            "--model",
            file,
            "--track",
            "longmere",
            "--controller",
            "recommended",
            "--time-limit",
            "1",
            "--out",
            &path("recommended-risk"),
        ],
        &["failure predictor", "prefer(any(spread:0.01,risk:1:0.01)"],
    );
}
