//! Training throughput on the paper's shape: one epoch over 8192 rows,
//! reported by criterion as elements (samples) per second, at batch 256 and
//! 1024 with one and two threads, BNN (L = 1). Validation is part of the
//! epoch (819 extra rows, forward only).

use std::hint::black_box;

use bayesteer_bnn::{Kind, TrainConfig, paper_layer_sizes, train};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let rows = 9102; // 8192 train + 910 validation
    let x: Vec<f32> = (0..rows * 19)
        .map(|i| ((i as f32) * 0.37).sin() * 20.0 + 30.0)
        .collect();
    let y: Vec<f32> = (0..rows).map(|i| ((i as f32) * 0.1).sin() * 0.5).collect();
    let sizes = paper_layer_sizes(19);
    let mut g = c.benchmark_group("train_epoch");
    g.sample_size(10);
    g.throughput(Throughput::Elements(8192));
    for batch in [256, 1024] {
        for threads in [1, 2] {
            let cfg = TrainConfig {
                epochs: 1,
                batch_size: batch,
                threads,
                ..Default::default()
            };
            g.bench_function(format!("bnn_batch{batch}_threads{threads}"), |b| {
                b.iter(|| {
                    black_box(
                        train(&x, 19, &y, Kind::Bnn, &sizes, &cfg, &mut |_| true)
                            .unwrap()
                            .1
                            .best_val_loss,
                    )
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
