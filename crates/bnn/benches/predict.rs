//! Prediction speed of every estimator on the paper's shape (19 -> 256,
//! 128, 64, 32, 16 -> 1), one input per call, on a model trained on a real
//! dataset when `BAYESTEER_BENCH_MODELS` names a folder holding
//! `bnn.safetensors`, `dropout.safetensors` and `ensemble.safetensors`
//! (e.g. trained like `reproduce` does on a Forza dataset); otherwise on
//! models trained for one epoch on synthetic scans (a fallback: BNN speed
//! depends a little on the values, since the kernel skips units a ReLU
//! switched off in every sample of a block, see `packed_moments.rs`).
//!
//! The input is a training scan: the first row of the model's novelty
//! subsample, de-standardised. Benches: `predict_bnn_n{10,30,100}` (MC
//! with the local reparameterisation), `predict_moments` (one pass),
//! `predict_dropout_n30`, `predict_ensemble5` (or `ensembleM`),
//! `predict_dnn`, `novelty_mahalanobis` and `novelty_knn` (standardising
//! included).

use std::hint::black_box;
use std::path::PathBuf;

use bayesteer_bnn::{Estimator, Kind, Model, Prediction, TrainConfig, paper_layer_sizes, train};
use criterion::{Criterion, criterion_group, criterion_main};

fn synthetic(kind: Kind) -> Model {
    let rows = 256;
    let x: Vec<f32> = (0..rows * 19)
        .map(|i| ((i as f32) * 0.37).sin() * 20.0 + 30.0)
        .collect();
    let y: Vec<f32> = (0..rows).map(|i| ((i as f32) * 0.1).sin() * 0.5).collect();
    let cfg = TrainConfig {
        epochs: 1,
        ..Default::default()
    };
    train(&x, 19, &y, kind, &paper_layer_sizes(19), &cfg, &mut |_| {
        true
    })
    .unwrap()
    .0
}

/// The real model of `kind` from `BAYESTEER_BENCH_MODELS`, or a synthetic one.
fn model(kind: Kind) -> Model {
    if let Some(dir) = std::env::var_os("BAYESTEER_BENCH_MODELS") {
        let path = PathBuf::from(dir).join(format!("{kind}.safetensors"));
        if path.exists() {
            eprintln!("bench model: {}", path.display());
            return Model::load_kind(&path, kind).unwrap().0;
        }
    }
    eprintln!("bench model: synthetic {kind} (set BAYESTEER_BENCH_MODELS for a real one)");
    synthetic(kind)
}

/// A training scan of `m`, in raw units.
fn scan(m: &Model) -> Vec<f32> {
    let s = m.standardiser();
    let z = m.novelty_stats().unwrap().subsample_row(0).unwrap();
    z.iter()
        .zip(s.mean.iter().zip(&s.std))
        .map(|(z, (mu, sd))| z * sd + mu)
        .collect()
}

fn run(c: &mut Criterion, name: &str, m: &Model, estimator: Estimator, n: usize, x: &[f32]) {
    let mut p = m.predictor_with(1, estimator).unwrap();
    let mut out = Prediction::default();
    p.predict_into(x, n, &mut out).unwrap();
    c.bench_function(name, |b| {
        b.iter(|| {
            p.predict_into(black_box(x), n, &mut out).unwrap();
            black_box(out.std)
        })
    });
}

fn bench(c: &mut Criterion) {
    let bnn = model(Kind::Bnn);
    let x = scan(&bnn);
    for n in [10, 30, 100] {
        run(c, &format!("predict_bnn_n{n}"), &bnn, Estimator::Mc, n, &x);
    }
    run(c, "predict_moments", &bnn, Estimator::Moments, 1, &x);
    let dropout = model(Kind::Dropout);
    run(
        c,
        "predict_dropout_n30",
        &dropout,
        Estimator::Mc,
        30,
        &scan(&dropout),
    );
    let ens = model(Kind::Ensemble);
    let name = format!("predict_ensemble{}", ens.members());
    run(c, &name, &ens, Estimator::Mc, 1, &scan(&ens));
    let dnn = synthetic(Kind::Dnn);
    run(c, "predict_dnn", &dnn, Estimator::Mc, 1, &x);

    let nv = bnn.novelty_stats().unwrap();
    let s = bnn.standardiser();
    let (mut z, mut work, mut best) = (vec![0.0f32; 19], vec![0.0f32; 19], Vec::new());
    c.bench_function("novelty_mahalanobis", |b| {
        b.iter(|| {
            s.apply(black_box(&x), &mut z);
            black_box(nv.mahalanobis(&z, &mut work))
        })
    });
    c.bench_function("novelty_knn", |b| {
        b.iter(|| {
            s.apply(black_box(&x), &mut z);
            black_box(nv.knn(&z, &mut best))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
