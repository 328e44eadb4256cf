//! The seeded toy regression of the issue: the ELBO rises, the mean fits
//! the data (no KL-overweighting collapse to a constant), and the
//! predictive std is larger away from the training inputs than on them.

use crate::common;

use bayesteer_bnn::{Kind, TrainConfig, train};

#[test]
fn elbo_rises_and_std_grows_off_the_training_inputs() {
    let (x, y) = common::sine_data(600, 1);
    let cfg = TrainConfig {
        epochs: 300,
        patience: 0,
        batch_size: 64,
        learning_rate: 3e-3,
        seed: 4,
        ..Default::default()
    };
    let (model, hist) = train(&x, 1, &y, Kind::Bnn, &[1, 32, 32, 1], &cfg, &mut |_| true).unwrap();
    let first = hist.epochs[0].elbo;
    let last = hist.epochs.last().unwrap().elbo;
    assert!(
        last > first + 0.5,
        "ELBO per row did not rise: {first} -> {last}"
    );

    let mut p = model.predictor(7);
    // mean fits sin(3x) on the data (a KL weighted per minibatch instead of
    // once per epoch gives a near-constant output here)
    let mut sq = 0.0;
    let mut on_std = 0.0;
    let grid: Vec<f32> = (-8..=8).map(|i| i as f32 / 10.0).collect();
    for &xv in &grid {
        let pr = p.predict(&[xv], 200).unwrap();
        sq += (pr.mean - (3.0 * xv).sin()).powi(2);
        on_std += pr.std;
    }
    let mse = sq / grid.len() as f32;
    on_std /= grid.len() as f32;
    assert!(mse < 0.02, "mean does not fit the data: MSE {mse}");
    let mut off_std = 0.0;
    for xv in [-3.0f32, -2.5, 2.5, 3.0] {
        off_std += p.predict(&[xv], 200).unwrap().std / 4.0;
    }
    eprintln!(
        "ELBO {first:.3} -> {last:.3}; mean MSE {mse:.4}; std on data {on_std:.4}, off data {off_std:.4}"
    );
    assert!(
        off_std > 2.0 * on_std,
        "std off the data {off_std} is not clearly above on the data {on_std}"
    );
}

#[test]
fn epoch_loss_counts_the_kl_exactly_once() {
    // 300 training rows in batches of 32 = 10 minibatches: a KL counted per
    // minibatch would make the epoch loss exceed data + KL / N by 9 KL / N.
    let (x, y) = common::sine_data(334, 2);
    let cfg = TrainConfig {
        epochs: 1,
        batch_size: 32,
        learning_rate: 1e-9,
        seed: 1,
        ..Default::default()
    };
    let (_, h) = train(&x, 1, &y, Kind::Bnn, &[1, 16, 1], &cfg, &mut |_| true).unwrap();
    let e = h.epochs[0];
    let n = h.n_train as f64;
    assert_eq!(h.n_train, 301);
    let want = e.train_data_loss + e.kl / n;
    assert!(e.kl > 1.0, "the KL should be sizeable at init: {}", e.kl);
    assert!(
        (e.train_loss - want).abs() < 1e-6 * e.kl / n + 1e-9,
        "{} vs {want}",
        e.train_loss
    );
    // The reported ELBO (data term plus the KL of the validation pass) is
    // the negative of the objective the optimiser accumulated over the
    // minibatches: two computations of the KL that must agree.
    assert!(
        (e.elbo + e.train_loss).abs() < 1e-6 * e.kl / n + 1e-9,
        "ELBO {} vs epoch loss {}",
        e.elbo,
        e.train_loss
    );
}

#[test]
fn dnn_fits_and_predicts_deterministically() {
    let (x, y) = common::sine_data(600, 3);
    let cfg = TrainConfig {
        epochs: 200,
        batch_size: 64,
        learning_rate: 3e-3,
        seed: 2,
        ..Default::default()
    };
    let (model, hist) = train(&x, 1, &y, Kind::Dnn, &[1, 32, 32, 1], &cfg, &mut |_| true).unwrap();
    assert!(
        hist.best_val_loss < 0.01,
        "validation MSE {}",
        hist.best_val_loss
    );
    let p = model.predict(&[0.3], 5, 1).unwrap();
    assert_eq!(p.std, 0.0);
    assert!(p.samples.iter().all(|&s| s == p.mean));
    assert!((p.mean - 0.9f32.sin()).abs() < 0.15);
}
