//! Every TOML file in configs/ parses into the configuration it is for, so
//! the examples the README points at cannot rot.

use bayesteer::collect::CollectJob;
use bayesteer::reproduce::{self, TrackSet};
use bayesteer_bnn::{Kind, TrainConfig};

fn read(name: &str) -> String {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/");
    std::fs::read_to_string(format!("{p}{name}")).unwrap()
}

#[test]
fn collect_config_parses_and_validates() {
    let job: CollectJob = toml::from_str(&read("collect-forza.toml")).unwrap();
    assert_eq!(job.track, "torcs:forza");
    assert_eq!(job.speeds_mph, vec![40.0, 50.0, 60.0, 70.0]);
    job.validate().unwrap();
}

#[test]
fn train_config_parses_and_validates() {
    let cfg: TrainConfig = toml::from_str(&read("train-paper.toml")).unwrap();
    assert_eq!(cfg.prior_std, 0.1);
    cfg.validate().unwrap();
}

/// The file says `bayesteer reproduce` trains with it; reproduce builds its
/// settings in code, so the two must not drift apart.
#[test]
fn train_config_is_what_reproduce_trains_with() {
    let file: TrainConfig = toml::from_str(&read("train-paper.toml")).unwrap();
    let plan = reproduce::plan(TrackSet::Project, false, file.seed).unwrap();
    assert_eq!(
        plan.train, file,
        "reproduce's full plan differs from train-paper.toml"
    );
}

/// The study configs in configs/, each covered by the test below.
const STUDY_CONFIGS: [&str; 15] = [
    "study-dagger.toml",
    "study-default.toml",
    "study-estimators.toml",
    "study-faults.toml",
    "study-hand-back.toml",
    "study-perturbed.toml",
    "study-quick.toml",
    "study-risk-tracks.toml",
    "study-risk.toml",
    "study-sensor.toml",
    "study-spread-ovals.toml",
    "study-spread.toml",
    "study-takeover.toml",
    "study-varied.toml",
    "study-wide.toml",
];

/// The other configs, each covered by a test of this file.
const OTHER_CONFIGS: [&str; 3] = ["collect-forza.toml", "sweep-cov.toml", "train-paper.toml"];

#[test]
fn every_config_file_is_covered() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut known: Vec<&str> = STUDY_CONFIGS
        .iter()
        .chain(&OTHER_CONFIGS)
        .copied()
        .collect();
    known.sort();
    assert_eq!(names, known);
}

#[test]
fn study_configs_parse_and_validate() {
    for name in STUDY_CONFIGS {
        let c = bayesteer::study::config::StudyConfig::from_toml(&read(name), name).unwrap();
        c.validate().unwrap_or_else(|e| panic!("{name}: {e:#}"));
    }
}

/// The DAgger study compares the pure-imitation BNN and a DAgger BNN, both
/// trained on Forza only, alone and calibrated, on test tracks only, at
/// 60, 70 and 80 mph.
#[test]
fn dagger_study_compares_the_two_bnns_on_the_test_grid() {
    use bayesteer::study::{Grid, StudyConfig};
    let c = StudyConfig::from_toml(&read("study-dagger.toml"), "study-dagger.toml").unwrap();
    let plain = c.models["bnn"].train.as_ref().unwrap();
    let dagger = c.models["dagger"].dagger.as_ref().unwrap();
    assert_eq!((plain.kind, dagger.kind), (Kind::Bnn, Kind::Bnn));
    assert_eq!(
        (plain.track.as_str(), dagger.track.as_str()),
        ("torcs:forza", "torcs:forza")
    );
    assert!(dagger.iterations >= 2);
    assert!(
        c.tracks.iter().all(|t| Grid::of(t) == Grid::Test),
        "{:?}",
        c.tracks
    );
    for t in reproduce::PAPER_TESTS {
        assert!(c.tracks.iter().any(|x| x == t), "{t}");
    }
    assert_eq!(c.scenarios, ["nominal", "fast", "faster"]);
    for (name, model, calibrated) in [
        ("dagger-alone", "dagger", false),
        ("dagger-std", "dagger", true),
    ] {
        let d = &c.controller_defs[name];
        assert_eq!(d.model.as_deref(), Some(model));
        assert_eq!(d.trigger.starts_with("calibrated"), calibrated, "{name}");
        assert!(c.controllers.iter().any(|k| k == name));
    }
    for builtin in ["bnn-alone", "bnn-std"] {
        assert!(c.controllers.iter().any(|k| k == builtin));
    }
}

/// The CoV sweep's grid: one factor at a time around today's setting, on
/// the paper's tracks.
#[test]
fn sweep_config_parses_and_validates() {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/sweep-cov.toml");
    let c = reproduce::SweepConfig::load(std::path::Path::new(p)).unwrap();
    let s = c.settings();
    assert!(s[0].is_today(), "the baseline is today's setting");
    // Other settings with today's choices differ only in their epochs: the
    // grid holds reproduce's budget (150) beside the baseline's, and data
    // from every tick.
    assert!(
        s[1..]
            .iter()
            .all(|x| !x.is_today() || x.epochs != s[0].epochs)
    );
    assert!(s.iter().any(|x| x.is_today() && x.epochs == 150));
    assert!(s.iter().any(|x| x.every == 1));
    assert_eq!(c.train_track, reproduce::PAPER_TRAIN);
    assert_eq!(c.test_tracks, reproduce::PAPER_TESTS);
}

/// The README's table of the tracks each shipped model saw, built from
/// reproduce's plans and the study configs: what the README must say.
fn seen_tracks_table() -> String {
    use bayesteer::study::StudyConfig;
    let mut md = String::from(
        "| where | model | kind | trained by | training tracks |\n|---|---|---|---|---|\n",
    );
    for (set, flag) in [(TrackSet::Torcs, "torcs"), (TrackSet::Project, "project")] {
        let plan = reproduce::plan(set, false, 0).unwrap();
        let iterations = plan.dagger.iterations;
        for (model, kind, how) in [
            ("bnn", "bnn", "imitation".to_string()),
            ("dnn", "dnn", "imitation".to_string()),
            ("dagger", "bnn", format!("DAgger, {iterations} iterations")),
        ] {
            md.push_str(&format!(
                "| `reproduce --tracks {flag}` | {model} | {kind} | {how} | {} |\n",
                plan.train_track
            ));
        }
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("study-"))
        .collect();
    names.sort();
    for name in names {
        let c = StudyConfig::from_toml(&read(&name), &name).unwrap();
        for (model, src) in &c.models {
            let (kind, how, tracks) = match (&src.train, &src.dagger, &src.risk) {
                (Some(t), _, _) => (t.kind, "imitation".to_string(), t.tracks_label()),
                (None, Some(d), _) => (
                    d.kind,
                    format!("DAgger, {} iterations", d.iterations),
                    d.train_source().tracks_label(),
                ),
                // A predictor's model: the other model's network, and the
                // predictor's rollouts, which are training data too.
                (None, None, Some(r)) => {
                    let Some(t) = c.models.get(&r.model).and_then(|m| m.trained()) else {
                        continue;
                    };
                    let rollouts = if r.tracks.is_empty() {
                        t.tracks().join(", ")
                    } else {
                        r.tracks.join(", ")
                    };
                    (
                        t.kind,
                        format!("{}'s network + failure predictor", r.model),
                        format!("{} (predictor's rollouts: {rollouts})", t.tracks_label()),
                    )
                }
                (None, None, None) => continue,
            };
            md.push_str(&format!(
                "| `configs/{name}` | {model} | {kind} | {how} | {tracks} |\n"
            ));
        }
    }
    md
}

/// The README says which tracks each model saw, generated from the plans
/// and configs (this test prints the table to paste when they change).
#[test]
fn readme_says_which_tracks_each_model_saw() {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md");
    let readme = std::fs::read_to_string(p).unwrap();
    let (start, end) = ("<!-- seen-tracks: start -->\n", "<!-- seen-tracks: end -->");
    let a = readme.find(start).expect("the README's seen-tracks marker") + start.len();
    let b = readme[a..].find(end).expect("the end marker") + a;
    let want = seen_tracks_table();
    assert_eq!(
        &readme[a..b],
        want,
        "README.md's table of training tracks is out of date; paste:\n{want}"
    );
}
