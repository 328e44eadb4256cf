//! A tiny study end to end (two project tracks, two controllers and the
//! expert every study adds, two repeats, short drives, a tiny model the
//! study trains): its table agrees with its cells' report.json, the thread
//! count and a rerun change no byte, a resumed study gives the same table
//! as an uninterrupted one, and bad inputs are refused before any cell
//! runs, naming the field.

use std::path::{Path, PathBuf};

use bayesteer::study::{StudyConfig, StudyJob, study};

use crate::study_common;

fn tiny() -> String {
    study_common::tiny(
        r#""longmere", "adder-pass""#,
        r#""bnn-cov", "bnn-alone""#,
        6.0,
    )
}

fn run(config: &StudyConfig, out: &Path, jobs: usize, resume: bool) -> anyhow::Result<usize> {
    let job = StudyJob {
        config: config.clone(),
        out: out.to_path_buf(),
        jobs,
        force: false,
        resume,
    };
    Ok(study(&job, &mut |_| {})?.ran)
}

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: PathBuf) -> serde_json::Value {
    serde_json::from_str(&read(p)).unwrap()
}

#[test]
fn a_tiny_study_is_consistent_repeatable_and_resumable() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let config = StudyConfig::from_toml(&tiny(), "tiny").unwrap();
    assert_eq!(run(&config, &a, 2, false).unwrap(), 12);

    // The table against the cells' own report.json.
    let results = json(a.join("results.json"));
    let rows = results["table"]["rows"].as_array().unwrap();
    // the expert (the ceiling) is a row of every study, named or not
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["controller"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["bnn-cov", "bnn-alone", "expert"]);
    for row in rows {
        let ctl = row["controller"].as_str().unwrap();
        let mut reports = Vec::new();
        for track in ["longmere", "adder-pass"] {
            for r in 0..2 {
                reports.push(json(
                    a.join(format!("cells/nominal/{track}/{ctl}/r{r}/report.json")),
                ));
            }
        }
        let crashed = reports.iter().filter(|r| r["crashed"] == true).count();
        assert_eq!(row["drives"], 4);
        assert_eq!(
            row["crash"]["k"].as_u64().unwrap() as usize,
            crashed,
            "{ctl}"
        );
        let dist: f64 = reports
            .iter()
            .map(|r| r["distance_m"].as_f64().unwrap())
            .sum();
        let auto: f64 = reports
            .iter()
            .map(|r| {
                r["distance_m"].as_f64().unwrap() * r["autonomy_share_distance"].as_f64().unwrap()
            })
            .sum();
        let share = row["autonomy_share"].as_f64().unwrap();
        assert!((share - auto / dist).abs() < 1e-12, "{ctl}: {share}");
        let handovers: u64 = reports
            .iter()
            .map(|r| r["handover_count"].as_u64().unwrap())
            .sum();
        let per_km = row["handovers_per_km"].as_f64().unwrap();
        assert!((per_km - 1000.0 * handovers as f64 / dist).abs() < 1e-9);
        if ctl == "expert" {
            assert_eq!(share, 0.0);
            assert_eq!(handovers, 0);
        }
        if ctl == "bnn-alone" {
            assert_eq!(share, 1.0);
            assert!(reports.iter().all(|r| r["cov_saturated_ticks"].is_u64()));
        }
    }
    let controllers = results["controllers"].as_array().unwrap();
    assert_eq!(controllers[0]["trigger"], "cov:3");
    assert!(
        controllers[0]["model_file"]
            .as_str()
            .unwrap()
            .ends_with("bnn.safetensors")
    );
    let readme = read(a.join("README.md"));
    assert!(readme.contains("cells/nominal/adder-pass/bnn-cov/r1/report.json"));
    assert!(a.join("figures/tradeoff_validation_nominal.png").is_file());
    // Project tracks are the validation grid: tables name it, no test rows.
    assert!(rows.iter().all(|r| r["grid"] == "validation"));
    assert!(readme.contains("Validation grid, nominal"));
    let prediction = results["table"]["prediction"].as_array().unwrap();
    // per horizon: std and |CoV|, then the BNN's mutual information and the
    // scans' novelty (the alone cells score it)
    let signals: Vec<&str> = prediction
        .iter()
        .filter(|p| p["horizon_s"] == 1.0)
        .map(|p| p["signal"].as_str().unwrap())
        .collect();
    assert_eq!(
        signals,
        [
            "std",
            "abs_cov",
            "mutual_information",
            "novelty_mahalanobis",
            "novelty_knn"
        ]
    );
    assert_eq!(prediction.len(), 3 * signals.len(), "three horizons");

    // One thread instead of two, another folder: the same bytes.
    assert_eq!(run(&config, &b, 1, false).unwrap(), 12);
    for f in ["results.csv", "cells/nominal/longmere/bnn-cov/r0/ticks.csv"] {
        assert_eq!(read(a.join(f)), read(b.join(f)), "{f}");
    }

    // Interrupted: some cells lost their result; resuming reruns only those.
    let before: Vec<String> = ["README.md", "results.csv", "results.json"]
        .iter()
        .map(|f| read(a.join(f)))
        .collect();
    for id in [
        "nominal/longmere/bnn-alone/r1",
        "nominal/adder-pass/bnn-cov/r0",
    ] {
        std::fs::remove_file(a.join(format!("cells/{id}/result.json"))).unwrap();
    }
    assert_eq!(run(&config, &a, 2, true).unwrap(), 2);
    for (f, old) in ["README.md", "results.csv", "results.json"]
        .iter()
        .zip(&before)
    {
        assert_eq!(&read(a.join(f)), old, "{f} after resuming");
    }

    // Never overwritten without --force or --resume.
    let e = run(&config, &a, 2, false).unwrap_err().to_string();
    assert!(e.contains("--force"), "{e}");

    // Bad inputs, each refused before any cell runs, naming the field.
    let model = a.join("models/bnn.safetensors");
    let with_file = format!(
        "tracks = [\"longmere\"]\ncontrollers = [\"bnn-alone\"]\n[models.bnn]\nfile = {:?}\n",
        model.display().to_string()
    );
    // The same model in a file written before calibrations were stored.
    let old_model = dir.path().join("old.safetensors");
    let (m, mut meta) = bayesteer_bnn::Model::load(&model).unwrap();
    meta.calibration = None;
    m.save(&old_model, &meta, false).unwrap();
    let with_old_file = with_file.replace(
        &format!("{:?}", model.display().to_string()),
        &format!("{:?}", old_model.display().to_string()),
    );
    let cases = [
        (
            with_file.replace("controllers =", "scenarios = [\"icy\"]\ncontrollers ="),
            "icy",
        ),
        (with_file.replace("bnn-alone", "bnn-magic"), "bnn-magic"),
        (with_file.replace("\"longmere\"", "\"nowhere\""), "tracks"),
        // every track that does not load is named, not only the first
        (
            with_file.replace(
                "\"longmere\"",
                "\"nowhere\", \"longmere\", \"elsewhere.xml\"",
            ),
            "2 of 3 do not load",
        ),
        (
            with_file.replace(
                "\"longmere\"",
                "\"nowhere\", \"longmere\", \"elsewhere.xml\"",
            ),
            "elsewhere.xml",
        ),
        (
            with_file.replace("\"longmere\"", "\"oakfield\""),
            "training data",
        ),
        (format!("repeats = 0\n{with_file}"), "repeats"),
        (
            format!("{with_file}[controller_defs.mine]\nmodel = \"bnn\"\ntrigger = \"std:inf\"\n")
                .replace("[\"bnn-alone\"]", "[\"mine\"]"),
            "trigger",
        ),
        (
            format!("{with_file}[sensor]\nrange = 150.0\n"),
            "sensor configuration",
        ),
        // The file was calibrated with the study's 10 samples per tick; the
        // default 30 would compare another statistic.
        (
            with_file.replace("[\"bnn-alone\"]", "[\"bnn-std\"]"),
            "calibrated with 10 samples per tick",
        ),
        (
            with_old_file.replace("[\"bnn-alone\"]", "[\"recommended\"]"),
            "no stored calibration",
        ),
        (
            format!("{with_file}[scenario_defs]\nbroken = [\"fault:nan:99@1\"]\n")
                .replace("controllers =", "scenarios = [\"broken\"]\ncontrollers ="),
            "sensor fault",
        ),
    ];
    for (i, (text, field)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("bad{i}"));
        let e =
            StudyConfig::from_toml(text, "bad").and_then(|c| run(&c, &out, 1, false).map(|_| ()));
        let e = format!("{:#}", e.expect_err(field));
        assert!(e.contains(field), "{field}: {e}");
        assert!(!out.join("cells").exists(), "{field}: a cell ran");
    }
}

/// A fault scenario, the moments estimator and the agree hand-back rule in
/// one study: the impossible scan hands over on the fault's first tick
/// (reason `sensor`; the table's detection delay 0), the network alone
/// holds its command through it, and the controllers' estimator and rule
/// reach the drives (results.json and each drive's report say so).
#[test]
fn a_fault_scenario_hands_over_at_once_under_every_estimator_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let text = tiny()
        .replace("[\"longmere\", \"adder-pass\"]", "[\"longmere\"]")
        .replace("[\"nominal\"]", "[\"nan-at-2\"]")
        .replace(
            "[\"bnn-cov\", \"bnn-alone\"]",
            "[\"bnn-moments-std\", \"bnn-std-agree\", \"bnn-alone\"]",
        )
        .replace("repeats = 2", "repeats = 1")
        + "[scenario_defs]\nnan-at-2 = [\"fault:nan:9@2\"]\n";
    let config = StudyConfig::from_toml(&text, "fault").unwrap();
    assert_eq!(run(&config, &out, 2, false).unwrap(), 4);
    let results = json(out.join("results.json"));
    // the table's detection: the supervised rows detected 1 of 1 with no
    // delay; the network alone has none, and held its command instead
    let rows = results["table"]["rows"].as_array().unwrap();
    for row in rows {
        let name = row["controller"].as_str().unwrap();
        if name == "bnn-alone" || name == "expert" {
            assert!(row["detected"].is_null(), "{row}");
        } else {
            assert_eq!(row["detected"]["rate"], 1.0, "{row}");
            assert_eq!(row["detection_max_s"], 0.0, "{row}");
        }
    }
    let csv = read(out.join("results.csv"));
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with("detection_median_s,detection_max_s")
    );
    let alone = json(out.join("cells/nan-at-2/longmere/bnn-alone/r0/report.json"));
    let ticks = alone["ticks"].as_u64().unwrap();
    assert_eq!(
        alone["held_command_ticks"],
        ticks.saturating_sub(1000),
        "{alone}"
    );
    let ctl = results["controllers"].as_array().unwrap();
    assert_eq!(ctl[0]["estimator"], "moments");
    assert_eq!(ctl[1]["hand_back"], "agree:0.05:0.01");
    for name in ["bnn-moments-std", "bnn-std-agree"] {
        let r = json(out.join(format!("cells/nan-at-2/longmere/{name}/r0/report.json")));
        let first = r["handovers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|h| h["reason"]["kind"] == "sensor")
            .unwrap_or_else(|| panic!("{name}: no sensor handover: {r}"));
        // 2 s = tick 1000: handed over on the fault's first tick.
        assert_eq!(first["start_tick"], 1000, "{name}");
        assert_eq!(r["crashed"], false, "{name}");
    }
    let job = json(out.join("cells/nan-at-2/longmere/bnn-moments-std/r0/job.json"));
    assert_eq!(job["estimator"], "moments");
}

/// A model the study trains on several tracks and their variants (two
/// project tracks, width x0.9, mirrored; no lap of either as it is):
/// its file names every variant it saw, and a study that drives one of
/// the real tracks behind them is refused before any cell runs.
#[test]
fn a_model_trained_on_track_variants_is_never_tested_on_their_tracks() {
    let dir = tempfile::tempdir().unwrap();
    let text = tiny()
        .replace("[\"longmere\", \"adder-pass\"]", "[\"longmere\"]")
        .replace("[\"bnn-cov\", \"bnn-alone\"]", "[\"bnn-alone\"]")
        .replace("repeats = 2", "repeats = 1")
        .replace(
            "track = \"oakfield\"",
            "track = \"oakfield,adder-pass\"\nwidth_scales = [0.9]\nmirror = true",
        );
    let first = dir.path().join("first");
    let config = StudyConfig::from_toml(&text, "variants").unwrap();
    assert_eq!(run(&config, &first, 1, false).unwrap(), 2);
    let model = first.join("models/bnn.safetensors");
    let (_, meta) = bayesteer_bnn::Model::load(&model).unwrap();
    assert_eq!(
        meta.train_tracks,
        [
            "oakfield [width x0.9]",
            "oakfield [width x0.9, mirrored]",
            "adder-pass [width x0.9]",
            "adder-pass [width x0.9, mirrored]",
        ]
    );
    for track in ["oakfield", "adder-pass"] {
        let out = dir.path().join(track);
        let bad = format!(
            "tracks = [\"{track}\"]\ncontrollers = [\"bnn-alone\"]\n[models.bnn]\nfile = {:?}\n",
            model.display().to_string()
        );
        let e = run(
            &StudyConfig::from_toml(&bad, "bad").unwrap(),
            &out,
            1,
            false,
        );
        let e = format!("{:#}", e.expect_err(track));
        assert!(e.contains(track) && e.contains("training data"), "{e}");
        assert!(!out.join("cells").exists(), "{track}: a cell ran");
    }
}
