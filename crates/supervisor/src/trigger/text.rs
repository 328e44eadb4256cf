//! The text form of a [`Trigger`]: parsing (`FromStr`, with errors that
//! name the parameter at fault and the expected form), writing
//! (`Display`, the string parsing reads back) and serde's string
//! conversions.

use std::fmt;
use std::str::FromStr;

use super::{DEFAULT_ALPHA, Trigger};
use crate::error::{Result, SupervisorError};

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
        for combination in ["any", "prefer"] {
            let Some(rest) = trimmed
                .strip_prefix(combination)
                .and_then(|r| r.strip_prefix('('))
            else {
                continue;
            };
            let bad = |reason: String| SupervisorError::BadTrigger {
                input: input.to_string(),
                reason,
            };
            let inner = rest
                .strip_suffix(')')
                .ok_or_else(|| bad(format!("{combination}(...) must end with ')'")))?;
            let texts = split_top_level(inner)
                .ok_or_else(|| bad(format!("unbalanced parentheses in {combination}(...)")))?;
            let mut parts = texts
                .into_iter()
                .map(str::parse)
                .collect::<Result<Vec<Trigger>>>()?;
            let trigger = if combination == "any" {
                Trigger::Any(parts)
            } else {
                if parts.len() != 2 {
                    return Err(bad(format!(
                        "prefer(A,B) takes two triggers, got {}",
                        parts.len()
                    )));
                }
                let b = parts.pop().unwrap_or_default();
                let a = parts.pop().unwrap_or_default();
                Trigger::Prefer(Box::new(a), Box::new(b))
            };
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
            "spread" if args.is_empty() => Trigger::Spread {
                alpha: DEFAULT_ALPHA,
            },
            "spread" => {
                let form = "spread[:ALPHA], e.g. spread:0.001";
                arity(form, 1)?;
                Trigger::Spread {
                    alpha: parse_value("alpha", args[0], form).map_err(bad)?,
                }
            }
            "risk" => {
                let form = "risk:HORIZON_S[:ALPHA], e.g. risk:1 or risk:1:0.01";
                if args.is_empty() || args.len() > 2 {
                    return Err(bad(format!(
                        "expected {form} (1 or 2 parameters), got {}",
                        args.len()
                    )));
                }
                Trigger::Risk {
                    horizon_s: parse_value("horizon", args[0], form).map_err(bad)?,
                    alpha: match args.get(1) {
                        Some(a) => parse_value("alpha", a, form).map_err(bad)?,
                        None => DEFAULT_ALPHA,
                    },
                }
            }
            "riskp" => {
                let form = "riskp:PROBABILITY, e.g. riskp:0.5";
                arity(form, 1)?;
                Trigger::RiskAbove {
                    threshold: parse_value("threshold", args[0], form).map_err(bad)?,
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
            Trigger::Risk { horizon_s, alpha } => write!(f, "risk:{horizon_s}:{alpha}"),
            Trigger::RiskAbove { threshold } => write!(f, "riskp:{threshold}"),
            Trigger::Spread { alpha } => write!(f, "spread:{alpha}"),
            Trigger::Never => write!(f, "never"),
            Trigger::Prefer(a, b) => write!(f, "prefer({a},{b})"),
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
