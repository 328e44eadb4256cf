//! Input novelty, usable with any model: how far a standardised scan lies
//! from the training scans, by two measures fitted at training time and
//! stored in the model file.
//!
//! - **Mahalanobis distance** to the training distribution:
//!   `sqrt((z - mu)^T (S + r I)^-1 (z - mu))` with `mu`, `S` the mean and
//!   (population) covariance of the standardised training scans and a small
//!   ridge `r` ([`RIDGE`]) so constant beams (a wall always at the same
//!   range) do not make `S` singular. Stored as `mu` and `L^-1`, the inverse
//!   of the Cholesky factor of `S + r I`: the distance is `|L^-1 (z - mu)|`.
//! - **k-nearest-neighbour distance**: the mean Euclidean distance from `z`
//!   to its `k` nearest rows of a seeded subsample of the standardised
//!   training scans (the subsample is stored).
//!
//! Both are 0-based distances in standardised units: the k-NN distance
//! (`k = 1`) is exactly 0 on a scan of the subsample, and both grow as a
//! scan moves away from the data.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{BnnError, Result};
use crate::model::Model;

/// Ridge added to the covariance diagonal (standardised units squared).
pub const RIDGE: f64 = 1e-3;

/// How the novelty statistics are fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct NoveltyParams {
    /// Rows of the training split kept for the k-NN distance (all when
    /// fewer).
    pub subsample: usize,
    /// Neighbours averaged (at least 1).
    pub k: usize,
}

/// The novelty of one scan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NoveltyScore {
    /// Mahalanobis distance to the training scans (standardised units).
    pub mahalanobis: f32,
    /// Mean distance to the k nearest training scans of the subsample.
    pub knn: f32,
}

/// The fitted statistics (standardised inputs).
#[derive(Clone, Debug, PartialEq)]
pub struct Novelty {
    pub(crate) n_in: usize,
    /// Mean of the standardised training scans `[n_in]`.
    pub(crate) mean: Vec<f32>,
    /// `L^-1`, lower-triangular, row-major `[n_in, n_in]`.
    pub(crate) inv_chol: Vec<f32>,
    /// The subsample, row-major `[rows, n_in]`.
    pub(crate) scans: Vec<f32>,
    pub(crate) k: usize,
    /// Rows the mean and covariance came from.
    pub(crate) fit_rows: usize,
}

impl Novelty {
    /// Fits the statistics on `x[rows, n_in]` (standardised scans); the
    /// subsample is drawn from `rng`. `rows >= 1`.
    pub(crate) fn fit<R: Rng + ?Sized>(
        x: &[f32],
        n_in: usize,
        p: NoveltyParams,
        rng: &mut R,
    ) -> Novelty {
        let rows = x.len() / n_in;
        let mut mean = vec![0.0f64; n_in];
        for r in x.chunks_exact(n_in) {
            for (m, &v) in mean.iter_mut().zip(r) {
                *m += v as f64;
            }
        }
        for m in &mut mean {
            *m /= rows.max(1) as f64;
        }
        // covariance [n_in, n_in], lower triangle filled then mirrored
        let mut cov = vec![0.0f64; n_in * n_in];
        let mut d = vec![0.0f64; n_in];
        for r in x.chunks_exact(n_in) {
            for ((di, &v), &m) in d.iter_mut().zip(r).zip(&mean) {
                *di = v as f64 - m;
            }
            for i in 0..n_in {
                for j in 0..=i {
                    cov[i * n_in + j] += d[i] * d[j];
                }
            }
        }
        for i in 0..n_in {
            for j in 0..=i {
                cov[i * n_in + j] /= rows.max(1) as f64;
            }
            cov[i * n_in + i] += RIDGE;
        }
        let l = cholesky(&cov, n_in);
        let inv = invert_lower(&l, n_in);
        let keep = p.subsample.min(rows).max(1);
        let mut idx = rand::seq::index::sample(rng, rows, keep).into_vec();
        idx.sort_unstable();
        let scans = idx
            .iter()
            .flat_map(|&r| x[r * n_in..(r + 1) * n_in].iter().copied())
            .collect();
        Novelty {
            n_in,
            mean: mean.iter().map(|&m| m as f32).collect(),
            inv_chol: inv.iter().map(|&v| v as f32).collect(),
            scans,
            k: p.k.clamp(1, keep),
            fit_rows: rows,
        }
    }

    /// Rows of the k-NN subsample.
    pub fn subsample_rows(&self) -> usize {
        self.scans.len() / self.n_in
    }

    /// Row `i` of the k-NN subsample (a standardised training scan).
    pub fn subsample_row(&self, i: usize) -> Option<&[f32]> {
        self.scans.chunks_exact(self.n_in).nth(i)
    }

    /// Neighbours averaged by the k-NN distance.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Training rows the mean and covariance were fitted on.
    pub fn fit_rows(&self) -> usize {
        self.fit_rows
    }

    /// Mahalanobis distance of a standardised scan `z[n_in]` (see
    /// [`Standardiser::apply`](crate::Standardiser::apply)); `work[n_in]`
    /// is scratch.
    pub fn mahalanobis(&self, z: &[f32], work: &mut [f32]) -> f32 {
        let n = self.n_in;
        for ((w, &v), &m) in work.iter_mut().zip(z).zip(&self.mean) {
            *w = v - m;
        }
        let mut sum = 0.0f32;
        for i in 0..n {
            // row i of L^-1 has entries 0..=i
            let row = &self.inv_chol[i * n..i * n + i + 1];
            let y: f32 = row.iter().zip(&work[..=i]).map(|(a, b)| a * b).sum();
            sum += y * y;
        }
        sum.sqrt()
    }

    /// Mean distance of `z[n_in]` to its `k` nearest subsample rows; `best`
    /// is scratch (`k` slots).
    pub fn knn(&self, z: &[f32], best: &mut Vec<f32>) -> f32 {
        best.clear();
        best.resize(self.k, f32::INFINITY);
        for r in self.scans.chunks_exact(self.n_in) {
            let d2: f32 = r.iter().zip(z).map(|(a, b)| (a - b) * (a - b)).sum();
            // `best` sorted ascending: insert when closer than the k-th
            if d2 < best[self.k - 1] {
                let mut i = self.k - 1;
                while i > 0 && best[i - 1] > d2 {
                    best[i] = best[i - 1];
                    i -= 1;
                }
                best[i] = d2;
            }
        }
        best.iter().map(|d2| d2.sqrt()).sum::<f32>() / self.k as f32
    }
}

impl Model {
    /// The input-novelty score of one scan `x[n_in]` (raw units, e.g.
    /// metres); an error for a bad input or a model without novelty
    /// statistics. (A [`Predictor`](crate::Predictor) with
    /// `set_novelty(true)` computes it with every prediction, allocating
    /// nothing.)
    pub fn novelty(&self, x: &[f32]) -> Result<NoveltyScore> {
        let stats = self.novelty.as_ref().ok_or_else(|| {
            BnnError::PredictInput("the model holds no novelty statistics".into())
        })?;
        let n_in = self.n_inputs();
        if x.len() != n_in {
            return Err(BnnError::PredictInput(format!(
                "expected one input of {n_in} values, got {}",
                x.len()
            )));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(BnnError::PredictInput(format!("value {i} is {}", x[i])));
        }
        let mut z = vec![0.0f32; n_in];
        self.standardiser.apply(x, &mut z);
        let mut work = vec![0.0f32; n_in];
        Ok(NoveltyScore {
            mahalanobis: stats.mahalanobis(&z, &mut work),
            knn: stats.knn(&z, &mut Vec::new()),
        })
    }
}

/// Cholesky factor `L` (lower, row-major) of a symmetric positive definite
/// `a[n, n]` whose lower triangle is filled.
fn cholesky(a: &[f64], n: usize) -> Vec<f64> {
    let mut l = vec![0.0f64; n * n];
    for i in 0..n {
        for j in 0..=i {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = if i == j {
                // the ridge keeps the pivot positive
                s.max(RIDGE * 1e-6).sqrt()
            } else {
                s / l[j * n + j]
            };
        }
    }
    l
}

/// `L^-1` of a lower-triangular `l[n, n]` (forward substitution per column).
fn invert_lower(l: &[f64], n: usize) -> Vec<f64> {
    let mut inv = vec![0.0f64; n * n];
    for c in 0..n {
        for i in c..n {
            let mut s = if i == c { 1.0 } else { 0.0 };
            for k in c..i {
                s -= l[i * n + k] * inv[k * n + c];
            }
            inv[i * n + c] = s / l[i * n + i];
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    fn data(rows: usize, n: usize) -> Vec<f32> {
        // correlated columns: column j mixes two latent waves
        (0..rows * n)
            .map(|i| {
                let (r, j) = ((i / n) as f32, (i % n) as f32);
                (r * 0.37).sin() * (1.0 + 0.1 * j) + (r * (0.53 + 0.17 * j)).sin()
            })
            .collect()
    }

    #[test]
    fn inverse_cholesky_inverts_the_covariance() {
        let a = [4.0, 0.0, 0.0, 2.0, 3.0, 0.0, 0.6, 0.4, 2.0];
        let l = cholesky(&a, 3);
        let inv = invert_lower(&l, 3);
        // (L^-1) L = I
        for i in 0..3 {
            for j in 0..3 {
                let v: f64 = (0..3).map(|k| inv[i * 3 + k] * l[k * 3 + j]).sum();
                assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn mean_squared_distance_over_the_fit_rows_is_the_dimension() {
        // mean of d^2 = trace((S + rI)^-1 S), which is n_in less a ridge term
        let (rows, n) = (400, 5);
        let x = data(rows, n);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let nv = Novelty::fit(
            &x,
            n,
            NoveltyParams {
                subsample: 50,
                k: 1,
            },
            &mut rng,
        );
        let mut w = vec![0.0; n];
        let mean_d2: f64 = x
            .chunks_exact(n)
            .map(|r| (nv.mahalanobis(r, &mut w) as f64).powi(2))
            .sum::<f64>()
            / rows as f64;
        assert!(mean_d2 < n as f64 && mean_d2 > n as f64 - 0.2, "{mean_d2}");
        assert!(nv.mahalanobis(&nv.mean.clone(), &mut w) < 1e-6);
    }
}
