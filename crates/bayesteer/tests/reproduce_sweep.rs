//! `bayesteer reproduce --sweep` on a tiny grid (two settings, short
//! drives, on the TORCS tracks the repository ships): every file is
//! written, its tables agree with its drives, and the same seed gives the
//! same bytes.

use std::path::Path;
use std::process::Command;

const TINY: &str = r#"
train_track = "torcs:forza"
test_tracks = ["torcs:wheel-2"]
speeds_mph = [60.0]
samples = 10
time_limit_s = 4.0
collect_time_s = 40.0

[grid]
kl_weight = [1.0, 0.01]
prior_std = [0.1]
posterior_std_init = [0.05]
every = [20]
epochs = [2]
"#;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bayesteer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn sweep(config: &Path, out: &Path) {
    let o = run(&[
        "reproduce",
        "--sweep",
        config.to_str().unwrap(),
        "--seed",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "sweep failed:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_tiny_sweep_writes_tables_that_agree_with_its_drives_and_repeats_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("sweep.toml");
    std::fs::write(&config, TINY).unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    sweep(&config, &a);
    for f in ["README.md", "sweep.csv", "sweep.json", "figures/timeseries_best.png"] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    assert!(!a.join("work").exists(), "the models and data are not kept");
    let results: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(a.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(results.len(), 2, "two settings");
    let csv = std::fs::read_to_string(a.join("sweep.csv")).unwrap();
    let readme = std::fs::read_to_string(a.join("README.md")).unwrap();
    for r in &results {
        let name = r["name"].as_str().unwrap();
        assert!(a.join(format!("figures/cov_vs_mean_{name}.png")).is_file());
        let drives = r["drives"].as_array().unwrap();
        // Forza and Wheel 2, each under cov:3 and cov:300.
        let keys: Vec<(&str, &str)> = drives
            .iter()
            .map(|d| (d["track"].as_str().unwrap(), d["trigger"].as_str().unwrap()))
            .collect();
        assert_eq!(
            keys,
            [
                ("torcs:forza", "cov:3"),
                ("torcs:forza", "cov:300"),
                ("torcs:wheel-2", "cov:3"),
                ("torcs:wheel-2", "cov:300")
            ]
        );
        for d in drives {
            let rep = &d["report"];
            assert_eq!(rep["trigger"], d["trigger"]);
            assert!(rep["time"].as_f64().unwrap() <= 4.01);
            let st = &d["stats"];
            let f = |v: &serde_json::Value| v.as_f64().unwrap();
            let line = format!(
                "{name},{},{},{},{},{},{},{:.6},{},{},{},{},{:.4}",
                f(&r["setting"]["kl_weight"]),
                f(&r["setting"]["prior_std"]),
                f(&r["setting"]["posterior_std_init"]),
                r["setting"]["every"],
                r["setting"]["epochs"],
                r["rows"],
                f(&r["history"]["best_val_loss"]),
                d["track"].as_str().unwrap(),
                d["trigger"].as_str().unwrap(),
                rep["completed"],
                rep["handover_count"],
                rep["autonomy_share_distance"].as_f64().unwrap(),
            );
            assert!(csv.contains(&line), "sweep.csv lacks {line}\n{csv}");
            // The tick counts split the drive: straights and hairpins are
            // disjoint parts of it.
            let ticks = rep["ticks"].as_u64().unwrap();
            let parts = st["ticks_straight"].as_u64().unwrap() + st["ticks_hairpin"].as_u64().unwrap();
            assert!(parts <= ticks + 1, "{parts} of {ticks}");
            let row = format!(
                "| {name} | {} | {} | {} | {} | {:.3} |",
                d["track"].as_str().unwrap(),
                d["trigger"].as_str().unwrap(),
                if rep["completed"].as_bool().unwrap() { "yes" } else { "no" },
                rep["handover_count"],
                rep["autonomy_share_distance"].as_f64().unwrap()
            );
            assert!(readme.contains(&row), "README lacks {row}");
        }
    }
    assert!(readme.contains("## The answer"));
    sweep(&config, &b);
    for f in ["sweep.csv", "sweep.json", "README.md"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between two runs with the same seed"
        );
    }
}

#[test]
fn a_bad_sweep_config_is_refused_naming_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("bad.toml");
    std::fs::write(&config, "[grid]\nkl_weight = []\n").unwrap();
    let o = run(&["reproduce", "--sweep", config.to_str().unwrap(), "--out", dir.path().join("o").to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("grid.kl_weight is empty"));
    std::fs::write(&config, "[grid]\nkl_weight = [-1.0]\n").unwrap();
    let o = run(&["reproduce", "--sweep", config.to_str().unwrap(), "--out", dir.path().join("o").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("kl_weight"), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(&config, "colour = 3\n").unwrap();
    let o = run(&["reproduce", "--sweep", config.to_str().unwrap(), "--out", dir.path().join("o").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("colour"));
    let o = run(&["reproduce", "--sweep", config.to_str().unwrap(), "--quick"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--sweep takes"));
}
