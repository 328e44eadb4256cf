//! The estimators behind one `Predictor`: the ensemble's members differ and
//! its prediction is their average, moment propagation agrees with Monte
//! Carlo, MC dropout is seeded, the novelty score is 0 on a training scan
//! and grows as a scan moves away from the data.

use crate::common;

use bayesteer_bnn::{BnnError, Estimator, Kind, Model, Prediction, TrainConfig, train};

fn trained(kind: Kind) -> (Model, Vec<f32>, usize) {
    let (x, y) = common::multi_data(300, 4);
    let cfg = TrainConfig {
        epochs: 8,
        batch_size: 32,
        seed: 4,
        members: 4,
        dropout_rate: 0.2,
        ..Default::default()
    };
    let (m, h) = train(&x, 4, &y, kind, &[4, 16, 8, 1], &cfg, &mut |_| true).unwrap();
    (m, x, h.n_train)
}

const X: [[f32; 4]; 3] = [
    [5.0, 5.0, 5.0, 5.0],
    [7.5, 2.5, 4.0, 6.0],
    [3.0, 8.0, 6.5, 2.0],
];

#[test]
fn ensemble_members_differ_and_its_mean_is_their_average() {
    let (model, _, _) = trained(Kind::Ensemble);
    assert_eq!(model.members(), 4);
    let members: Vec<Model> = (0..4).map(|m| model.member(m).unwrap()).collect();
    assert!(model.member(4).is_none());
    for x in X {
        let p = model.predict(&x, 1, 0).unwrap();
        let each: Vec<f32> = members
            .iter()
            .map(|m| m.predict(&x, 1, 0).unwrap().mean)
            .collect();
        assert_eq!(p.samples.len(), 4);
        for (a, b) in p.samples.iter().zip(&each) {
            assert!((a - b).abs() < 1e-5, "member output {a} vs {b}");
        }
        let avg = each.iter().sum::<f32>() / 4.0;
        assert!((p.mean - avg).abs() < 1e-5, "{} vs {avg}", p.mean);
        for i in 0..4 {
            for j in 0..i {
                assert!(
                    (each[i] - each[j]).abs() > 1e-4,
                    "members {i} and {j} agree"
                );
            }
        }
        assert!(p.std > 0.0);
        let d = p.signals.disagreement.unwrap();
        assert!(
            (d - p.std * (3.0f32 / 4.0).sqrt()).abs() < 1e-5,
            "population std"
        );
        assert_eq!(p.signals.mutual_information, None);
    }
}

/// Moment propagation against 200 000 MC samples on a trained [4, 16, 8, 1]
/// BNN: the mean within 5 % of the predictive std, the std within 15 %
/// (two approximations: Gaussian ReLU outputs, uncorrelated units).
#[test]
fn moments_agree_with_monte_carlo_within_the_stated_tolerance() {
    let (model, _, _) = trained(Kind::Bnn);
    let mut mom = model.predictor_with(0, Estimator::Moments).unwrap();
    let mut mc = model.predictor(1);
    for x in X {
        let a = mom.predict(&x, 1).unwrap();
        let b = mc.predict(&x, 200_000).unwrap();
        assert!(a.samples.is_empty());
        eprintln!(
            "moments vs MC(200k) at {x:?}: mean {:.5} vs {:.5}, std {:.5} vs {:.5} ({:+.1} %)",
            a.mean,
            b.mean,
            a.std,
            b.std,
            100.0 * (a.std / b.std - 1.0)
        );
        assert!(b.std > 1e-3, "spread to compare: {}", b.std);
        assert!(
            (a.mean - b.mean).abs() < 0.05 * b.std,
            "mean {} vs MC {} (std {})",
            a.mean,
            b.mean,
            b.std
        );
        assert!(
            (a.std / b.std - 1.0).abs() < 0.15,
            "std {} vs MC {}",
            a.std,
            b.std
        );
        let mi = a.signals.mutual_information.unwrap();
        let want = 0.5 * (1.0 + (a.std / model.noise_std()).powi(2)).ln();
        assert!((mi - want).abs() < 1e-5 && mi > 0.0);
    }
}

#[test]
fn moments_apply_to_the_bnn_only_and_are_deterministic() {
    for kind in [Kind::Dnn, Kind::Dropout, Kind::Ensemble] {
        let (model, _, _) = trained(kind);
        let e = model.predictor_with(0, Estimator::Moments).unwrap_err();
        assert!(matches!(e, BnnError::Estimator { .. }), "{e}");
        assert!(e.to_string().contains(kind.as_str()), "{e}");
    }
    let (model, _, _) = trained(Kind::Bnn);
    let a = model
        .predictor_with(0, Estimator::Moments)
        .unwrap()
        .predict(&X[1], 1)
        .unwrap();
    let b = model
        .predictor_with(9, Estimator::Moments)
        .unwrap()
        .predict(&X[1], 30)
        .unwrap();
    assert_eq!(a, b, "no randomness, no samples");
    assert_eq!("moments".parse::<Estimator>().unwrap(), Estimator::Moments);
    assert!("sampling".parse::<Estimator>().is_err());
}

#[test]
fn mc_dropout_is_seeded_and_spread_by_its_masks() {
    let (model, _, _) = trained(Kind::Dropout);
    assert!((model.dropout_rate() - 0.2).abs() < 1e-4);
    let mut p = model.predictor(5);
    let mut out = Prediction::default();
    p.predict_into(&X[0], 30, &mut out).unwrap();
    assert_eq!(out.samples.len(), 30);
    assert!(out.std > 0.0);
    let first = out.clone();
    p.predict_into(&X[0], 30, &mut out).unwrap();
    assert_ne!(out.samples, first.samples, "new masks each call");
    p.reseed(5);
    p.predict_into(&X[0], 30, &mut out).unwrap();
    assert_eq!(out, first);
    // the batched form gives one prediction per input
    let batch = model
        .predictor(5)
        .predict_batch(&X.concat(), 3, 30)
        .unwrap();
    assert_eq!(batch[0], first);
    assert_eq!(batch.len(), 3);
}

#[test]
fn novelty_is_zero_on_a_training_scan_and_grows_with_a_shift() {
    for kind in [Kind::Bnn, Kind::Ensemble] {
        let (model, x, n_train) = trained(kind);
        let nv = model.novelty_stats().unwrap();
        assert_eq!(
            (nv.fit_rows(), nv.subsample_rows(), nv.k()),
            (n_train, n_train, 1)
        );
        // every training scan is in the subsample (1000 > 270 rows): k-NN 0
        let zeros = x
            .chunks_exact(4)
            .filter(|r| model.novelty(r).unwrap().knn == 0.0)
            .count();
        assert_eq!(zeros, n_train, "{kind}");
        // shifting the mean scan (Mahalanobis 0 there) by t column stds
        let s = model.standardiser();
        let shifted =
            |t: f32| -> Vec<f32> { s.mean.iter().zip(&s.std).map(|(m, d)| m + t * d).collect() };
        assert!(model.novelty(&shifted(0.0)).unwrap().mahalanobis < 1e-3);
        let scores: Vec<_> = [0.5, 1.0, 2.0, 4.0, 8.0]
            .iter()
            .map(|&t| model.novelty(&shifted(t)).unwrap())
            .collect();
        for w in scores.windows(2) {
            assert!(w[1].mahalanobis > w[0].mahalanobis, "{scores:?}");
        }
        assert!(
            scores[4].knn > scores[2].knn && scores[2].knn > 0.0,
            "{scores:?}"
        );
        // the predictor reports the same score with every prediction
        let mut p = model.predictor(0);
        assert_eq!(p.predict(&X[0], 8).unwrap().signals.novelty, None);
        p.set_novelty(&model, true).unwrap();
        let got = p
            .predict(&shifted(2.0), 8)
            .unwrap()
            .signals
            .novelty
            .unwrap();
        assert_eq!(got, scores[2]);
        assert!(model.novelty(&[1.0, 2.0]).is_err());
    }
}
