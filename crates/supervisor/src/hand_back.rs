//! Hand-back rules: when the safety driver may give the wheel back to the
//! network.
//!
//! The handover state machine counts consecutive *ready* manual ticks and
//! hands back on the `off_ticks`-th one (and not before `min_manual_ticks`
//! ticks of manual driving). The rule says what makes a manual tick ready:
//!
//! - `clear` (the paper's): the trigger is clear.
//! - `agree:TOL` or `agree:TOL:CURV`: the trigger is clear, **and** the
//!   network's proposed steering (its MC mean) is within `TOL` (steering
//!   units) of the steering the safety driver applied, **and** the track's
//!   largest |curvature| ahead is below `CURV` (1/m; default
//!   [`DEFAULT_MAX_CURVATURE`], a 100 m radius). This is ThriftyDAgger's
//!   switch back ("the learner's action agrees with the expert's"), with a
//!   geometric guard: the developers saw hand-backs after 50 clear ticks
//!   inside a curve precede crashes.
//!
//! Whatever the rule, a tick on which the safety driver says it is still
//! busy (braking or recovering the line after a takeover) is never ready:
//! see [`TickContext::safety_busy`].
//!
//! [`Display`](std::fmt::Display) writes the string [`FromStr`] reads;
//! serde uses the same string.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Result, SupervisorError};

/// The default curvature bound of `agree`, 1/m (a 100 m radius).
pub const DEFAULT_MAX_CURVATURE: f64 = 0.01;

/// The hand-back forms [`HandBack`] parses, quoted in error messages.
pub const HAND_BACK_FORMS: &str = "clear, agree:TOLERANCE (e.g. agree:0.02) or agree:TOLERANCE:MAX_CURVATURE (e.g. agree:0.02:0.01)";

/// What makes a manual tick count towards giving the wheel back.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum HandBack {
    /// `clear`: the trigger is clear (the paper's rule).
    #[default]
    Clear,
    /// `agree:TOL[:CURV]`: the trigger is clear, the network agrees with the
    /// safety driver within `tolerance` and the road ahead is straight
    /// enough.
    Agree {
        /// Largest |network mean - safety steering|, steering units; > 0.
        tolerance: f64,
        /// Largest |curvature| of the track ahead, 1/m; > 0.
        max_curvature: f64,
    },
}

/// What the caller knows at a tick besides the MC samples: the safety
/// driver's side and the road ahead. Every field is optional for the rules
/// that do not need it; `agree` needs `safety_steer` and `curvature_ahead`
/// on manual ticks.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TickContext {
    /// The steering the safety driver applied on the previous tick, in
    /// [-1, 1]; `None` when it has not driven yet.
    pub safety_steer: Option<f64>,
    /// The largest |curvature| of the track over the stretch ahead the
    /// caller looks at, 1/m.
    pub curvature_ahead: Option<f64>,
    /// The safety driver is still braking or recovering the line: it vetoes
    /// any hand-back on this tick.
    pub safety_busy: bool,
    /// The learned failure predictor's probability for this tick, in
    /// [0, 1]; a `riskp` trigger needs it on every tick.
    pub risk: Option<f64>,
}

impl HandBack {
    /// Whether a manual tick on which the trigger was clear counts towards
    /// giving back, given the network's proposed steering `proposed` and the
    /// context. A busy safety driver vetoes. Errors when `agree` lacks a
    /// value it needs, or a value is not finite.
    pub fn ready(&self, proposed: f64, ctx: &TickContext) -> Result<bool> {
        if ctx.safety_busy {
            return Ok(false);
        }
        match *self {
            HandBack::Clear => Ok(true),
            HandBack::Agree {
                tolerance,
                max_curvature,
            } => {
                let safety = need("safety_steer", ctx.safety_steer)?;
                let curvature = need("curvature_ahead", ctx.curvature_ahead)?;
                Ok((proposed - safety).abs() <= tolerance && curvature.abs() < max_curvature)
            }
        }
    }

    /// Checks the parameters: both `agree` bounds finite and positive.
    pub fn validate(&self) -> Result<()> {
        if let HandBack::Agree {
            tolerance,
            max_curvature,
        } = *self
        {
            for (name, v) in [("tolerance", tolerance), ("max_curvature", max_curvature)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(SupervisorError::BadHandBack {
                        input: self.to_string(),
                        reason: format!("{name} must be a finite number > 0, got {v}"),
                    });
                }
            }
        }
        Ok(())
    }
}

/// A context value the rule needs, finite.
fn need(field: &'static str, v: Option<f64>) -> Result<f64> {
    match v {
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(SupervisorError::BadContext {
            field,
            reason: format!("{x} is not a finite number"),
        }),
        None => Err(SupervisorError::BadContext {
            field,
            reason: "the `agree` hand-back needs it on every manual tick".into(),
        }),
    }
}

impl FromStr for HandBack {
    type Err = SupervisorError;

    fn from_str(input: &str) -> Result<Self> {
        let bad = |reason: String| SupervisorError::BadHandBack {
            input: input.to_string(),
            reason,
        };
        let mut parts = input.trim().split(':');
        let name = parts.next().unwrap_or_default();
        let args: Vec<&str> = parts.collect();
        let number = |name: &str, text: &str| -> Result<f64> {
            text.parse::<f64>()
                .map_err(|_| bad(format!("{name} {text:?} is not a number")))
        };
        let rule = match (name, args.as_slice()) {
            ("clear", []) => HandBack::Clear,
            ("agree", [tol]) => HandBack::Agree {
                tolerance: number("tolerance", tol)?,
                max_curvature: DEFAULT_MAX_CURVATURE,
            },
            ("agree", [tol, curv]) => HandBack::Agree {
                tolerance: number("tolerance", tol)?,
                max_curvature: number("max_curvature", curv)?,
            },
            ("clear" | "agree", _) => {
                return Err(bad(format!(
                    "wrong number of parameters ({}); expected {HAND_BACK_FORMS}",
                    args.len()
                )));
            }
            _ => {
                return Err(bad(format!(
                    "unknown rule {name:?}; expected {HAND_BACK_FORMS}"
                )));
            }
        };
        rule.validate()?;
        Ok(rule)
    }
}

impl fmt::Display for HandBack {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HandBack::Clear => f.write_str("clear"),
            HandBack::Agree {
                tolerance,
                max_curvature,
            } => write!(f, "agree:{tolerance}:{max_curvature}"),
        }
    }
}

impl TryFrom<String> for HandBack {
    type Error = SupervisorError;

    fn try_from(s: String) -> Result<Self> {
        s.parse()
    }
}

impl From<HandBack> for String {
    fn from(h: HandBack) -> Self {
        h.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx(safety: f64, curvature: f64) -> TickContext {
        TickContext {
            safety_steer: Some(safety),
            curvature_ahead: Some(curvature),
            ..TickContext::default()
        }
    }

    #[test]
    fn agree_needs_agreement_and_a_straight_road() {
        let rule: HandBack = "agree:0.02:0.01".parse().unwrap();
        assert!(rule.ready(0.10, &ctx(0.11, 0.005)).unwrap());
        assert!(!rule.ready(0.10, &ctx(0.13, 0.005)).unwrap());
        assert!(!rule.ready(0.10, &ctx(0.11, -0.02)).unwrap());
    }

    #[test]
    fn a_busy_safety_driver_vetoes_every_rule() {
        let busy = TickContext {
            safety_busy: true,
            ..ctx(0.0, 0.0)
        };
        assert!(!HandBack::Clear.ready(0.0, &busy).unwrap());
        assert!(
            !"agree:1"
                .parse::<HandBack>()
                .unwrap()
                .ready(0.0, &busy)
                .unwrap()
        );
    }

    #[test]
    fn agree_without_its_context_names_the_missing_field() {
        let rule: HandBack = "agree:0.02".parse().unwrap();
        let err = rule.ready(0.0, &TickContext::default()).unwrap_err();
        assert!(err.to_string().contains("safety_steer"), "{err}");
        let no_curv = TickContext {
            safety_steer: Some(0.0),
            ..TickContext::default()
        };
        let err = rule.ready(0.0, &no_curv).unwrap_err();
        assert!(err.to_string().contains("curvature_ahead"), "{err}");
    }

    #[test]
    fn strings_round_trip_and_bad_ones_say_why() {
        for s in ["clear", "agree:0.02:0.01", "agree:0.5:0.003"] {
            assert_eq!(s.parse::<HandBack>().unwrap().to_string(), s);
        }
        assert_eq!(
            "agree:0.02".parse::<HandBack>().unwrap(),
            HandBack::Agree {
                tolerance: 0.02,
                max_curvature: DEFAULT_MAX_CURVATURE
            }
        );
        for (s, says) in [
            ("agree", "number of parameters"),
            ("agree:x", "not a number"),
            ("agree:0", "> 0"),
            ("agree:0.1:inf", "finite"),
            ("clear:3", "number of parameters"),
            ("later", "unknown rule"),
        ] {
            let err = s.parse::<HandBack>().unwrap_err().to_string();
            assert!(err.contains(says), "{s}: {err}");
        }
    }
}
