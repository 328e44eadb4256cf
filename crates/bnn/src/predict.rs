//! The [`Predictor`]: one seeded object per model that gives the
//! [`Prediction`] of every kind and estimator (see `prediction.rs`), and
//! the BNN's Monte Carlo prediction with the local reparameterisation.
//! Moments, MC dropout and the ensemble live in `predict_moments.rs`,
//! `predict_dropout.rs` and `predict_ensemble.rs`.
//!
//! For one input `x`, the MC sample `s` of a BNN draws its own weights; at
//! each layer its pre-activations given the layer's input `h_s` are then
//! exactly `N(h_s mu_W + mu_b, h_s^2 sigma_W^2 + sigma_b^2)` independently
//! per unit. Sampling those (not the weights) gives exactly the
//! distribution weight sampling gives, for the two products `h mu_W` and
//! `h^2 sigma_W^2` per layer on the n samples stacked as rows, computed in
//! one pass by the packed kernel of `packed_moments.rs` (which skips the
//! units a ReLU switched off in every sample of a block). The first
//! layer's moments are shared by all samples of an input and computed once.
//!
//! Draw order (same seed, same samples): per layer, row-major over
//! `(input, sample, unit)`. Samples are of the network output `f(x; w)`
//! (epistemic spread), without the observation noise. The normals of a
//! layer are drawn in one batch (`normal_stream.rs`: the exact ziggurat
//! of `normal.rs` on eight xoshiro256++ lanes) before its products; `z = m + sqrt(v) eps` and the ReLU are the
//! kernel's epilogue.
//!
//! A [`Predictor`] owns its RNG and scratch buffers: after the first call
//! (or [`Predictor::reserve`]) with at most that many rows, a prediction
//! allocates nothing.

use crate::activation::{relu_forward, softplus};
use crate::error::{BnnError, Result};
use crate::layer_dense::dense_forward;
use crate::layout::{Kind, LayerSlot};
use crate::model::Model;
use crate::normal_stream::NormalStream;
use crate::novelty::{Novelty, NoveltyScore};
use crate::packed_moments::{Epilogue, PackedLayer, Scratch, Source};
use crate::predict_dropout::DropoutNet;
use crate::predict_ensemble::EnsembleNet;
use crate::predict_moments::MomentsNet;
use crate::prediction::{Estimator, Prediction, mutual_information};
use crate::standardise::Standardiser;

/// The per-kind networks outside the batched BNN MC / DNN path.
#[derive(Clone, Debug)]
enum Other {
    /// BNN MC or DNN: `run` below.
    None,
    Moments(MomentsNet),
    Dropout(DropoutNet),
    Ensemble(EnsembleNet),
}

/// Novelty statistics with their scratch.
#[derive(Clone, Debug)]
struct NoveltyWork {
    stats: Novelty,
    work: Vec<f32>,
    best: Vec<f32>,
}

impl NoveltyWork {
    fn score(&mut self, z: &[f32]) -> NoveltyScore {
        NoveltyScore {
            mahalanobis: self.stats.mahalanobis(z, &mut self.work),
            knn: self.stats.knn(z, &mut self.best),
        }
    }
}

/// A seeded MC predictor with reusable buffers (see the module doc).
#[derive(Clone, Debug)]
pub struct Predictor {
    kind: Kind,
    sizes: Vec<usize>,
    slots: Vec<LayerSlot>,
    /// DNN: its weights, dense layout `[D]` (BNN: empty, see `packed`).
    mu: Vec<f32>,
    /// The BNN layers' means and variances packed for the moments kernel.
    packed: Vec<PackedLayer>,
    scratch: Scratch,
    standardiser: Standardiser,
    normals: NormalStream,
    /// Standardised inputs `[inputs, n_in]`.
    xs: Vec<f32>,
    /// `[2 inputs n max_width]` each: a layer's input and output
    /// activations (swapped after each layer; BNN hidden layers in the
    /// kernel's blocked layout, values and squares).
    h: Vec<f32>,
    h2: Vec<f32>,
    /// `[inputs * n, max_width]` each: means, variances (DNN: the layer
    /// outputs in `m`; BNN: the first layer's moments).
    m: Vec<f32>,
    v: Vec<f32>,
    /// `[inputs * n, max_width]`: the standard normal draws of one layer.
    eps: Vec<f32>,
    estimator: Estimator,
    other: Other,
    /// The BNN's observation noise std (for the mutual information).
    noise_std: f32,
    /// The model's novelty statistics, when the score is asked for.
    novelty: Option<NoveltyWork>,
}

impl Predictor {
    /// A Monte Carlo predictor for `model` whose draws come from `seed`.
    pub fn new(model: &Model, seed: u64) -> Self {
        Self::build(model, seed, Estimator::Mc)
    }

    /// A predictor using `estimator`; [`Estimator::Moments`] applies to the
    /// BNN only (the other kinds have no weight distribution to propagate).
    pub fn with_estimator(model: &Model, seed: u64, estimator: Estimator) -> Result<Self> {
        if estimator == Estimator::Moments && model.kind() != Kind::Bnn {
            return Err(BnnError::Estimator {
                estimator: estimator.to_string(),
                kind: model.kind().to_string(),
                reason: "moment propagation needs the BNN's weight distribution; use `mc`",
            });
        }
        Ok(Self::build(model, seed, estimator))
    }

    fn build(model: &Model, seed: u64, estimator: Estimator) -> Self {
        let d = model.layout.dense_len;
        let mu = &model.params[..d];
        let other = match (model.kind(), estimator) {
            (Kind::Bnn, Estimator::Moments) => Other::Moments(MomentsNet::new(model)),
            (Kind::Dropout, _) => Other::Dropout(DropoutNet::new(model, seed)),
            (Kind::Ensemble, _) => Other::Ensemble(EnsembleNet::new(model)),
            _ => Other::None,
        };
        // the BNN's MC path keeps only the packed layers; the DNN its dense means
        let (packed, dense) = match (model.kind(), &other) {
            (Kind::Bnn, Other::None) => {
                let var: Vec<f32> = model.params[d..2 * d]
                    .iter()
                    .map(|&r| {
                        let s = softplus(r);
                        s * s
                    })
                    .collect();
                let packed = model
                    .layout
                    .slots
                    .iter()
                    .map(|s| {
                        let (w, b) = (s.w_range(), s.b_range());
                        PackedLayer::new(
                            s.n_in,
                            s.n_out,
                            &mu[w.clone()],
                            &var[w],
                            &mu[b.clone()],
                            &var[b],
                        )
                    })
                    .collect();
                (packed, Vec::new())
            }
            (Kind::Dnn, _) => (Vec::new(), mu.to_vec()),
            _ => (Vec::new(), Vec::new()),
        };
        Predictor {
            kind: model.kind(),
            sizes: model.layout.sizes.clone(),
            slots: model.layout.slots.clone(),
            mu: dense,
            packed,
            scratch: Scratch::default(),
            standardiser: model.standardiser.clone(),
            normals: NormalStream::new(seed),
            xs: Vec::new(),
            h: Vec::new(),
            h2: Vec::new(),
            m: Vec::new(),
            v: Vec::new(),
            eps: Vec::new(),
            estimator,
            other,
            noise_std: model.noise_std,
            novelty: None,
        }
    }

    /// The estimator in use.
    pub fn estimator(&self) -> Estimator {
        self.estimator
    }

    /// Computes the input-novelty score with every prediction (into
    /// [`Signals::novelty`](crate::Signals)) when `on`; an error when the
    /// model file holds no novelty statistics.
    pub fn set_novelty(&mut self, model: &Model, on: bool) -> Result<()> {
        self.novelty = if on {
            let stats = model.novelty.clone().ok_or_else(|| {
                BnnError::PredictInput(
                    "the model holds no novelty statistics (retrain it to get them)".into(),
                )
            })?;
            Some(NoveltyWork {
                work: vec![0.0; stats.n_in],
                best: Vec::new(),
                stats,
            })
        } else {
            None
        };
        Ok(())
    }

    /// Restarts the random stream from `seed`.
    pub fn reseed(&mut self, seed: u64) {
        self.normals = NormalStream::new(seed);
        if let Other::Dropout(d) = &mut self.other {
            d.reseed(seed);
        }
    }

    /// Sizes the buffers for `inputs` inputs of `n` samples each, so later
    /// calls within that size allocate nothing.
    pub fn reserve(&mut self, inputs: usize, n: usize) {
        let w = self.sizes.iter().copied().max().unwrap_or(1);
        let rows = inputs * n;
        for (b, len) in [
            (&mut self.h, 2 * rows * w),
            (&mut self.h2, 2 * rows * w),
            (&mut self.m, rows * w),
            (&mut self.v, rows * w),
            (&mut self.eps, rows * w),
        ] {
            if b.len() < len {
                b.resize(len, 0.0);
            }
        }
        if self.xs.len() < inputs * self.sizes[0] {
            self.xs.resize(inputs * self.sizes[0], 0.0);
        }
    }

    fn check(&self, x: &[f32], inputs: usize, n: usize) -> Result<()> {
        let n_in = self.sizes[0];
        if n == 0 {
            return Err(BnnError::PredictInput(
                "the number of samples n must be at least 1".into(),
            ));
        }
        if x.len() != inputs * n_in {
            return Err(BnnError::PredictInput(format!(
                "expected {inputs} input(s) of {n_in} values ({} in all), got {}",
                inputs * n_in,
                x.len()
            )));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(BnnError::PredictInput(format!(
                "value {} of input {} is {}",
                i % n_in,
                i / n_in,
                x[i]
            )));
        }
        Ok(())
    }

    /// Runs the network on `inputs` rows of `x`; the `inputs * n` outputs
    /// (input-major) end up in `self.h[..inputs * n]`.
    fn run(&mut self, x: &[f32], inputs: usize, n: usize) {
        self.reserve(inputs, n);
        let n_in = self.sizes[0];
        for (o, row) in self.xs.chunks_exact_mut(n_in).zip(x.chunks_exact(n_in)) {
            self.standardiser.apply(row, o);
        }
        let last = self.slots.len() - 1;
        // the DNN has no packed layers (other kinds never come here)
        match self.packed.is_empty() {
            true => {
                self.h[..inputs * n_in].copy_from_slice(&self.xs[..inputs * n_in]);
                for (l, s) in self.slots.iter().enumerate() {
                    let (w, b) = (&self.mu[s.w_range()], &self.mu[s.b_range()]);
                    dense_forward(&self.h, inputs, s.n_in, s.n_out, w, b, &mut self.m);
                    if l < last {
                        relu_forward(&mut self.m[..inputs * s.n_out]);
                    }
                    std::mem::swap(&mut self.h, &mut self.m);
                }
                for i in (0..inputs).rev() {
                    let y = self.h[i];
                    self.h[i * n..(i + 1) * n].fill(y);
                }
            }
            false => {
                let rows = inputs * n;
                for (l, (s, pk)) in self.slots.iter().zip(&self.packed).enumerate() {
                    let (inner, k) = (l < last, s.n_out);
                    let src = if l == 0 {
                        // moments shared by the n samples of each input
                        let (m, v) = (&mut self.m[..inputs * k], &mut self.v[..inputs * k]);
                        pk.apply(
                            Source::RowMajor(&self.xs),
                            inputs,
                            &mut self.scratch,
                            Epilogue::Moments { m, v },
                        );
                        Source::Shared {
                            m: &self.m[..inputs * k],
                            v: &self.v[..inputs * k],
                            n,
                        }
                    } else {
                        Source::Blocked(&self.h)
                    };
                    let eps = &mut self.eps[..rows * k];
                    self.normals.fill(eps);
                    pk.apply(
                        src,
                        rows,
                        &mut self.scratch,
                        Epilogue::Sample {
                            eps,
                            relu: inner,
                            blocked: inner,
                            out: &mut self.h2,
                        },
                    );
                    std::mem::swap(&mut self.h, &mut self.h2);
                }
            }
        }
    }

    /// The prediction for one input `x[n_in]` with `n` samples (BNN and
    /// dropout MC; the ensemble has one per member and moments none),
    /// written into `out` (whose `samples` buffer is reused: no allocation
    /// once it and this predictor have grown to `n`).
    pub fn predict_into(&mut self, x: &[f32], n: usize, out: &mut Prediction) -> Result<()> {
        self.check(x, 1, n)?;
        if matches!(self.other, Other::None) {
            self.run(x, 1, n);
            out.samples.clear();
            out.samples.extend_from_slice(&self.h[..n]);
            out.summarise();
        } else {
            let n_in = self.sizes[0];
            if self.xs.len() < n_in {
                self.xs.resize(n_in, 0.0);
            }
            self.standardiser.apply(x, &mut self.xs[..n_in]);
            let xs = &self.xs[..n_in];
            match &mut self.other {
                Other::Moments(net) => {
                    let (m, v) = net.run(xs);
                    out.samples.clear();
                    out.mean = m;
                    out.std = v.sqrt();
                }
                Other::Dropout(net) => {
                    net.run(xs, n, &mut out.samples);
                    out.summarise();
                }
                Other::Ensemble(net) => {
                    net.run(xs, &mut out.samples);
                    out.summarise();
                }
                Other::None => {}
            }
        }
        self.fill_signals(x, out);
        Ok(())
    }

    /// The signals beyond mean and std (see `prediction.rs`).
    fn fill_signals(&mut self, x: &[f32], out: &mut Prediction) {
        out.signals.mutual_information = match self.kind {
            Kind::Bnn => mutual_information(out.std, self.noise_std),
            _ => None,
        };
        out.signals.disagreement = match self.kind {
            Kind::Ensemble => Some(out.population_std()),
            _ => None,
        };
        out.signals.novelty = match &mut self.novelty {
            Some(nw) => {
                let n_in = self.sizes[0];
                self.standardiser.apply(x, &mut self.xs[..n_in]);
                Some(nw.score(&self.xs[..n_in]))
            }
            None => None,
        };
    }

    /// Mean, std and `n` samples for one input `x[n_in]`.
    pub fn predict(&mut self, x: &[f32], n: usize) -> Result<Prediction> {
        let mut p = Prediction {
            samples: Vec::with_capacity(n),
            ..Default::default()
        };
        self.predict_into(x, n, &mut p)?;
        Ok(p)
    }

    /// Predictions for `inputs` rows of `x[inputs, n_in]`, `n` samples each
    /// (independent draws per input), in one batched pass.
    /// (The BNN's MC and the DNN run all inputs in one pass; the other
    /// estimators one input after another.)
    pub fn predict_batch(&mut self, x: &[f32], inputs: usize, n: usize) -> Result<Vec<Prediction>> {
        self.check(x, inputs, n)?;
        let n_in = self.sizes[0];
        if !matches!(self.other, Other::None) {
            return x
                .chunks_exact(n_in)
                .map(|row| {
                    let mut p = Prediction::default();
                    self.predict_into(row, n, &mut p).map(|()| p)
                })
                .collect();
        }
        self.run(x, inputs, n);
        let mut preds: Vec<Prediction> = (0..inputs)
            .map(|i| {
                let mut p = Prediction {
                    samples: self.h[i * n..(i + 1) * n].to_vec(),
                    ..Default::default()
                };
                p.summarise();
                p
            })
            .collect();
        for (p, row) in preds.iter_mut().zip(x.chunks_exact(n_in)) {
            self.fill_signals(row, p);
        }
        Ok(preds)
    }
}

impl Model {
    /// A seeded Monte Carlo [`Predictor`] for this model (keep it for
    /// repeated calls).
    pub fn predictor(&self, seed: u64) -> Predictor {
        Predictor::new(self, seed)
    }

    /// A seeded [`Predictor`] using `estimator` (an error when it does not
    /// apply to this kind).
    pub fn predictor_with(&self, seed: u64, estimator: Estimator) -> Result<Predictor> {
        Predictor::with_estimator(self, seed, estimator)
    }

    /// One-off prediction for one input with the draws seeded by `seed`
    /// (allocates; the control loop should hold a [`Predictor`]).
    pub fn predict(&self, x: &[f32], n: usize, seed: u64) -> Result<Prediction> {
        self.predictor(seed).predict(x, n)
    }
}
