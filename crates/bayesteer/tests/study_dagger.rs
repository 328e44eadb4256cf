//! A study with a DAgger model (`[models.NAME.dagger]`): the study trains
//! it into its models/ folder and drives cells with it, a rerun gives the
//! same model bytes, a resumed study reuses it, and its bad inputs (a test
//! track among its tracks, an unknown field, a bad schedule, two sources)
//! are refused before anything runs, naming the field.

use std::path::Path;

use bayesteer::study::{StudyConfig, StudyJob, study};

use crate::study_common;

/// The DAgger model (the tiny model's fields, two warm-started iterations)
/// and the controllers on it.
fn dagger_section() -> String {
    format!(
        "\n[models.dagger.dagger]\n{}iterations = 2\nwarm_start = true\n\n\
         [controller_defs.dagger-alone]\nmodel = \"dagger\"\ntrigger = \"never\"\n\n\
         [controller_defs.dagger-std]\nmodel = \"dagger\"\ntrigger = \"calibrated\"\n",
        study_common::TINY_MODEL_FIELDS
    )
}

/// The shared tiny study on longmere with the two DAgger controllers, one
/// repeat, and `dagger` as the DAgger model's section (the study's `bnn`
/// model is used by no controller, so never trained).
fn tiny_with(dagger: &str) -> String {
    study_common::tiny("\"longmere\"", "\"dagger-alone\", \"dagger-std\"", 6.0)
        .replace("repeats = 2", "repeats = 1")
        + dagger
}

fn tiny() -> String {
    tiny_with(&dagger_section())
}

fn run(text: &str, out: &Path, resume: bool) -> anyhow::Result<usize> {
    let job = StudyJob {
        config: StudyConfig::from_toml(text, "tiny-dagger")?,
        out: out.to_path_buf(),
        jobs: 1,
        force: false,
        resume,
    };
    Ok(study(&job, &mut |_| {})?.ran)
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_study_trains_its_dagger_model_drives_with_it_and_reuses_it() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    assert_eq!(run(&tiny(), &a, false).unwrap(), 3);
    let model = a.join("models/dagger.safetensors");
    let folder = a.join("models/dagger.dagger");
    // The last iteration's network is the study's model.
    assert_eq!(
        bytes(&model),
        bytes(&folder.join("iter-1/model.safetensors"))
    );
    let csv = String::from_utf8(bytes(&folder.join("dagger.csv"))).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let results: serde_json::Value =
        serde_json::from_slice(&bytes(&a.join("results.json"))).unwrap();
    let info = &results["models"][0];
    assert_eq!(info["name"], "dagger");
    assert_eq!(info["kind"], "bnn");
    assert_eq!(info["train_tracks"].as_array().unwrap().len(), 1, "{info}");
    // The calibrated controller resolved against the DAgger model's file.
    assert!(
        info["std_thresholds"]["mc:0.01"].as_f64().unwrap() > 0.0,
        "{info}"
    );
    for ctl in ["dagger-alone", "dagger-std"] {
        let report = a.join(format!("cells/nominal/longmere/{ctl}/r0/report.json"));
        assert!(report.is_file(), "{ctl}");
    }

    // Same seed, the same model (parameters and metadata; the safetensors
    // header's key order is not fixed).
    assert_eq!(run(&tiny(), &b, false).unwrap(), 3);
    let load = |p: &Path| bayesteer_bnn::Model::load(p).unwrap();
    assert!(load(&model) == load(&b.join("models/dagger.safetensors")));
    assert_eq!(bytes(&a.join("results.csv")), bytes(&b.join("results.csv")));

    // Resuming reuses the trained model (its file is not written again).
    let before = std::fs::metadata(&model).unwrap().modified().unwrap();
    assert_eq!(run(&tiny(), &a, true).unwrap(), 0);
    assert_eq!(
        std::fs::metadata(&model).unwrap().modified().unwrap(),
        before
    );
}

#[test]
fn bad_dagger_models_are_refused_by_name_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            tiny_with(
                &dagger_section().replace("track = \"oakfield\"", "track = \"oakfield,longmere\""),
            ),
            "models.dagger.dagger.track: `longmere` is also a test track",
        ),
        (
            tiny_with(
                &dagger_section()
                    .replace("warm_start = true", "warm_start = true\nwarm_stat = true"),
            ),
            "warm_stat",
        ),
        (
            tiny_with(&dagger_section().replace("iterations = 2", "iterations = 0")),
            "iterations must be at least 1",
        ),
        (
            tiny_with(&dagger_section().replace("iterations = 2", "iterations = 2\nbeta = [1.5]")),
            "beta must be in [0, 1]",
        ),
        (
            tiny_with(&dagger_section().replace("epochs = 3", "epochs = 0")),
            "models.dagger.dagger",
        ),
        (
            tiny_with(&dagger_section().replace(
                "[models.dagger.dagger]",
                "[models.dagger]\nfile = \"m.safetensors\"\n[models.dagger.dagger]",
            )),
            "only one of `file`, `train`, `dagger` and `risk`",
        ),
    ];
    for (i, (text, says)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("bad{i}"));
        let e = format!("{:#}", run(text, &out, false).expect_err(says));
        assert!(e.contains(says), "expected {says:?} in {e}");
        assert!(!out.join("models").exists(), "{says}: a model was trained");
    }
}
