//! `bayesteer reproduce --quick` on the project's tracks: every file is
//! produced, the table's numbers are those of the drives' own reports, the
//! same seed gives the same table, and `--estimators` adds a controller per
//! estimator and changes nothing else.

use std::path::Path;
use std::process::Command;

fn reproduce(out: &Path, extra: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_bayesteer"))
        .args([
            "reproduce",
            "--quick",
            "--tracks",
            "project",
            "--seed",
            "3",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "reproduce failed:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

#[test]
fn quick_reproduction_is_complete_consistent_and_repeatable() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    reproduce(&a, &[]);
    for f in [
        "README.md",
        "results.csv",
        "results.json",
        "claims.json",
        "reports.json",
        "plan.json",
        "models/bnn.safetensors",
        "models/dnn.safetensors",
        "models/bnn.loss.csv",
        "models/dagger.safetensors",
        "models/dagger/dagger.csv",
        "figures/loss.png",
    ] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("plan.json")).unwrap()).unwrap();
    let tests: Vec<String> = plan["test_tracks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap().to_string())
        .collect();
    assert!(tests.len() >= 3);
    for t in &tests {
        for fig in [
            format!("map_{t}_bnn-cov.png"),
            format!("timeseries_{t}_bnn-cov.png"),
            format!("std_{t}.png"),
        ] {
            assert!(a.join("figures").join(&fig).is_file(), "{fig} missing");
        }
    }
    let rows: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(a.join("results.json")).unwrap()).unwrap();
    assert_eq!(
        rows.len(),
        tests.len() * 7,
        "a row per track and controller"
    );
    // `recommended` is listed with its model file and its trigger, planned
    // and resolved from the BNN's stored calibration: the same threshold as
    // bnn-std's (the same alpha, model and samples).
    for t in &tests {
        let row = |c: &str| {
            rows.iter()
                .find(|r| {
                    r["controller"] == c && r["folder"].as_str().unwrap().contains(t.as_str())
                })
                .unwrap_or_else(|| panic!("no {c} row on {t}"))
        };
        let (rec, std) = (row("recommended"), row("bnn-std"));
        assert_eq!(rec["model_file"], "models/bnn.safetensors", "{rec}");
        // (no failure predictor in reproduce's models: the calibration)
        assert_eq!(
            rec["trigger_planned"], "prefer(any(spread:0.01,risk:1:0.01),calibrated:0.01)",
            "{rec}"
        );
        assert!(
            rec["trigger"].as_str().unwrap().starts_with("std:"),
            "{rec}"
        );
        assert_eq!(rec["trigger"], std["trigger"], "{rec} {std}");
        assert_eq!(row("dnn-alone")["model_file"], "models/dnn.safetensors");
        // The DAgger BNN, alone and under the recommended controller, with
        // its own file and calibration, trained on the same track only.
        for c in ["dagger-alone", "dagger-recommended"] {
            assert_eq!(row(c)["model_file"], "models/dagger.safetensors", "{c}");
            assert_eq!(row(c)["train_tracks"], rec["train_tracks"], "{c}");
        }
        assert_eq!(
            rec["train_tracks"],
            serde_json::json!([plan["train_track"]])
        );
        let dagger_rec = row("dagger-recommended");
        assert_eq!(dagger_rec["trigger_planned"], rec["trigger_planned"]);
        assert!(dagger_rec["trigger"].as_str().unwrap().starts_with("std:"));
    }
    assert_eq!(plan["dagger"]["iterations"], 1, "quick: one iteration");
    let rec_plan = plan["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "recommended")
        .unwrap();
    assert_eq!(
        rec_plan["settings"]["hand_back"], "agree:0.05:0.01",
        "{rec_plan}"
    );
    let readme = std::fs::read_to_string(a.join("README.md")).unwrap();
    // The models table names each model's file and training tracks.
    for (name, file) in [
        ("bnn", "models/bnn.safetensors"),
        ("dnn", "models/dnn.safetensors"),
        ("dagger", "models/dagger.safetensors"),
    ] {
        let line = readme
            .lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap_or_else(|| panic!("no model row {name} in the README"));
        assert!(line.contains(&format!("`{file}`")), "{line}");
    }
    for row in &rows {
        let folder = a.join(row["folder"].as_str().unwrap());
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(folder.join("report.json")).unwrap())
                .unwrap();
        assert_eq!(row["track"], report["track"]);
        assert_eq!(row["completed"], report["completed"]);
        assert_eq!(row["handovers"], report["handover_count"]);
        assert_eq!(row["odd_total"], report["odd_total"]);
        assert_eq!(
            num(&row["off_track_time_s"]),
            num(&report["off_track_time_s"])
        );
        assert_eq!(num(&row["mean_std"]), num(&report["mean_std"]));
        assert_eq!(
            num(&row["autonomy_share"]),
            num(&report["autonomy_share_distance"])
        );
        assert_eq!(
            num(&row["mean_abs_track_pos"]),
            num(&report["mean_abs_track_pos"])
        );
        // The README's row for this track and controller shows the same
        // numbers, rounded, in the columns of its header.
        let prefix = format!(
            "| {} | {} |",
            row["track"].as_str().unwrap(),
            row["controller"].as_str().unwrap()
        );
        let rows_md: Vec<&str> = readme.lines().filter(|l| l.starts_with(&prefix)).collect();
        assert_eq!(rows_md.len(), 1, "README rows for {prefix}: {rows_md:?}");
        let cells: Vec<&str> = rows_md[0].split('|').map(str::trim).collect();
        let completed = if row["completed"].as_bool().unwrap() {
            "yes"
        } else {
            "no"
        };
        assert_eq!(cells[3], completed, "{}", rows_md[0]);
        assert_eq!(cells[5], row["handovers"].to_string(), "{}", rows_md[0]);
        // cells[6] is the off-track time.
        assert_eq!(cells[7], format!("{:.3}", num(&row["autonomy_share"])));
        assert_eq!(cells[8], format!("{:.3}", num(&row["mean_abs_track_pos"])));
        assert_eq!(cells[9], format!("{:.4}", num(&row["mean_std"])));
        assert_eq!(cells[10], row["odd_total"].to_string(), "{}", rows_md[0]);
    }
    // The claims: the easy test track judges the networks alone, the hard
    // one the paper's supervisor, the medium one nothing; one drive each,
    // so each verdict is that drive's row.
    let claims: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(a.join("claims.json")).unwrap()).unwrap();
    let judged: Vec<(String, String)> = claims
        .iter()
        .map(|c| {
            (
                c["track"].as_str().unwrap().to_string(),
                c["controller"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let want = |t: &str, c: &str| (t.to_string(), c.to_string());
    assert_eq!(
        judged,
        [
            want(&tests[0], "bnn-alone"),
            want(&tests[0], "dnn-alone"),
            want(&tests[2], "bnn-cov")
        ]
    );
    for c in &claims {
        assert_eq!(c["drives"], 1);
        let row = rows
            .iter()
            .find(|r| r["track"] == c["track"] && r["controller"] == c["controller"])
            .unwrap();
        assert_eq!(row["matched"], c["holds"], "{c}");
        assert_eq!(
            c["matched"].as_u64().unwrap(),
            u64::from(c["holds"].as_bool().unwrap())
        );
    }
    let held = claims.iter().filter(|c| c["holds"] == true).count();
    assert!(
        readme.contains(&format!("{held} of the 3 checkable claims hold")),
        "{readme}"
    );
    assert!(rows.iter().filter(|r| !r["matched"].is_null()).count() == 3);
    // The training data are removed once the drives have run, and the
    // README says so; --keep-datasets keeps them and changes nothing else.
    assert!(!a.join("data").exists(), "data/ left behind");
    let line = |readme: &str| {
        readme
            .lines()
            .find(|l| l.starts_with("- datasets:"))
            .map(str::to_string)
            .expect("a datasets line")
    };
    assert!(
        line(&readme).contains("removed") && line(&readme).contains("`data/train.mcap`"),
        "{}",
        line(&readme)
    );
    reproduce(&b, &["--keep-datasets"]);
    assert!(b.join("data/train.mcap").is_file());
    let readme_b = std::fs::read_to_string(b.join("README.md")).unwrap();
    assert!(line(&readme_b).contains("kept"), "{}", line(&readme_b));
    for f in ["results.csv", "claims.json", "reports.json"] {
        assert_eq!(
            std::fs::read_to_string(a.join(f)).unwrap(),
            std::fs::read_to_string(b.join(f)).unwrap(),
            "{f} differs between two runs with the same seed"
        );
    }
    let others = |r: &str| {
        r.lines()
            .filter(|l| !l.starts_with("- datasets:"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(
        others(&readme),
        others(&readme_b),
        "README.md differs beyond its datasets line"
    );

    // --estimators: the same rows for the paper's controllers, and a row per
    // estimator's controller on every track, each on its own model file
    let c = dir.path().join("c");
    reproduce(&c, &["--estimators"]);
    let csv_a = std::fs::read_to_string(a.join("results.csv")).unwrap();
    let csv_c = std::fs::read_to_string(c.join("results.csv")).unwrap();
    let controller = |l: &str| l.split(',').nth(1).unwrap_or("").to_string();
    let paper: Vec<String> = csv_a.lines().skip(1).map(controller).collect();
    let kept: Vec<&str> = csv_c
        .lines()
        .enumerate()
        .filter(|(i, l)| *i == 0 || paper.contains(&controller(l)))
        .map(|(_, l)| l)
        .collect();
    assert_eq!(
        kept,
        csv_a.lines().collect::<Vec<_>>(),
        "--estimators changed a paper row"
    );
    let rows_c: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(c.join("results.json")).unwrap()).unwrap();
    let tracks: std::collections::BTreeSet<&str> =
        rows_c.iter().filter_map(|r| r["track"].as_str()).collect();
    for (name, file, estimator) in [
        ("bnn-moments-std", "models/bnn.safetensors", "moments"),
        ("dropout-std", "models/dropout.safetensors", "mc"),
        ("dropout-alone", "models/dropout.safetensors", "mc"),
        ("ensemble-std", "models/ensemble.safetensors", "mc"),
        ("ensemble-alone", "models/ensemble.safetensors", "mc"),
    ] {
        let mine: Vec<_> = rows_c.iter().filter(|r| r["controller"] == name).collect();
        assert_eq!(mine.len(), tracks.len(), "{name}: a row per track");
        for r in mine {
            assert_eq!(r["model_file"], file, "{name}");
            assert!(c.join(file).is_file(), "{file}");
            let job: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(c.join(r["folder"].as_str().unwrap()).join("job.json"))
                    .unwrap(),
            )
            .unwrap();
            // job.json leaves the default estimator (mc) out
            assert_eq!(
                job["estimator"].as_str().unwrap_or("mc"),
                estimator,
                "{name}"
            );
            // the calibrated ones resolve to the model's own std threshold
            let trigger = r["trigger"].as_str().unwrap();
            assert!(
                trigger == "never" || trigger.starts_with("std:"),
                "{name}: {trigger}"
            );
        }
    }
}

/// `--repeats 2`: every (track, controller) driven twice with different
/// draws, and the README's rates table counts exactly those drives.
#[test]
fn repeats_give_rates_with_intervals_counted_from_the_drives() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    reproduce(&out, &["--repeats", "2"]);
    let reports: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(out.join("reports.json")).unwrap()).unwrap();
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    let section = readme
        .split("## Rates over 2 repeats")
        .nth(1)
        .expect("a rates section");
    let mut pairs = std::collections::BTreeMap::<(String, String), Vec<&serde_json::Value>>::new();
    for r in &reports {
        let key = (
            r["track"].as_str().unwrap().to_string(),
            r["controller"]["name"].as_str().unwrap().to_string(),
        );
        pairs.entry(key).or_default().push(r);
    }
    assert!(pairs.len() >= 3 * 7, "{} pairs", pairs.len());
    let mut differ = 0;
    for ((track, ctl), drives) in &pairs {
        let repeats: Vec<u64> = drives
            .iter()
            .map(|d| d["repeat"].as_u64().unwrap())
            .collect();
        assert_eq!(repeats, [0, 1], "{track} {ctl}");
        let count = |key: &str| drives.iter().filter(|d| d["report"][key] == true).count();
        let line = section
            .lines()
            .find(|l| l.starts_with(&format!("| {track} | {ctl} |")))
            .unwrap_or_else(|| panic!("no rates row for {track} {ctl}"));
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        for (cell, k) in [(cells[3], count("crashed")), (cells[4], count("completed"))] {
            let rate = format!("{:.2} ", k as f64 / 2.0);
            assert!(
                cell.starts_with(&rate) && cell.ends_with(&format!("({k}/2)")),
                "{line}: want {k}/2"
            );
        }
        let handovers: f64 = drives
            .iter()
            .map(|d| d["report"]["handover_count"].as_f64().unwrap())
            .sum();
        assert_eq!(cells[5], format!("{:.2}", handovers / 2.0), "{line}");
        if drives[0]["report"]["mean_std"] != drives[1]["report"]["mean_std"] {
            differ += 1;
        }
    }
    assert!(differ > 0, "the two repeats drove with the same draws");
}
