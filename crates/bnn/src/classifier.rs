//! A small binary classifier: standardised inputs, one hidden layer of
//! `tanh` units, a logistic output, trained by Adam on the class-balanced
//! binary cross-entropy, with the epoch of the best validation loss kept.
//! The failure predictor of `risk` triggers ([`crate::RiskPredictor`]) is
//! one; nothing in it knows what the inputs are.
//!
//! In `f64` throughout: the inputs are a few dozen per row and the rows a
//! few hundred thousand, so a training run is seconds, and the stored
//! weights read back to the same probabilities on every machine.
//!
//! Class balance: with `n1` positive and `n0` negative training rows, a
//! positive row weighs `n / (2 n1)` and a negative one `n / (2 n0)`, so a
//! rare failure class is not learnt away as "always negative"; the
//! probabilities are then those of a balanced prior (ranking, and so the
//! area under the ROC curve and quantile thresholds, is unaffected).

use rand::rngs::Xoshiro256PlusPlus;
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::adam::{Adam, AdamParams};
use crate::error::{BnnError, Result};

/// How a classifier is trained.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClassifierConfig {
    /// Hidden `tanh` units, >= 1.
    pub hidden: usize,
    /// Passes over the training rows, >= 1.
    pub epochs: usize,
    /// Rows per Adam step, >= 1.
    pub batch: usize,
    /// Adam's step size, > 0.
    pub lr: f64,
    /// L2 penalty on the weights (not the biases), >= 0.
    pub l2: f64,
    /// Seed of the initial weights and of the batch order.
    pub seed: u64,
}

impl Default for ClassifierConfig {
    fn default() -> Self {
        ClassifierConfig {
            hidden: 16,
            epochs: 40,
            batch: 256,
            lr: 3e-3,
            l2: 1e-4,
            seed: 0,
        }
    }
}

impl ClassifierConfig {
    /// Checks every field's range; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| BnnError::Classifier {
            field: format!("classifier.{field}"),
            reason,
        };
        for (field, v) in [
            ("hidden", self.hidden),
            ("epochs", self.epochs),
            ("batch", self.batch),
        ] {
            if v == 0 {
                return Err(bad(field, "must be at least 1".into()));
            }
        }
        if !(self.lr.is_finite() && self.lr > 0.0) {
            return Err(bad("lr", format!("must be a number > 0, got {}", self.lr)));
        }
        if !(self.l2.is_finite() && self.l2 >= 0.0) {
            return Err(bad("l2", format!("must be a number >= 0, got {}", self.l2)));
        }
        Ok(())
    }
}

/// A trained classifier: `p = sigmoid(w2 . tanh(W1 z + b1) + b2)`, `z` the
/// standardised input.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Classifier {
    /// Input means (training rows).
    pub mean: Vec<f64>,
    /// Input standard deviations (training rows; 1 for a constant input).
    pub std: Vec<f64>,
    /// Hidden weights, one row of `inputs` per hidden unit.
    pub w1: Vec<f64>,
    /// Hidden biases.
    pub b1: Vec<f64>,
    /// Output weights, one per hidden unit.
    pub w2: Vec<f64>,
    /// Output bias.
    pub b2: f64,
}

/// What training saw, per epoch and at the end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClassifierFit {
    /// Balanced cross-entropy on the validation rows, per epoch.
    pub val_loss: Vec<f64>,
    /// The epoch (0-based) whose weights were kept.
    pub best_epoch: usize,
    /// Share of positive training rows.
    pub train_positive_share: f64,
}

impl Classifier {
    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.mean.len()
    }

    /// Checks that the shapes agree and every number is finite (what a file
    /// may hold).
    pub fn validate(&self) -> std::result::Result<(), String> {
        let d = self.mean.len();
        let h = self.b1.len();
        if d == 0 || h == 0 {
            return Err("no inputs or no hidden units".into());
        }
        if self.std.len() != d || self.w1.len() != d * h || self.w2.len() != h {
            return Err(format!(
                "shapes disagree: {d} inputs, {h} hidden, std {}, w1 {}, w2 {}",
                self.std.len(),
                self.w1.len(),
                self.w2.len()
            ));
        }
        let all = self.mean.iter().chain(&self.w1).chain(&self.b1);
        if all.chain(&self.w2).any(|v| !v.is_finite()) || !self.b2.is_finite() {
            return Err("holds a number that is not finite".into());
        }
        if self.std.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err("an input std is not a positive number".into());
        }
        Ok(())
    }

    /// The probability of the positive class for one input row (`x` of
    /// [`Classifier::inputs`] values; `hidden` is scratch, resized here).
    pub fn probability(&self, x: &[f64], hidden: &mut Vec<f64>) -> f64 {
        self.forward(x, hidden);
        sigmoid(self.output(hidden))
    }

    fn forward(&self, x: &[f64], hidden: &mut Vec<f64>) {
        let d = self.inputs();
        hidden.clear();
        for (j, b) in self.b1.iter().enumerate() {
            let w = &self.w1[j * d..(j + 1) * d];
            let mut a = *b;
            for i in 0..d {
                a += w[i] * (x[i] - self.mean[i]) / self.std[i];
            }
            hidden.push(a.tanh());
        }
    }

    fn output(&self, hidden: &[f64]) -> f64 {
        self.b2 + hidden.iter().zip(&self.w2).map(|(h, w)| h * w).sum::<f64>()
    }

    /// Trains on rows `train` of `x[rows, inputs]` with labels `y`, keeping
    /// the epoch of the least balanced cross-entropy on rows `val`. Errors
    /// when a split is empty, the training rows hold one class only, a
    /// value is not finite, or the configuration is out of range.
    pub fn fit(
        x: &[f64],
        inputs: usize,
        y: &[bool],
        train: &[usize],
        val: &[usize],
        config: &ClassifierConfig,
    ) -> Result<(Classifier, ClassifierFit)> {
        config.validate()?;
        let bad = |reason: String| BnnError::Classifier {
            field: "data".into(),
            reason,
        };
        if inputs == 0 || x.len() != y.len() * inputs {
            return Err(bad(format!(
                "{} values are not {} rows of {inputs} inputs",
                x.len(),
                y.len()
            )));
        }
        if train.is_empty() || val.is_empty() {
            return Err(bad(
                "the training and validation rows must both be non-empty".into(),
            ));
        }
        if let Some(&r) = train.iter().chain(val).find(|&&r| r >= y.len()) {
            return Err(bad(format!("row {r} is outside the {} rows", y.len())));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "input {} of row {} is not finite",
                i % inputs,
                i / inputs
            )));
        }
        let positives = train.iter().filter(|&&r| y[r]).count();
        if positives == 0 || positives == train.len() {
            return Err(bad(format!(
                "the {} training rows hold one class only ({positives} positive): nothing to \
                 tell apart",
                train.len()
            )));
        }
        let n = train.len() as f64;
        let weights = [
            n / (2.0 * (train.len() - positives) as f64),
            n / (2.0 * positives as f64),
        ];
        let (mean, std) = column_stats(x, inputs, train);
        let h = config.hidden;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(config.seed);
        let scale = (6.0 / (inputs + h) as f64).sqrt();
        let mut c = Classifier {
            mean,
            std,
            w1: (0..inputs * h)
                .map(|_| rng.random_range(-scale..scale))
                .collect(),
            b1: vec![0.0; h],
            w2: (0..h)
                .map(|_| rng.random_range(-1.0..1.0) / (h as f64).sqrt())
                .collect(),
            b2: 0.0,
        };
        let mut params = c.flatten();
        let mut adam = Adam::new(
            AdamParams {
                lr: config.lr,
                ..AdamParams::default()
            },
            params.len(),
        );
        let mut order = train.to_vec();
        let mut grad = vec![0.0; params.len()];
        let mut hidden = Vec::with_capacity(h);
        let (mut best, mut best_loss, mut best_epoch) = (c.clone(), f64::INFINITY, 0);
        let mut val_loss = Vec::with_capacity(config.epochs);
        for epoch in 0..config.epochs {
            order.shuffle(&mut rng);
            for batch in order.chunks(config.batch) {
                grad.iter_mut().for_each(|g| *g = 0.0);
                let norm = 1.0 / batch.len() as f64;
                for &r in batch {
                    c.accumulate(
                        &x[r * inputs..(r + 1) * inputs],
                        y[r],
                        weights,
                        norm,
                        &mut hidden,
                        &mut grad,
                    );
                }
                // L2 on the weights only (the first d*h and the h after the biases).
                for (g, p) in grad.iter_mut().zip(&params).take(inputs * h) {
                    *g += config.l2 * p;
                }
                let w2 = inputs * h + h;
                for (g, p) in grad[w2..w2 + h].iter_mut().zip(&params[w2..w2 + h]) {
                    *g += config.l2 * p;
                }
                adam.step(&mut params, &grad);
                c.unflatten(&params);
            }
            let loss = c.loss(x, inputs, y, val, weights, &mut hidden);
            val_loss.push(loss);
            if loss < best_loss {
                (best, best_loss, best_epoch) = (c.clone(), loss, epoch);
            }
        }
        Ok((
            best,
            ClassifierFit {
                val_loss,
                best_epoch,
                train_positive_share: positives as f64 / n,
            },
        ))
    }

    /// Adds one row's gradient of the weighted cross-entropy, times `norm`.
    fn accumulate(
        &self,
        x: &[f64],
        y: bool,
        weights: [f64; 2],
        norm: f64,
        hidden: &mut Vec<f64>,
        grad: &mut [f64],
    ) {
        let (d, h) = (self.inputs(), self.b1.len());
        self.forward(x, hidden);
        let p = sigmoid(self.output(hidden));
        let da = norm * weights[usize::from(y)] * (p - f64::from(u8::from(y)));
        let (gw1, rest) = grad.split_at_mut(d * h);
        let (gb1, rest) = rest.split_at_mut(h);
        let (gw2, gb2) = rest.split_at_mut(h);
        gb2[0] += da;
        for j in 0..h {
            gw2[j] += da * hidden[j];
            let dz = da * self.w2[j] * (1.0 - hidden[j] * hidden[j]);
            gb1[j] += dz;
            let row = &mut gw1[j * d..(j + 1) * d];
            for i in 0..d {
                row[i] += dz * (x[i] - self.mean[i]) / self.std[i];
            }
        }
    }

    /// The balanced cross-entropy over `rows`.
    fn loss(
        &self,
        x: &[f64],
        d: usize,
        y: &[bool],
        rows: &[usize],
        weights: [f64; 2],
        hidden: &mut Vec<f64>,
    ) -> f64 {
        let mut sum = 0.0;
        for &r in rows {
            self.forward(&x[r * d..(r + 1) * d], hidden);
            let a = self.output(hidden);
            // -log sigmoid(a) and -log(1 - sigmoid(a)), stable for large |a|
            let nll = if y[r] { softplus(-a) } else { softplus(a) };
            sum += weights[usize::from(y[r])] * nll;
        }
        sum / rows.len() as f64
    }

    /// The parameters as one buffer: w1, b1, w2, b2.
    fn flatten(&self) -> Vec<f64> {
        let mut p = Vec::with_capacity(self.w1.len() + 2 * self.b1.len() + 1);
        p.extend_from_slice(&self.w1);
        p.extend_from_slice(&self.b1);
        p.extend_from_slice(&self.w2);
        p.push(self.b2);
        p
    }

    fn unflatten(&mut self, p: &[f64]) {
        let (n1, h) = (self.w1.len(), self.b1.len());
        self.w1.copy_from_slice(&p[..n1]);
        self.b1.copy_from_slice(&p[n1..n1 + h]);
        self.w2.copy_from_slice(&p[n1 + h..n1 + 2 * h]);
        self.b2 = p[n1 + 2 * h];
    }
}

/// Column means and population stds of rows `rows` (a constant column
/// gets std 1).
fn column_stats(x: &[f64], d: usize, rows: &[usize]) -> (Vec<f64>, Vec<f64>) {
    let n = rows.len() as f64;
    let mut mean = vec![0.0; d];
    for &r in rows {
        for (m, v) in mean.iter_mut().zip(&x[r * d..(r + 1) * d]) {
            *m += v / n;
        }
    }
    let mut var = vec![0.0; d];
    for &r in rows {
        for ((s, v), m) in var.iter_mut().zip(&x[r * d..(r + 1) * d]).zip(&mean) {
            *s += (v - m).powi(2) / n;
        }
    }
    let std = var
        .into_iter()
        .map(|v| if v.sqrt() > 1e-9 { v.sqrt() } else { 1.0 })
        .collect();
    (mean, std)
}

fn sigmoid(a: f64) -> f64 {
    1.0 / (1.0 + (-a).exp())
}

/// `ln(1 + e^a)` without overflow.
fn softplus(a: f64) -> f64 {
    a.max(0.0) + (-a.abs()).exp().ln_1p()
}

/// The area under the ROC curve of `scores` for `labels` (the probability
/// that a random positive scores above a random negative, ties counting a
/// half), by ranks; `None` when one class is absent.
pub fn roc_auc(scores: &[f64], labels: &[bool]) -> Option<f64> {
    let mut idx: Vec<usize> = (0..scores.len()).collect();
    idx.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    let (mut rank_sum, mut i) = (0.0, 0);
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && scores[idx[j + 1]] == scores[idx[i]] {
            j += 1;
        }
        // ranks i+1 ..= j+1 share their mean
        let rank = (i + j + 2) as f64 / 2.0;
        rank_sum += rank * idx[i..=j].iter().filter(|&&k| labels[k]).count() as f64;
        i = j + 1;
    }
    let pos = labels.iter().filter(|&&l| l).count() as f64;
    let neg = labels.len() as f64 - pos;
    (pos > 0.0 && neg > 0.0).then(|| (rank_sum - pos * (pos + 1.0) / 2.0) / (pos * neg))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two noisy classes, positive where x0 + x1^2 > 1 (not linearly
    /// separable in x1): the classifier ranks held-out rows far above
    /// chance, and the same seed gives the same weights.
    #[test]
    fn learns_a_nonlinear_boundary_and_is_deterministic() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let rows = 4000;
        let mut x = Vec::new();
        let mut y = Vec::new();
        for _ in 0..rows {
            let (a, b, c): (f64, f64, f64) = (
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-1.0..1.0),
            );
            x.extend([a * 10.0 + 5.0, b, c]); // a scaled column: standardisation matters
            y.push(a + b * b + 0.2 * c > 1.0);
        }
        let train: Vec<usize> = (0..3000).collect();
        let val: Vec<usize> = (3000..rows).collect();
        let cfg = ClassifierConfig {
            epochs: 30,
            ..Default::default()
        };
        let (c, fit) = Classifier::fit(&x, 3, &y, &train, &val, &cfg).unwrap();
        c.validate().unwrap();
        let mut h = Vec::new();
        let p: Vec<f64> = val
            .iter()
            .map(|&r| c.probability(&x[r * 3..r * 3 + 3], &mut h))
            .collect();
        let labels: Vec<bool> = val.iter().map(|&r| y[r]).collect();
        let auc = roc_auc(&p, &labels).unwrap();
        assert!(auc > 0.95, "held-out AUC {auc}");
        assert!(fit.val_loss[fit.best_epoch] < fit.val_loss[0], "{fit:?}");
        let (again, _) = Classifier::fit(&x, 3, &y, &train, &val, &cfg).unwrap();
        assert_eq!(again, c);
    }

    #[test]
    fn auc_counts_ties_as_halves_and_needs_both_classes() {
        assert_eq!(roc_auc(&[0.1, 0.9], &[false, true]), Some(1.0));
        assert_eq!(roc_auc(&[0.9, 0.1], &[false, true]), Some(0.0));
        assert_eq!(roc_auc(&[0.5, 0.5], &[false, true]), Some(0.5));
        assert_eq!(
            roc_auc(&[0.1, 0.4, 0.4, 0.8], &[false, true, false, true]),
            Some(0.875)
        );
        assert_eq!(roc_auc(&[0.1, 0.2], &[true, true]), None);
    }

    #[test]
    fn bad_data_and_settings_are_named() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [false, true, false, true];
        let cfg = ClassifierConfig::default();
        type Case<'a> = (
            &'a [bool],
            &'a [usize],
            &'a [usize],
            ClassifierConfig,
            &'a str,
        );
        let cases: [Case; 5] = [
            (&y, &[0, 2], &[1], cfg, "one class"),
            (&y, &[], &[1], cfg, "non-empty"),
            (&y, &[0, 1], &[9], cfg, "row 9"),
            (&y[..3], &[0, 1], &[2], cfg, "rows of 1"),
            (
                &y,
                &[0, 1],
                &[2],
                ClassifierConfig { hidden: 0, ..cfg },
                "classifier.hidden",
            ),
        ];
        for (labels, train, val, c, says) in cases {
            let err = Classifier::fit(&x, 1, labels, train, val, &c)
                .unwrap_err()
                .to_string();
            assert!(err.contains(says), "{says}: {err}");
        }
        let nan = [0.0, f64::NAN, 2.0, 3.0];
        let err = Classifier::fit(&nan, 1, &y, &[0, 1], &[2, 3], &cfg).unwrap_err();
        assert!(err.to_string().contains("not finite"), "{err}");
    }
}
