//! `recommended`: the controller this project recommends, defined here and
//! nowhere else: the estimator, the trigger, the hysteresis, the hand-back
//! rule, the least manual time and the safety driver. `bayesteer drive
//! --controller recommended`, `bayesteer eval --controller recommended`,
//! the study's built-in controller `recommended`, reproduce's
//! `recommended` row and Python's `controller="recommended"` all read
//! [`recommended`], so choosing other values is one edit of that function.
//!
//! Its values: the `mc` estimator; the trigger
//! `prefer(any(spread:0.01,risk:1:0.01),calibrated:0.01)`, i.e. on a model
//! with a failure predictor (`bayesteer train-risk`) hand over when the
//! std passes what it passes on 1 % of the well-driven ticks of the
//! network's own rollouts or the predictor's probability what it passes on
//! 1 % of its held-out ticks, and on a model without one when the std
//! passes its stored calibration's 1 % (the expert's states); the paper's
//! 50 ticks on and off, the `agree:0.05:0.01` hand-back and at least 500
//! ticks (1 s) manual, the MPC safety driver.
//!
//! Chosen on validation rows only. docs/study-risk (the ovals and the
//! project's tracks, 80 mph, with and without dead beams): `calibrated:0.01`
//! crashed in no drive but handed whole ovals over (autonomy 0.000); the
//! risk trigger alone kept the wheel and crashed in every dead-beam drive.
//! docs/study-spread-ovals (the same grid; the predictor's rollouts on
//! Forza, the project's tracks and two ovals outside the grid):
//! `any(spread:0.01,risk:1:0.01)` crashed in none of 16 validation drives,
//! kept autonomy 1.000 at 80 mph with no handover, and handed over before
//! every dead-beam crash of the network alone (8 of 8); `spread:0.001`
//! gave the same rows, and the more cautious 0.01 was kept. With a
//! predictor whose rollouts never left 11-15 m tracks (docs/study-spread)
//! the spread handed the ovals over as the calibration does.

use anyhow::{Result, bail};
use bayesteer_bnn::Estimator;
use bayesteer_supervisor::{
    DEFAULT_ALPHA, DEFAULT_MAX_CURVATURE, HandBack, PAPER_HYSTERESIS_TICKS, SupervisorConfig,
    Trigger,
};
use serde::{Deserialize, Serialize};

use crate::drive::DriveJob;
use crate::expert::ExpertKind;

/// The name of the recommended controller.
pub const NAME: &str = "recommended";

/// The controllers known by name outside a study's own definitions.
pub const NAMES: [&str; 1] = [NAME];

/// What a named controller sets in a drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSettings {
    /// How the spread is estimated.
    pub estimator: Estimator,
    /// When a tick is too uncertain (may hold `prefer`, `calibrated`,
    /// `spread` and `risk` parts, resolved against the model's file when
    /// the drive starts).
    pub trigger: Trigger,
    /// Consecutive triggered ticks before a handover.
    pub on_ticks: u32,
    /// Consecutive ready ticks before the wheel goes back.
    pub off_ticks: u32,
    /// What makes a manual tick ready to give the wheel back.
    pub hand_back: HandBack,
    /// Least ticks the safety driver keeps the wheel after a handover.
    pub min_manual_ticks: u32,
    /// The safety driver.
    pub safety: ExpertKind,
}

/// The recommended controller's values (the one place they are set).
pub fn recommended() -> ControllerSettings {
    ControllerSettings {
        estimator: Estimator::Mc,
        trigger: Trigger::Prefer(
            Box::new(Trigger::Any(vec![
                Trigger::Spread {
                    alpha: DEFAULT_ALPHA,
                },
                Trigger::Risk {
                    horizon_s: 1.0,
                    alpha: DEFAULT_ALPHA,
                },
            ])),
            Box::new(Trigger::Calibrated {
                alpha: DEFAULT_ALPHA,
            }),
        ),
        on_ticks: PAPER_HYSTERESIS_TICKS,
        off_ticks: PAPER_HYSTERESIS_TICKS,
        hand_back: HandBack::Agree {
            tolerance: 0.05,
            max_curvature: DEFAULT_MAX_CURVATURE,
        },
        min_manual_ticks: 500,
        safety: ExpertKind::Mpc,
    }
}

/// The settings of the controller called `name` (only `recommended`).
pub fn named(name: &str) -> Result<ControllerSettings> {
    match name {
        NAME => Ok(recommended()),
        other => bail!(
            "unknown controller `{other}`: known are {}",
            NAMES.join(", ")
        ),
    }
}

impl ControllerSettings {
    /// The supervisor configuration (trigger still unresolved).
    pub fn supervisor(&self) -> SupervisorConfig {
        SupervisorConfig {
            trigger: self.trigger.clone(),
            on_ticks: self.on_ticks,
            off_ticks: self.off_ticks,
            hand_back: self.hand_back,
            min_manual_ticks: self.min_manual_ticks,
        }
    }

    /// Sets the job's supervisor, estimator and safety driver to these.
    pub fn apply(&self, job: &mut DriveJob) {
        job.supervisor = self.supervisor();
        job.estimator = self.estimator;
        job.safety = self.safety;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recommended_is_named_and_sets_the_drive() {
        let mut job = DriveJob::default();
        named("recommended").unwrap().apply(&mut job);
        assert_eq!(
            job.supervisor.trigger.to_string(),
            "prefer(any(spread:0.01,risk:1:0.01),calibrated:0.01)"
        );
        assert_eq!(job.supervisor.hand_back.to_string(), "agree:0.05:0.01");
        assert_eq!(job.supervisor.min_manual_ticks, 500);
        let e = named("best").unwrap_err().to_string();
        assert!(e.contains("best") && e.contains("recommended"), "{e}");
    }
}
