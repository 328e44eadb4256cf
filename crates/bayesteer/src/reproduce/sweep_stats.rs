//! What the CoV sweep measures on the ticks of its drives: where each tick
//! is (a straight, a hairpin or another bend) and, per part, the fraction
//! of ticks with |CoV| > 3 (the paper's threshold) and > 300 (the paper's
//! threshold without the factor 100, |std / mean| > 3), the mean MC std and
//! the median |mean steer|. Parts of several drives pool tick by tick.

use anyhow::Result;
use bayesteer_sim::Track;
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::track::hairpin::{Hairpin, hairpins};
use serde::Serialize;

use crate::drive::TickLog;

/// The paper's threshold on |CoV|, %.
pub const COV_LIMIT: f64 = 3.0;

/// The paper's threshold read without the factor 100: |std / mean| > 3,
/// i.e. |CoV| > 300 in our units (CoV = 100 std / mean).
pub const COV_LIMIT_NO_100: f64 = 300.0;

/// Where a tick is on its track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Where {
    /// Zero curvature, outside every hairpin.
    Straight,
    /// Inside a hairpin ([`bayesteer_sim::track::hairpin`]).
    Hairpin,
    /// Any other bend.
    Bend,
}

/// A track and its hairpins, to place ticks.
pub struct Places {
    track: Track,
    pins: Vec<Hairpin>,
}

impl Places {
    /// Loads `track` and finds its hairpins.
    pub fn of(track: &str) -> Result<Places> {
        let track = load_track(track)?;
        let pins = hairpins(&track);
        Ok(Places { track, pins })
    }

    /// Where arc length `s` is.
    pub fn at(&self, s: f64) -> Where {
        if self.pins.iter().any(|p| p.contains(&self.track, s)) {
            Where::Hairpin
        } else if self.track.curvature_at(s) == 0.0 {
            Where::Straight
        } else {
            Where::Bend
        }
    }
}

/// The ticks of one part (straights or hairpins) of one or more drives.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Part {
    over_3: usize,
    over_300: usize,
    sum_std: f64,
    abs_mean: Vec<f64>,
}

impl Part {
    fn add(&mut self, cov: f64, std: f64, mean: f64) {
        self.over_3 += usize::from(cov.abs() > COV_LIMIT);
        self.over_300 += usize::from(cov.abs() > COV_LIMIT_NO_100);
        self.sum_std += std;
        self.abs_mean.push(mean.abs());
    }

    /// Adds the ticks of `other`.
    pub fn merge(&mut self, other: &Part) {
        self.over_3 += other.over_3;
        self.over_300 += other.over_300;
        self.sum_std += other.sum_std;
        self.abs_mean.extend_from_slice(&other.abs_mean);
    }

    /// Its figures.
    pub fn stats(&self) -> PartStats {
        let n = self.abs_mean.len();
        let frac = |k: usize| (n > 0).then(|| k as f64 / n as f64);
        let mut m = self.abs_mean.clone();
        m.sort_by(f64::total_cmp);
        PartStats {
            ticks: n,
            cov_over_3: frac(self.over_3),
            cov_over_300: frac(self.over_300),
            std: (n > 0).then(|| self.sum_std / n as f64),
            median_abs_mean: m.get(n / 2).copied(),
        }
    }
}

/// The figures of a [`Part`]; `None` where it has no tick.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PartStats {
    /// Ticks in the part.
    pub ticks: usize,
    /// Fraction of its ticks with |CoV| > 3.
    pub cov_over_3: Option<f64>,
    /// Fraction of its ticks with |CoV| > 300 (|std / mean| > 3).
    pub cov_over_300: Option<f64>,
    /// Mean MC std of the steering.
    pub std: Option<f64>,
    /// Median |mean steer|.
    pub median_abs_mean: Option<f64>,
}

/// What the sweep measures on one drive.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DriveStats {
    /// On straights.
    pub straight: PartStats,
    /// At hairpins.
    pub hairpin: PartStats,
    /// The ticks behind them, to pool drives (not serialised).
    #[serde(skip)]
    pub parts: [Part; 2],
}

/// [`DriveStats`] of the ticks of a drive on `track`.
pub fn drive_stats(track: &str, ticks: &TickLog) -> Result<DriveStats> {
    let places = Places::of(track)?;
    let mut parts = [Part::default(), Part::default()];
    for i in 0..ticks.len() {
        let k = match places.at(ticks.s[i]) {
            Where::Straight => 0,
            Where::Hairpin => 1,
            Where::Bend => continue,
        };
        parts[k].add(ticks.cov[i], ticks.std[i], ticks.mean[i]);
    }
    Ok(DriveStats {
        straight: parts[0].stats(),
        hairpin: parts[1].stats(),
        parts,
    })
}

/// The straights and hairpins of several drives pooled tick by tick.
pub fn pool<'a>(stats: impl IntoIterator<Item = &'a DriveStats>) -> DriveStats {
    let mut parts = [Part::default(), Part::default()];
    for s in stats {
        parts[0].merge(&s.parts[0]);
        parts[1].merge(&s.parts[1]);
    }
    DriveStats {
        straight: parts[0].stats(),
        hairpin: parts[1].stats(),
        parts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_part_counts_both_readings_of_the_threshold() {
        let mut p = Part::default();
        // |CoV| 2 (quiet), 50 (paper's trigger only), 400 (both).
        p.add(2.0, 0.001, 0.05);
        p.add(-50.0, 0.002, -0.004);
        p.add(400.0, 0.003, 0.00075);
        let s = p.stats();
        assert_eq!(s.ticks, 3);
        assert_eq!(s.cov_over_3, Some(2.0 / 3.0));
        assert_eq!(s.cov_over_300, Some(1.0 / 3.0));
        assert!((s.std.unwrap() - 0.002).abs() < 1e-12);
        assert_eq!(s.median_abs_mean, Some(0.004));
    }

    #[test]
    fn pooling_weighs_every_tick_alike() {
        let mut a = Part::default();
        a.add(10.0, 0.01, 0.1);
        let mut b = Part::default();
        for _ in 0..3 {
            b.add(1.0, 0.03, 0.2);
        }
        let da = DriveStats {
            straight: a.stats(),
            parts: [a, Part::default()],
            ..DriveStats::default()
        };
        let db = DriveStats {
            straight: b.stats(),
            parts: [b, Part::default()],
            ..DriveStats::default()
        };
        let p = pool([&da, &db]);
        assert_eq!(p.straight.ticks, 4);
        assert_eq!(p.straight.cov_over_3, Some(0.25));
        assert!((p.straight.std.unwrap() - 0.025).abs() < 1e-12);
        assert_eq!(p.hairpin.ticks, 0);
        assert_eq!(p.hairpin.cov_over_3, None);
    }
}
