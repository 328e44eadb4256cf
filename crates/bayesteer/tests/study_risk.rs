//! A study with a failure-predictor model (`[models.NAME.risk]`): the study
//! trains its own model once, trains the predictor for it, drives `risk`
//! cells with it, and reuses both when resumed; bad risk sections (an
//! unknown or `risk` model named, a rollout track that is a study track,
//! a bad setting, two sources) are refused before anything runs, naming
//! the field.

use std::path::Path;

use bayesteer::study::{StudyConfig, StudyJob, study};

use crate::study_common;

/// The predictor's section for the tiny model `plain` (45 mph on its own
/// training track; the fixture-sized network leaves the expert's steering
/// by about 0.1 everywhere, so a tolerance of 0.3 and a 0.5 s horizon
/// leave ticks of both classes) and a controller on it.
fn risk_section() -> String {
    "\n[models.risky.risk]\nmodel = \"bnn\"\nspeeds_mph = [45.0]\nevery = 10\n\
     tolerance = 0.3\nhorizon_s = 0.5\nclassifier = { epochs = 15 }\n\n\
     [controller_defs.risky-risk]\nmodel = \"risky\"\ntrigger = \"risk:0.5:0.05\"\n"
        .to_string()
}

/// The shared tiny study on longmere with the risk controller and the
/// plain network alone, one repeat.
fn tiny_with(risk: &str) -> String {
    study_common::tiny("\"longmere\"", "\"risky-risk\", \"bnn-alone\"", 4.0)
        .replace("repeats = 2", "repeats = 1")
        + risk
}

fn run(text: &str, out: &Path, resume: bool, said: &mut Vec<String>) -> anyhow::Result<usize> {
    let job = StudyJob {
        config: StudyConfig::from_toml(text, "tiny-risk")?,
        out: out.to_path_buf(),
        jobs: 1,
        force: false,
        resume,
    };
    Ok(study(&job, &mut |line| said.push(line.to_string()))?.ran)
}

#[test]
fn a_study_trains_a_predictor_for_its_own_model_and_drives_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let mut said = Vec::new();
    assert_eq!(
        run(&tiny_with(&risk_section()), &out, false, &mut said).unwrap(),
        3
    );
    // The plain model is trained once, though both a controller and the
    // predictor need it.
    let trained = said
        .iter()
        .filter(|l| l.contains("models.bnn: training"))
        .count();
    assert_eq!(trained, 1, "{said:#?}");
    assert!(
        said.iter()
            .any(|l| l.contains("models.risky: a failure predictor for models.bnn"))
    );

    let load = |p: &Path| bayesteer_bnn::Model::load(p).unwrap();
    let (plain, plain_meta) = load(&out.join("models/bnn.safetensors"));
    let (risky, risky_meta) = load(&out.join("models/risky.safetensors"));
    assert!(
        plain == risky,
        "the predictor's model holds the plain network"
    );
    assert!(plain_meta.risk.is_none());
    let p = risky_meta
        .risk
        .as_ref()
        .expect("the risky model holds a predictor");
    assert_eq!(p.horizon_s, 0.5);
    assert!(out.join("models/risky.risk.json").is_file());

    // The cell resolved `risk:0.5:0.05` against that predictor.
    let cell = out.join("cells/nominal/longmere/risky-risk/r0");
    let job: serde_json::Value =
        serde_json::from_slice(&std::fs::read(cell.join("job.json")).unwrap()).unwrap();
    let want = format!("riskp:{}", p.threshold(0.05).unwrap());
    assert_eq!(job["supervisor"]["trigger"], want, "{job}");

    // Resuming trains nothing and writes neither model again.
    let before = std::fs::metadata(out.join("models/risky.safetensors"))
        .unwrap()
        .modified()
        .unwrap();
    let mut again = Vec::new();
    assert_eq!(
        run(&tiny_with(&risk_section()), &out, true, &mut again).unwrap(),
        0
    );
    assert!(
        !again
            .iter()
            .any(|l| l.contains("training") || l.contains("predictor")),
        "{again:#?}"
    );
    let after = std::fs::metadata(out.join("models/risky.safetensors"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after);
}

#[test]
fn bad_risk_models_are_refused_by_name_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let risk = risk_section();
    let cases = [
        (
            risk.replace("model = \"bnn\"", "model = \"nope\""),
            "models.risky.risk.model: `nope` is not a model of this study",
        ),
        (
            risk.replace("model = \"bnn\"", "model = \"risky\""),
            "models.risky.risk.model: `risky` is itself a `risk` model",
        ),
        (
            risk.replace("speeds_mph", "tracks = [\"longmere\"]\nspeeds_mph"),
            "models.risky.risk.tracks: `longmere` is also a track of this study",
        ),
        (
            risk.replace("horizon_s = 0.5", "horizon_s = -1.0"),
            "models.risky.risk: horizon_s must be a number > 0",
        ),
        (risk.replace("every = 10", "every = 10\nevry = 3"), "evry"),
        (
            risk.replace(
                "[models.risky.risk]",
                "[models.risky]\nfile = \"m.safetensors\"\n[models.risky.risk]",
            ),
            "only one of `file`, `train`, `dagger` and `risk`",
        ),
    ];
    for (i, (section, says)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("bad{i}"));
        let e = format!(
            "{:#}",
            run(&tiny_with(section), &out, false, &mut Vec::new()).expect_err(says)
        );
        assert!(e.contains(says), "expected {says:?} in {e}");
        assert!(!out.join("models").exists(), "{says}: a model was trained");
    }
}
