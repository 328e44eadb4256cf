//! Model files of every kind: round trip, the official layout of the
//! ensemble's and dropout's tensors, a file of one kind loaded as another
//! is a clear error, and a truncated or corrupted file of each kind is
//! refused without a panic; the same model saved twice is the same bytes.

use crate::common;

use std::path::Path;

use bayesteer_bnn::{BnnError, Kind, Model, ModelMetadata, TrainConfig, train};
use serde_json::json;

fn meta() -> ModelMetadata {
    ModelMetadata {
        sensor_config: json!({"angles_deg": [-90, 0, 90]}),
        train_config: serde_json::to_value(TrainConfig::default()).unwrap(),
        seed: 1,
        epochs_run: 2,
        best_val_loss: 0.5,
        program_version: "test".into(),
        train_tracks: Vec::new(),
        calibration: None,
        risk: None,
    }
}

/// A small model of `kind` (3 ensemble members, dropout 0.2).
fn model(kind: Kind) -> Model {
    let (x, y) = common::multi_data(200, 4);
    let cfg = TrainConfig {
        epochs: 2,
        batch_size: 32,
        members: 3,
        dropout_rate: 0.2,
        novelty_subsample: 50,
        ..Default::default()
    };
    train(&x, 4, &y, kind, &[4, 8, 6, 1], &cfg, &mut |_| true)
        .unwrap()
        .0
}

fn saved(kind: Kind, dir: &Path) -> (Model, std::path::PathBuf) {
    let m = model(kind);
    let path = dir.join(format!("{kind}.safetensors"));
    m.save(&path, &meta(), false).unwrap();
    (m, path)
}

#[test]
fn the_same_model_saved_again_is_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    for kind in Kind::ALL {
        let (m, path) = saved(kind, dir.path());
        let first = std::fs::read(&path).unwrap();
        for i in 0..4 {
            let again = dir.path().join(format!("{kind}-{i}.safetensors"));
            m.save(&again, &meta(), false).unwrap();
            assert!(
                std::fs::read(&again).unwrap() == first,
                "{kind}: save {i} differs"
            );
        }
    }
}

#[test]
fn every_kind_round_trips_and_predicts_the_same() {
    let dir = tempfile::tempdir().unwrap();
    for kind in Kind::ALL {
        let (m, path) = saved(kind, dir.path());
        let (back, md) = Model::load_kind(&path, kind).unwrap();
        assert_eq!(back, m, "{kind}");
        assert_eq!(md, meta());
        assert_eq!(back.members(), if kind == Kind::Ensemble { 3 } else { 1 });
        assert!(back.novelty_stats().is_some());
        let x = [5.0f32, 4.0, 6.0, 5.5];
        assert_eq!(
            m.predict(&x, 10, 3).unwrap(),
            back.predict(&x, 10, 3).unwrap(),
            "{kind}"
        );
    }
}

#[test]
fn ensemble_and_dropout_tensors_are_named_as_documented() {
    let dir = tempfile::tempdir().unwrap();
    let (_, path) = saved(Kind::Ensemble, dir.path());
    let bytes = std::fs::read(&path).unwrap();
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    for m in 0..3 {
        for i in 0..3 {
            assert!(st.tensor(&format!("members.{m}.layers.{i}.weight")).is_ok());
            assert!(st.tensor(&format!("members.{m}.layers.{i}.bias")).is_ok());
        }
    }
    assert_eq!(st.tensor("novelty.scans").unwrap().shape(), &[50, 4]);
    let (_, md) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
    let md = md.metadata().clone().unwrap();
    assert_eq!(
        (md["kind"].as_str(), md["members"].as_str()),
        ("ensemble", "3")
    );
    let (_, path) = saved(Kind::Dropout, dir.path());
    let bytes = std::fs::read(&path).unwrap();
    let (_, md) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
    let md = md.metadata().clone().unwrap();
    assert_eq!(md["kind"], "dropout");
    assert!((md["dropout_rate"].parse::<f64>().unwrap() - 0.2).abs() < 1e-4);
}

#[test]
fn a_file_of_one_kind_loaded_as_another_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    for kind in Kind::ALL {
        let (_, path) = saved(kind, dir.path());
        for other in Kind::ALL.into_iter().filter(|&k| k != kind) {
            let e = Model::load_kind(&path, other).unwrap_err();
            assert!(matches!(e, BnnError::WrongKind { .. }), "{e}");
            let msg = e.to_string();
            assert!(
                msg.contains(kind.as_str()) && msg.contains(other.as_str()),
                "{msg}"
            );
        }
    }
}

#[test]
fn truncated_or_corrupted_files_of_each_kind_are_refused_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    for kind in Kind::ALL {
        let (_, path) = saved(kind, dir.path());
        let good = std::fs::read(&path).unwrap();
        let p = Path::new("bad.safetensors");
        // every cut of the header and a spread of cuts in the data
        let n = u64::from_le_bytes(good[..8].try_into().unwrap()) as usize;
        let cuts = (0..8 + n).chain((8 + n..good.len()).step_by(97));
        for cut in cuts {
            let e = Model::from_bytes(&good[..cut], p).unwrap_err();
            assert!(
                e.to_string().contains("bad.safetensors"),
                "{kind} cut {cut}: {e}"
            );
        }
        // bytes flipped in the header: an error or (inside a number's
        // digits or padding) a model, never a panic
        for at in (8..8 + n).step_by(3) {
            let mut c = good.clone();
            c[at] ^= 0x5A;
            let _ = Model::from_bytes(&c, p);
        }
        // the kind's own metadata made inconsistent
        let edit = |key: &str, value: &str| {
            let mut h: serde_json::Value = serde_json::from_slice(&good[8..8 + n]).unwrap();
            h["__metadata__"][key] = json!(value);
            let mut hs = serde_json::to_vec(&h).unwrap();
            while !hs.len().is_multiple_of(8) {
                hs.push(b' ');
            }
            let mut out = (hs.len() as u64).to_le_bytes().to_vec();
            out.extend(hs);
            out.extend(&good[8 + n..]);
            Model::from_bytes(&out, p).unwrap_err()
        };
        let e = edit("members", "1000000000000");
        assert!(
            matches!(&e, BnnError::Metadata { key, .. } if key == "members"),
            "{kind}: {e}"
        );
        let e = edit("dropout_rate", "1.5");
        assert!(
            matches!(&e, BnnError::Metadata { key, .. } if key == "dropout_rate"),
            "{kind}: {e}"
        );
        let e = edit(
            "novelty",
            r#"{"k": 5, "fit_rows": 10, "subsample_rows": 2}"#,
        );
        assert!(
            matches!(&e, BnnError::Metadata { key, .. } if key == "novelty"),
            "{kind}: {e}"
        );
    }
}
