//! DAgger on a project track: the mixed policy's data, the expert's labels,
//! the aggregate growing each iteration, the network getting better, and
//! the options refused with their names.

use std::collections::BTreeMap;
use std::path::Path;

use bayesteer::collect::{CollectJob, Learner, PerturbParams, collect, collect_with};
use bayesteer::dagger::{DaggerJob, DaggerStart, IterationRow, dagger};
use bayesteer_bnn::{Kind, Model, TrainConfig};
use bayesteer_log::{Dataset, read_dataset};

/// One lap of oakfield at 50 mph, every 20th tick.
fn lap(out: &Path) -> CollectJob {
    CollectJob {
        track: "oakfield".into(),
        speeds_mph: vec![50.0],
        every: 20,
        out: out.to_path_buf(),
        ..CollectJob::default()
    }
}

#[test]
fn beta_one_is_plain_imitation_and_labels_are_the_experts() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.mcap");
    collect(&lap(&plain), &mut |_| {}).unwrap();
    // The learner never gets the wheel: the same states, the same labels.
    let mixed = dir.path().join("mixed.mcap");
    let mut wheel = |_: &[f32]| -> anyhow::Result<f64> { Ok(1.0) };
    let learner = Learner {
        steer: &mut wheel,
        beta: 1.0,
        seed: 7,
    };
    collect_with(&lap(&mixed), Some(learner), &BTreeMap::new(), &mut |_| {}).unwrap();
    let (a, b) = (
        read_dataset(&[plain]).unwrap(),
        read_dataset(&[mixed]).unwrap(),
    );
    assert!(a.rows() > 100);
    assert_eq!(a.inputs, b.inputs);
    assert_eq!(a.targets, b.targets);
}

/// `job`'s laps driven by a learner that always steers `steer`, the
/// expert mixed in at `beta`; the dataset they make.
fn mixed_laps(job: &CollectJob, steer: f64, beta: f64) -> Dataset {
    let mut learner_steer = |_: &[f32]| -> anyhow::Result<f64> { Ok(steer) };
    let learner = Learner {
        steer: &mut learner_steer,
        beta,
        seed: 1,
    };
    collect_with(job, Some(learner), &BTreeMap::new(), &mut |_| {}).unwrap();
    read_dataset(std::slice::from_ref(&job.out)).unwrap()
}

#[test]
fn the_expert_labels_the_states_a_bad_learner_drives_into() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drift.mcap");
    // A learner that always steers a little left: the car drifts left, and
    // the expert's label says steer right wherever the car is left of the
    // centre line.
    let job = CollectJob {
        time_per_lap_s: 20.0,
        ..lap(&out)
    };
    let d = mixed_laps(&job, 0.05, 0.0);
    assert!(d.rows() > 20, "{} rows", d.rows());
    assert!(
        d.targets.iter().any(|&t| t < -0.02),
        "no correcting label in {:?}",
        &d.targets[..20]
    );
    assert!(d.targets.iter().all(|&t| t != 0.05));
}

#[test]
fn a_mixed_policys_laps_are_nudged_when_asked_and_the_nudges_not_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, perturb: Option<PerturbParams>| {
        let job = CollectJob {
            every: 1,
            perturb,
            ..lap(&dir.path().join(name))
        };
        mixed_laps(&job, 0.0, 0.5)
    };
    let plain = run("plain.mcap", None);
    let nudged = run(
        "nudged.mcap",
        Some(PerturbParams {
            interval_m: 100.0,
            ..PerturbParams::default()
        }),
    );
    // The nudges' own ticks are left out, the recovery after them kept.
    assert!(
        nudged.rows() < plain.rows(),
        "{} nudged rows, {} plain",
        nudged.rows(),
        plain.rows()
    );
    assert!(nudged.rows() > plain.rows() / 2);
}

fn small_job(out: &Path, iterations: u32) -> DaggerJob {
    DaggerJob {
        collect: CollectJob {
            track: "oakfield".into(),
            speeds_mph: vec![50.0],
            every: 20,
            ..CollectJob::default()
        },
        iterations,
        beta_decay: 0.5,
        kind: Kind::Dnn,
        hidden: vec![32, 16],
        train: TrainConfig {
            epochs: 60,
            patience: 0,
            ..TrainConfig::default()
        },
        samples: 1,
        eval_speed_mph: 50.0,
        out: out.to_path_buf(),
        ..DaggerJob::default()
    }
}

#[test]
fn dagger_aggregates_the_visited_states_and_drives_closer_to_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dagger");
    let outcome = dagger(&small_job(&out, 3), &mut |_| {}).unwrap();
    let rows = &outcome.rows;
    assert_eq!(rows.len(), 3);
    let mut total = 0;
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.iteration as usize, i);
        assert!(r.new_rows > 0);
        total += r.new_rows;
        assert_eq!(r.rows, total, "iteration {i} trains on all data so far");
        let d = read_dataset(std::slice::from_ref(&r.dataset)).unwrap();
        assert_eq!(d.rows() as u64, r.new_rows);
        assert!(r.model.exists());
    }
    assert_eq!(rows[0].beta, 1.0);
    assert_eq!((rows[1].beta, rows[2].beta), (0.5, 0.25));
    let csv = std::fs::read_to_string(&outcome.csv).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(
        rows[2].mean_abs_track_pos < rows[0].mean_abs_track_pos,
        "iteration 2 {} vs 0 {}",
        rows[2].mean_abs_track_pos,
        rows[0].mean_abs_track_pos
    );
    // Nothing is overwritten without force.
    let e = dagger(&small_job(&out, 3), &mut |_| {}).unwrap_err();
    assert!(format!("{e:#}").contains("exists"), "{e:#}");
    assert!(rows[0].model.exists());
}

#[test]
fn bad_options_are_refused_by_name_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bad");
    let cases: Vec<(DaggerJob, &str)> = vec![
        (small_job(&out, 0), "iterations"),
        (
            DaggerJob {
                beta_decay: 1.5,
                ..small_job(&out, 2)
            },
            "beta_decay",
        ),
        (
            DaggerJob {
                beta: Some(vec![-0.1]),
                ..small_job(&out, 2)
            },
            "beta",
        ),
        (
            DaggerJob {
                beta: Some(vec![0.5, 0.5]),
                ..small_job(&out, 2)
            },
            "one value per iteration",
        ),
        (
            DaggerJob {
                collect: CollectJob {
                    width_scales: vec![0.0],
                    ..small_job(&out, 2).collect
                },
                ..small_job(&out, 2)
            },
            "width_scale",
        ),
        (
            DaggerJob {
                collect: CollectJob {
                    track: "oakfield,nowhere-ring".into(),
                    ..small_job(&out, 2).collect
                },
                ..small_job(&out, 2)
            },
            "nowhere-ring",
        ),
    ];
    for (job, says) in cases {
        let e = format!("{:#}", dagger(&job, &mut |_| {}).unwrap_err());
        assert!(e.contains(says), "expected {says:?} in {e}");
        assert!(!out.exists(), "{says}: nothing may be written");
    }
}

/// The first epoch's validation loss of iteration `i` (its loss.csv).
fn first_val_loss(out: &Path, i: u32) -> f64 {
    let csv = std::fs::read_to_string(out.join(format!("iter-{i}/model.loss.csv"))).unwrap();
    let line = csv.lines().nth(1).expect("an epoch");
    line.split(',').nth(2).unwrap().parse().unwrap()
}

#[test]
fn a_warm_started_iteration_begins_where_the_previous_one_ended() {
    let dir = tempfile::tempdir().unwrap();
    let job = |name: &str, warm_start: bool| DaggerJob {
        warm_start,
        kind: Kind::Bnn,
        samples: 4,
        train: TrainConfig {
            epochs: 20,
            patience: 0,
            prior_std: 0.1,
            ..TrainConfig::default()
        },
        ..small_job(&dir.path().join(name), 2)
    };
    let warm = dagger(&job("warm", true), &mut |_| {}).unwrap();
    dagger(&job("fresh", false), &mut |_| {}).unwrap();
    let best0 = warm.rows[0].val_loss;
    let warm1 = first_val_loss(&dir.path().join("warm"), 1);
    let fresh1 = first_val_loss(&dir.path().join("fresh"), 1);
    eprintln!("iteration 0 best {best0}, iteration 1 first epoch: warm {warm1}, fresh {fresh1}");
    // Iteration 1 starts at iteration 0's fit (its validation split holds
    // the new, harder states too), far below where a fresh init starts.
    assert!(
        warm1 - best0 < 0.25 * (fresh1 - best0),
        "iteration 0 best {best0}, iteration 1 first epoch: warm {warm1}, fresh {fresh1}"
    );
    // Same seed, the same model: every parameter and metadata entry (the
    // safetensors header's key order is not fixed, so not the file bytes).
    let again = dagger(&job("again", true), &mut |_| {}).unwrap();
    let strip = |r: &IterationRow| IterationRow {
        model: Default::default(),
        dataset: Default::default(),
        ..r.clone()
    };
    for (a, b) in warm.rows.iter().zip(&again.rows) {
        let (ma, mb) = (
            Model::load(&a.model).unwrap(),
            Model::load(&b.model).unwrap(),
        );
        assert!(ma == mb, "iteration {}: the models differ", a.iteration);
        assert_eq!(strip(a), strip(b));
    }
}

#[test]
fn an_iteration_0_made_before_gives_the_same_later_iterations_and_is_not_made_again() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dagger(&small_job(&dir.path().join("whole"), 2), &mut |_| {}).unwrap();
    let start = DaggerStart {
        data: whole.rows[0].dataset.clone(),
        model: whole.rows[0].model.clone(),
    };
    let out = dir.path().join("started");
    let job = DaggerJob {
        start: Some(start.clone()),
        ..small_job(&out, 2)
    };
    let started = dagger(&job, &mut |_| {}).unwrap();
    assert!(!out.join("iter-0").exists(), "iteration 0 made again");
    assert!(started.histories[0].is_none() && started.histories[1].is_some());
    // its row is the given network's, its files the given ones
    assert_eq!(started.rows[0].dataset, start.data);
    assert_eq!(started.rows[0].model, start.model);
    let strip = |r: &IterationRow| IterationRow {
        model: Default::default(),
        dataset: Default::default(),
        ..r.clone()
    };
    for (a, b) in whole.rows.iter().zip(&started.rows) {
        assert_eq!(strip(a), strip(b));
    }
    let (a, b) = (
        Model::load(&whole.rows[1].model).unwrap(),
        Model::load(&started.rows[1].model).unwrap(),
    );
    assert!(a == b, "iteration 1's network differs");

    // a start of another shape, or a network of other data, is refused by name
    let other = DaggerJob {
        hidden: vec![8],
        start: Some(start.clone()),
        ..small_job(&dir.path().join("other"), 2)
    };
    let e = format!("{:#}", dagger(&other, &mut |_| {}).unwrap_err());
    assert!(
        e.contains("start.model") && e.contains("hidden sizes"),
        "{e}"
    );
    let elsewhere = dir.path().join("elsewhere.mcap");
    collect(
        &CollectJob {
            track: "longmere".into(),
            ..lap(&elsewhere)
        },
        &mut |_| {},
    )
    .unwrap();
    let mismatched = DaggerJob {
        start: Some(DaggerStart {
            data: elsewhere,
            model: start.model.clone(),
        }),
        ..small_job(&dir.path().join("mismatched"), 2)
    };
    let e = format!("{:#}", dagger(&mismatched, &mut |_| {}).unwrap_err());
    assert!(e.contains("trained on") && e.contains("start.data"), "{e}");
    assert!(!dir.path().join("mismatched").exists());
}
