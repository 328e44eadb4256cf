//! Choosing an expert or safety driver by name (`pid`, `mpc`) with its
//! cruise speed.

use std::fmt;
use std::str::FromStr;

use anyhow::{Result, bail};
use bayesteer_sim::car::CarParams;
use bayesteer_sim::driver::{CarDrivers, Driver};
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

/// A driver of `kind` for `car` cruising at `cruise_mps`.
pub fn make_driver(
    kind: ExpertKind,
    car: &CarParams,
    cruise_mps: f64,
) -> Result<Box<dyn Driver + Send>> {
    let drivers = CarDrivers::for_car(car, cruise_mps);
    Ok(match kind {
        ExpertKind::Pid => Box::new(drivers.pid()?),
        ExpertKind::Mpc => Box::new(drivers.mpc()?),
    })
}
