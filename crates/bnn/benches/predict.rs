//! Prediction speed on the paper's shape (19 -> 256, 128, 64, 32, 16 -> 1):
//! one input, n MC samples with the local reparameterisation, and the DNN.
//! The model is trained for one epoch on synthetic scans. BNN speed
//! depends a little on the values: the kernel skips the units a ReLU
//! switched off in every sample of a block (see `packed_moments.rs`), so a
//! network with more units alive for this input is slower.

use std::hint::black_box;

use bayesteer_bnn::{Kind, Prediction, TrainConfig, paper_layer_sizes, train};
use criterion::{Criterion, criterion_group, criterion_main};

fn model(kind: Kind) -> bayesteer_bnn::Model {
    let rows = 64;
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

fn bench(c: &mut Criterion) {
    let x: Vec<f32> = (0..19).map(|i| 10.0 + i as f32).collect();
    let bnn = model(Kind::Bnn);
    for n in [10, 30, 100] {
        let mut p = bnn.predictor(1);
        let mut out = Prediction::default();
        p.predict_into(&x, n, &mut out).unwrap();
        c.bench_function(&format!("predict_bnn_n{n}"), |b| {
            b.iter(|| {
                p.predict_into(black_box(&x), n, &mut out).unwrap();
                black_box(out.std)
            })
        });
    }
    let dnn = model(Kind::Dnn);
    let mut p = dnn.predictor(1);
    let mut out = Prediction::default();
    p.predict_into(&x, 1, &mut out).unwrap();
    c.bench_function("predict_dnn", |b| {
        b.iter(|| {
            p.predict_into(black_box(&x), 1, &mut out).unwrap();
            black_box(out.mean)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
