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
//! - `prefer(A,B)`: A when the model holds what A reads (a failure
//!   predictor for its `risk` and `spread` parts, a calibration for its
//!   `calibrated` parts), else B; e.g.
//!   `prefer(any(spread:0.01,risk:1:0.01),calibrated:0.01)`, what a model
//!   gains from `train-risk`. Outermost only, resolved by the caller like
//!   `calibrated` ([`Trigger::resolve_prefer`]).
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
    /// `prefer(A,B)`: A where the model holds what it reads, else B; must
    /// be resolved ([`Trigger::resolve_prefer`]) before a supervisor uses
    /// it. Only outermost; neither part is a `prefer`.
    Prefer(Box<Trigger>, Box<Trigger>),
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
            | Trigger::Prefer(..)
            | Trigger::Never => false,
            Trigger::Any(ref parts) => parts.iter().any(|t| t.holds(m, risk)),
        }
    }

    /// The part of a `prefer(A,B)` to drive with: A when `holds_what_a_reads`
    /// (the caller's look at the model: a predictor where A has `risk` or
    /// `spread` parts, a calibration where it has `calibrated` ones), else
    /// B. Any other trigger is itself.
    pub fn resolve_prefer(&self, holds_what_a_reads: &dyn Fn(&Trigger) -> bool) -> Trigger {
        match self {
            Trigger::Prefer(a, b) => {
                if holds_what_a_reads(a) {
                    (**a).clone()
                } else {
                    (**b).clone()
                }
            }
            other => other.clone(),
        }
    }

    /// Whether a model must resolve something in it before it drives: a
    /// `calibrated`, `risk` or `spread` part, or a `prefer`.
    pub fn needs_model(&self) -> bool {
        matches!(self, Trigger::Prefer(..)) || self.is_calibrated() || self.is_risk()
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
            Trigger::Prefer(a, b) => a.any_part(f) || b.any_part(f),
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
            Trigger::Prefer(a, b) => Ok(Trigger::Prefer(
                Box::new(a.map_simple(f)?),
                Box::new(b.map_simple(f)?),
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
            Trigger::Prefer(a, b) => a.parts().into_iter().chain(b.parts()).collect(),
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
                    if matches!(p, Trigger::Prefer(..)) {
                        return Err(bad("prefer(...) goes outermost, not inside any(...)".into()));
                    }
                    p.validate()?;
                }
            }
            Trigger::Prefer(ref a, ref b) => {
                for p in [a, b] {
                    if matches!(**p, Trigger::Prefer(..)) {
                        return Err(bad("prefer(...) does not nest".into()));
                    }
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
mod tests;
