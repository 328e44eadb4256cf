//! MC dropout prediction: `n` forward passes of the dropout network for
//! one input, each with its own dropout masks (drawn from the predictor's
//! seeded RNG, per layer row-major over `(sample, unit)`, as in training).
//! The first layer's pre-activations are the same for every sample and
//! computed once; the deeper layers run the `n` samples as the rows of one
//! matrix product.

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

use crate::activation::relu_forward;
use crate::dropout::Dropout;
use crate::layer_dense::dense_forward;
use crate::layout::LayerSlot;
use crate::model::Model;
use crate::rowvec::vecmat;
use crate::simd::{Isa, detect};

/// A dropout network with its mask RNG and scratch.
#[derive(Clone, Debug)]
pub(crate) struct DropoutNet {
    isa: Isa,
    slots: Vec<LayerSlot>,
    /// Dense layout `[D]`.
    w: Vec<f32>,
    dropout: Dropout,
    rng: Xoshiro256PlusPlus,
    /// `[n, max_width]` each: a layer's input and output.
    a: Vec<f32>,
    b: Vec<f32>,
}

impl DropoutNet {
    /// The network of a dropout `model`, masks from `seed`.
    pub fn new(model: &Model, seed: u64) -> DropoutNet {
        DropoutNet {
            isa: detect(),
            slots: model.layout.slots.clone(),
            w: model.params[..model.layout.dense_len].to_vec(),
            dropout: Dropout::new(model.dropout_rate as f64),
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            a: Vec::new(),
            b: Vec::new(),
        }
    }

    /// Restarts the masks from `seed`.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    }

    /// `n` samples of the output for one standardised input `xs`, into
    /// `out` (cleared first).
    pub fn run(&mut self, xs: &[f32], n: usize, out: &mut Vec<f32>) {
        let width = self.slots.iter().map(|s| s.n_out).max().unwrap_or(1);
        for buf in [&mut self.a, &mut self.b] {
            if buf.len() < n * width {
                buf.resize(n * width, 0.0);
            }
        }
        let last = self.slots.len() - 1;
        let s0 = self.slots[0];
        // the shared first layer, then one row per sample
        vecmat(
            self.isa,
            xs,
            &self.w[s0.w_range()],
            &self.w[s0.b_range()],
            &mut self.b[..s0.n_out],
        );
        for r in 1..n {
            self.b.copy_within(..s0.n_out, r * s0.n_out);
        }
        for (l, s) in self.slots.iter().enumerate() {
            if l > 0 {
                let (w, b) = (&self.w[s.w_range()], &self.w[s.b_range()]);
                dense_forward(&self.a, n, s.n_in, s.n_out, w, b, &mut self.b);
            }
            if l < last {
                let h = &mut self.b[..n * s.n_out];
                relu_forward(h);
                self.dropout.forward(h, &mut self.rng);
            }
            std::mem::swap(&mut self.a, &mut self.b);
        }
        out.clear();
        out.extend_from_slice(&self.a[..n]);
    }
}
