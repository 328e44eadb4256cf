//! The training objective and its gradient, for a minibatch, on the flat
//! parameter buffer. For the BNN it is the negative ELBO per training row,
//!
//! ```text
//! J = (1 / (B L)) sum_{l, i} NLL(y_i | f(x_i; w_l), s)  +  KL(q || p) / N
//! ```
//!
//! with `w_l = mu + softplus(rho) eps_l` (one draw per step and MC sample,
//! shared by the minibatch), `s` the observation noise std (fixed, or
//! `exp` of a learned parameter), the KL the closed-form **sum** over all
//! weights and `N` the training-set size: a minibatch of `B` rows carries
//! `B / N` of the KL, so one epoch counts it exactly once. For the DNN it
//! is the mean squared error.
//!
//! Rows are processed in fixed chunks of [`CHUNK_ROWS`] whose gradients are
//! reduced in chunk order, so the result is bit-identical for any thread
//! count.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng, SeedableRng};

use crate::activation::softplus_and_sigmoid;
use crate::dropout::Dropout;
use crate::layer_bayes::{kl_backward, kl_gaussian, posterior_backward, sample_weights};
use crate::layout::{Kind, ParamLayout};
use crate::network::{ChunkWork, DataLoss};
use crate::parallel::for_each_chunk;
use crate::real::Real;

/// Rows per chunk: the unit of work and of gradient reduction.
pub(crate) const CHUNK_ROWS: usize = 64;

/// The constants of the objective.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Objective {
    /// Prior std of every weight and bias.
    pub prior_std: f64,
    /// Observation noise std when fixed (ignored when the layout learns it).
    pub noise_std: f64,
    /// MC weight draws per step (L).
    pub mc_samples: usize,
    /// Training-set size N (the KL weight is `kl_weight / N` per row).
    pub n_train: usize,
    /// Fraction of the full ELBO's KL term (1: the ELBO).
    pub kl_weight: f64,
    /// Dropout after every hidden ReLU while training (deterministic
    /// kinds): one `u64` of the step's RNG seeds the masks, each chunk
    /// its own stream from it, so the masks do not depend on the thread
    /// count. Evaluation never drops.
    pub dropout: Option<Dropout>,
}

/// The mask RNG of chunk `c` of a step seeded by `step`.
fn chunk_rng(step: u64, c: usize) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(step ^ (c as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// One evaluation of the objective.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct StepLoss {
    /// Mean data term per row: NLL (BNN) or squared error (DNN).
    pub data: f64,
    /// Total KL of the posterior from the prior (0 for the DNN).
    pub kl: f64,
    /// `data + kl_weight * kl / N`.
    pub loss: f64,
}

/// Reusable buffers for evaluating the objective.
pub(crate) struct Engine<T> {
    pub layout: ParamLayout,
    threads: usize,
    chunks: Vec<ChunkWork<T>>,
    /// Concrete weights in use, dense layout `[D]`.
    w: Vec<T>,
    /// softplus(rho), sigmoid(rho), eps: `[D]` each (BNN).
    sigma: Vec<T>,
    dsigma: Vec<T>,
    eps: Vec<T>,
    /// Reduced dL/dw, dense layout `[D]`.
    dense_grad: Vec<T>,
}

#[allow(clippy::too_many_arguments)]
fn run_chunks<T: Real>(
    layout: &ParamLayout,
    threads: usize,
    chunks: &mut [ChunkWork<T>],
    w: &[T],
    dense_grad: &mut [T],
    x: &[T],
    y: &[T],
    rows: usize,
    loss: DataLoss<T>,
    backward: bool,
    dropout: Option<(Dropout, u64)>,
) -> (f64, f64) {
    let n_in = layout.sizes[0];
    let active = rows.div_ceil(CHUNK_ROWS);
    let chunks = &mut chunks[..active];
    for_each_chunk(threads, chunks, |c, ws| {
        let r0 = c * CHUNK_ROWS;
        let rc = CHUNK_ROWS.min(rows - r0);
        let xc = &x[r0 * n_in..(r0 + rc) * n_in];
        let mut rng = dropout.map(|(d, step)| (d, chunk_rng(step, c)));
        ws.forward(layout, w, xc, rc, rng.as_mut().map(|(d, r)| (*d, r)));
        ws.loss_and_backward(layout, w, xc, &y[r0..r0 + rc], rc, loss, backward);
    });
    if backward {
        dense_grad.copy_from_slice(&chunks[0].grad);
        for ws in &chunks[1..] {
            for (g, &c) in dense_grad.iter_mut().zip(&ws.grad) {
                *g += c;
            }
        }
    }
    chunks.iter().fold((0.0, 0.0), |(a, b), ws| {
        (a + ws.loss_sum, b + ws.dlog_noise_sum)
    })
}

impl<T: Real> Engine<T> {
    /// Buffers for minibatches of up to `max_rows` rows.
    pub fn new(layout: ParamLayout, max_rows: usize, threads: usize) -> Self {
        let n_chunks = max_rows.max(1).div_ceil(CHUNK_ROWS);
        let d = layout.dense_len;
        Engine {
            chunks: (0..n_chunks)
                .map(|_| ChunkWork::new(&layout, CHUNK_ROWS))
                .collect(),
            layout,
            threads: threads.max(1),
            w: vec![T::ZERO; d],
            sigma: vec![T::ZERO; d],
            dsigma: vec![T::ZERO; d],
            eps: vec![T::ZERO; d],
            dense_grad: vec![T::ZERO; d],
        }
    }

    /// Largest minibatch the buffers hold.
    pub fn capacity(&self) -> usize {
        self.chunks.len() * CHUNK_ROWS
    }

    fn noise_std(&self, params: &[T], obj: &Objective) -> T {
        match self.layout.noise {
            Some(i) => params[i].exp(),
            None => T::from_f64(obj.noise_std),
        }
    }

    fn refresh_sigma(&mut self, params: &[T]) {
        let d = self.layout.dense_len;
        for ((s, ds), &r) in self
            .sigma
            .iter_mut()
            .zip(&mut self.dsigma)
            .zip(&params[d..2 * d])
        {
            (*s, *ds) = softplus_and_sigmoid(r);
        }
    }

    fn draw_weights<R: Rng + ?Sized>(&mut self, params: &[T], rng: &mut R) {
        T::fill_standard_normal(rng, &mut self.eps);
        let d = self.layout.dense_len;
        sample_weights(&params[..d], &self.sigma, &self.eps, &mut self.w);
    }

    /// The objective `J` on `x[rows, n_in]`, `y[rows]` (rows <= capacity)
    /// and its gradient w.r.t. every parameter, written to `grad` (same
    /// layout as `params`). Draws `L * D` normals from `rng` (BNN).
    #[allow(clippy::too_many_arguments)]
    pub fn loss_and_grad<R: Rng + ?Sized>(
        &mut self,
        params: &[T],
        x: &[T],
        y: &[T],
        rows: usize,
        obj: &Objective,
        rng: &mut R,
        grad: &mut [T],
    ) -> StepLoss {
        debug_assert!(rows > 0 && rows <= self.capacity());
        let d = self.layout.dense_len;
        grad.fill(T::ZERO);
        match self.layout.kind {
            Kind::Dnn | Kind::Dropout | Kind::Ensemble => {
                let scale = T::ONE / T::from_f64(rows as f64);
                let dropout = obj.dropout.map(|d| (d, rng.next_u64()));
                let (sum, _) = run_chunks(
                    &self.layout,
                    self.threads,
                    &mut self.chunks,
                    &params[..d],
                    &mut grad[..d],
                    x,
                    y,
                    rows,
                    DataLoss::Squared { scale },
                    true,
                    dropout,
                );
                let data = sum / rows as f64;
                StepLoss {
                    data,
                    kl: 0.0,
                    loss: data,
                }
            }
            Kind::Bnn => {
                self.refresh_sigma(params);
                let prior = T::from_f64(obj.prior_std);
                let kl = kl_gaussian(&params[..d], &self.sigma, prior).to_f64();
                let (g_mu, rest) = grad.split_at_mut(d);
                let (g_rho, g_noise) = rest.split_at_mut(d);
                let kl_scale = T::from_f64(obj.kl_weight / obj.n_train as f64);
                kl_backward(
                    &params[..d],
                    &self.sigma,
                    &self.dsigma,
                    prior,
                    kl_scale,
                    g_mu,
                    g_rho,
                );
                let l = obj.mc_samples.max(1);
                let per = (rows * l) as f64;
                let loss = DataLoss::GaussianNll {
                    noise_std: self.noise_std(params, obj),
                    scale: T::from_f64(1.0 / per),
                };
                let (mut sum, mut dls) = (0.0, 0.0);
                for _ in 0..l {
                    self.draw_weights(params, rng);
                    let (s, q) = run_chunks(
                        &self.layout,
                        self.threads,
                        &mut self.chunks,
                        &self.w,
                        &mut self.dense_grad,
                        x,
                        y,
                        rows,
                        loss,
                        true,
                        None,
                    );
                    posterior_backward(&self.dense_grad, &self.eps, &self.dsigma, g_mu, g_rho);
                    sum += s;
                    dls += q;
                }
                if self.layout.noise.is_some() {
                    g_noise[0] = T::from_f64(dls / per);
                }
                let data = sum / per;
                StepLoss {
                    data,
                    kl,
                    loss: data + obj.kl_weight * kl / obj.n_train as f64,
                }
            }
        }
    }

    /// The objective on any number of rows (forward only, in blocks of the
    /// capacity), with `mc` weight draws for the BNN.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate<R: Rng + ?Sized>(
        &mut self,
        params: &[T],
        x: &[T],
        y: &[T],
        rows: usize,
        obj: &Objective,
        rng: &mut R,
        mc: usize,
    ) -> StepLoss {
        let d = self.layout.dense_len;
        let n_in = self.layout.sizes[0];
        let cap = self.capacity();
        let (draws, kl, loss) = match self.layout.kind {
            Kind::Dnn | Kind::Dropout | Kind::Ensemble => {
                self.w.copy_from_slice(&params[..d]);
                (1, 0.0, DataLoss::Squared { scale: T::ONE })
            }
            Kind::Bnn => {
                self.refresh_sigma(params);
                let kl =
                    kl_gaussian(&params[..d], &self.sigma, T::from_f64(obj.prior_std)).to_f64();
                let noise_std = self.noise_std(params, obj);
                (
                    mc.max(1),
                    kl,
                    DataLoss::GaussianNll {
                        noise_std,
                        scale: T::ONE,
                    },
                )
            }
        };
        let mut sum = 0.0;
        for _ in 0..draws {
            if self.layout.kind == Kind::Bnn {
                self.draw_weights(params, rng);
            }
            let mut r0 = 0;
            while r0 < rows {
                let rc = cap.min(rows - r0);
                let (s, _) = run_chunks(
                    &self.layout,
                    self.threads,
                    &mut self.chunks,
                    &self.w,
                    &mut self.dense_grad,
                    &x[r0 * n_in..(r0 + rc) * n_in],
                    &y[r0..r0 + rc],
                    rc,
                    loss,
                    false,
                    None,
                );
                sum += s;
                r0 += rc;
            }
        }
        let data = sum / (rows * draws).max(1) as f64;
        StepLoss {
            data,
            kl,
            loss: data + obj.kl_weight * kl / obj.n_train.max(1) as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    fn data(rows: usize, n_in: usize) -> (Vec<f64>, Vec<f64>) {
        let x: Vec<f64> = (0..rows * n_in)
            .map(|i| ((i as f64) * 0.731).sin())
            .collect();
        let y: Vec<f64> = (0..rows).map(|i| ((i as f64) * 0.37).cos() * 0.5).collect();
        (x, y)
    }

    /// The whole objective (all layers, ReLU, sampled weights with fixed
    /// eps, KL, learned noise, two chunks, two threads) against central
    /// differences in f64: the same code that trains in f32.
    fn check(kind: Kind, learn_noise: bool, mc: usize, kl_weight: f64) {
        let sizes = [3, 6, 4, 1];
        let layout = ParamLayout::new(kind, &sizes, learn_noise).unwrap();
        let rows = 70;
        let (x, y) = data(rows, 3);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut p: Vec<f64> = layout.init(&mut rng, 0.3, 0.4);
        for (i, v) in p.iter_mut().enumerate() {
            *v += 0.05 * ((i as f64) * 1.9).sin(); // break symmetry in biases and rho
        }
        let obj = Objective {
            prior_std: 0.7,
            noise_std: 0.3,
            mc_samples: mc,
            n_train: 500,
            kl_weight,
            dropout: (kind == Kind::Dropout).then(|| Dropout::new(0.3)),
        };
        let mut eng = Engine::<f64>::new(layout.clone(), rows, 2);
        let mut grad = vec![0.0; layout.len];
        let mut f = |p: &[f64], g: &mut [f64]| {
            let mut r = Xoshiro256PlusPlus::seed_from_u64(11);
            eng.loss_and_grad(p, &x, &y, rows, &obj, &mut r, g).loss
        };
        let f0 = f(&p, &mut grad);
        assert!(f0.is_finite());
        let mut scratch = vec![0.0; layout.len];
        let h = 1e-6;
        for i in 0..p.len() {
            let mut q = p.clone();
            q[i] = p[i] + h;
            let fp = f(&q, &mut scratch);
            q[i] = p[i] - h;
            let fm = f(&q, &mut scratch);
            let fd = (fp - fm) / (2.0 * h);
            let tol = 1e-6 * (1.0 + fd.abs());
            assert!(
                (fd - grad[i]).abs() < tol,
                "{kind:?} param {i}: fd {fd} vs analytic {}",
                grad[i]
            );
        }
    }

    #[test]
    fn bnn_objective_gradient_matches_finite_differences() {
        check(Kind::Bnn, true, 1, 1.0);
        check(Kind::Bnn, false, 2, 0.01);
    }

    #[test]
    fn dnn_objective_gradient_matches_finite_differences() {
        check(Kind::Dnn, false, 1, 1.0);
    }

    #[test]
    fn the_kl_weight_scales_only_the_kl_term() {
        let layout = ParamLayout::new(Kind::Bnn, &[3, 5, 1], false).unwrap();
        let rows = 40;
        let (x, y) = data(rows, 3);
        let p: Vec<f64> = layout.init(&mut Xoshiro256PlusPlus::seed_from_u64(1), 0.3, 0.2);
        let mut eng = Engine::<f64>::new(layout.clone(), rows, 1);
        let mut grad = vec![0.0; layout.len];
        let mut at = |kl_weight| {
            let obj = Objective {
                prior_std: 0.5,
                noise_std: 0.2,
                mc_samples: 1,
                n_train: 100,
                kl_weight,
                dropout: None,
            };
            let mut r = Xoshiro256PlusPlus::seed_from_u64(5);
            eng.loss_and_grad(&p, &x, &y, rows, &obj, &mut r, &mut grad)
        };
        let (full, tenth) = (at(1.0), at(0.1));
        assert_eq!(full.data, tenth.data);
        assert_eq!(full.kl, tenth.kl);
        assert!(full.kl > 0.0);
        assert!((full.loss - (full.data + full.kl / 100.0)).abs() < 1e-12);
        assert!((tenth.loss - (tenth.data + 0.1 * tenth.kl / 100.0)).abs() < 1e-12);
    }

    /// Training with dropout: the masks are fixed by the seeded step RNG,
    /// so the objective is a smooth function of the weights between kinks.
    #[test]
    fn dropout_objective_gradient_matches_finite_differences() {
        check(Kind::Dropout, false, 1, 1.0);
    }

    #[test]
    fn result_is_bit_identical_for_any_thread_count() {
        let layout = ParamLayout::new(Kind::Bnn, &[3, 8, 1], true).unwrap();
        let (x, y) = data(200, 3);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let p: Vec<f32> = layout.init(&mut rng, 0.05, 0.1);
        let xf: Vec<f32> = x.iter().map(|&v| v as f32).collect();
        let yf: Vec<f32> = y.iter().map(|&v| v as f32).collect();
        let obj = Objective {
            prior_std: 1.0,
            noise_std: 0.1,
            mc_samples: 1,
            n_train: 200,
            kl_weight: 1.0,
            dropout: None,
        };
        let run = |threads| {
            let mut eng = Engine::<f32>::new(layout.clone(), 200, threads);
            let mut g = vec![0.0f32; layout.len];
            let mut r = Xoshiro256PlusPlus::seed_from_u64(5);
            let l = eng.loss_and_grad(&p, &xf, &yf, 200, &obj, &mut r, &mut g);
            (l, g.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
        };
        let one = run(1);
        for t in 2..5 {
            assert_eq!(run(t), one, "threads = {t}");
        }
    }
}
