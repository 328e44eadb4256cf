//! Controllers of a study: a model (by its name in the config's `[models]`)
//! + a trigger + the hand-back rule (hysteresis) + a safety driver, named.
//!
//! Built-in controllers ([`builtin`]):
//!
//! | name | model | trigger |
//! |---|---|---|
//! | `bnn-cov` | `bnn` | `cov:3` (the paper's) |
//! | `bnn-std` | `bnn` | `std:T`, T calibrated on the training data (`calibrated`) |
//! | `bnn-relstd` | `bnn` | `relstd:0.03:0.02` |
//! | `bnn-alone` | `bnn` | `never` (the network alone) |
//! | `dnn-alone` | `dnn` | `never` |
//! | `expert` | none | the safety driver drives everything (the ceiling) |
//!
//! All hand over after `hysteresis` consecutive triggered ticks and hand
//! back after as many clear ones (the paper's 50) to the MPC safety driver,
//! unless a `[controller_defs.NAME]` says otherwise.

use anyhow::{Result, bail};
use bayesteer_supervisor::Trigger;
use serde::{Deserialize, Serialize};

use crate::expert::ExpertKind;

/// The trigger string that means "the std quantile of the training data".
pub const CALIBRATED: &str = "calibrated";

/// A controller as the config defines it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerDef {
    /// The model's name in `[models]`; none for the safety driver alone.
    pub model: Option<String>,
    /// The trigger (`cov:3`, `std:0.02`, `relstd:0.03:0.02`, `never`,
    /// `calibrated`); ignored without a model.
    #[serde(default = "default_trigger")]
    pub trigger: String,
    /// Consecutive triggered ticks before a handover (default: the study's
    /// `hysteresis`).
    pub on_ticks: Option<u32>,
    /// Consecutive clear ticks before the wheel goes back (default: the
    /// study's `hysteresis`).
    pub off_ticks: Option<u32>,
    /// The safety driver, `mpc` or `pid`.
    #[serde(default = "default_safety")]
    pub safety: ExpertKind,
}

fn default_trigger() -> String {
    "never".into()
}

fn default_safety() -> ExpertKind {
    ExpertKind::Mpc
}

/// The built-in controllers, by name.
pub fn builtin() -> Vec<(&'static str, ControllerDef)> {
    let c = |model: Option<&str>, trigger: &str| ControllerDef {
        model: model.map(String::from),
        trigger: trigger.into(),
        on_ticks: None,
        off_ticks: None,
        safety: ExpertKind::Mpc,
    };
    vec![
        ("bnn-cov", c(Some("bnn"), "cov:3")),
        ("bnn-std", c(Some("bnn"), CALIBRATED)),
        ("bnn-relstd", c(Some("bnn"), "relstd:0.03:0.02")),
        ("bnn-alone", c(Some("bnn"), "never")),
        ("dnn-alone", c(Some("dnn"), "never")),
        ("expert", c(None, "never")),
    ]
}

/// A controller resolved for the cells: the trigger parsed (a calibrated
/// one replaced by its threshold).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Controller {
    /// Name (table rows, cell folders).
    pub name: String,
    /// The model's name in `[models]`; none for `expert`.
    pub model: Option<String>,
    /// The trigger.
    pub trigger: Trigger,
    /// Consecutive triggered ticks before a handover.
    pub on_ticks: u32,
    /// Consecutive clear ticks before the wheel goes back.
    pub off_ticks: u32,
    /// The safety driver.
    pub safety: ExpertKind,
}

impl Controller {
    /// Whether the network drives alone (no trigger, a model).
    pub fn is_alone(&self) -> bool {
        self.model.is_some() && self.trigger == Trigger::Never
    }

    /// Whether this is the safety driver alone.
    pub fn is_expert(&self) -> bool {
        self.model.is_none()
    }

    /// The trigger family (`cov`, `std`, `relstd`) of a supervised
    /// controller.
    pub fn family(&self) -> Option<&'static str> {
        match self.trigger {
            Trigger::Cov { .. } => Some("cov"),
            Trigger::Std { .. } => Some("std"),
            Trigger::RelStd { .. } => Some("relstd"),
            Trigger::Any(_) => Some("any"),
            Trigger::Never => None,
        }
    }
}

/// Resolves `name` against the config's definitions (first) and the
/// built-ins; `calibrated(model)` gives a model's calibrated std threshold.
pub fn resolve(
    name: &str,
    defined: &[(String, ControllerDef)],
    hysteresis: u32,
    calibrated: &dyn Fn(&str) -> Result<f64>,
) -> Result<Controller> {
    let known = builtin();
    let def = match defined.iter().find(|(n, _)| n == name) {
        Some((_, d)) => d.clone(),
        None => match known.iter().find(|(n, _)| *n == name) {
            Some((_, d)) => d.clone(),
            None => {
                let mut names: Vec<String> = known.iter().map(|(n, _)| n.to_string()).collect();
                names.extend(defined.iter().map(|(n, _)| n.clone()));
                bail!(
                    "unknown controller `{name}`: known are {}",
                    names.join(", ")
                );
            }
        },
    };
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        bail!("controller name `{name}` must be letters, digits, - and _");
    }
    let trigger = match &def.model {
        None => Trigger::Never,
        Some(m) if def.trigger == CALIBRATED => Trigger::Std {
            threshold: calibrated(m)?,
        },
        Some(_) => def
            .trigger
            .parse()
            .map_err(|e| anyhow::anyhow!("controller `{name}`: trigger: {e}"))?,
    };
    trigger
        .validate()
        .map_err(|e| anyhow::anyhow!("controller `{name}`: trigger: {e}"))?;
    let on_ticks = def.on_ticks.unwrap_or(hysteresis);
    let off_ticks = def.off_ticks.unwrap_or(hysteresis);
    if on_ticks == 0 || off_ticks == 0 {
        bail!("controller `{name}`: on_ticks and off_ticks must be at least 1");
    }
    Ok(Controller {
        name: name.to_string(),
        model: def.model,
        trigger,
        on_ticks,
        off_ticks,
        safety: def.safety,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn none(_: &str) -> Result<f64> {
        bail!("no calibration")
    }

    #[test]
    fn builtins_resolve_and_unknown_names_are_refused() {
        let c = resolve("bnn-cov", &[], 50, &none).unwrap();
        assert_eq!(c.trigger.to_string(), "cov:3");
        assert!(!c.is_alone() && !c.is_expert());
        assert!(resolve("expert", &[], 50, &none).unwrap().is_expert());
        assert!(resolve("dnn-alone", &[], 50, &none).unwrap().is_alone());
        let s = resolve("bnn-std", &[], 50, &|_| Ok(0.02)).unwrap();
        assert_eq!(s.trigger.to_string(), "std:0.02");
        let e = resolve("bnn-magic", &[], 50, &none)
            .unwrap_err()
            .to_string();
        assert!(e.contains("bnn-magic"), "{e}");
    }

    #[test]
    fn a_bad_trigger_is_named_with_its_controller() {
        let d = ControllerDef {
            model: Some("bnn".into()),
            trigger: "std:inf".into(),
            on_ticks: None,
            off_ticks: None,
            safety: ExpertKind::Mpc,
        };
        let e = resolve("mine", &[("mine".into(), d)], 50, &none)
            .unwrap_err()
            .to_string();
        assert!(e.contains("mine") && e.contains("trigger"), "{e}");
    }
}
