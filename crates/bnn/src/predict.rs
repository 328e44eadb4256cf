//! Monte Carlo prediction with the local reparameterisation.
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
use crate::packed_moments::{Epilogue, PackedLayer, Scratch, Source};
use crate::standardise::Standardiser;

/// The MC prediction for one input.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prediction {
    /// Mean of the samples (target units: steering command).
    pub mean: f32,
    /// Sample standard deviation (n - 1 denominator; 0 for n = 1 and for
    /// the DNN).
    pub std: f32,
    /// The n samples of the network output (DNN: n copies of the output).
    pub samples: Vec<f32>,
}

impl Prediction {
    /// Fills `mean` and `std` from `samples`.
    pub(crate) fn summarise(&mut self) {
        let n = self.samples.len();
        let mean = self.samples.iter().map(|&v| v as f64).sum::<f64>() / n.max(1) as f64;
        let var = if n > 1 {
            self.samples
                .iter()
                .map(|&v| (v as f64 - mean).powi(2))
                .sum::<f64>()
                / (n - 1) as f64
        } else {
            0.0
        };
        self.mean = mean as f32;
        self.std = var.sqrt() as f32;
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
}

impl Predictor {
    /// A predictor for `model` whose draws come from `seed`.
    pub fn new(model: &Model, seed: u64) -> Self {
        let d = model.layout.dense_len;
        let mu = &model.params[..d];
        // the BNN keeps only the packed layers; the DNN its dense means
        let (packed, dense) = match model.kind() {
            Kind::Bnn => {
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
            Kind::Dnn => (Vec::new(), mu.to_vec()),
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
        }
    }

    /// Restarts the random stream from `seed`.
    pub fn reseed(&mut self, seed: u64) {
        self.normals = NormalStream::new(seed);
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
        match self.kind {
            Kind::Dnn => {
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
            Kind::Bnn => {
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

    /// Mean, std and `n` samples for one input `x[n_in]`, written into
    /// `out` (whose `samples` buffer is reused: no allocation once it and
    /// this predictor have grown to `n`).
    pub fn predict_into(&mut self, x: &[f32], n: usize, out: &mut Prediction) -> Result<()> {
        self.check(x, 1, n)?;
        self.run(x, 1, n);
        out.samples.clear();
        out.samples.extend_from_slice(&self.h[..n]);
        out.summarise();
        Ok(())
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
    pub fn predict_batch(&mut self, x: &[f32], inputs: usize, n: usize) -> Result<Vec<Prediction>> {
        self.check(x, inputs, n)?;
        self.run(x, inputs, n);
        Ok((0..inputs)
            .map(|i| {
                let mut p = Prediction {
                    samples: self.h[i * n..(i + 1) * n].to_vec(),
                    ..Default::default()
                };
                p.summarise();
                p
            })
            .collect())
    }
}

impl Model {
    /// A seeded [`Predictor`] for this model (keep it for repeated calls).
    pub fn predictor(&self, seed: u64) -> Predictor {
        Predictor::new(self, seed)
    }

    /// One-off prediction for one input with the draws seeded by `seed`
    /// (allocates; the control loop should hold a [`Predictor`]).
    pub fn predict(&self, x: &[f32], n: usize, seed: u64) -> Result<Prediction> {
        self.predictor(seed).predict(x, n)
    }
}
