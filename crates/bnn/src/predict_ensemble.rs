//! Deep-ensemble prediction: every member's deterministic forward pass on
//! the one standardised input, one row through each layer (`rowvec.rs`).
//! The members' outputs are the prediction's samples.

use crate::activation::relu_forward;
use crate::layout::LayerSlot;
use crate::model::Model;
use crate::rowvec::vecmat;
use crate::simd::{Isa, detect};

/// An ensemble's members with scratch.
#[derive(Clone, Debug)]
pub(crate) struct EnsembleNet {
    isa: Isa,
    slots: Vec<LayerSlot>,
    /// `[members, D]`: the members' dense layouts, one after another.
    w: Vec<f32>,
    dense_len: usize,
    /// `[max_width]` each.
    a: Vec<f32>,
    b: Vec<f32>,
}

impl EnsembleNet {
    /// The members of an ensemble `model`.
    pub fn new(model: &Model) -> EnsembleNet {
        let w = model.layout.max_width();
        EnsembleNet {
            isa: detect(),
            slots: model.layout.slots.clone(),
            w: model.params.clone(),
            dense_len: model.layout.dense_len,
            a: vec![0.0; w],
            b: vec![0.0; w],
        }
    }

    /// Every member's output for one standardised input `xs`, into `out`
    /// (cleared first), member order.
    pub fn run(&mut self, xs: &[f32], out: &mut Vec<f32>) {
        out.clear();
        let last = self.slots.len() - 1;
        for w in self.w.chunks_exact(self.dense_len) {
            self.a[..xs.len()].copy_from_slice(xs);
            for (l, s) in self.slots.iter().enumerate() {
                vecmat(
                    self.isa,
                    &self.a[..s.n_in],
                    &w[s.w_range()],
                    &w[s.b_range()],
                    &mut self.b,
                );
                if l < last {
                    relu_forward(&mut self.b[..s.n_out]);
                }
                std::mem::swap(&mut self.a, &mut self.b);
            }
            out.push(self.a[0]);
        }
    }
}
