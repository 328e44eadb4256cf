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
//! [`FromStr`] reads, with the shortest decimal that reads
//! back to the same number; serde uses the same string.

use std::fmt;
use std::str::FromStr;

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
    /// Whether the trigger holds for one tick's metrics.
    pub fn holds(&self, m: &TickMetrics) -> bool {
        match *self {
            Trigger::Cov { threshold } => m.cov.abs() > threshold,
            Trigger::Std { threshold } => m.std > threshold,
            Trigger::RelStd { ratio, floor } => m.std > ratio * m.mean.abs().max(floor),
            Trigger::Calibrated { .. } | Trigger::Never => false,
            Trigger::Any(ref parts) => parts.iter().any(|t| t.holds(m)),
        }
    }

    /// This trigger with every `calibrated:ALPHA` in it replaced by
    /// `std:T`, `T = threshold(ALPHA)` (the caller's lookup in a model's
    /// calibration); the lookup's error is returned as is.
    pub fn resolve_calibrated<E>(
        &self,
        threshold: &mut dyn FnMut(f64) -> std::result::Result<f64, E>,
    ) -> std::result::Result<Trigger, E> {
        Ok(match self {
            Trigger::Calibrated { alpha } => Trigger::Std {
                threshold: threshold(*alpha)?,
            },
            Trigger::Any(parts) => Trigger::Any(
                parts
                    .iter()
                    .map(|p| p.resolve_calibrated(threshold))
                    .collect::<std::result::Result<_, E>>()?,
            ),
            other => other.clone(),
        })
    }

    /// Whether a `calibrated` part is still in it.
    pub fn is_calibrated(&self) -> bool {
        self.parts()
            .iter()
            .any(|p| matches!(p, Trigger::Calibrated { .. }))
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
            Trigger::Calibrated { alpha } => {
                if !(alpha.is_finite() && alpha > 0.0 && alpha < 1.0) {
                    return Err(bad(format!(
                        "alpha must be a number in (0, 1), got {alpha}"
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

/// Splits the inside of `any(...)` at its top-level commas; `None` when
/// the parentheses do not balance.
fn split_top_level(inner: &str) -> Option<Vec<&str>> {
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0_i32, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth < 0 {
                    return None;
                }
            }
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    (depth == 0).then(|| {
        parts.push(&inner[start..]);
        parts
    })
}

/// The lower bound a parameter must respect.
#[derive(Clone, Copy)]
enum Bound {
    NonNegative,
    Positive,
}

/// Checks one finite, bounded parameter; the error text names it.
fn check_value(name: &str, v: f64, bound: Bound) -> std::result::Result<(), String> {
    if !v.is_finite() {
        return Err(format!("{name} must be a finite number, got {v}"));
    }
    match bound {
        Bound::NonNegative if v < 0.0 => Err(format!("{name} must be >= 0, got {v}")),
        Bound::Positive if v <= 0.0 => Err(format!("{name} must be > 0, got {v}")),
        _ => Ok(()),
    }
}

/// Parses one parameter text; the error text names it and the expected form.
fn parse_value(name: &str, text: &str, form: &str) -> std::result::Result<f64, String> {
    if text.is_empty() {
        return Err(format!("{name} is missing; expected {form}"));
    }
    text.parse::<f64>()
        .map_err(|_| format!("{name} {text:?} is not a number; expected {form}"))
}

impl FromStr for Trigger {
    type Err = SupervisorError;

    fn from_str(input: &str) -> Result<Self> {
        let trimmed = input.trim();
        if let Some(rest) = trimmed.strip_prefix("any(") {
            let bad = |reason: String| SupervisorError::BadTrigger {
                input: input.to_string(),
                reason,
            };
            let inner = rest
                .strip_suffix(')')
                .ok_or_else(|| bad("any(...) must end with ')'".into()))?;
            let texts = split_top_level(inner)
                .ok_or_else(|| bad("unbalanced parentheses in any(...)".into()))?;
            let parts = texts
                .into_iter()
                .map(str::parse)
                .collect::<Result<Vec<Trigger>>>()?;
            let trigger = Trigger::Any(parts);
            trigger.validate()?;
            return Ok(trigger);
        }
        let mut parts = trimmed.split(':');
        let name = parts.next().unwrap_or_default();
        let args: Vec<&str> = parts.collect();
        let bad = |reason: String| SupervisorError::BadTrigger {
            input: input.to_string(),
            reason,
        };
        let arity = |form: &str, n: usize| -> Result<()> {
            if args.len() == n {
                Ok(())
            } else {
                Err(bad(format!(
                    "expected {form} ({n} parameter{}), got {}",
                    if n == 1 { "" } else { "s" },
                    args.len()
                )))
            }
        };
        let trigger = match name {
            "cov" if args.is_empty() => Trigger::default(),
            "cov" => {
                let form = "cov:THRESHOLD, e.g. cov:3";
                arity(form, 1)?;
                Trigger::Cov {
                    threshold: parse_value("threshold", args[0], form).map_err(bad)?,
                }
            }
            "std" => {
                let form = "std:THRESHOLD, e.g. std:0.05";
                arity(form, 1)?;
                Trigger::Std {
                    threshold: parse_value("threshold", args[0], form).map_err(bad)?,
                }
            }
            "relstd" => {
                let form = "relstd:RATIO:FLOOR, e.g. relstd:0.03:0.02";
                arity(form, 2)?;
                Trigger::RelStd {
                    ratio: parse_value("ratio", args[0], form).map_err(bad)?,
                    floor: parse_value("floor", args[1], form).map_err(bad)?,
                }
            }
            "calibrated" if args.is_empty() => Trigger::Calibrated {
                alpha: DEFAULT_ALPHA,
            },
            "calibrated" => {
                let form = "calibrated[:ALPHA], e.g. calibrated:0.01";
                arity(form, 1)?;
                Trigger::Calibrated {
                    alpha: parse_value("alpha", args[0], form).map_err(bad)?,
                }
            }
            "never" => {
                arity("never", 0)?;
                Trigger::Never
            }
            _ => {
                return Err(SupervisorError::UnknownTrigger {
                    input: input.to_string(),
                    name: name.to_string(),
                });
            }
        };
        trigger.validate().map_err(|e| match e {
            SupervisorError::BadTrigger { reason, .. } => bad(reason),
            other => other,
        })?;
        Ok(trigger)
    }
}

impl fmt::Display for Trigger {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Trigger::Cov { threshold } => write!(f, "cov:{threshold}"),
            Trigger::Std { threshold } => write!(f, "std:{threshold}"),
            Trigger::RelStd { ratio, floor } => write!(f, "relstd:{ratio}:{floor}"),
            Trigger::Calibrated { alpha } => write!(f, "calibrated:{alpha}"),
            Trigger::Never => write!(f, "never"),
            Trigger::Any(parts) => {
                f.write_str("any(")?;
                for (i, p) in parts.iter().enumerate() {
                    if i > 0 {
                        f.write_str(",")?;
                    }
                    write!(f, "{p}")?;
                }
                f.write_str(")")
            }
        }
    }
}

impl TryFrom<String> for Trigger {
    type Error = SupervisorError;

    fn try_from(s: String) -> Result<Self> {
        s.parse()
    }
}

impl From<Trigger> for String {
    fn from(t: Trigger) -> Self {
        t.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(mean: f64, std: f64) -> TickMetrics {
        TickMetrics::from_mean_std(mean, std)
    }

    #[test]
    fn cov_rule_is_symmetric_in_the_sign_of_the_mean() {
        let t = Trigger::default();
        assert!(t.holds(&m(-0.1, 0.0031))); // cov = -3.1
        assert!(t.holds(&m(0.1, 0.0031)));
        assert!(!t.holds(&m(-0.1, 0.0029)));
        assert!(!t.holds(&m(100.0, 3.0))); // exactly 3 is not beyond 3
    }

    #[test]
    fn relstd_is_cov_away_from_zero_and_absolute_near_it() {
        let t: Trigger = "relstd:0.03:0.02".parse().unwrap();
        // |mean| = 0.5 >= floor: std > 0.015, i.e. |cov| > 3.
        assert!(t.holds(&m(-0.5, 0.016)));
        assert!(!t.holds(&m(-0.5, 0.014)));
        // mean 0: std > 0.03 * 0.02 = 0.0006, where cov:3 fires on any spread.
        assert!(!t.holds(&m(0.0, 0.0005)));
        assert!(Trigger::default().holds(&m(0.0, 0.0005)));
        assert!(t.holds(&m(0.0, 0.0007)));
    }

    #[test]
    fn any_holds_when_either_part_holds_and_round_trips() {
        let t: Trigger = "any(std:0.02,cov:50)".parse().unwrap();
        assert_eq!(t.to_string(), "any(std:0.02,cov:50)");
        assert!(t.holds(&m(0.0, 0.03))); // std fires
        assert!(!t.holds(&m(0.1, 0.01))); // cov 10 % < 50, std 0.01 < 0.02
        assert!(t.holds(&m(0.001, 0.01))); // cov = 1000 % fires, std does not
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
    fn never_never_holds() {
        assert!(!Trigger::Never.holds(&m(0.0, 1e9)));
    }
}
