//! Model files: round trip, overwrite protection, and a clear error (no
//! panic) for every kind of bad file.

use crate::common;

use std::path::Path;

use bayesteer_bnn::{BnnError, Kind, Model, ModelMetadata, TrainConfig};
use serde_json::json;

fn meta() -> ModelMetadata {
    ModelMetadata {
        sensor_config: json!({"angles_deg": [-90, 0, 90], "range_m": 200.0, "noise": null}),
        train_config: serde_json::to_value(TrainConfig::default()).unwrap(),
        seed: 9,
        epochs_run: 4,
        best_val_loss: 0.125,
        program_version: "0.1.0-test".into(),
        train_tracks: vec!["Forza".into()],
        calibration: None,
        risk: None,
    }
}

#[test]
fn round_trip_keeps_the_model_and_metadata_exactly() {
    let dir = tempfile::tempdir().unwrap();
    for kind in [Kind::Bnn, Kind::Dnn] {
        let model = common::small_model(kind, 2);
        let path = dir.path().join(format!("{}.safetensors", kind.as_str()));
        model.save(&path, &meta(), false).unwrap();
        let (back, m) = Model::load(&path).unwrap();
        assert_eq!(back, model);
        assert_eq!(m, meta());
        let x = [1.0f32, 2.0, 3.0, 4.0];
        assert_eq!(
            model.predict(&x, 20, 1).unwrap(),
            back.predict(&x, 20, 1).unwrap()
        );
    }
}

#[test]
fn tensors_and_metadata_are_named_as_documented() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    common::small_model(Kind::Bnn, 1)
        .save(&path, &meta(), false)
        .unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let mut names = st.names();
    names.sort();
    let mut want: Vec<String> = [
        "input_mean",
        "input_std",
        "novelty.mean",
        "novelty.inverse_cholesky",
        "novelty.scans",
    ]
    .map(String::from)
    .to_vec();
    for i in 0..3 {
        for t in ["weight_mu", "weight_rho", "bias_mu", "bias_rho"] {
            want.push(format!("layers.{i}.{t}"));
        }
    }
    want.sort();
    assert_eq!(names, want.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(st.tensor("layers.0.weight_mu").unwrap().shape(), &[4, 16]);
    let (_, md) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
    let md = md.metadata().clone().unwrap();
    assert_eq!(md["format"], "bayesteer-model");
    assert_eq!(md["kind"], "bnn");
    assert_eq!(md["layer_sizes"], "[4,16,8,1]");
    assert_eq!(md["members"], "1");
    assert_eq!(md["dropout_rate"], "0");
    for k in [
        "novelty",
        "prior",
        "noise_std",
        "input_standardisation",
        "sensor_config",
        "train_config",
        "seed",
        "epochs_run",
        "best_val_loss",
        "program_version",
        "train_tracks",
    ] {
        assert!(md.contains_key(k), "{k}");
    }
}

#[test]
fn existing_files_are_kept_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    std::fs::write(&path, b"precious").unwrap();
    let model = common::small_model(Kind::Dnn, 1);
    let e = model.save(&path, &meta(), false).unwrap_err();
    assert!(matches!(e, BnnError::FileExists { .. }), "{e}");
    assert_eq!(std::fs::read(&path).unwrap(), b"precious");
    model.save(&path, &meta(), true).unwrap();
    assert_eq!(Model::load(&path).unwrap().0, model);
    // no temporary files left behind
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// A valid saved BNN file's bytes.
fn good_bytes() -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    common::small_model(Kind::Bnn, 1)
        .save(&path, &meta(), false)
        .unwrap();
    std::fs::read(path).unwrap()
}

fn load(bytes: &[u8]) -> BnnError {
    Model::from_bytes(bytes, Path::new("bad.safetensors")).unwrap_err()
}

/// Rewrites the header JSON with `f` (keeping the data section).
fn edit_header(bytes: &[u8], f: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let mut h: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    f(&mut h);
    let mut hs = serde_json::to_vec(&h).unwrap();
    while !hs.len().is_multiple_of(8) {
        hs.push(b' ');
    }
    let mut out = (hs.len() as u64).to_le_bytes().to_vec();
    out.extend(hs);
    out.extend(&bytes[8 + n..]);
    out
}

#[test]
fn bad_files_are_clear_errors() {
    let good = good_bytes();
    assert!(Model::from_bytes(&good, Path::new("x")).is_ok());

    // truncated: data cut short, header cut short
    let e = load(&good[..good.len() - 10]);
    assert!(matches!(e, BnnError::Truncated { .. }), "{e}");
    let e = load(&good[..100]);
    assert!(matches!(e, BnnError::Truncated { .. }), "{e}");
    assert!(e.to_string().contains("bad.safetensors"));

    // corrupted header: bytes overwritten inside the JSON
    let mut c = good.clone();
    c[20..30].copy_from_slice(b"\"]]}}{{[[:");
    let e = load(&c);
    assert!(matches!(e, BnnError::CorruptHeader { .. }), "{e}");

    // not safetensors at all
    let e = load(b"epoch,train_loss,val_loss\n0,1.0,2.0\n");
    assert!(matches!(e, BnnError::NotSafetensors { .. }), "{e}");
    let e = load(b"tiny");
    assert!(matches!(e, BnnError::NotSafetensors { .. }), "{e}");

    // foreign safetensors file: valid, but not ours
    let data = [0u8; 8];
    let view =
        safetensors::tensor::TensorView::new(safetensors::Dtype::F32, vec![2], &data).unwrap();
    let foreign = safetensors::serialize([("w", view)], None).unwrap();
    let e = load(&foreign);
    assert!(matches!(e, BnnError::ForeignFile { .. }), "{e}");

    // missing tensor (a consistent file that simply lacks it)
    let st = safetensors::SafeTensors::deserialize(&good).unwrap();
    let (_, md) = safetensors::SafeTensors::read_metadata(&good).unwrap();
    let kept: Vec<_> = st
        .tensors()
        .into_iter()
        .filter(|(n, _)| n != "layers.1.bias_rho")
        .collect();
    let missing = safetensors::serialize(kept, md.metadata().clone()).unwrap();
    let e = load(&missing);
    assert!(
        matches!(&e, BnnError::MissingTensor { name, .. } if name == "layers.1.bias_rho"),
        "{e}"
    );

    // a shape that does not match the metadata
    let e = load(&edit_header(&good, |h| {
        h["__metadata__"]["layer_sizes"] = json!("[4,8,16,1]");
    }));
    assert!(
        matches!(&e, BnnError::TensorMismatch { name, .. } if name == "layers.0.weight_mu"),
        "{e}"
    );

    // malformed and missing metadata entries
    let e = load(&edit_header(&good, |h| {
        h["__metadata__"]["kind"] = json!("gp")
    }));
    assert!(
        matches!(&e, BnnError::Metadata { key, .. } if key == "kind"),
        "{e}"
    );
    let e = load(&edit_header(&good, |h| {
        h["__metadata__"]
            .as_object_mut()
            .unwrap()
            .remove("sensor_config");
    }));
    assert!(
        matches!(&e, BnnError::Metadata { key, .. } if key == "sensor_config"),
        "{e}"
    );

    // a missing file
    let e = Model::load(Path::new("/nonexistent/dir/m.safetensors")).unwrap_err();
    assert!(matches!(e, BnnError::Io { .. }), "{e}");
}

/// The stored calibration comes back exactly, and a file whose
/// `calibration` entry is not a usable one is refused naming the key.
#[test]
fn a_stored_calibration_round_trips_and_a_bad_one_is_named() {
    use bayesteer_bnn::{Calibration, Estimator, EstimatorCalibration};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.safetensors");
    let mut m = meta();
    m.calibration = Some(Calibration {
        signal: "TickMetrics.std".into(),
        val_rows: 5,
        seed: 3,
        estimators: vec![
            EstimatorCalibration::from_values(Estimator::Mc, 30, vec![0.3, 0.1, 0.2, 0.01, 0.5]),
            EstimatorCalibration::from_values(Estimator::Moments, 0, vec![0.1; 5]),
        ],
    });
    common::small_model(Kind::Bnn, 1)
        .save(&path, &m, false)
        .unwrap();
    let (_, back) = Model::load(&path).unwrap();
    assert_eq!(back, m);
    let mc = back
        .calibration
        .as_ref()
        .unwrap()
        .get(Estimator::Mc)
        .unwrap();
    assert_eq!(mc.sorted, [0.01, 0.1, 0.2, 0.3, 0.5]);
    assert_eq!(mc.threshold(0.2).unwrap(), 0.3);
    let good = std::fs::read(&path).unwrap();
    for bad in [
        r#"{"signal":"s","val_rows":2,"seed":0,"estimators":[{"estimator":"mc","samples":30,"sorted":[0.2,0.1]}]}"#,
        r#"{"signal":"s","val_rows":2,"seed":0,"estimators":[]}"#,
        r#"{"signal":"s","val_rows":2,"seed":0,"estimators":[{"estimator":"mc","samples":30,"sorted":[]}]}"#,
        "[1, 2]",
    ] {
        let edited = edit_header(&good, |h| {
            h["__metadata__"]["calibration"] = serde_json::Value::String(bad.into());
        });
        let e = load(&edited);
        assert!(
            matches!(&e, BnnError::Metadata { key, .. } if key == "calibration"),
            "{bad}: {e}"
        );
    }
}
