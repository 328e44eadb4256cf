//! Controllers of a study: a model (by its name in the config's `[models]`),
//! an estimator, a trigger, a hand-back rule (hysteresis, rule, least
//! manual time) and a safety driver, named.
//!
//! Built-in controllers ([`builtin`]):
//!
//! | name | model | estimator | trigger | hand-back |
//! |---|---|---|---|---|
//! | `bnn-cov` | `bnn` | mc | `cov:3` (the paper's) | clear |
//! | `bnn-std` | `bnn` | mc | `calibrated` (`calibrated:0.01`: `std:T`, T from the model file's stored calibration) | clear |
//! | `bnn-std-agree` | `bnn` | mc | calibrated | `agree:0.05`, at least 1 s manual |
//! | `recommended` | `bnn` | [`crate::recommended`]'s | its trigger | its rule, least manual time, hysteresis and safety driver |
//! | `bnn-moments-std` | `bnn` | moments | calibrated | clear |
//! | `bnn-relstd` | `bnn` | mc | `relstd:0.03:0.02` | clear |
//! | `bnn-alone` | `bnn` | mc | `never` (the network alone) | - |
//! | `bnn-moments-alone` | `bnn` | moments | `never` | - |
//! | `dnn-alone` | `dnn` | - | `never` | - |
//! | `ensemble-std` | `ensemble` | members | calibrated | clear |
//! | `ensemble-alone` | `ensemble` | members | `never` | - |
//! | `dropout-std` | `dropout` | masks | calibrated | clear |
//! | `dropout-alone` | `dropout` | masks | `never` | - |
//! | `expert` | none | - | the safety driver drives everything (the ceiling; every study drives it, named or not) | - |
//!
//! All hand over after `hysteresis` consecutive triggered ticks and hand
//! back after as many ready ones (the paper's 50) to the MPC safety driver,
//! unless a `[controller_defs.NAME]` says otherwise (`recommended` keeps
//! its own). A `calibrated[:ALPHA]` trigger (alone or inside `any(...)`)
//! is resolved by [`crate::calibrate::resolve_trigger`] against the
//! model file's stored calibration for the controller's own estimator,
//! the same path a drive takes.

use anyhow::{Result, bail};
use bayesteer_bnn::Estimator;
use bayesteer_supervisor::{HandBack, Trigger};
use serde::{Deserialize, Serialize};

use crate::expert::ExpertKind;

/// The trigger string of the built-ins that use the model's calibration.
pub const CALIBRATED: &str = "calibrated";

/// A controller as the config defines it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerDef {
    /// The model's name in `[models]`; none for the safety driver alone.
    pub model: Option<String>,
    /// The trigger (`cov:3`, `std:0.02`, `relstd:0.03:0.02`, `never`,
    /// `calibrated[:ALPHA]`, `any(...)`); ignored without a model.
    #[serde(default = "default_trigger")]
    pub trigger: String,
    /// Consecutive triggered ticks before a handover (default: the study's
    /// `hysteresis`).
    pub on_ticks: Option<u32>,
    /// Consecutive ready ticks before the wheel goes back (default: the
    /// study's `hysteresis`).
    pub off_ticks: Option<u32>,
    /// How the spread is estimated, `mc` or `moments` (BNN only).
    #[serde(default)]
    pub estimator: Estimator,
    /// What makes a manual tick ready to give the wheel back: `clear` (the
    /// paper's) or `agree:TOL[:CURV]`.
    #[serde(default)]
    pub hand_back: HandBack,
    /// Least ticks the safety driver keeps the wheel after a handover.
    #[serde(default)]
    pub min_manual_ticks: u32,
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
        estimator: Estimator::Mc,
        hand_back: HandBack::Clear,
        min_manual_ticks: 0,
        safety: ExpertKind::Mpc,
    };
    vec![
        ("bnn-cov", c(Some("bnn"), "cov:3")),
        ("bnn-std", c(Some("bnn"), CALIBRATED)),
        (
            "bnn-std-agree",
            ControllerDef {
                hand_back: HandBack::Agree {
                    tolerance: AGREE_TOLERANCE,
                    max_curvature: bayesteer_supervisor::DEFAULT_MAX_CURVATURE,
                },
                min_manual_ticks: AGREE_MIN_MANUAL_TICKS,
                ..c(Some("bnn"), CALIBRATED)
            },
        ),
        (
            "bnn-moments-std",
            ControllerDef {
                estimator: Estimator::Moments,
                ..c(Some("bnn"), CALIBRATED)
            },
        ),
        ("bnn-relstd", c(Some("bnn"), "relstd:0.03:0.02")),
        ("bnn-alone", c(Some("bnn"), "never")),
        (
            "bnn-moments-alone",
            ControllerDef {
                estimator: Estimator::Moments,
                ..c(Some("bnn"), "never")
            },
        ),
        ("dnn-alone", c(Some("dnn"), "never")),
        ("ensemble-std", c(Some("ensemble"), CALIBRATED)),
        ("ensemble-alone", c(Some("ensemble"), "never")),
        ("dropout-std", c(Some("dropout"), CALIBRATED)),
        ("dropout-alone", c(Some("dropout"), "never")),
        ("expert", c(None, "never")),
        (crate::recommended::NAME, recommended_def()),
    ]
}

/// The study's `recommended`: the BNN under [`crate::recommended`]'s
/// settings, hysteresis included.
fn recommended_def() -> ControllerDef {
    let r = crate::recommended::recommended();
    ControllerDef {
        model: Some("bnn".into()),
        trigger: r.trigger.to_string(),
        on_ticks: Some(r.on_ticks),
        off_ticks: Some(r.off_ticks),
        estimator: r.estimator,
        hand_back: r.hand_back,
        min_manual_ticks: r.min_manual_ticks,
        safety: r.safety,
    }
}

/// `bnn-std-agree`'s tolerance: the network's mean within 0.05 of the
/// safety driver's steering (5 % of full lock).
pub const AGREE_TOLERANCE: f64 = 0.05;
/// `bnn-std-agree`'s least manual time: 500 ticks (1 s).
pub const AGREE_MIN_MANUAL_TICKS: u32 = 500;

/// A controller resolved for the cells: the trigger parsed (a calibrated
/// one replaced by its threshold, `std:T`).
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
    /// Consecutive ready ticks before the wheel goes back.
    pub off_ticks: u32,
    /// How the spread is estimated.
    #[serde(default)]
    pub estimator: Estimator,
    /// What makes a manual tick ready to give the wheel back.
    #[serde(default)]
    pub hand_back: HandBack,
    /// Least ticks the safety driver keeps the wheel.
    #[serde(default)]
    pub min_manual_ticks: u32,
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

    /// The trigger family (`cov`, `std`, `relstd`, `any`, `risk`, ...) of a supervised
    /// controller.
    pub fn family(&self) -> Option<&'static str> {
        match self.trigger {
            Trigger::Cov { .. } => Some("cov"),
            Trigger::Std { .. } => Some("std"),
            Trigger::RelStd { .. } => Some("relstd"),
            Trigger::Any(_) => Some("any"),
            Trigger::RiskAbove { .. } => Some("risk"),
            // Resolved before a cell sees it; named for completeness.
            Trigger::Calibrated { .. } => Some("calibrated"),
            Trigger::Risk { .. } => Some("risk"),
            Trigger::Spread { .. } => Some("spread"),
            Trigger::Prefer(..) => Some("prefer"),
            Trigger::Never => None,
        }
    }
}

/// A controller name is a folder name of the study: letters, digits, `-`
/// and `_`.
pub fn check_name(name: &str) -> Result<()> {
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        bail!("controller name `{name}` must be letters, digits, - and _");
    }
    Ok(())
}

/// The definition of `name`: the config's (first) or the built-in one.
pub fn definition(name: &str, defined: &[(String, ControllerDef)]) -> Result<ControllerDef> {
    let known = builtin();
    match defined.iter().find(|(n, _)| n == name) {
        Some((_, d)) => Ok(d.clone()),
        None => match known.iter().find(|(n, _)| *n == name) {
            Some((_, d)) => Ok(d.clone()),
            None => {
                let mut names: Vec<String> = known.iter().map(|(n, _)| n.to_string()).collect();
                names.extend(defined.iter().map(|(n, _)| n.clone()));
                bail!(
                    "unknown controller `{name}`: known are {}",
                    names.join(", ")
                );
            }
        },
    }
}

/// Resolves `name` against the config's definitions (first) and the
/// built-ins; `calibrated(model, trigger, estimator)` resolves a trigger
/// with a `calibrated` part against that model's stored calibration.
pub fn resolve(
    name: &str,
    defined: &[(String, ControllerDef)],
    hysteresis: u32,
    calibrated: &dyn Fn(&str, &Trigger, Estimator) -> Result<Trigger>,
) -> Result<Controller> {
    let def = definition(name, defined)?;
    check_name(name)?;
    let trigger = match &def.model {
        None => Trigger::Never,
        Some(m) => {
            let t: Trigger = def
                .trigger
                .parse()
                .map_err(|e| anyhow::anyhow!("controller `{name}`: trigger: {e}"))?;
            if t.needs_model() {
                calibrated(m, &t, def.estimator)
                    .map_err(|e| anyhow::anyhow!("controller `{name}`: {e:#}"))?
            } else {
                t
            }
        }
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
        estimator: def.estimator,
        hand_back: def.hand_back,
        min_manual_ticks: def.min_manual_ticks,
        safety: def.safety,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn none(_: &str, _: &Trigger, _: Estimator) -> Result<Trigger> {
        bail!("no calibration")
    }

    /// Resolves every `calibrated:ALPHA` to `std:T`, T = `f(estimator)` at
    /// alpha 0.01 and in proportion to alpha otherwise.
    /// A model with a calibration (`f` gives its 1 % std threshold) and no
    /// failure predictor.
    fn fixed(f: fn(Estimator) -> f64) -> impl Fn(&str, &Trigger, Estimator) -> Result<Trigger> {
        move |_, t, e| {
            let t = t.resolve_prefer(&|a| !a.is_risk());
            t.resolve_calibrated(&mut |alpha| {
                Ok::<_, anyhow::Error>(if alpha == 0.01 {
                    f(e)
                } else {
                    f(e) * alpha / 0.01
                })
            })
        }
    }

    #[test]
    fn builtins_resolve_and_unknown_names_are_refused() {
        let c = resolve("bnn-cov", &[], 50, &none).unwrap();
        assert_eq!(c.trigger.to_string(), "cov:3");
        assert!(!c.is_alone() && !c.is_expert());
        assert!(resolve("expert", &[], 50, &none).unwrap().is_expert());
        assert!(resolve("dnn-alone", &[], 50, &none).unwrap().is_alone());
        let s = resolve("bnn-std", &[], 50, &fixed(|_| 0.02)).unwrap();
        assert_eq!(s.trigger.to_string(), "std:0.02");
        // A calibrated trigger asks for the controller's own estimator.
        let m = resolve(
            "bnn-moments-std",
            &[],
            50,
            &fixed(|e| if e == Estimator::Moments { 0.03 } else { 0.02 }),
        )
        .unwrap();
        assert_eq!(m.trigger.to_string(), "std:0.03");
        let a = resolve("bnn-std-agree", &[], 50, &fixed(|_| 0.02)).unwrap();
        assert_eq!(a.hand_back.to_string(), "agree:0.05:0.01");
        assert_eq!(a.min_manual_ticks, AGREE_MIN_MANUAL_TICKS);
        // `recommended` is crate::recommended's, hysteresis included; on a
        // model without a failure predictor, its calibrated std.
        let r = resolve("recommended", &[], 7, &fixed(|_| 0.02)).unwrap();
        let want = crate::recommended::recommended();
        assert_eq!(r.trigger.to_string(), "std:0.02");
        assert_eq!((r.on_ticks, r.off_ticks), (want.on_ticks, want.off_ticks));
        assert_eq!(r.hand_back, want.hand_back);
        assert_eq!(r.min_manual_ticks, want.min_manual_ticks);
        // An alpha of its own, inside any(...).
        let d = ControllerDef {
            trigger: "any(calibrated:0.05,cov:50)".into(),
            ..definition("bnn-std", &[]).unwrap()
        };
        let k = resolve("mine", &[("mine".into(), d)], 50, &fixed(|_| 0.02)).unwrap();
        let want = Trigger::Any(vec![
            Trigger::Std {
                threshold: 0.02 * 0.05 / 0.01,
            },
            Trigger::Cov { threshold: 50.0 },
        ]);
        assert_eq!(k.trigger, want);
        let e = resolve("bnn-magic", &[], 50, &none)
            .unwrap_err()
            .to_string();
        assert!(e.contains("bnn-magic"), "{e}");
    }

    #[test]
    fn a_bad_trigger_is_named_with_its_controller() {
        let d = ControllerDef {
            trigger: "std:inf".into(),
            ..definition("bnn-alone", &[]).unwrap()
        };
        let e = resolve("mine", &[("mine".into(), d)], 50, &none)
            .unwrap_err()
            .to_string();
        assert!(e.contains("mine") && e.contains("trigger"), "{e}");
    }
}
