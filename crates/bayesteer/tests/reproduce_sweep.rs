//! `bayesteer reproduce --sweep` on a tiny grid (two settings, one factor
//! at a time, short drives, on the TORCS tracks the repository ships):
//! every file is written, its tables agree with its drives, and the same
//! seed gives the same bytes whatever the number of drive workers.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn tiny(jobs: usize) -> String {
    format!(
        r#"
train_track = "torcs:forza"
test_tracks = ["torcs:e-track-4", "torcs:wheel-2"]
speeds_mph = [60.0]
samples = 10
time_limit_s = 4.0
collect_time_s = 30.0
design = "one-at-a-time"
jobs = {jobs}

[grid]
kl_weight = [1.0, 0.01]
prior_std = [0.1]
posterior_std_init = [0.05]
every = [5]
epochs = [2]
"#
    )
}

fn run(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bayesteer"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs the tiny sweep in `dir` (config and output relative to it, so the
/// README, which names the config, is the same wherever it runs).
fn sweep(dir: &Path, jobs: usize) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("sweep.toml"), tiny(jobs)).unwrap();
    let o = run(
        dir,
        &[
            "reproduce",
            "--sweep",
            "sweep.toml",
            "--seed",
            "2",
            "--out",
            "out",
        ],
    );
    assert!(
        o.status.success(),
        "sweep failed:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// Every file a sweep writes into its folder.
const OUTPUTS: [&str; 6] = [
    "README.md",
    "settings.csv",
    "sweep.csv",
    "sweep.json",
    "figures/timeseries_best.png",
    "figures/timeseries_today.png",
];

#[test]
fn a_tiny_sweep_writes_tables_that_agree_with_its_drives_and_repeats_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    sweep(&a, 2);
    let out = a.join("out");
    for file in OUTPUTS {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    assert!(
        !out.join("work").exists(),
        "the models and data are not kept"
    );
    let results: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let names: Vec<&str> = results
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "kl1-prior0.1-init0.05-every5-ep2",
            "kl0.01-prior0.1-init0.05-every5-ep2"
        ],
        "the baseline, then the one change"
    );
    let settings_csv = std::fs::read_to_string(out.join("settings.csv")).unwrap();
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    for r in &results {
        let name = r["name"].as_str().unwrap();
        assert!(
            out.join(format!("figures/cov_vs_mean_{name}.png"))
                .is_file()
        );
        let drives = r["drives"].as_array().unwrap();
        // Every track under both readings, E-Track 4 also by the BNN alone.
        let keys: Vec<(&str, &str)> = drives
            .iter()
            .map(|d| (d["track"].as_str().unwrap(), d["trigger"].as_str().unwrap()))
            .collect();
        assert_eq!(
            keys,
            [
                ("torcs:forza", "cov:3"),
                ("torcs:forza", "cov:300"),
                ("torcs:e-track-4", "cov:3"),
                ("torcs:e-track-4", "cov:300"),
                ("torcs:e-track-4", "never"),
                ("torcs:wheel-2", "cov:3"),
                ("torcs:wheel-2", "cov:300"),
            ]
        );
        for d in drives {
            let rep = &d["report"];
            assert_eq!(rep["trigger"], d["trigger"]);
            assert!(f(&rep["time_s"]) <= 4.01);
            let st = &d["stats"];
            let (track, trigger) = (d["track"].as_str().unwrap(), d["trigger"].as_str().unwrap());
            let line = format!(
                "{name},{track},{trigger},{},{},{:.3},{},{:.4},{},",
                rep["completed"],
                rep["crashed"],
                f(&rep["off_track_time_s"]),
                rep["handover_count"],
                f(&rep["autonomy_share_distance"]),
                st["straight"]["ticks"],
            );
            assert!(csv.contains(&line), "sweep.csv lacks {line}\n{csv}");
            // Straights and hairpins are disjoint parts of the drive.
            let parts = st["straight"]["ticks"].as_u64().unwrap()
                + st["hairpin"]["ticks"].as_u64().unwrap();
            assert!(parts <= rep["ticks"].as_u64().unwrap() + 1);
            // The never-triggering drive never hands over.
            if trigger == "never" {
                assert_eq!(rep["handover_count"], 0);
            }
            let row = format!(
                "| {name} | {track} | {trigger} | {} | {:.1} | {} | {:.3} | {} |",
                if rep["completed"].as_bool().unwrap() {
                    "yes"
                } else {
                    "no"
                },
                f(&rep["off_track_time_s"]),
                rep["handover_count"],
                f(&rep["autonomy_share_distance"]),
                st["straight"]["ticks"],
            );
            assert!(readme.contains(&row), "README lacks {row}");
        }
        // The summary is the drives': test tracks' cov:3 drives pooled,
        // autonomy their mean, claims judged on E-Track 4 (alone) and
        // Wheel 2 (the trigger), none matched by drives cut at 4 s.
        let s = &r["summary"];
        let tests3: Vec<&Value> = drives
            .iter()
            .filter(|d| d["track"] != "torcs:forza" && d["trigger"] == "cov:3")
            .collect();
        let ticks: u64 = tests3
            .iter()
            .map(|d| d["stats"]["straight"]["ticks"].as_u64().unwrap())
            .sum();
        assert_eq!(s["tests"]["straight"]["ticks"].as_u64().unwrap(), ticks);
        let autonomy = tests3
            .iter()
            .map(|d| f(&d["report"]["autonomy_share_distance"]))
            .sum::<f64>()
            / 2.0;
        assert!((f(&s["autonomy_tests_cov3"]) - autonomy).abs() < 1e-12);
        assert_eq!(s["train"], drives[0]["stats"]);
        for key in ["claims_cov3", "claims_cov300"] {
            assert_eq!(s[key]["judged"], 2, "{key}");
            assert_eq!(s[key]["matched"], 0, "{key}: no drive completed");
            // E-Track 4's claim is about the network alone; Wheel 2's the trigger decides.
            assert_eq!(s[key]["alone_judged"], 1, "{key}");
            assert_eq!(s[key]["alone_matched"], 0, "{key}");
        }
        let g = &r["setting"];
        let line = format!(
            "{name},{},{},{},{},{},{},{:.6},{:.6},0,2,0,2,",
            f(&g["kl_weight"]),
            f(&g["prior_std"]),
            f(&g["posterior_std_init"]),
            g["every"],
            g["epochs"],
            r["rows"],
            f(&s["val_loss"]),
            f(&s["val_nll"]),
        );
        assert!(
            settings_csv.contains(&line),
            "settings.csv lacks {line}\n{settings_csv}"
        );
        // The NLL is the objective without its (non-negative) KL term.
        assert!(f(&s["val_nll"]) <= f(&s["val_loss"]) + 1e-12);
    }
    assert!(readme.contains("## The answer"));
    // The answer keeps the claims the trigger decides apart from the one about the network
    // alone, which matches whatever the trigger does.
    assert!(
        readme.contains("Of the claims the trigger decides")
            && readme.contains("none of the 1 matched under any setting")
            && readme.contains("matched in 0 of the 2 settings that judged it"),
        "{readme}"
    );
    assert!(readme.contains("`bayesteer reproduce --sweep sweep.toml --seed 2`"));
    sweep(&b, 1);
    for file in OUTPUTS {
        assert_eq!(
            std::fs::read(out.join(file)).unwrap(),
            std::fs::read(b.join("out").join(file)).unwrap(),
            "{file} differs between two runs with the same seed"
        );
    }
}

#[test]
fn a_bad_sweep_config_is_refused_naming_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let refused = |toml: &str, extra: &[&str]| {
        std::fs::write(d.join("bad.toml"), toml).unwrap();
        let mut args = vec!["reproduce", "--sweep", "bad.toml", "--out", "o"];
        args.extend_from_slice(extra);
        let o = run(d, &args);
        assert!(!o.status.success(), "{toml} was accepted");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(refused("[grid]\nkl_weight = []\n", &[]).contains("grid.kl_weight is empty"));
    let e = refused("[grid]\nkl_weight = [-1.0]\n", &[]);
    assert!(e.contains("kl_weight"), "{e}");
    assert!(refused("colour = 3\n", &[]).contains("colour"));
    let e = refused("design = \"latin-square\"\n", &[]);
    assert!(e.contains("latin-square"), "{e}");
    assert!(refused("", &["--quick"]).contains("--sweep takes"));
    assert!(!d.join("o").exists(), "a refused config writes nothing");
}
