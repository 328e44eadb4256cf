//! Forward and backward through the whole layer stack for one chunk of rows
//! with one set of concrete (dense-layout) weights: dense layers, ReLU
//! (and, when training with dropout, inverted dropout) between them, a
//! linear output, and the data term of the loss at the end.

use rand::rngs::Xoshiro256PlusPlus;

use crate::activation::{relu_backward, relu_forward};
use crate::dropout::{Dropout, relu_dropout_backward};
use crate::layer_dense::{dense_backward, dense_forward};
use crate::layout::ParamLayout;
use crate::real::Real;

/// The data term of the loss, per row, with `r = f(x) - y`.
#[derive(Clone, Copy, Debug)]
pub(crate) enum DataLoss<T> {
    /// `r^2`; the output gradient is `2 r * scale`.
    Squared { scale: T },
    /// Gaussian NLL `0.5 ln(2 pi) + ln s + r^2 / (2 s^2)`; the output
    /// gradient is `r / s^2 * scale`.
    GaussianNll { noise_std: T, scale: T },
}

/// Scratch and results of one chunk. Buffers are sized once for
/// `CHUNK_ROWS` rows and reused every step.
pub(crate) struct ChunkWork<T> {
    /// `acts[l]`: output of layer `l`, `[rows, sizes[l + 1]]` (after ReLU
    /// for hidden layers; the last one is the network output).
    pub acts: Vec<Vec<T>>,
    /// Delta buffers `[rows, max_width]`.
    pub d_cur: Vec<T>,
    pub d_next: Vec<T>,
    /// dL/dw in the dense layout `[D]`.
    pub grad: Vec<T>,
    /// Sum over the chunk's rows of the data loss.
    pub loss_sum: f64,
    /// Sum over the rows of `1 - r^2 / s^2` (d NLL / d ln s).
    pub dlog_noise_sum: f64,
    /// The dropout scale of the last forward pass, when it dropped units.
    dropout_scale: Option<f64>,
}

impl<T: Real> ChunkWork<T> {
    pub fn new(layout: &ParamLayout, rows: usize) -> Self {
        let w = layout.max_width();
        ChunkWork {
            acts: layout.sizes[1..]
                .iter()
                .map(|&n| vec![T::ZERO; rows * n])
                .collect(),
            d_cur: vec![T::ZERO; rows * w],
            d_next: vec![T::ZERO; rows * w],
            grad: vec![T::ZERO; layout.dense_len],
            loss_sum: 0.0,
            dlog_noise_sum: 0.0,
            dropout_scale: None,
        }
    }

    /// Forward pass over `x[rows, n_in]`; the output lands in `acts.last()`.
    /// With `dropout`, every hidden layer's ReLU output is dropped out with
    /// masks from its RNG (row-major per layer, layer after layer).
    pub fn forward(
        &mut self,
        layout: &ParamLayout,
        w: &[T],
        x: &[T],
        rows: usize,
        mut dropout: Option<(Dropout, &mut Xoshiro256PlusPlus)>,
    ) {
        let n = layout.slots.len();
        self.dropout_scale = dropout.as_ref().map(|(d, _)| d.scale);
        for (l, s) in layout.slots.iter().enumerate() {
            let (done, rest) = self.acts.split_at_mut(l);
            let input: &[T] = if l == 0 { x } else { &done[l - 1] };
            let out = &mut rest[0][..rows * s.n_out];
            dense_forward(
                input,
                rows,
                s.n_in,
                s.n_out,
                &w[s.w_range()],
                &w[s.b_range()],
                out,
            );
            if l + 1 < n {
                relu_forward(out);
                if let Some((d, rng)) = dropout.as_mut() {
                    d.forward(out, &mut **rng);
                }
            }
        }
    }

    /// Data loss of the last forward pass; when `backward`, also writes the
    /// gradient of `scale * sum(loss)` w.r.t. the weights into `grad`.
    #[allow(clippy::too_many_arguments)]
    pub fn loss_and_backward(
        &mut self,
        layout: &ParamLayout,
        w: &[T],
        x: &[T],
        y: &[T],
        rows: usize,
        loss: DataLoss<T>,
        backward: bool,
    ) {
        let out = &self.acts[layout.slots.len() - 1];
        let (mut sum, mut dls) = (0.0f64, 0.0f64);
        let half_ln_2pi = 0.5 * (2.0 * std::f64::consts::PI).ln();
        for i in 0..rows {
            let r = out[i] - y[i];
            match loss {
                DataLoss::Squared { scale } => {
                    sum += (r * r).to_f64();
                    self.d_cur[i] = T::from_f64(2.0) * r * scale;
                }
                DataLoss::GaussianNll { noise_std, scale } => {
                    let inv_s2 = T::ONE / (noise_std * noise_std);
                    let q = (r * r * inv_s2).to_f64();
                    sum += half_ln_2pi + noise_std.ln().to_f64() + 0.5 * q;
                    dls += 1.0 - q;
                    self.d_cur[i] = r * inv_s2 * scale;
                }
            }
        }
        self.loss_sum = sum;
        self.dlog_noise_sum = dls;
        if !backward {
            return;
        }
        self.grad.fill(T::ZERO);
        for (l, s) in layout.slots.iter().enumerate().rev() {
            let input: &[T] = if l == 0 { x } else { &self.acts[l - 1] };
            let (gw, gb) = self.grad[s.w..s.b + s.n_out].split_at_mut(s.n_in * s.n_out);
            let dx = (l > 0).then_some(&mut self.d_next[..rows * s.n_in]);
            dense_backward(
                input,
                rows,
                s.n_in,
                s.n_out,
                &w[s.w_range()],
                &self.d_cur,
                gw,
                gb,
                dx,
            );
            if l > 0 {
                let (a, d) = (
                    &self.acts[l - 1][..rows * s.n_in],
                    &mut self.d_next[..rows * s.n_in],
                );
                match self.dropout_scale {
                    Some(scale) => relu_dropout_backward(a, d, scale),
                    None => relu_backward(a, d),
                }
                std::mem::swap(&mut self.d_cur, &mut self.d_next);
            }
        }
    }
}
