//! Training: bit-identical results for any thread count, seeds, early
//! stopping with the best weights restored, the callback, and the errors
//! for bad datasets and configurations.

use crate::common;

use bayesteer_bnn::{BnnError, Kind, StopReason, TrainConfig, train};

fn run(kind: Kind, threads: usize, seed: u64) -> (Vec<f32>, Vec<f64>) {
    let (x, y) = common::multi_data(400, 4);
    let cfg = TrainConfig {
        epochs: 3,
        batch_size: 150,
        threads,
        seed,
        ..Default::default()
    };
    let (m, h) = train(&x, 4, &y, kind, &[4, 70, 9, 1], &cfg, &mut |_| true).unwrap();
    let p = m.predict(&[1.0, 2.0, 3.0, 4.0], 16, 5).unwrap();
    (
        p.samples,
        h.epochs
            .iter()
            .flat_map(|e| [e.train_loss, e.val_loss, e.kl])
            .collect(),
    )
}

#[test]
fn results_are_bit_identical_for_any_thread_count() {
    for kind in [Kind::Bnn, Kind::Dnn] {
        let one = run(kind, 1, 3);
        for t in [2, 3, 8] {
            let other = run(kind, t, 3);
            assert_eq!(
                one.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                other.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "{kind:?} threads {t}"
            );
            assert_eq!(
                one.1.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                other.1.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
    }
}

#[test]
fn same_seed_same_model_other_seed_other_model() {
    assert_eq!(run(Kind::Bnn, 1, 11), run(Kind::Bnn, 1, 11));
    assert_ne!(run(Kind::Bnn, 1, 11).0, run(Kind::Bnn, 1, 12).0);
}

#[test]
fn early_stopping_restores_the_best_epoch() {
    // a large learning rate makes the validation loss bounce
    let (x, y) = common::multi_data(300, 4);
    let cfg = TrainConfig {
        epochs: 200,
        patience: 3,
        batch_size: 16,
        learning_rate: 0.05,
        seed: 1,
        ..Default::default()
    };
    let (model, h) = train(&x, 4, &y, Kind::Dnn, &[4, 16, 1], &cfg, &mut |_| true).unwrap();
    assert_eq!(h.stop, StopReason::EarlyStopping);
    assert_eq!(h.epochs_run(), h.best_epoch + 1 + 3);
    let best = h
        .epochs
        .iter()
        .map(|e| e.val_loss)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(h.best_val_loss, best);
    assert_eq!(h.epochs[h.best_epoch].val_loss, best);
    // the restored model reproduces the best validation loss: recompute it
    // through a copy trained with epochs = best_epoch + 1 (same stream)
    let cfg2 = TrainConfig {
        epochs: h.best_epoch + 1,
        patience: 0,
        ..cfg
    };
    let (m2, _) = train(&x, 4, &y, Kind::Dnn, &[4, 16, 1], &cfg2, &mut |_| true).unwrap();
    let q = [0.5, 1.0, 2.0, 7.0];
    assert_eq!(
        model.predict(&q, 1, 0).unwrap().mean,
        m2.predict(&q, 1, 0).unwrap().mean
    );
}

#[test]
fn the_callback_can_stop_training() {
    let (x, y) = common::multi_data(100, 4);
    let cfg = TrainConfig {
        epochs: 50,
        batch_size: 32,
        ..Default::default()
    };
    let mut seen = 0;
    let (_, h) = train(&x, 4, &y, Kind::Bnn, &[4, 8, 1], &cfg, &mut |e| {
        seen += 1;
        e.epoch < 4
    })
    .unwrap();
    assert_eq!((seen, h.epochs_run(), h.stop), (5, 5, StopReason::Callback));
}

#[test]
fn bad_datasets_and_configs_are_clear_errors() {
    let cfg = TrainConfig {
        epochs: 1,
        ..Default::default()
    };
    let sizes = [2, 4, 1];
    let mut nop = |_: &_| true;
    let e = train(&[], 2, &[], Kind::Bnn, &sizes, &cfg, &mut nop).unwrap_err();
    assert!(matches!(e, BnnError::EmptyDataset), "{e}");

    let mut x = vec![1.0f32; 40];
    x[13] = f32::NAN;
    x[30] = f32::INFINITY;
    let mut y = vec![0.5f32; 20];
    y[2] = f32::NEG_INFINITY;
    let e = train(&x, 2, &y, Kind::Bnn, &sizes, &cfg, &mut nop).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(
            e,
            BnnError::NonFinite {
                count: 3,
                row: 2,
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("3 NaN or infinite") && msg.contains("row 2, target"),
        "{msg}"
    );

    let e = train(
        &[1.0, 2.0, 3.0, 4.0],
        2,
        &[0.0, 1.0],
        Kind::Dnn,
        &sizes,
        &cfg,
        &mut nop,
    )
    .unwrap_err();
    assert!(
        matches!(e, BnnError::TooSmallToSplit { rows: 2, .. }),
        "{e}"
    );

    let x = vec![1.0f32; 40];
    let y = vec![0.5f32; 20];
    let bad = TrainConfig {
        prior_std: -1.0,
        ..cfg.clone()
    };
    let e = train(&x, 2, &y, Kind::Bnn, &sizes, &bad, &mut nop).unwrap_err();
    assert!(e.to_string().contains("prior_std"), "{e}");
    let e = train(&x, 2, &y, Kind::Bnn, &[3, 4, 1], &cfg, &mut nop).unwrap_err();
    assert!(matches!(e, BnnError::LayerSizes { .. }), "{e}");
    let e = train(&x, 2, &y[..19], Kind::Bnn, &sizes, &cfg, &mut nop).unwrap_err();
    assert!(matches!(e, BnnError::DatasetShape(_)), "{e}");
}
