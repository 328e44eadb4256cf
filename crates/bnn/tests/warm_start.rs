//! Warm starts (`train_from`): training resumes from a trained model's
//! weights and standardisation for every kind, same seed gives the same
//! bytes, and a model that does not fit the data or the configuration is a
//! clear error.

mod common;

use bayesteer_bnn::{BnnError, History, Kind, Model, TrainConfig, train, train_from};

const SIZES: [usize; 4] = [4, 16, 8, 1];

fn config(kind: Kind, epochs: usize, learning_rate: f64) -> TrainConfig {
    TrainConfig {
        epochs,
        patience: 0,
        batch_size: 32,
        learning_rate,
        seed: 9,
        members: if kind == Kind::Ensemble { 3 } else { 5 },
        ..Default::default()
    }
}

fn fresh(kind: Kind, rows: usize, epochs: usize) -> (Model, History) {
    let (x, y) = common::multi_data(rows, 4);
    train(
        &x,
        4,
        &y,
        kind,
        &SIZES,
        &config(kind, epochs, 1e-2),
        &mut |_| true,
    )
    .unwrap()
}

fn warm(start: &Model, rows: usize, epochs: usize, lr: f64) -> (Model, History) {
    let (x, y) = common::multi_data(rows, 4);
    let cfg = config(start.kind(), epochs, lr);
    train_from(&x, 4, &y, start, &cfg, &mut |_| true).unwrap()
}

#[test]
fn a_warm_start_begins_at_the_start_models_validation_loss_for_every_kind() {
    for kind in Kind::ALL {
        let (start, h0) = fresh(kind, 300, 40);
        // a learning rate of ~0 leaves the start weights: the first epoch's
        // validation loss (same data, same split) is the start's best
        let (_, still) = warm(&start, 300, 1, 1e-12);
        let v = still.epochs[0].val_loss;
        assert!(
            (v - h0.best_val_loss).abs() <= 1e-4 * h0.best_val_loss.abs().max(1.0),
            "{kind}: warm start at {v}, the start model's best {}",
            h0.best_val_loss
        );
        // on more data with a real learning rate the first epoch is still
        // far below a fresh init's first epoch
        let (_, fresh_h) = fresh(kind, 450, 1);
        let (_, warm_h) = warm(&start, 450, 1, 1e-2);
        let (w, f) = (warm_h.epochs[0].val_loss, fresh_h.epochs[0].val_loss);
        assert!(
            w < f - 0.5 * (f - h0.best_val_loss).abs(),
            "{kind}: warm first epoch {w}, fresh first epoch {f}, start best {}",
            h0.best_val_loss
        );
    }
}

#[test]
fn a_warm_start_keeps_the_start_models_standardisation_and_shape() {
    let (start, _) = fresh(Kind::Bnn, 300, 5);
    let (m, _) = warm(&start, 450, 2, 1e-2);
    assert_eq!(m.standardiser(), start.standardiser());
    assert_eq!(m.layer_sizes(), start.layer_sizes());
    assert_eq!(m.kind(), Kind::Bnn);
}

#[test]
fn same_start_and_seed_give_the_same_bytes() {
    for kind in [Kind::Bnn, Kind::Ensemble] {
        let (start, _) = fresh(kind, 300, 5);
        let q = [5.5, 4.0, 6.0, 3.0];
        let draw = |m: &Model| -> Vec<u32> {
            m.predict(&q, 8, 3)
                .unwrap()
                .samples
                .iter()
                .map(|v| v.to_bits())
                .collect()
        };
        let (a, ha) = warm(&start, 450, 3, 1e-2);
        let (b, hb) = warm(&start, 450, 3, 1e-2);
        assert_eq!(draw(&a), draw(&b), "{kind}");
        assert_eq!(ha.best_val_loss.to_bits(), hb.best_val_loss.to_bits());
        assert_ne!(draw(&a), draw(&start), "{kind}: training moved nothing");
    }
}

#[test]
fn a_start_model_that_does_not_fit_is_a_clear_error() {
    let (start, _) = fresh(Kind::Dnn, 300, 2);
    let (x, y) = common::multi_data(100, 5);
    let cfg = config(Kind::Dnn, 1, 1e-2);
    let e = train_from(&x, 5, &y, &start, &cfg, &mut |_| true).unwrap_err();
    assert!(matches!(e, BnnError::WarmStart(_)), "{e}");
    assert!(e.to_string().contains("4 inputs"), "{e}");

    let (ens, _) = fresh(Kind::Ensemble, 300, 2);
    let (x, y) = common::multi_data(100, 4);
    let cfg = TrainConfig {
        members: 4,
        ..config(Kind::Ensemble, 1, 1e-2)
    };
    let e = train_from(&x, 4, &y, &ens, &cfg, &mut |_| true).unwrap_err();
    assert!(
        matches!(e, BnnError::WarmStart(_)) && e.to_string().contains("`members`"),
        "{e}"
    );
}
