//! What the network alone does with a scan no working sensor gives
//! (non-finite, beyond the range, missing: the supervisor's sensor-health
//! check). Under a supervisor such a scan always hands over at once; with
//! no supervisor (trigger `never`) there is nobody to hand to, and the
//! drive must still say what the car did.

use std::fmt;
use std::str::FromStr;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

/// The network alone's answer to an impossible scan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnreadableScan {
    /// The network is not asked and its last command is held (zero-order
    /// hold, straight ahead before its first command), as an embedded
    /// controller that rejects invalid input does; the drive goes on and
    /// the report counts the held ticks. The charitable baseline: a
    /// network fed the NaN would steer NaN.
    #[default]
    Hold,
    /// The drive fails with an error at the first such tick.
    Error,
}

impl UnreadableScan {
    /// Whether this is the default (`hold`), which job files leave out.
    pub fn is_hold(&self) -> bool {
        *self == UnreadableScan::Hold
    }
}

impl FromStr for UnreadableScan {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "hold" => Ok(UnreadableScan::Hold),
            "error" => Ok(UnreadableScan::Error),
            other => {
                bail!("unknown answer to an unreadable scan '{other}': expected 'hold' or 'error'")
            }
        }
    }
}

impl fmt::Display for UnreadableScan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            UnreadableScan::Hold => "hold",
            UnreadableScan::Error => "error",
        })
    }
}
