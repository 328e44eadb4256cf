//! Fuzzing the model-file loader: damaged or random bytes given to
//! `Model::from_bytes` give a model or an error, never a panic, and a model
//! that loads predicts without panicking. `PROPTEST_CASES` sets the count
//! (scripts/fuzz runs 100,000).

use crate::common;
use crate::fuzz_common;

use std::path::Path;
use std::sync::OnceLock;

use bayesteer_bnn::{Kind, Model, ModelMetadata, TrainConfig};
use fuzz_common::{mutated, noise};
use proptest::prelude::*;

/// A saved BNN and DNN, as bytes, made once.
fn seeds() -> &'static [Vec<u8>; 2] {
    static S: OnceLock<[Vec<u8>; 2]> = OnceLock::new();
    S.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let meta = ModelMetadata {
            sensor_config: serde_json::json!({"angles_deg": [-90, 0, 90, 45], "range": 200.0}),
            train_config: serde_json::to_value(TrainConfig::default()).unwrap(),
            seed: 1,
            epochs_run: 1,
            best_val_loss: 0.5,
            program_version: "fuzz".into(),
            train_tracks: Vec::new(),
            calibration: None,
            risk: None,
        };
        [Kind::Bnn, Kind::Dnn].map(|kind| {
            let p = dir.path().join(format!("{}.safetensors", kind.as_str()));
            common::small_model(kind, 1).save(&p, &meta, false).unwrap();
            std::fs::read(p).unwrap()
        })
    })
}

proptest! {
    #[test]
    fn damaged_model_files_never_panic(
        bytes in prop_oneof![
            4 => mutated(seeds()[0].clone()),
            4 => mutated(seeds()[1].clone()),
            1 => noise(512),
        ]
    ) {
        if let Ok((model, _)) = Model::from_bytes(&bytes, Path::new("fuzz.safetensors")) {
            let x = vec![1.0f32; model.n_inputs()];
            let _ = model.predict(&x, 4, 0);
        }
    }
}
