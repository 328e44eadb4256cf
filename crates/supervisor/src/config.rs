//! The supervisor's configuration: which trigger, and how many consecutive
//! ticks hand the wheel over and back.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SupervisorError};
use crate::trigger::Trigger;

/// The paper's hysteresis length: 50 consecutive 2 ms steps, 0.1 s.
pub const PAPER_HYSTERESIS_TICKS: u32 = 50;

/// Trigger and hysteresis of a [`crate::Supervisor`].
///
/// In TOML or JSON the trigger is its string, e.g.
/// `trigger = "relstd:0.03:0.02"`; missing fields take the defaults, unknown
/// fields are an error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupervisorConfig {
    /// When a tick counts as too uncertain (default the paper's `cov:3`).
    pub trigger: Trigger,
    /// Consecutive triggered ticks before the safety driver takes over,
    /// ticks, >= 1 (default 50).
    pub on_ticks: u32,
    /// Consecutive clear ticks before the network drives again, ticks, >= 1
    /// (default 50).
    pub off_ticks: u32,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self {
            trigger: Trigger::default(),
            on_ticks: PAPER_HYSTERESIS_TICKS,
            off_ticks: PAPER_HYSTERESIS_TICKS,
        }
    }
}

impl SupervisorConfig {
    /// Checks the trigger's parameters and that both tick counts are >= 1.
    pub fn validate(&self) -> Result<()> {
        self.trigger.validate()?;
        if self.on_ticks == 0 {
            return Err(SupervisorError::ZeroTicks { param: "on_ticks" });
        }
        if self.off_ticks == 0 {
            return Err(SupervisorError::ZeroTicks { param: "off_ticks" });
        }
        Ok(())
    }
}
