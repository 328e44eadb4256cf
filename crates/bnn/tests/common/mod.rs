//! Shared helpers of the integration tests: small seeded datasets and
//! quickly trained models.

use bayesteer_bnn::{Kind, Model, TrainConfig, train};

/// A seeded 1-D regression set: x uniform in [-1, 1], y = sin(3x) + noise.
pub fn sine_data(rows: usize, seed: u64) -> (Vec<f32>, Vec<f32>) {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut unif = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let mut x = Vec::with_capacity(rows);
    let mut y = Vec::with_capacity(rows);
    for _ in 0..rows {
        let xv = 2.0 * unif() - 1.0;
        let noise = 0.05 * (unif() + unif() + unif() - 1.5) * 2.0;
        x.push(xv as f32);
        y.push(((3.0 * xv).sin() + noise) as f32);
    }
    (x, y)
}

/// A seeded multi-input set: `n_in` inputs, a smooth target.
pub fn multi_data(rows: usize, n_in: usize) -> (Vec<f32>, Vec<f32>) {
    let x: Vec<f32> = (0..rows * n_in)
        .map(|i| ((i as f32) * 0.618).sin() * 3.0 + 5.0)
        .collect();
    let y: Vec<f32> = (0..rows)
        .map(|r| (x[r * n_in] - 5.0) * 0.1 + ((x[r * n_in + 1] - 5.0) * 0.3).tanh())
        .collect();
    (x, y)
}

/// A small model trained for a few epochs.
pub fn small_model(kind: Kind, epochs: usize) -> Model {
    let (x, y) = multi_data(300, 4);
    let cfg = TrainConfig {
        epochs,
        batch_size: 32,
        seed: 9,
        ..Default::default()
    };
    train(&x, 4, &y, kind, &[4, 16, 8, 1], &cfg, &mut |_| true)
        .unwrap()
        .0
}
