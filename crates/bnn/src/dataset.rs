//! Checks of a training dataset (shape, emptiness, NaN / infinite values)
//! and the seeded train/validation split.

use rand::Rng;
use rand::seq::SliceRandom;

use crate::error::{BnnError, Result};

/// Checks `inputs[rows, n_inputs]` and `targets[rows]`; returns `rows`.
pub fn check_dataset(inputs: &[f32], n_inputs: usize, targets: &[f32]) -> Result<usize> {
    if n_inputs == 0 {
        return Err(BnnError::DatasetShape("n_inputs is 0".into()));
    }
    if targets.is_empty() && inputs.is_empty() {
        return Err(BnnError::EmptyDataset);
    }
    if !inputs.len().is_multiple_of(n_inputs) {
        return Err(BnnError::DatasetShape(format!(
            "{} input values are not a whole number of rows of {n_inputs}",
            inputs.len()
        )));
    }
    let rows = inputs.len() / n_inputs;
    if rows != targets.len() {
        return Err(BnnError::DatasetShape(format!(
            "{rows} input rows but {} targets",
            targets.len()
        )));
    }
    let mut count = 0;
    let mut first: Option<(usize, String)> = None;
    for r in 0..rows {
        for (j, v) in inputs[r * n_inputs..(r + 1) * n_inputs].iter().enumerate() {
            if !v.is_finite() {
                count += 1;
                first.get_or_insert((r, format!("input column {j}")));
            }
        }
        if !targets[r].is_finite() {
            count += 1;
            first.get_or_insert((r, "target".into()));
        }
    }
    if let Some((row, column)) = first {
        return Err(BnnError::NonFinite { count, row, column });
    }
    Ok(rows)
}

/// Row indices of the training and validation splits.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Split {
    pub train: Vec<usize>,
    pub val: Vec<usize>,
}

/// A random split: `round(rows * val_fraction)` (at least 1) rows validate,
/// the rest (at least 2) train.
pub(crate) fn split<R: Rng + ?Sized>(rows: usize, val_fraction: f64, rng: &mut R) -> Result<Split> {
    let n_val = ((rows as f64 * val_fraction).round() as usize).max(1);
    if rows < n_val + 2 {
        return Err(BnnError::TooSmallToSplit { rows, val_fraction });
    }
    let mut idx: Vec<usize> = (0..rows).collect();
    idx.shuffle(rng);
    let train = idx.split_off(n_val);
    Ok(Split { train, val: idx })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    #[test]
    fn non_finite_values_are_counted_and_located() {
        let x = [1.0, 2.0, 3.0, f32::NAN, 5.0, f32::INFINITY];
        let y = [0.0, 0.0, f32::NAN];
        match check_dataset(&x, 2, &y) {
            Err(BnnError::NonFinite { count, row, column }) => {
                assert_eq!((count, row, column.as_str()), (3, 1, "input column 1"));
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            check_dataset(&[], 2, &[]),
            Err(BnnError::EmptyDataset)
        ));
        assert!(matches!(
            check_dataset(&x, 4, &y),
            Err(BnnError::DatasetShape(_))
        ));
        assert!(matches!(
            check_dataset(&x, 2, &[0.0]),
            Err(BnnError::DatasetShape(_))
        ));
    }

    #[test]
    fn split_is_seeded_disjoint_and_complete() {
        let mut r = Xoshiro256PlusPlus::seed_from_u64(1);
        let s = split(100, 0.1, &mut r).unwrap();
        assert_eq!((s.train.len(), s.val.len()), (90, 10));
        let mut all: Vec<usize> = s.train.iter().chain(&s.val).copied().collect();
        all.sort();
        assert_eq!(all, (0..100).collect::<Vec<_>>());
        let mut r2 = Xoshiro256PlusPlus::seed_from_u64(1);
        assert_eq!(split(100, 0.1, &mut r2).unwrap(), s);
        assert!(matches!(
            split(2, 0.1, &mut r),
            Err(BnnError::TooSmallToSplit { rows: 2, .. })
        ));
    }
}
