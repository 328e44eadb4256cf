//! The supervisor's configuration: which trigger, how many consecutive
//! ticks hand the wheel over and back, what makes a manual tick count
//! towards giving it back, and the least time the safety driver keeps it.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SupervisorError};
use crate::hand_back::HandBack;
use crate::trigger::Trigger;

/// The paper's hysteresis length: 50 consecutive 2 ms steps, 0.1 s.
pub const PAPER_HYSTERESIS_TICKS: u32 = 50;

/// Trigger, hysteresis and hand-back rule of a [`crate::Supervisor`].
///
/// In TOML or JSON the trigger and the rule are their strings, e.g.
/// `trigger = "relstd:0.03:0.02"`, `hand_back = "agree:0.02:0.01"`; missing
/// fields take the defaults, unknown fields are an error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupervisorConfig {
    /// When a tick counts as too uncertain (default the paper's `cov:3`).
    pub trigger: Trigger,
    /// Consecutive triggered ticks before the safety driver takes over,
    /// ticks, >= 1 (default 50).
    pub on_ticks: u32,
    /// Consecutive ready ticks (see `hand_back`) before the network drives
    /// again, ticks, >= 1 (default 50).
    pub off_ticks: u32,
    /// What makes a manual tick ready (default the paper's `clear`).
    pub hand_back: HandBack,
    /// The least number of ticks the safety driver drives before it may
    /// give the wheel back, ticks (default 0: only `off_ticks` counts).
    pub min_manual_ticks: u32,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self {
            trigger: Trigger::default(),
            on_ticks: PAPER_HYSTERESIS_TICKS,
            off_ticks: PAPER_HYSTERESIS_TICKS,
            hand_back: HandBack::Clear,
            min_manual_ticks: 0,
        }
    }
}

impl SupervisorConfig {
    /// Checks the trigger's and the rule's parameters, that the trigger
    /// holds no unresolved `prefer`, `calibrated` or `risk` part (see
    /// [`Trigger::resolve_calibrated`], [`Trigger::resolve_risk`]) and that both tick counts are >= 1.
    pub fn validate(&self) -> Result<()> {
        self.trigger.validate()?;
        if matches!(self.trigger, Trigger::Prefer(..)) {
            return Err(SupervisorError::UnresolvedPrefer {
                trigger: self.trigger.to_string(),
            });
        }
        if self.trigger.is_calibrated() {
            return Err(SupervisorError::UnresolvedCalibrated {
                trigger: self.trigger.to_string(),
            });
        }
        if self.trigger.is_risk() {
            return Err(SupervisorError::UnresolvedRisk {
                trigger: self.trigger.to_string(),
            });
        }
        self.hand_back.validate()?;
        if self.on_ticks == 0 {
            return Err(SupervisorError::ZeroTicks { param: "on_ticks" });
        }
        if self.off_ticks == 0 {
            return Err(SupervisorError::ZeroTicks { param: "off_ticks" });
        }
        Ok(())
    }
}
