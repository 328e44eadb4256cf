//! Warm starts (`train_from`): training resumes from a trained model's
//! function for every kind, on the new data's standardisation (the first
//! layer re-expressed, `Model::restandardised`), same seed gives the same
//! bytes, and a model that does not fit the data or the configuration is a
//! clear error.

use crate::common;

use bayesteer_bnn::{BnnError, History, Kind, Model, Standardiser, TrainConfig, train, train_from};

const SIZES: [usize; 4] = [4, 16, 8, 1];

fn config(kind: Kind, epochs: usize, learning_rate: f64) -> TrainConfig {
    TrainConfig {
        epochs,
        patience: 0,
        batch_size: 32,
        learning_rate,
        seed: 9,
        members: if kind == Kind::Ensemble { 3 } else { 5 },
        ..Default::default()
    }
}

fn fresh(kind: Kind, rows: usize, epochs: usize) -> (Model, History) {
    let (x, y) = common::multi_data(rows, 4);
    train(
        &x,
        4,
        &y,
        kind,
        &SIZES,
        &config(kind, epochs, 1e-2),
        &mut |_| true,
    )
    .unwrap()
}

fn warm(start: &Model, rows: usize, epochs: usize, lr: f64) -> (Model, History) {
    let (x, y) = common::multi_data(rows, 4);
    let cfg = config(start.kind(), epochs, lr);
    train_from(&x, 4, &y, start, &cfg, &mut |_| true).unwrap()
}

#[test]
fn a_warm_start_begins_at_the_start_models_validation_loss_for_every_kind() {
    for kind in Kind::ALL {
        let (start, h0) = fresh(kind, 300, 40);
        // a learning rate of ~0 leaves the start weights: the first epoch's
        // validation loss (same data, same split) is the start's best
        let (_, still) = warm(&start, 300, 1, 1e-12);
        let v = still.epochs[0].val_loss;
        assert!(
            (v - h0.best_val_loss).abs() <= 1e-4 * h0.best_val_loss.abs().max(1.0),
            "{kind}: warm start at {v}, the start model's best {}",
            h0.best_val_loss
        );
        // on more data with a real learning rate the first epoch is still
        // far below a fresh init's first epoch
        let (_, fresh_h) = fresh(kind, 450, 1);
        let (_, warm_h) = warm(&start, 450, 1, 1e-2);
        let (w, f) = (warm_h.epochs[0].val_loss, fresh_h.epochs[0].val_loss);
        assert!(
            w < f - 0.5 * (f - h0.best_val_loss).abs(),
            "{kind}: warm first epoch {w}, fresh first epoch {f}, start best {}",
            h0.best_val_loss
        );
    }
}

#[test]
fn a_warm_start_standardises_on_its_own_data_and_keeps_the_shape() {
    let (start, _) = fresh(Kind::Bnn, 300, 5);
    // inputs shifted and stretched: a DAgger aggregate far from round 0's
    let (x, y) = common::multi_data(450, 4);
    let x: Vec<f32> = x.iter().map(|v| 3.0 * v + 20.0).collect();
    let cfg = config(Kind::Bnn, 2, 1e-2);
    let (m, _) = train_from(&x, 4, &y, &start, &cfg, &mut |_| true).unwrap();
    let (f, _) = train(&x, 4, &y, Kind::Bnn, &SIZES, &cfg, &mut |_| true).unwrap();
    assert_eq!(
        m.standardiser(),
        f.standardiser(),
        "a fresh start's standardisation"
    );
    assert_ne!(m.standardiser(), start.standardiser());
    assert_eq!(m.layer_sizes(), start.layer_sizes());
    assert_eq!(m.kind(), Kind::Bnn);
    assert!(
        m.novelty_stats().is_some(),
        "novelty refitted on the new data"
    );
}

/// A standardisation far from `m`'s: means moved by 2 and stds x 1.7.
fn moved(m: &Model) -> Standardiser {
    let s = m.standardiser();
    Standardiser {
        mean: s.mean.iter().map(|v| v + 2.0).collect(),
        std: s.std.iter().map(|v| v * 1.7).collect(),
    }
}

const QUERIES: [[f32; 4]; 3] = [
    [5.5, 4.0, 6.0, 3.0],
    [2.0, 8.0, 5.0, 5.0],
    [7.5, 7.5, 2.5, 4.0],
];

#[test]
fn a_restandardised_deterministic_model_computes_the_same_function() {
    for kind in [Kind::Dnn, Kind::Dropout, Kind::Ensemble] {
        let (m, _) = fresh(kind, 300, 20);
        let r = m.restandardised(&moved(&m)).unwrap();
        assert_eq!(r.standardiser(), &moved(&m));
        for q in QUERIES {
            let (a, b) = (m.predict(&q, 16, 4).unwrap(), r.predict(&q, 16, 4).unwrap());
            // dropout: the same masks from the same seed
            for (u, v) in a.samples.iter().zip(&b.samples) {
                assert!(
                    (u - v).abs() <= 1e-4 * u.abs().max(1.0),
                    "{kind} at {q:?}: {u} vs {v}"
                );
            }
            assert!(
                (a.mean - b.mean).abs() <= 1e-4 * a.mean.abs().max(1.0),
                "{kind}"
            );
        }
        // onto its own standardisation: the model itself
        let same = m.restandardised(m.standardiser()).unwrap();
        let q = &QUERIES[0];
        assert_eq!(same.predict(q, 1, 4).unwrap(), m.predict(q, 1, 4).unwrap());
    }
}

/// `m`'s standardisation with means moved by `shift` of a std and stds
/// scaled by `scale`.
fn shifted(m: &Model, shift: f32, scale: f32) -> Standardiser {
    let s = m.standardiser();
    Standardiser {
        mean: s
            .mean
            .iter()
            .zip(&s.std)
            .map(|(v, sd)| v + shift * sd)
            .collect(),
        std: s.std.iter().map(|v| v * scale).collect(),
    }
}

#[test]
fn a_restandardised_bnn_keeps_its_predictive_mean_and_about_its_spread() {
    // the mean pre-activations are exact; the spread loses the weights'
    // correlation with the folded bias (see restandardise.rs), a loss that
    // grows with the shift: within 10 % for a shift of a quarter std, 45 %
    // for a whole std with stds x 1.7, on inputs across the data's range
    let (m, _) = fresh(Kind::Bnn, 300, 20);
    let n = 4000;
    for (shift, scale, spread) in [(0.25, 1.1, 0.10), (1.0, 1.7, 0.45)] {
        let r = m.restandardised(&shifted(&m, shift, scale)).unwrap();
        for q in QUERIES {
            let (a, b) = (m.predict(&q, n, 4).unwrap(), r.predict(&q, n, 5).unwrap());
            let se = (a.std.powi(2) / n as f32 * 2.0).sqrt();
            assert!(
                (a.mean - b.mean).abs() <= 0.1 * a.std + 4.0 * se,
                "shift {shift} at {q:?}: mean {} vs {} (std {})",
                a.mean,
                b.mean,
                a.std
            );
            let ratio = b.std / a.std;
            assert!(
                (1.0 / (1.0 + spread)..1.0 + spread).contains(&ratio),
                "shift {shift} at {q:?}: std {} vs {}",
                a.std,
                b.std
            );
        }
    }
}

#[test]
fn a_bad_standardisation_is_a_clear_error() {
    let (m, _) = fresh(Kind::Dnn, 300, 2);
    let short = Standardiser {
        mean: vec![0.0; 3],
        std: vec![1.0; 3],
    };
    let e = m.restandardised(&short).unwrap_err();
    assert!(
        e.to_string().contains("3 columns") && e.to_string().contains("4 inputs"),
        "{e}"
    );
    let mut zero = moved(&m);
    zero.std[2] = 0.0;
    let e = m.restandardised(&zero).unwrap_err();
    assert!(e.to_string().contains("column 2"), "{e}");
}

#[test]
fn same_start_and_seed_give_the_same_bytes() {
    for kind in [Kind::Bnn, Kind::Ensemble] {
        let (start, _) = fresh(kind, 300, 5);
        let q = [5.5, 4.0, 6.0, 3.0];
        let draw = |m: &Model| -> Vec<u32> {
            m.predict(&q, 8, 3)
                .unwrap()
                .samples
                .iter()
                .map(|v| v.to_bits())
                .collect()
        };
        let (a, ha) = warm(&start, 450, 3, 1e-2);
        let (b, hb) = warm(&start, 450, 3, 1e-2);
        assert_eq!(draw(&a), draw(&b), "{kind}");
        assert_eq!(ha.best_val_loss.to_bits(), hb.best_val_loss.to_bits());
        assert_ne!(draw(&a), draw(&start), "{kind}: training moved nothing");
    }
}

#[test]
fn a_start_model_that_does_not_fit_is_a_clear_error() {
    let (start, _) = fresh(Kind::Dnn, 300, 2);
    let (x, y) = common::multi_data(100, 5);
    let cfg = config(Kind::Dnn, 1, 1e-2);
    let e = train_from(&x, 5, &y, &start, &cfg, &mut |_| true).unwrap_err();
    assert!(matches!(e, BnnError::WarmStart(_)), "{e}");
    assert!(e.to_string().contains("4 inputs"), "{e}");

    let (ens, _) = fresh(Kind::Ensemble, 300, 2);
    let (x, y) = common::multi_data(100, 4);
    let cfg = TrainConfig {
        members: 4,
        ..config(Kind::Ensemble, 1, 1e-2)
    };
    let e = train_from(&x, 4, &y, &ens, &cfg, &mut |_| true).unwrap_err();
    assert!(
        matches!(e, BnnError::WarmStart(_)) && e.to_string().contains("`members`"),
        "{e}"
    );
}
