//! Choosing an expert or safety driver by name (`pid`, `mpc`) with its
//! cruise speed.

use std::fmt;
use std::str::FromStr;

use anyhow::{Result, bail};
use bayesteer_sim::driver::{
    Driver, LongitudinalParams, MpcDriver, MpcParams, PidDriver, PidParams,
};
use serde::{Deserialize, Serialize};

/// The drivers that can lap a track on privileged state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExpertKind {
    /// The tuned PID driver (the paper's data generator).
    Pid,
    /// The MPC driver (the default safety driver).
    Mpc,
}

impl FromStr for ExpertKind {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "pid" => Ok(ExpertKind::Pid),
            "mpc" => Ok(ExpertKind::Mpc),
            other => bail!("unknown driver '{other}': expected 'pid' or 'mpc'"),
        }
    }
}

impl fmt::Display for ExpertKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ExpertKind::Pid => "pid",
            ExpertKind::Mpc => "mpc",
        })
    }
}

/// The longitudinal parameters for a cruise speed in m/s.
pub fn longitudinal(cruise_mps: f64) -> LongitudinalParams {
    LongitudinalParams::with_cruise(cruise_mps)
}

/// A driver of `kind` cruising at `cruise_mps`.
pub fn make_driver(kind: ExpertKind, cruise_mps: f64) -> Result<Box<dyn Driver + Send>> {
    Ok(match kind {
        ExpertKind::Pid => Box::new(PidDriver::new(PidParams {
            longitudinal: longitudinal(cruise_mps),
            ..PidParams::default()
        })?),
        ExpertKind::Mpc => Box::new(MpcDriver::new(MpcParams {
            longitudinal: longitudinal(cruise_mps),
            ..MpcParams::default()
        })?),
    })
}
