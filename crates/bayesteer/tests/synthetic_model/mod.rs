//! A BNN trained for one epoch on synthetic 19-beam scans, for the tests
//! and benches that need a model to drive with but not one that drives
//! well: what counts is its shape (its speed, its spread), not its steering.
//! Shared by `tests/drive_takeover.rs` and `benches/drive_tick.rs`.

use bayesteer_bnn::{Kind, Model, ModelMetadata, TrainConfig, train};
use bayesteer_sim::lidar::LidarParams;

/// Beams of the default sensor, the model's inputs.
const BEAMS: usize = 19;

/// A BNN of `layer_sizes` (inputs first) trained for one epoch on `rows`
/// synthetic scans, with the default sensor recorded as its own.
pub fn synthetic_bnn(rows: usize, layer_sizes: &[usize]) -> (Model, ModelMetadata) {
    let inputs: Vec<f32> = (0..rows * BEAMS)
        .map(|i| ((i * 37 % 200) as f32) * 0.5)
        .collect();
    let targets: Vec<f32> = (0..rows).map(|i| ((i % 21) as f32 - 10.0) * 0.01).collect();
    let cfg = TrainConfig {
        epochs: 1,
        ..TrainConfig::default()
    };
    let (m, h) = train(
        &inputs,
        BEAMS,
        &targets,
        Kind::Bnn,
        layer_sizes,
        &cfg,
        &mut |_| true,
    )
    .expect("training the synthetic model");
    let sensor = serde_json::to_value(LidarParams::default()).expect("sensor JSON");
    (m, ModelMetadata::from_training(&cfg, &h, sensor))
}
