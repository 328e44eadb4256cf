//! Training checkpoints (`train_checkpointed`): a run killed after an epoch
//! and resumed from the checkpoint it left gives the same model and history
//! as a run never stopped, for every kind and for a warm start; a checkpoint
//! of another run, or a damaged one, is refused with an error naming it.

use crate::common;

use std::path::{Path, PathBuf};

use bayesteer_bnn::{
    BnnError, Checkpointing, History, Kind, Model, TrainConfig, train, train_checkpointed,
};

const SIZES: [usize; 4] = [4, 16, 8, 1];

fn config(kind: Kind) -> TrainConfig {
    TrainConfig {
        epochs: 9,
        patience: 0,
        batch_size: 32,
        learning_rate: 1e-2,
        seed: 5,
        members: 3,
        threads: 2,
        // bootstrap resamples for the ensemble: one more stream to restore
        bootstrap: kind == Kind::Ensemble,
        ..Default::default()
    }
}

fn run(
    kind: Kind,
    start: Option<&Model>,
    ck: &Checkpointing,
    on_epoch: &mut dyn FnMut(usize) -> bool,
) -> Result<(Model, History), BnnError> {
    let (x, y) = common::multi_data(400, 4);
    train_checkpointed(
        &x,
        4,
        &y,
        kind,
        &SIZES,
        &config(kind),
        start,
        ck,
        &mut |e| on_epoch(e.epoch),
    )
}

/// Copies the checkpoint files of `from` as a kill would leave them. An
/// ensemble's other members keep training meanwhile: a file listed may be
/// a temporary one renamed away (or replaced) before it is copied, which
/// is what a kill at that instant would leave too, so it is skipped.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        match std::fs::copy(e.path(), to.join(e.file_name())) {
            Ok(_) => {}
            Err(err) if err.kind() == std::io::ErrorKind::NotFound => {}
            Err(err) => panic!("copying {}: {err}", e.path().display()),
        }
    }
}

/// Trains `kind` to the end while copying the checkpoint folder as it
/// stands when epoch `kill_at` has finished (the state a kill then would
/// leave: epoch `kill_at - 1` saved); then resumes from the copy. Returns
/// (never stopped, resumed).
fn killed_and_resumed(
    kind: Kind,
    start: Option<&Model>,
    kill_at: usize,
) -> ((Model, History), (Model, History)) {
    let dir = tempfile::tempdir().unwrap();
    let live = Checkpointing {
        dir: dir.path().join("live"),
        resume: false,
    };
    let killed: PathBuf = dir.path().join("killed");
    let mut copied = false;
    let whole = run(kind, start, &live, &mut |epoch| {
        // an ensemble's members report in any order: copy at the first
        // report of `kill_at` from any of them
        if epoch == kill_at && !copied {
            copy_dir(&live.dir, &killed);
            copied = true;
        }
        true
    })
    .unwrap();
    assert!(copied, "{kind}: epoch {kill_at} never ran");
    let resumed = run(
        kind,
        start,
        &Checkpointing {
            dir: killed,
            resume: true,
        },
        &mut |epoch| {
            // (an ensemble's members were copied at different epochs)
            assert!(
                epoch >= kill_at || kind == Kind::Ensemble,
                "{kind}: epoch {epoch} rerun"
            );
            true
        },
    )
    .unwrap();
    (whole, resumed)
}

#[test]
fn a_killed_run_resumed_gives_the_same_model_for_every_kind() {
    for kind in Kind::ALL {
        let ((a, ha), (b, hb)) = killed_and_resumed(kind, None, 4);
        assert_eq!(a, b, "{kind}: resumed model differs");
        assert_eq!(ha, hb, "{kind}: resumed history differs");
        // and both are the plain `train`'s model
        let (x, y) = common::multi_data(400, 4);
        let (c, hc) = train(&x, 4, &y, kind, &SIZES, &config(kind), &mut |_| true).unwrap();
        assert_eq!(a, c, "{kind}: checkpointing changed the model");
        assert_eq!(ha, hc, "{kind}");
    }
}

#[test]
fn a_killed_warm_start_resumed_gives_the_same_model() {
    let (x, y) = common::multi_data(250, 4);
    let (start, _) = train(
        &x,
        4,
        &y,
        Kind::Bnn,
        &SIZES,
        &config(Kind::Bnn),
        &mut |_| true,
    )
    .unwrap();
    let ((a, ha), (b, hb)) = killed_and_resumed(Kind::Bnn, Some(&start), 3);
    assert_eq!(a, b);
    assert_eq!(ha, hb);
}

#[test]
fn a_finished_checkpoint_resumes_to_its_model_without_training() {
    let dir = tempfile::tempdir().unwrap();
    let ck = Checkpointing {
        dir: dir.path().join("c"),
        resume: false,
    };
    let (a, _) = run(Kind::Dnn, None, &ck, &mut |_| true).unwrap();
    let mut ran = 0;
    let resume = Checkpointing { resume: true, ..ck };
    let (b, _) = run(Kind::Dnn, None, &resume, &mut |_| {
        ran += 1;
        true
    })
    .unwrap();
    assert_eq!(a, b);
    assert_eq!(ran, 0, "a finished run trained again");
}

#[test]
fn a_checkpoint_of_another_run_or_a_damaged_one_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let ck = Checkpointing {
        dir: dir.path().join("c"),
        resume: false,
    };
    run(Kind::Bnn, None, &ck, &mut |e| e < 2).unwrap();
    let file = ck.file(0);
    assert!(file.is_file(), "no checkpoint at {}", file.display());
    // other data
    let (x, y) = common::multi_data(300, 4);
    let resume = Checkpointing {
        resume: true,
        ..ck.clone()
    };
    let other = train_checkpointed(
        &x,
        4,
        &y,
        Kind::Bnn,
        &SIZES,
        &config(Kind::Bnn),
        None,
        &resume,
        &mut |_| true,
    )
    .unwrap_err();
    assert!(
        matches!(other, BnnError::Checkpoint { .. }) && other.to_string().contains("other data"),
        "{other}"
    );
    assert!(
        other.to_string().contains("member-0.safetensors"),
        "{other}"
    );
    // other settings
    let cfg = TrainConfig {
        learning_rate: 2e-2,
        ..config(Kind::Bnn)
    };
    let (x, y) = common::multi_data(400, 4);
    let e = train_checkpointed(
        &x,
        4,
        &y,
        Kind::Bnn,
        &SIZES,
        &cfg,
        None,
        &resume,
        &mut |_| true,
    )
    .unwrap_err();
    assert!(e.to_string().contains("other data or settings"), "{e}");
    // damaged: cut in half, then garbage
    let bytes = std::fs::read(&file).unwrap();
    for damaged in [
        bytes[..bytes.len() / 2].to_vec(),
        b"not a checkpoint".to_vec(),
    ] {
        std::fs::write(&file, &damaged).unwrap();
        let e = run(Kind::Bnn, None, &resume, &mut |_| true).unwrap_err();
        assert!(matches!(e, BnnError::Checkpoint { .. }), "{e}");
    }
    // starting over (resume off) replaces it
    run(Kind::Bnn, None, &ck, &mut |_| true).unwrap();
    run(Kind::Bnn, None, &resume, &mut |_| true).unwrap();
}
