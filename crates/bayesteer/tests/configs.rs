//! Every TOML file in configs/ parses into the configuration it is for, so
//! the examples the README points at cannot rot.

use bayesteer::collect::CollectJob;
use bayesteer::reproduce::{self, TrackSet};
use bayesteer_bnn::TrainConfig;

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

#[test]
fn every_config_file_is_covered() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "collect-forza.toml",
            "study-default.toml",
            "study-faults.toml",
            "study-quick.toml",
            "study-takeover.toml",
            "sweep-cov.toml",
            "train-paper.toml"
        ]
    );
}

#[test]
fn study_configs_parse_and_validate() {
    for name in [
        "study-default.toml",
        "study-faults.toml",
        "study-quick.toml",
        "study-takeover.toml",
    ] {
        let c = bayesteer::study::config::StudyConfig::from_toml(&read(name), name).unwrap();
        c.validate().unwrap_or_else(|e| panic!("{name}: {e:#}"));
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
