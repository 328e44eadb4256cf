//! Where episodes of the lateral task start: fixed, or at an arc length
//! drawn uniformly along the track and an offset drawn uniformly within a
//! fraction of the half width, from a generator the caller owns and seeds.

use bayesteer_sim::{Result, SimError, Track};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// Random starts on an open track stay this far before its end, m: a car
/// started closer would end its episode before it could steer.
pub const END_MARGIN_M: f64 = 50.0;

/// How episodes start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartConfig {
    /// Draw the start (arc length and offset) at random; else use `s`,
    /// `offset`.
    pub random: bool,
    /// Fixed start arc length, m.
    pub s: f64,
    /// Fixed start offset from the centreline, m (+ left).
    pub offset: f64,
    /// Largest random offset as a fraction of the half width, in [0, 1].
    pub offset_fraction: f64,
}

impl Default for StartConfig {
    fn default() -> Self {
        StartConfig {
            random: true,
            s: 0.0,
            offset: 0.0,
            offset_fraction: 0.5,
        }
    }
}

/// One drawn start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartState {
    /// Arc length, m.
    pub s: f64,
    /// Offset from the centreline, m (+ left).
    pub offset: f64,
}

impl StartConfig {
    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        if !(self.offset_fraction.is_finite() && (0.0..=1.0).contains(&self.offset_fraction)) {
            return Err(SimError::param(
                "StartConfig.offset_fraction",
                format!("must be in [0, 1], got {}", self.offset_fraction),
            ));
        }
        for (name, v) in [("s", self.s), ("offset", self.offset)] {
            if !v.is_finite() {
                return Err(SimError::param(
                    format!("StartConfig.{name}"),
                    format!("must be finite, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// The start of the next episode on `track`: drawn from `rng` when
    /// random (s uniform over the track, or over all but its last
    /// [`END_MARGIN_M`] when open), else the fixed one (`rng` untouched).
    pub fn draw<R: Rng + ?Sized>(&self, track: &Track, rng: &mut R) -> StartState {
        if !self.random {
            return StartState {
                s: self.s,
                offset: self.offset,
            };
        }
        let span = if track.is_closed() {
            track.length()
        } else {
            (track.length() - END_MARGIN_M).max(0.0)
        };
        let s = if span > 0.0 {
            rng.random_range(0.0..span)
        } else {
            0.0
        };
        let half = self.offset_fraction * 0.5 * track.width();
        let offset = if half > 0.0 {
            rng.random_range(-half..half)
        } else {
            0.0
        };
        StartState { s, offset }
    }
}

#[cfg(test)]
mod tests {
    use bayesteer_sim::track::catalog::load_track;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    use super::*;

    fn draws(track: &Track, cfg: &StartConfig, seed: u64, n: usize) -> Vec<StartState> {
        let mut rng = StdRng::seed_from_u64(seed);
        (0..n).map(|_| cfg.draw(track, &mut rng)).collect()
    }

    #[test]
    fn random_starts_are_reproducible_from_the_seed_and_within_bounds() {
        let track = load_track("oakfield").unwrap();
        let cfg = StartConfig::default();
        let a = draws(&track, &cfg, 7, 200);
        assert_eq!(a, draws(&track, &cfg, 7, 200));
        assert_ne!(a, draws(&track, &cfg, 8, 200));
        let half = cfg.offset_fraction * 0.5 * track.width();
        for st in &a {
            assert!((0.0..track.length()).contains(&st.s), "{st:?}");
            assert!(st.offset.abs() <= half, "{st:?}");
        }
        // The draws cover the track, not one corner of it.
        let far = a.iter().filter(|st| st.s > 0.5 * track.length()).count();
        assert!((50..150).contains(&far), "{far} of 200 in the second half");
    }

    #[test]
    fn open_tracks_keep_the_end_margin() {
        let spec = "name = \"strip\"\nwidth = 10.0\nclosed = false\n\
                    [[segment]]\ntype = \"straight\"\nlength = 120.0\n";
        let track = bayesteer_sim::track::toml_format::parse(spec, "strip").unwrap();
        assert!(!track.is_closed());
        for st in draws(&track, &StartConfig::default(), 1, 500) {
            assert!(st.s < track.length() - END_MARGIN_M, "{st:?}");
        }
    }

    #[test]
    fn a_fixed_start_ignores_the_generator() {
        let track = load_track("oakfield").unwrap();
        let cfg = StartConfig {
            random: false,
            s: 12.0,
            offset: -1.0,
            ..StartConfig::default()
        };
        let st = cfg.draw(&track, &mut StdRng::seed_from_u64(3));
        assert_eq!(
            st,
            StartState {
                s: 12.0,
                offset: -1.0
            }
        );
        let bad = StartConfig {
            offset_fraction: 1.5,
            ..StartConfig::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("offset_fraction")
        );
    }
}
