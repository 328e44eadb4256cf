//! Triggers: the named, configured rule that says whether one tick's metrics
//! are "too uncertain". The handover state machine counts consecutive ticks
//! on which the trigger holds.
//!
//! - `cov:T`: holds when `abs(cov) > T` (percent); the paper's rule is
//!   `cov:3`, and `cov` alone means `cov:3`.
//! - `std:T`: holds when `std > T` (absolute spread, steering units).
//! - `relstd:R:F`: holds when `std > R * max(abs(mean), F)` (relative spread
//!   with a floor).
//! - `calibrated:ALPHA` (`calibrated` alone: ALPHA = [`DEFAULT_ALPHA`],
//!   0.01): the `std` rule with the threshold the model's stored
//!   calibration gives for ALPHA, the (1 - ALPHA) quantile of the std on the
//!   validation split of its training data (so ALPHA is the target share of
//!   in-distribution ticks on which it holds). A model, not this crate,
//!   knows that threshold: the caller replaces the trigger with
//!   [`Trigger::resolve_calibrated`] before building a supervisor, which
//!   refuses an unresolved one. ALPHA is in (0, 1).
//! - `risk:H[:ALPHA]` (ALPHA = [`DEFAULT_ALPHA`] when left out): a learned
//!   failure predictor's probability that within H seconds the network
//!   steers away from the expert or leaves the track, compared with the
//!   threshold it passes on a fraction ALPHA of the held-out ticks it was
//!   trained with (`bayesteer train-risk` stores the predictor in the
//!   model file). Like `calibrated`, the caller resolves it
//!   ([`Trigger::resolve_risk`]) into `riskp:P` before building a
//!   supervisor; H must be the horizon the stored predictor was trained
//!   for. H is finite and > 0.
//! - `spread[:ALPHA]` (ALPHA = [`DEFAULT_ALPHA`] when left out): the `std`
//!   rule with the threshold the (1 - ALPHA) quantile of the network's std
//!   on the ticks of its own rollouts where it drove well (no failure
//!   within the predictor's horizon), measured by `bayesteer train-risk`
//!   and stored with the failure predictor: a spread calibrated on the
//!   states the network visits on the rollout tracks, where `calibrated`
//!   uses the expert's states on the training data. Resolved like `risk`
//!   ([`Trigger::resolve_spread`]) into `std:T`.
//! - `riskp:P`: holds when the tick's risk probability
//!   ([`crate::TickContext::risk`]) is above P, in [0, 1); a supervisor
//!   with it refuses a tick whose context holds no risk.
//! - `never`: never holds; the supervisor monitors and never hands over.
//! - `any(A,B,...)`: holds when any of the triggers in it holds (at least
//!   two; they may nest), e.g. `any(std:0.02,cov:50)`.
//!
//! `relstd` is built to be sound near a zero mean: where `|mean| >= F` it is
//! the CoV rule with threshold `100 * R` (`relstd:0.03:0.02` is `cov:3` there),
//! and where the mean steer is near zero, on straights, it becomes the
//! absolute rule `std > R * F` instead of firing on any spread at all, as the
//! CoV rule does when `100 * std / mean` blows up.
//!
//! Thresholds are finite and not negative; `cov` thresholds must be below
//! [`COV_CAP`] so that a saturated CoV always counts as beyond them; the
//! `relstd` floor must be positive (a zero floor would bring back the CoV
//! problem). [`Display`](std::fmt::Display) writes the string
//! [`FromStr`](std::str::FromStr) reads, with the shortest decimal that reads
//! back to the same number; serde uses the same string.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SupervisorError};
use crate::metrics::{COV_CAP, TickMetrics};

/// The paper's CoV threshold, percent.
pub const PAPER_COV_THRESHOLD: f64 = 3.0;

/// The `alpha` of `calibrated` without one: hand over on 1 % of
/// in-distribution ticks.
pub const DEFAULT_ALPHA: f64 = 0.01;

/// When a tick counts as too uncertain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Trigger {
    /// `cov:T`: `|cov| > threshold`, the paper's rule.
    Cov {
        /// CoV threshold, percent; 0 <= threshold < [`COV_CAP`].
        threshold: f64,
    },
    /// `std:T`: `std > threshold`.
    Std {
        /// Standard deviation threshold, steering units; >= 0.
        threshold: f64,
    },
    /// `relstd:R:F`: `std > ratio * max(|mean|, floor)`.
    RelStd {
        /// Allowed std per unit of |mean| (0.03 is 3 % CoV); >= 0.
        ratio: f64,
        /// The |mean| below which the threshold stops shrinking, steering
        /// units; > 0.
        floor: f64,
    },
    /// `calibrated:ALPHA`: `std` above the model's calibrated threshold
    /// for `alpha`; must be resolved ([`Trigger::resolve_calibrated`])
    /// before a supervisor uses it (unresolved, it never holds).
    Calibrated {
        /// Target share of in-distribution ticks beyond the threshold; in
        /// (0, 1).
        alpha: f64,
    },
    /// `risk:H:ALPHA`: the learned failure predictor for horizon `H`
    /// above its threshold for `alpha`; must be resolved
    /// ([`Trigger::resolve_risk`]) into [`Trigger::RiskAbove`] before a
    /// supervisor uses it.
    Risk {
        /// The predictor's horizon, s; > 0.
        horizon_s: f64,
        /// Target share of held-out ticks beyond the threshold; in (0, 1).
        alpha: f64,
    },
    /// `spread:ALPHA`: `std` above the quantile of the network's std on
    /// its own rollouts (stored with the failure predictor) for `alpha`;
    /// must be resolved ([`Trigger::resolve_spread`]) into
    /// [`Trigger::Std`] before a supervisor uses it.
    Spread {
        /// Target share of the rollouts' well-driven ticks beyond the
        /// threshold; in (0, 1).
        alpha: f64,
    },
    /// `riskp:P`: the tick's risk probability above `threshold`.
    RiskAbove {
        /// Probability threshold, in [0, 1).
        threshold: f64,
    },
    /// `never`: monitors, never hands over.
    Never,
    /// `any(A,B,...)`: holds when any part holds; two parts or more.
    Any(Vec<Trigger>),
}

impl Default for Trigger {
    /// The paper's `cov:3`.
    fn default() -> Self {
        Trigger::Cov {
            threshold: PAPER_COV_THRESHOLD,
        }
    }
}

impl Trigger {
    /// Whether the trigger holds for one tick's metrics and, for `riskp`,
    /// its risk probability (`None`: no predictor ran, and `riskp` does not
    /// hold; the supervisor refuses such a tick, see
    /// [`Trigger::needs_risk`]).
    pub fn holds(&self, m: &TickMetrics, risk: Option<f64>) -> bool {
        match *self {
            Trigger::Cov { threshold } => m.cov.abs() > threshold,
            Trigger::Std { threshold } => m.std > threshold,
            Trigger::RelStd { ratio, floor } => m.std > ratio * m.mean.abs().max(floor),
            Trigger::RiskAbove { threshold } => risk.is_some_and(|p| p > threshold),
            Trigger::Calibrated { .. }
            | Trigger::Risk { .. }
            | Trigger::Spread { .. }
            | Trigger::Never => false,
            Trigger::Any(ref parts) => parts.iter().any(|t| t.holds(m, risk)),
        }
    }

    /// This trigger with every `risk:H:ALPHA` in it replaced by `riskp:P`,
    /// `P = threshold(H, ALPHA)` (the caller's lookup in a model's stored
    /// predictor); the lookup's error is returned as is.
    pub fn resolve_risk<E>(
        &self,
        threshold: &mut dyn FnMut(f64, f64) -> std::result::Result<f64, E>,
    ) -> std::result::Result<Trigger, E> {
        self.map_simple(&mut |t| match *t {
            Trigger::Risk { horizon_s, alpha } => Ok(Some(Trigger::RiskAbove {
                threshold: threshold(horizon_s, alpha)?,
            })),
            _ => Ok(None),
        })
    }

    /// This trigger with every `spread:ALPHA` in it replaced by `std:T`,
    /// `T = threshold(ALPHA)` (the caller's lookup in the spreads a model's
    /// failure predictor stores); the lookup's error is returned as is.
    pub fn resolve_spread<E>(
        &self,
        threshold: &mut dyn FnMut(f64) -> std::result::Result<f64, E>,
    ) -> std::result::Result<Trigger, E> {
        self.alpha_parts_to_std(
            &|t| match *t {
                Trigger::Spread { alpha } => Some(alpha),
                _ => None,
            },
            threshold,
        )
    }

    /// Whether a part still reads the model's stored failure predictor (an
    /// unresolved `risk` or `spread`).
    pub fn is_risk(&self) -> bool {
        self.any_part(&|p| matches!(p, Trigger::Risk { .. } | Trigger::Spread { .. }))
    }

    /// Whether a part reads the tick's risk probability (`riskp`): the
    /// caller must then run the predictor on every tick.
    /// Allocates nothing (the supervisor asks on every tick).
    pub fn needs_risk(&self) -> bool {
        self.any_part(&|p| matches!(p, Trigger::RiskAbove { .. }))
    }

    /// Whether `f` holds for a simple part, without collecting the parts.
    fn any_part(&self, f: &dyn Fn(&Trigger) -> bool) -> bool {
        match self {
            Trigger::Any(parts) => parts.iter().any(|p| p.any_part(f)),
            simple => f(simple),
        }
    }

    /// This trigger with every `calibrated:ALPHA` in it replaced by
    /// `std:T`, `T = threshold(ALPHA)` (the caller's lookup in a model's
    /// calibration); the lookup's error is returned as is.
    pub fn resolve_calibrated<E>(
        &self,
        threshold: &mut dyn FnMut(f64) -> std::result::Result<f64, E>,
    ) -> std::result::Result<Trigger, E> {
        self.alpha_parts_to_std(
            &|t| match *t {
                Trigger::Calibrated { alpha } => Some(alpha),
                _ => None,
            },
            threshold,
        )
    }

    /// This trigger with every part whose ALPHA `alpha_of` reads replaced
    /// by `std:T`, `T = threshold(ALPHA)`: what `calibrated` and `spread`
    /// share (they differ only in whose std quantile T is).
    fn alpha_parts_to_std<E>(
        &self,
        alpha_of: &dyn Fn(&Trigger) -> Option<f64>,
        threshold: &mut dyn FnMut(f64) -> std::result::Result<f64, E>,
    ) -> std::result::Result<Trigger, E> {
        self.map_simple(&mut |t| match alpha_of(t) {
            Some(alpha) => Ok(Some(Trigger::Std {
                threshold: threshold(alpha)?,
            })),
            None => Ok(None),
        })
    }

    /// This trigger with each simple part `f` maps to `Some` replaced by
    /// it (the others kept), the combinations rebuilt around them; the
    /// first error is returned as is.
    fn map_simple<E>(
        &self,
        f: &mut dyn FnMut(&Trigger) -> std::result::Result<Option<Trigger>, E>,
    ) -> std::result::Result<Trigger, E> {
        match self {
            Trigger::Any(parts) => Ok(Trigger::Any(
                parts
                    .iter()
                    .map(|p| p.map_simple(f))
                    .collect::<std::result::Result<_, E>>()?,
            )),
            simple => Ok(f(simple)?.unwrap_or_else(|| simple.clone())),
        }
    }

    /// Whether a `calibrated` part is still in it.
    pub fn is_calibrated(&self) -> bool {
        self.any_part(&|p| matches!(p, Trigger::Calibrated { .. }))
    }

    /// The simple triggers this one is made of, in order (itself when it is
    /// not a combination).
    pub fn parts(&self) -> Vec<&Trigger> {
        match self {
            Trigger::Any(parts) => parts.iter().flat_map(Trigger::parts).collect(),
            simple => vec![simple],
        }
    }

    /// Checks the parameters (a trigger built in code, not parsed, may hold
    /// anything): the rules of the module doc.
    pub fn validate(&self) -> Result<()> {
        let bad = |reason: String| SupervisorError::BadTrigger {
            input: self.to_string(),
            reason,
        };
        match *self {
            Trigger::Cov { threshold } => {
                check_value("threshold", threshold, Bound::NonNegative).map_err(bad)?;
                if threshold >= COV_CAP {
                    return Err(bad(format!(
                        "threshold must be below the CoV cap {COV_CAP}, got {threshold}"
                    )));
                }
            }
            Trigger::Std { threshold } => {
                check_value("threshold", threshold, Bound::NonNegative).map_err(bad)?;
            }
            Trigger::RelStd { ratio, floor } => {
                check_value("ratio", ratio, Bound::NonNegative).map_err(bad)?;
                check_value("floor", floor, Bound::Positive).map_err(bad)?;
            }
            Trigger::Calibrated { alpha } | Trigger::Spread { alpha } => {
                if !(alpha.is_finite() && alpha > 0.0 && alpha < 1.0) {
                    return Err(bad(format!(
                        "alpha must be a number in (0, 1), got {alpha}"
                    )));
                }
            }
            Trigger::Risk { horizon_s, alpha } => {
                check_value("horizon", horizon_s, Bound::Positive).map_err(bad)?;
                if !(alpha.is_finite() && alpha > 0.0 && alpha < 1.0) {
                    return Err(bad(format!(
                        "alpha must be a number in (0, 1), got {alpha}"
                    )));
                }
            }
            Trigger::RiskAbove { threshold } => {
                check_value("threshold", threshold, Bound::NonNegative).map_err(bad)?;
                if threshold >= 1.0 {
                    return Err(bad(format!(
                        "a probability threshold must be below 1, got {threshold}"
                    )));
                }
            }
            Trigger::Never => {}
            Trigger::Any(ref parts) => {
                if parts.len() < 2 {
                    return Err(bad(format!(
                        "any(...) combines at least two triggers, got {}",
                        parts.len()
                    )));
                }
                for p in parts {
                    p.validate()?;
                }
            }
        }
        Ok(())
    }
}

/// The lower bound a parameter must respect.
#[derive(Clone, Copy)]
pub(crate) enum Bound {
    NonNegative,
    Positive,
}

/// Checks one finite, bounded parameter; the error text names it.
pub(crate) fn check_value(name: &str, v: f64, bound: Bound) -> std::result::Result<(), String> {
    if !v.is_finite() {
        return Err(format!("{name} must be a finite number, got {v}"));
    }
    match bound {
        Bound::NonNegative if v < 0.0 => Err(format!("{name} must be >= 0, got {v}")),
        Bound::Positive if v <= 0.0 => Err(format!("{name} must be > 0, got {v}")),
        _ => Ok(()),
    }
}

mod text;

#[cfg(test)]
mod tests {
    use super::*;

    fn m(mean: f64, std: f64) -> TickMetrics {
        TickMetrics::from_mean_std(mean, std)
    }

    #[test]
    fn cov_rule_is_symmetric_in_the_sign_of_the_mean() {
        let t = Trigger::default();
        assert!(t.holds(&m(-0.1, 0.0031), None)); // cov = -3.1
        assert!(t.holds(&m(0.1, 0.0031), None));
        assert!(!t.holds(&m(-0.1, 0.0029), None));
        assert!(!t.holds(&m(100.0, 3.0), None)); // exactly 3 is not beyond 3
    }

    #[test]
    fn relstd_is_cov_away_from_zero_and_absolute_near_it() {
        let t: Trigger = "relstd:0.03:0.02".parse().unwrap();
        // |mean| = 0.5 >= floor: std > 0.015, i.e. |cov| > 3.
        assert!(t.holds(&m(-0.5, 0.016), None));
        assert!(!t.holds(&m(-0.5, 0.014), None));
        // mean 0: std > 0.03 * 0.02 = 0.0006, where cov:3 fires on any spread.
        assert!(!t.holds(&m(0.0, 0.0005), None));
        assert!(Trigger::default().holds(&m(0.0, 0.0005), None));
        assert!(t.holds(&m(0.0, 0.0007), None));
    }

    #[test]
    fn any_holds_when_either_part_holds_and_round_trips() {
        let t: Trigger = "any(std:0.02,cov:50)".parse().unwrap();
        assert_eq!(t.to_string(), "any(std:0.02,cov:50)");
        assert!(t.holds(&m(0.0, 0.03), None)); // std fires
        assert!(!t.holds(&m(0.1, 0.01), None)); // cov 10 % < 50, std 0.01 < 0.02
        assert!(t.holds(&m(0.001, 0.01), None)); // cov = 1000 % fires, std does not
        let nested: Trigger = "any(never,any(std:1,relstd:0.03:0.02))".parse().unwrap();
        assert_eq!(nested.parts().len(), 3);
        assert_eq!(nested.to_string().parse::<Trigger>().unwrap(), nested);
    }

    #[test]
    fn bad_any_strings_say_why() {
        for (s, says) in [
            ("any(std:0.1)", "at least two"),
            ("any(std:0.1,cov:3", "end with ')'"),
            ("any(std:0.1),cov:3)", "unbalanced"),
            ("any(std:0.1,wobble:3)", "unknown trigger"),
            ("any(std:-1,cov:3)", ">= 0"),
        ] {
            let err = s.parse::<Trigger>().unwrap_err().to_string();
            assert!(err.contains(says), "{s}: {err}");
        }
    }

    #[test]
    fn calibrated_parses_resolves_and_refuses_bad_alphas() {
        let t: Trigger = "calibrated".parse().unwrap();
        assert_eq!(t, Trigger::Calibrated { alpha: 0.01 });
        assert_eq!(t.to_string().parse::<Trigger>().unwrap(), t);
        let any: Trigger = "any(calibrated:0.05,cov:50)".parse().unwrap();
        assert!(any.is_calibrated() && !Trigger::default().is_calibrated());
        let r = any
            .resolve_calibrated(&mut |a| Ok::<_, ()>(a * 2.0))
            .unwrap();
        assert_eq!(r.to_string(), "any(std:0.1,cov:50)");
        assert!(
            crate::Supervisor::new(crate::SupervisorConfig {
                trigger: r,
                ..Default::default()
            })
            .is_ok()
        );
        // A supervisor refuses it unresolved, saying what to do.
        let cfg = crate::SupervisorConfig {
            trigger: any,
            ..Default::default()
        };
        let err = crate::Supervisor::new(cfg).unwrap_err().to_string();
        assert!(
            err.contains("calibrated") && err.contains("resolve"),
            "{err}"
        );
        for s in [
            "calibrated:0",
            "calibrated:1",
            "calibrated:NaN",
            "calibrated:abc",
            "calibrated:",
        ] {
            let err = s.parse::<Trigger>().unwrap_err().to_string();
            assert!(err.contains("alpha"), "{s}: {err}");
        }
    }

    #[test]
    fn spread_parses_reads_the_predictor_and_resolves_to_std() {
        let t: Trigger = "spread".parse().unwrap();
        assert_eq!(
            t,
            Trigger::Spread {
                alpha: DEFAULT_ALPHA
            }
        );
        assert_eq!(t.to_string(), "spread:0.01");
        let any: Trigger = "any(spread:0.001,risk:1)".parse().unwrap();
        assert!(any.is_risk() && !any.is_calibrated() && !any.needs_risk());
        let r = any.resolve_spread(&mut |a| Ok::<_, ()>(a * 100.0)).unwrap();
        assert_eq!(r.to_string(), "any(std:0.1,risk:1:0.01)");
        assert!(!t.holds(&m(0.0, 9.0), None), "unresolved, it never holds");
        for (bad, what) in [
            ("spread:0", "alpha"),
            ("spread:1", "alpha"),
            ("spread:1:2", "ALPHA"),
        ] {
            let e = bad.parse::<Trigger>().unwrap_err().to_string();
            assert!(e.contains(what), "{bad}: {e}");
        }
        let cfg = crate::SupervisorConfig {
            trigger: t,
            ..Default::default()
        };
        assert!(
            crate::Supervisor::new(cfg).is_err(),
            "unresolved spread refused"
        );
    }

    #[test]
    fn risk_parses_resolves_and_compares_the_probability() {
        let t: Trigger = "risk:1.5".parse().unwrap();
        assert_eq!(
            t,
            Trigger::Risk {
                horizon_s: 1.5,
                alpha: DEFAULT_ALPHA
            }
        );
        assert_eq!(t.to_string().parse::<Trigger>().unwrap(), t);
        let any: Trigger = "any(calibrated:0.01,risk:1:0.02)".parse().unwrap();
        assert!(any.is_risk() && !any.needs_risk());
        let r = any
            .resolve_risk(&mut |h, a| Ok::<_, ()>(h * a * 10.0))
            .unwrap();
        assert_eq!(r.to_string(), "any(calibrated:0.01,riskp:0.2)");
        assert!(!r.is_risk() && r.needs_risk());
        let p: Trigger = "riskp:0.2".parse().unwrap();
        let quiet = m(0.1, 0.0);
        assert!(p.holds(&quiet, Some(0.21)));
        assert!(!p.holds(&quiet, Some(0.2))); // exactly P is not beyond P
        assert!(!p.holds(&quiet, None));
        // A supervisor refuses it unresolved.
        let err = crate::Supervisor::new(crate::SupervisorConfig {
            trigger: "risk:1".parse().unwrap(),
            ..Default::default()
        })
        .unwrap_err()
        .to_string();
        assert!(err.contains("risk") && err.contains("train-risk"), "{err}");
        for (s, says) in [
            ("risk", "HORIZON"),
            ("risk:0", "horizon"),
            ("risk:-1", "horizon"),
            ("risk:inf", "horizon"),
            ("risk:1:0", "alpha"),
            ("risk:1:1", "alpha"),
            ("risk:1:0.1:3", "HORIZON"),
            ("riskp:1", "below 1"),
            ("riskp:-0.1", ">= 0"),
            ("riskp:x", "not a number"),
        ] {
            let err = s.parse::<Trigger>().unwrap_err().to_string();
            assert!(err.contains(says), "{s}: {err}");
        }
    }

    /// A supervisor with `riskp` hands over on the risk of the context,
    /// refuses a tick without one and a probability outside [0, 1].
    #[test]
    fn a_risk_supervisor_reads_the_context_and_refuses_ticks_without_risk() {
        let mut sup = crate::Supervisor::new(crate::SupervisorConfig {
            trigger: "riskp:0.5".parse().unwrap(),
            on_ticks: 2,
            ..Default::default()
        })
        .unwrap();
        let ctx = |p: Option<f64>| crate::TickContext {
            risk: p,
            ..Default::default()
        };
        let quiet = m(0.1, 0.0);
        for bad in [None, Some(1.5), Some(f64::NAN)] {
            let err = sup.tick_with(0, 0.0, quiet, &ctx(bad)).unwrap_err();
            assert!(err.to_string().contains("risk"), "{bad:?}: {err}");
        }
        let modes: Vec<_> = [0.2, 0.6, 0.7, 0.1]
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                sup.tick_with(i as u64, 0.0, quiet, &ctx(Some(p)))
                    .unwrap()
                    .mode
            })
            .collect();
        use crate::Mode::{Autonomous as A, Manual as M};
        assert_eq!(modes, [A, A, M, M]);
    }

    #[test]
    fn never_never_holds() {
        assert!(!Trigger::Never.holds(&m(0.0, 1e9), None));
    }
}
