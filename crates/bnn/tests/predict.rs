//! Prediction: the local reparameterisation agrees with weight sampling in
//! distribution, same seed gives the same samples, the batched form, the
//! DNN is deterministic, bad inputs are errors.

use crate::common;

use bayesteer_bnn::{BnnError, Kind, Prediction};
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

#[test]
fn local_reparameterisation_matches_weight_sampling() {
    let model = common::small_model(Kind::Bnn, 5);
    let n = 20_000;
    for x in [[5.0f32, 5.0, 5.0, 5.0], [9.0, 1.0, 4.0, 12.0]] {
        let local = model.predict(&x, n, 1).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let weights = model.predict_weight_sampling(&x, n, &mut rng).unwrap();
        assert!(local.std > 0.01, "the posterior has spread: {}", local.std);
        // MC standard errors: mean std/sqrt(n); std about std/sqrt(2n)
        let se_mean = local.std.max(weights.std) / (n as f32).sqrt();
        let se_std = local.std.max(weights.std) / (2.0 * n as f32).sqrt();
        assert!(
            (local.mean - weights.mean).abs() < 5.0 * se_mean * 2f32.sqrt(),
            "{local:?} vs {weights:?}"
        );
        assert!(
            (local.std - weights.std).abs() < 5.0 * se_std * 2f32.sqrt() + 1e-3 * local.std,
            "std {} vs {}",
            local.std,
            weights.std
        );
        // the 10% / 90% quantiles agree as well (shape, not only moments)
        let q = |p: &Prediction, f: f64| {
            let mut s = p.samples.clone();
            s.sort_by(f32::total_cmp);
            s[(f * n as f64) as usize]
        };
        for f in [0.1, 0.5, 0.9] {
            assert!(
                (q(&local, f) - q(&weights, f)).abs() < 0.05 * local.std + 4.0 * se_std * 3.0,
                "quantile {f}"
            );
        }
    }
}

#[test]
fn same_seed_same_samples_and_predictor_reuse() {
    let model = common::small_model(Kind::Bnn, 2);
    let x = [1.0f32, 2.0, 3.0, 4.0];
    let a = model.predict(&x, 30, 42).unwrap();
    assert_eq!(a, model.predict(&x, 30, 42).unwrap());
    assert_ne!(a.samples, model.predict(&x, 30, 43).unwrap().samples);
    let mut p = model.predictor(42);
    let mut out = Prediction::default();
    p.predict_into(&x, 30, &mut out).unwrap();
    assert_eq!(out, a);
    p.predict_into(&x, 30, &mut out).unwrap();
    assert_ne!(out.samples, a.samples, "the stream moves on");
    p.reseed(42);
    p.predict_into(&x, 30, &mut out).unwrap();
    assert_eq!(out, a);
    // the mean and std are those of the samples
    let m = a.samples.iter().sum::<f32>() / 30.0;
    assert!((a.mean - m).abs() < 1e-5);
}

#[test]
fn batched_prediction_gives_one_prediction_per_input() {
    let model = common::small_model(Kind::Bnn, 2);
    let xs = [
        1.0f32, 2.0, 3.0, 4.0, 9.0, 8.0, 7.0, 6.0, 1.0, 2.0, 3.0, 4.0,
    ];
    let mut p = model.predictor(3);
    let out = p.predict_batch(&xs, 3, 4000).unwrap();
    assert_eq!(out.len(), 3);
    let single = model.predict(&xs[..4], 4000, 9).unwrap();
    for o in [&out[0], &out[2]] {
        assert_eq!(o.samples.len(), 4000);
        assert!((o.mean - single.mean).abs() < 6.0 * single.std / 4000f32.sqrt() * 2f32.sqrt());
    }
    assert_ne!(
        out[0].samples, out[2].samples,
        "independent draws per input"
    );
    assert!((out[1].mean - out[0].mean).abs() > 1e-4);
}

#[test]
fn dnn_is_deterministic_and_matches_the_reference_path() {
    let model = common::small_model(Kind::Dnn, 3);
    let x = [3.0f32, 1.0, 4.0, 1.5];
    let a = model.predict(&x, 7, 1).unwrap();
    assert_eq!(a.std, 0.0);
    assert_eq!(a.samples, vec![a.mean; 7]);
    assert_eq!(a, model.predict(&x, 7, 99).unwrap());
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
    let r = model.predict_weight_sampling(&x, 7, &mut rng).unwrap();
    assert!((r.mean - a.mean).abs() < 1e-5);
    let b = model
        .predictor(0)
        .predict_batch(&[x, x].concat(), 2, 3)
        .unwrap();
    assert!((b[1].mean - a.mean).abs() < 1e-5);
}

#[test]
fn bad_prediction_inputs_are_errors() {
    let model = common::small_model(Kind::Bnn, 1);
    let mut p = model.predictor(0);
    assert!(matches!(
        p.predict(&[1.0, 2.0, 3.0], 10),
        Err(BnnError::PredictInput(_))
    ));
    assert!(matches!(
        p.predict(&[1.0, 2.0, 3.0, 4.0], 0),
        Err(BnnError::PredictInput(_))
    ));
    let e = p
        .predict(&[1.0, f32::NAN, 3.0, 4.0], 10)
        .unwrap_err()
        .to_string();
    assert!(e.contains("value 1"), "{e}");
    assert!(p.predict_batch(&[1.0; 7], 2, 3).is_err());
}
