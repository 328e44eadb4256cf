//! `recommended`: the controller this project recommends, defined here and
//! nowhere else: the estimator, the trigger, the hysteresis, the hand-back
//! rule, the least manual time and the safety driver. `bayesteer drive
//! --controller recommended`, `bayesteer eval --controller recommended`,
//! the study's built-in controller `recommended`, reproduce's
//! `recommended` row and Python's `controller="recommended"` all read
//! [`recommended`], so choosing other values is one edit of that function.
//!
//! Its values for now are the study's `bnn-std-agree`: the `mc` estimator,
//! `calibrated:0.01` (the model's stored calibration: hand over on about 1
//! % of in-distribution ticks), the paper's 50 ticks on and off, the
//! `agree:0.05:0.01` hand-back and at least 500 ticks (1 s) manual, the MPC
//! safety driver. Against the learned `risk:1:0.01` trigger and
//! `any(calibrated:0.01,risk:1:0.01)` on the validation rows of
//! docs/study-risk (the ovals and the project's tracks, 80 mph, with and
//! without dead beams) it crashed in no drive, as did `any` (whose std
//! part decides: the same handovers); the risk trigger kept far more
//! autonomy but crashed in every dead-beam drive of its validation grid.
//! The other values are still a priori.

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
    /// When a tick is too uncertain (may be `calibrated:ALPHA`, resolved
    /// against the model's stored calibration when the drive starts).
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
        trigger: Trigger::Calibrated {
            alpha: DEFAULT_ALPHA,
        },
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
        assert_eq!(job.supervisor.trigger.to_string(), "calibrated:0.01");
        assert_eq!(job.supervisor.hand_back.to_string(), "agree:0.05:0.01");
        assert_eq!(job.supervisor.min_manual_ticks, 500);
        let e = named("best").unwrap_err().to_string();
        assert!(e.contains("best") && e.contains("recommended"), "{e}");
    }
}
