//! The `calibrated[:ALPHA]` trigger end to end: `train` stores the
//! distribution of the supervisor's own std on the validation split, the
//! resolved threshold hands over on a share alpha of those ticks, what
//! cannot be answered is refused naming the problem, and the
//! `recommended` controller drives from the command line.

use crate::cli_common;

use std::path::Path;

use bayesteer::calibrate::resolve_trigger;
use bayesteer_bnn::{
    Estimator, Kind, Model, ModelMetadata, Prediction, TrainConfig, validation_rows,
};
use bayesteer_supervisor::{Supervisor, SupervisorConfig, TickMetrics, Trigger};
use cli_common::{drive_fails, fails, ok, path};

/// The supervisor's metrics of one prediction, as the drive builds them:
/// from the samples where there are any, else from the propagated moments.
fn metrics(pred: &Prediction) -> TickMetrics {
    if pred.samples.len() >= 2 {
        return TickMetrics::from_samples(&pred.samples).unwrap();
    }
    TickMetrics::from_mean_std(f64::from(pred.mean), f64::from(pred.std))
}

/// Ticks of the validation split on which a supervisor with `trigger`
/// (resolved) holds, the model predicting with draws from `seed`; and the
/// number of validation ticks.
fn triggered_ticks(
    model: &Model,
    meta: &ModelMetadata,
    trigger: &Trigger,
    estimator: Estimator,
    samples: usize,
    seed: u64,
) -> (usize, usize) {
    let data = bayesteer_log::read_dataset(&[Path::new(&path("d.mcap")).to_path_buf()]).unwrap();
    let config: TrainConfig = serde_json::from_value(meta.train_config.clone()).unwrap();
    let rows = validation_rows(data.rows(), &config).unwrap();
    let mut sup = Supervisor::new(SupervisorConfig {
        trigger: trigger.clone(),
        on_ticks: 1,
        ..SupervisorConfig::default()
    })
    .unwrap();
    let mut p = model.predictor_with(seed, estimator).unwrap();
    let n = bayesteer::calibrate::samples_per_tick(model, samples);
    let mut pred = Prediction::default();
    let mut held = 0;
    for (tick, &r) in rows.iter().enumerate() {
        let x = &data.inputs[r * data.n_inputs..(r + 1) * data.n_inputs];
        p.predict_into(x, n, &mut pred).unwrap();
        if sup
            .tick_metrics(tick as u64, 0.0, metrics(&pred))
            .unwrap()
            .triggered
        {
            held += 1;
        }
    }
    (held, rows.len())
}

/// On the validation split, the threshold of `calibrated:ALPHA` is
/// exceeded on floor(alpha n) ticks exactly when the drive's statistic is
/// recomputed with the calibration's own draws (so the calibration measured
/// the very number the supervisor compares: the n - 1 std would be 1.7 %
/// larger at 30 samples and leave fewer ticks above), and on alpha n
/// ticks within three binomial standard deviations (plus one) with fresh
/// draws. Every kind with a spread, every estimator it has.
#[test]
fn the_calibrated_threshold_hands_over_on_alpha_of_the_validation_ticks() {
    for (file, kind, estimators) in [
        (
            "bnn.safetensors",
            Kind::Bnn,
            &[Estimator::Mc, Estimator::Moments][..],
        ),
        ("dropout.safetensors", Kind::Dropout, &[Estimator::Mc][..]),
        ("ensemble.safetensors", Kind::Ensemble, &[Estimator::Mc][..]),
    ] {
        let (model, meta) = Model::load(Path::new(&path(file))).unwrap();
        assert_eq!(model.kind(), kind);
        let cal = meta
            .calibration
            .clone()
            .expect("train stores a calibration");
        assert_eq!(cal.estimators.len(), estimators.len(), "{file}");
        for &e in estimators {
            let entry = cal.get(e).unwrap();
            assert_eq!(entry.sorted.len(), cal.val_rows, "{file} {e}: every row");
            for alpha in [0.05, 0.2] {
                let t = resolve_trigger(&Trigger::Calibrated { alpha }, &model, &meta, file, e, 30)
                    .unwrap();
                assert!(matches!(t, Trigger::Std { .. }), "{t}");
                let (held, n) = triggered_ticks(&model, &meta, &t, e, 30, cal.seed);
                let want = (alpha * n as f64).floor() as usize;
                assert_eq!(held, want, "{file} {e} alpha {alpha}: same draws");
                if e == Estimator::Mc {
                    let (held, n) = triggered_ticks(&model, &meta, &t, e, 30, cal.seed ^ 0x5EED);
                    let mean = alpha * n as f64;
                    let tol = 3.0 * (mean * (1.0 - alpha)).sqrt() + 1.0;
                    assert!(
                        (held as f64 - mean).abs() <= tol,
                        "{file} {e} alpha {alpha}: {held} of {n} ticks, expected {mean} +- {tol}"
                    );
                }
            }
        }
    }
    let (dnn, meta) = Model::load(Path::new(&path("dnn.safetensors"))).unwrap();
    assert_eq!(dnn.kind(), Kind::Dnn);
    assert!(
        meta.calibration.is_none(),
        "a DNN has no spread to calibrate"
    );
}

/// Bad alphas, a DNN, a file without a calibration, another sample count
/// and unknown controllers are refused, each naming the problem; a file
/// without a calibration still loads and drives with another trigger.
#[test]
fn calibrated_refuses_what_it_cannot_answer() {
    let out = path("bad_calibrated");
    for alpha in ["0", "1", "NaN", "abc", "-0.1", "1.5"] {
        drive_fails(
            "bnn.safetensors",
            &["--trigger", &format!("calibrated:{alpha}"), "--out", &out],
            &["alpha"],
        );
    }
    for (file, args, needles) in [
        (
            "bnn.safetensors",
            &["--trigger", "calibrated:0.000001"][..],
            &["alpha", "below"][..],
        ),
        (
            "dnn.safetensors",
            &["--trigger", "calibrated"],
            &["DNN", "no spread"],
        ),
        (
            "bnn.safetensors",
            &["--trigger", "calibrated:0.01", "--samples", "10"],
            &["30 samples", "10"],
        ),
        (
            "ensemble.safetensors",
            &["--trigger", "calibrated", "--estimator", "moments"],
            &["moments"],
        ),
    ] {
        drive_fails(file, &[args, &["--out", &out]].concat(), needles);
    }
    // An old file: the same model without the calibration entry.
    let (model, mut meta) = Model::load(Path::new(&path("bnn.safetensors"))).unwrap();
    meta.calibration = None;
    model
        .save(Path::new(&path("old.safetensors")), &meta, true)
        .unwrap();
    for args in [
        &["--trigger", "any(cov:50,calibrated:0.01)"][..],
        &["--controller", "recommended"],
    ] {
        drive_fails(
            "old.safetensors",
            &[args, &["--out", &out]].concat(),
            &["no stored calibration", "retrain"],
        );
    }
    let old = path("old_drive");
    ok(&[
        "drive",
        "--model",
        &path("old.safetensors"),
        "--track",
        "longmere",
        "--trigger",
        "cov:3",
        "--time-limit",
        "0.5",
        "--out",
        &old,
    ]);
    drive_fails(
        "bnn.safetensors",
        &["--controller", "best", "--out", &out],
        &["best", "recommended"],
    );
    drive_fails(
        "bnn.safetensors",
        &[
            "--controller",
            "recommended",
            "--trigger",
            "cov:3",
            "--out",
            &out,
        ],
        &["--controller", "--trigger"],
    );
    fails(
        &[
            "eval",
            "--model",
            &path("old.safetensors"),
            "--tracks",
            "longmere,kestrel-ridge",
            "--trigger",
            "calibrated",
            "--out",
            &path("bad_eval"),
        ],
        &["no stored calibration"],
    );
    assert!(
        !Path::new(&path("bad_eval")).join("longmere").exists(),
        "nothing is driven"
    );
}

/// `--controller recommended` drives a project track end to end with the
/// settings of `bayesteer::recommended`, its calibrated trigger resolved
/// from the model file; `eval` takes it too.
#[test]
fn the_recommended_controller_drives_end_to_end_on_a_project_track() {
    let out = path("recommended");
    let text = ok(&[
        "drive",
        "--model",
        &path("bnn.safetensors"),
        "--track",
        "longmere",
        "--controller",
        "recommended",
        "--time-limit",
        "20",
        "--out",
        &out,
    ]);
    assert!(text.contains("wrote"), "{text}");
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(Path::new(&out).join(f)).unwrap()).unwrap()
    };
    let (report, job) = (read("report.json"), read("job.json"));
    let want = bayesteer::recommended::recommended();
    let (model, meta) = Model::load(Path::new(&path("bnn.safetensors"))).unwrap();
    let resolved =
        resolve_trigger(&want.trigger, &model, &meta, "bnn", want.estimator, 30).unwrap();
    assert_eq!(report["trigger"], resolved.to_string(), "{report}");
    assert!(report["ticks"].as_u64().unwrap() > 0, "{report}");
    assert_eq!(job["supervisor"]["hand_back"], want.hand_back.to_string());
    assert_eq!(
        job["supervisor"]["min_manual_ticks"],
        u64::from(want.min_manual_ticks)
    );
    assert_eq!(job["supervisor"]["on_ticks"], u64::from(want.on_ticks));
    let eval = path("recommended_eval");
    ok(&[
        "eval",
        "--model",
        &path("bnn.safetensors"),
        "--tracks",
        "longmere,kestrel-ridge",
        "--controller",
        "recommended",
        "--time-limit",
        "2",
        "--jobs",
        "1",
        "--out",
        &eval,
    ]);
    let table = std::fs::read_to_string(Path::new(&eval).join("eval.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "{table}");
    let row = std::fs::read_to_string(Path::new(&eval).join("kestrel-ridge/report.json")).unwrap();
    let row: serde_json::Value = serde_json::from_str(&row).unwrap();
    assert_eq!(row["trigger"], resolved.to_string(), "{row}");
}
