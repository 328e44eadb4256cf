//! Training throughput on a real dataset: one epoch of the paper-shaped BNN
//! (L = 1) over 8,192 rows of the PID expert's Forza data, batch 256, one
//! thread, reported by criterion as samples per second (#16's target:
//! 150,000). Validation (910 more rows, forward only) is part of the epoch,
//! as in `bayesteer train`.
//!
//! The rows: `BAYESTEER_BENCH_DATA` names a dataset (.mcap, e.g. what
//! `bayesteer collect --track torcs:forza --every 5` writes); otherwise the
//! bench collects that dataset itself (about 5 s; Forza from
//! BAYESTEER_TORCS_DIR or ../shared/torcs, the project's training track
//! oakfield when neither has it). 9,102 rows are taken evenly spaced over
//! the whole dataset, so every speed of the collection is in the epoch.
//! crates/bnn's `train_epoch` bench is the same epoch on synthetic rows.

use std::hint::black_box;
use std::path::PathBuf;

use bayesteer::collect::{CollectJob, collect};
use bayesteer_bnn::{Kind, TrainConfig, paper_layer_sizes, train};
use bayesteer_log::{Dataset, read_dataset};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// Rows of one epoch: 8,192 to train on, 910 to validate.
const ROWS: usize = 9102;

/// Forza's track file, if TORCS's tracks are found.
fn forza() -> Option<String> {
    let rel = "tracks/road/forza/forza.xml";
    let dirs = [
        std::env::var("BAYESTEER_TORCS_DIR").ok().map(PathBuf::from),
        Some(PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/torcs"
        ))),
    ];
    dirs.into_iter()
        .flatten()
        .map(|d| d.join(rel))
        .find(|p| p.is_file())
        .map(|p| p.display().to_string())
}

/// The dataset named by `BAYESTEER_BENCH_DATA`, or one collected here.
fn dataset(dir: &tempfile::TempDir) -> Dataset {
    if let Some(path) = std::env::var_os("BAYESTEER_BENCH_DATA") {
        eprintln!("bench data: {}", PathBuf::from(&path).display());
        return read_dataset(&[PathBuf::from(path)]).expect("the dataset of BAYESTEER_BENCH_DATA");
    }
    let track = forza().unwrap_or_else(|| {
        eprintln!("Forza not found; collecting on the project track oakfield");
        "oakfield".into()
    });
    eprintln!("bench data: collected on {track} at 40-70 mph, every 5th tick");
    let out = dir.path().join("forza.mcap");
    let job = CollectJob {
        track,
        every: 5,
        out: out.clone(),
        ..CollectJob::default()
    };
    collect(&job, &mut |_| {}).expect("collecting the bench data");
    read_dataset(&[out]).expect("the collected dataset")
}

/// `ROWS` rows evenly spaced over `data`: inputs and targets.
fn spread_rows(data: &Dataset) -> (Vec<f32>, Vec<f32>) {
    let n = data.n_inputs;
    let rows = data.rows();
    assert!(
        rows >= ROWS,
        "the bench needs {ROWS} rows, the dataset has {rows}"
    );
    let (mut x, mut y) = (Vec::with_capacity(ROWS * n), Vec::with_capacity(ROWS));
    for i in 0..ROWS {
        let r = i * rows / ROWS;
        x.extend_from_slice(&data.inputs[r * n..(r + 1) * n]);
        y.push(data.targets[r]);
    }
    (x, y)
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let data = dataset(&dir);
    let (x, y) = spread_rows(&data);
    let n = data.n_inputs;
    let sizes = paper_layer_sizes(n);
    let cfg = TrainConfig {
        epochs: 1,
        batch_size: 256,
        threads: 1,
        prior_std: 0.1,
        ..TrainConfig::default()
    };
    let mut g = c.benchmark_group("train_epoch_forza");
    g.sample_size(10);
    g.throughput(Throughput::Elements(8192));
    g.bench_function("bnn_batch256_threads1", |b| {
        b.iter(|| {
            black_box(
                train(&x, n, &y, Kind::Bnn, &sizes, &cfg, &mut |_| true)
                    .expect("an epoch")
                    .1
                    .best_val_loss,
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
