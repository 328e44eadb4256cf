//! The study's statistics, each a pure function checked on hand-made
//! numbers: Wilson score intervals for rates, quantiles, AUROC (ties
//! counted half), the score threshold that reaches a precision, and the
//! lead time an alarm gives before a failure.

use serde::{Deserialize, Serialize};

/// A rate with its 95 % Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Events.
    pub k: u64,
    /// Trials.
    pub n: u64,
    /// k / n.
    pub rate: f64,
    /// Lower end of the 95 % interval.
    pub lo: f64,
    /// Upper end of the 95 % interval.
    pub hi: f64,
}

/// z of a two-sided 95 % normal interval.
const Z95: f64 = 1.959_963_984_540_054;

/// `k` events in `n` trials with the 95 % Wilson score interval; none when
/// `n` is 0.
pub fn wilson(k: u64, n: u64) -> Option<Rate> {
    if n == 0 {
        return None;
    }
    let (kf, nf) = (k as f64, n as f64);
    let p = kf / nf;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * nf)) / (1.0 + z2 / nf);
    let half = Z95 / (1.0 + z2 / nf) * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    Some(Rate {
        k,
        n,
        rate: p,
        lo: (centre - half).max(0.0),
        hi: (centre + half).min(1.0),
    })
}

/// The `q` quantile (0..1) of `values` by linear interpolation between
/// order statistics; none when empty.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    let next = v[(i + 1).min(v.len() - 1)];
    Some(v[i] + frac * (next - v[i]))
}

/// Area under the ROC curve of `scores` (higher: more likely positive)
/// against `labels`: the probability that a random positive scores above a
/// random negative, ties counted half. None without both classes.
pub fn auroc(scores: &[f64], labels: &[bool]) -> Option<f64> {
    let mut idx: Vec<usize> = (0..scores.len().min(labels.len())).collect();
    idx.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    let (mut rank_sum, mut pos) = (0.0, 0u64);
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && scores[idx[j + 1]] == scores[idx[i]] {
            j += 1;
        }
        // Ranks i+1 ..= j+1 share their mean.
        let mean_rank = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            if labels[k] {
                rank_sum += mean_rank;
                pos += 1;
            }
        }
        i = j + 1;
    }
    let neg = idx.len() as u64 - pos;
    if pos == 0 || neg == 0 {
        return None;
    }
    let (p, n) = (pos as f64, neg as f64);
    Some((rank_sum - p * (p + 1.0) / 2.0) / (p * n))
}

/// The lowest threshold `t` such that "score >= t" has precision at least
/// `precision` (the alarm with the most recall at that precision); none if
/// no threshold reaches it.
pub fn threshold_at_precision(scores: &[f64], labels: &[bool], precision: f64) -> Option<f64> {
    let mut idx: Vec<usize> = (0..scores.len().min(labels.len())).collect();
    idx.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]));
    let (mut tp, mut all) = (0u64, 0u64);
    let mut best = None;
    let mut i = 0;
    while i < idx.len() {
        let t = scores[idx[i]];
        while i < idx.len() && scores[idx[i]] == t {
            all += 1;
            tp += u64::from(labels[idx[i]]);
            i += 1;
        }
        if tp > 0 && tp as f64 >= precision * all as f64 {
            best = Some(t);
        }
    }
    best
}

/// One drive's signal for the lead time: tick times, scores and when it
/// failed (none: it did not).
#[derive(Debug, Clone, Copy)]
pub struct ScoredDrive<'a> {
    /// Tick times, s, rising.
    pub time: &'a [f64],
    /// The score of each tick.
    pub score: &'a [f64],
    /// Time of the failure, s.
    pub failure: Option<f64>,
}

/// For each drive that failed: the seconds from the first tick scoring at
/// least `threshold` (before the failure) to the failure; none for a
/// failing drive with no such tick.
pub fn lead_times(drives: &[ScoredDrive<'_>], threshold: f64) -> Vec<Option<f64>> {
    drives
        .iter()
        .filter_map(|d| {
            let fail = d.failure?;
            let first = d
                .time
                .iter()
                .zip(d.score)
                .find(|(t, s)| **t < fail && **s >= threshold)
                .map(|(t, _)| fail - t);
            Some(first)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // 0 of 10: [0, 0.2775]; 5 of 10: [0.2366, 0.7634] (Wilson 1927,
        // as tabulated by Newcombe 1998).
        let r = wilson(0, 10).unwrap();
        assert_eq!(r.lo, 0.0);
        assert!((r.hi - 0.2775).abs() < 1e-4, "{r:?}");
        let r = wilson(5, 10).unwrap();
        assert!((r.lo - 0.2366).abs() < 1e-4 && (r.hi - 0.7634).abs() < 1e-4);
        assert!(wilson(0, 0).is_none());
    }

    #[test]
    fn quantiles_interpolate() {
        let v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(quantile(&v, 0.5), Some(2.5));
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert!((quantile(&v, 0.1).unwrap() - 1.3).abs() < 1e-12);
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn auroc_of_known_orderings() {
        let l = [false, false, true, true];
        assert_eq!(auroc(&[0.1, 0.2, 0.3, 0.4], &l), Some(1.0));
        assert_eq!(auroc(&[0.4, 0.3, 0.2, 0.1], &l), Some(0.0));
        assert_eq!(auroc(&[1.0, 1.0, 1.0, 1.0], &l), Some(0.5));
        // (positive, negative) pairs: 0.3 beats 0.1 and 0.25, 0.2 beats
        // 0.1 only: 3 of 4.
        assert_eq!(
            auroc(&[0.1, 0.25, 0.3, 0.2], &[false, false, true, true]),
            Some(0.75)
        );
        assert_eq!(auroc(&[0.1, 0.2], &[true, true]), None);
    }

    #[test]
    fn threshold_reaching_a_precision() {
        // Sorted down: 0.9 T, 0.8 T, 0.7 F, 0.6 T, 0.5 F. Precision at
        // >= 0.9: 1, >= 0.8: 1, >= 0.7: 2/3, >= 0.6: 3/4, >= 0.5: 3/5.
        let s = [0.5, 0.6, 0.7, 0.8, 0.9];
        let l = [false, true, false, true, true];
        assert_eq!(threshold_at_precision(&s, &l, 0.9), Some(0.8));
        assert_eq!(threshold_at_precision(&s, &l, 0.75), Some(0.6));
        assert_eq!(threshold_at_precision(&s, &[false; 5], 0.9), None);
    }

    #[test]
    fn lead_time_from_the_first_alarm() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let s = [0.0, 0.5, 0.9, 0.2, 0.9];
        let d = [
            ScoredDrive {
                time: &t,
                score: &s,
                failure: Some(4.5),
            },
            ScoredDrive {
                time: &t,
                score: &s,
                failure: Some(1.5),
            },
            ScoredDrive {
                time: &t,
                score: &s,
                failure: None,
            },
        ];
        assert_eq!(lead_times(&d, 0.8), vec![Some(2.5), None]);
    }
}
