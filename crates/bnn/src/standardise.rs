//! Input standardisation `x' = (x - mean) / std` per input column, with
//! statistics from the training split, stored in the model.

use serde::{Deserialize, Serialize};

/// Per-column mean and std of the training inputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Standardiser {
    /// Column means (input units, e.g. metres for LIDAR ranges).
    pub mean: Vec<f32>,
    /// Column standard deviations (input units); a constant column gets 1
    /// so it maps to 0 instead of dividing by zero.
    pub std: Vec<f32>,
}

/// Columns with a std below this are treated as constant.
const MIN_STD: f64 = 1e-6;

impl Standardiser {
    /// Statistics of the given rows of `inputs[_, n_in]` (population std).
    pub fn fit(inputs: &[f32], n_in: usize, rows: &[usize]) -> Self {
        let mut mean = vec![0.0f64; n_in];
        let mut sq = vec![0.0f64; n_in];
        for &r in rows {
            for (j, &v) in inputs[r * n_in..(r + 1) * n_in].iter().enumerate() {
                mean[j] += v as f64;
            }
        }
        let n = rows.len().max(1) as f64;
        for m in &mut mean {
            *m /= n;
        }
        for &r in rows {
            for (j, &v) in inputs[r * n_in..(r + 1) * n_in].iter().enumerate() {
                sq[j] += (v as f64 - mean[j]).powi(2);
            }
        }
        let std = sq
            .iter()
            .map(|&s| {
                let s = (s / n).sqrt();
                if s < MIN_STD { 1.0 } else { s as f32 }
            })
            .collect();
        Standardiser {
            mean: mean.iter().map(|&m| m as f32).collect(),
            std,
        }
    }

    /// Number of input columns.
    pub fn len(&self) -> usize {
        self.mean.len()
    }

    /// Whether there are no columns.
    pub fn is_empty(&self) -> bool {
        self.mean.is_empty()
    }

    /// Standardises one row `x[n_in]` into `out[n_in]`.
    #[inline]
    pub fn apply(&self, x: &[f32], out: &mut [f32]) {
        for (((o, &v), &m), &s) in out.iter_mut().zip(x).zip(&self.mean).zip(&self.std) {
            *o = (v - m) / s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_uses_only_the_given_rows_and_guards_constant_columns() {
        let x = [1.0, 5.0, 3.0, 5.0, 100.0, 7.0];
        let s = Standardiser::fit(&x, 2, &[0, 1]);
        assert_eq!(s.mean, vec![2.0, 5.0]);
        assert_eq!(s.std, vec![1.0, 1.0]);
        let mut o = [0.0; 2];
        s.apply(&[3.0, 5.0], &mut o);
        assert_eq!(o, [1.0, 0.0]);
    }
}
