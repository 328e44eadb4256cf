//! Scenarios: named shifts applied to a drive. Each [`Shift`] is one small
//! validated change (cruise speed, start state, friction, LIDAR noise),
//! written as a string (`cruise:70`, `start:0.5:5:20`, `friction:0.7`,
//! `noise:1`); a [`Scenario`] is a name and a list of shifts applied in
//! order. `nominal` (no shift) is the paper's drive: 60 mph from the start
//! line, dry, the model's own sensor.
//!
//! Built-in scenarios ([`builtin`]): `nominal`, `fast` (70 mph), `faster`
//! (80 mph), `wet` (friction x 0.7), `offset-start` (1 m left, 5 degrees,
//! 20 m/s), `noisy` (SCR's LIDAR noise, std 0.1). A config may define more
//! and may compose any of them with `+` (`wet+fast`).

use std::fmt;
use std::str::FromStr;

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

use crate::collect::MAX_SPEED_MPH;
use crate::drive::{DriveJob, StartPose};

/// SCR's LIDAR noise std, the unit of `noise:K`.
pub const SCR_NOISE_STD: f64 = 0.1;

/// One change to a drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Shift {
    /// `cruise:MPH`: the cruise speed, mph, in (0, `MAX_SPEED_MPH`].
    Cruise(f64),
    /// `start:OFFSET:HEADING:SPEED`: lateral offset (m, + left, within the
    /// track), heading error (degrees, |.| <= 90) and speed (m/s, 0..=60)
    /// at the start line.
    Start {
        /// Lateral offset, m.
        offset_m: f64,
        /// Heading error, degrees.
        heading_deg: f64,
        /// Speed, m/s.
        speed_mps: f64,
    },
    /// `friction:K`: tyre friction times K, K in (0, 2] (a wet track < 1).
    Friction(f64),
    /// `noise:K`: LIDAR noise N(1, K x 0.1) on every beam, K in [0, 10].
    Noise(f64),
}

fn num(field: &str, s: &str) -> Result<f64> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => bail!("{field}: `{s}` is not a finite number"),
    }
}

impl FromStr for Shift {
    type Err = anyhow::Error;
    fn from_str(text: &str) -> Result<Self> {
        let parts: Vec<&str> = text.split(':').collect();
        let shift = match parts.as_slice() {
            ["cruise", v] => Shift::Cruise(num("cruise speed", v)?),
            ["start", o, h, v] => Shift::Start {
                offset_m: num("start offset", o)?,
                heading_deg: num("start heading", h)?,
                speed_mps: num("start speed", v)?,
            },
            ["friction", k] => Shift::Friction(num("friction scale", k)?),
            ["noise", k] => Shift::Noise(num("noise scale", k)?),
            _ => bail!(
                "unknown shift `{text}`: expected cruise:MPH, start:OFFSET_M:HEADING_DEG:SPEED_MPS, \
                 friction:K or noise:K"
            ),
        };
        shift.validate()?;
        Ok(shift)
    }
}

impl TryFrom<String> for Shift {
    type Error = anyhow::Error;
    fn try_from(s: String) -> Result<Self> {
        s.parse()
    }
}

impl From<Shift> for String {
    fn from(s: Shift) -> String {
        s.to_string()
    }
}

impl fmt::Display for Shift {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Shift::Cruise(v) => write!(f, "cruise:{v}"),
            Shift::Start {
                offset_m,
                heading_deg,
                speed_mps,
            } => write!(f, "start:{offset_m}:{heading_deg}:{speed_mps}"),
            Shift::Friction(k) => write!(f, "friction:{k}"),
            Shift::Noise(k) => write!(f, "noise:{k}"),
        }
    }
}

impl Shift {
    /// Checks the parameters (the offset against the track is checked when
    /// the car is placed).
    pub fn validate(&self) -> Result<()> {
        match *self {
            Shift::Cruise(v) if !(v > 0.0 && v <= MAX_SPEED_MPH) => {
                bail!("cruise speed {v} mph is out of range (0, {MAX_SPEED_MPH}]")
            }
            Shift::Start {
                offset_m,
                heading_deg,
                speed_mps,
            } => {
                if !offset_m.is_finite() || offset_m.abs() > 20.0 {
                    bail!("start offset {offset_m} m is out of range [-20, 20]");
                }
                if heading_deg.abs() > 90.0 {
                    bail!("start heading {heading_deg} degrees is out of range [-90, 90]");
                }
                if !(0.0..=60.0).contains(&speed_mps) {
                    bail!("start speed {speed_mps} m/s is out of range [0, 60]");
                }
                Ok(())
            }
            Shift::Friction(k) if !(k > 0.0 && k <= 2.0) => {
                bail!("friction scale {k} is out of range (0, 2]")
            }
            Shift::Noise(k) if !(0.0..=10.0).contains(&k) => {
                bail!("noise scale {k} is out of range [0, 10]")
            }
            _ => Ok(()),
        }
    }

    /// Applies the shift to a drive job.
    pub fn apply(&self, job: &mut DriveJob) {
        match *self {
            Shift::Cruise(v) => job.cruise_mph = v,
            Shift::Start {
                offset_m,
                heading_deg,
                speed_mps,
            } => {
                job.start = Some(StartPose {
                    lateral_m: offset_m,
                    heading_error_rad: heading_deg.to_radians(),
                    speed_mps,
                })
            }
            Shift::Friction(k) => job.world.car.tire_friction *= k,
            Shift::Noise(k) => job.lidar_noise_std = Some(k * SCR_NOISE_STD),
        }
    }
}

/// A named list of shifts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Its name in the table and in cell folders.
    pub name: String,
    /// Applied in order.
    pub shifts: Vec<Shift>,
}

impl Scenario {
    /// Applies every shift to `job`.
    pub fn apply(&self, job: &mut DriveJob) {
        for s in &self.shifts {
            s.apply(job);
        }
    }
}

/// The built-in scenarios, by name.
pub fn builtin() -> Vec<(&'static str, Vec<Shift>)> {
    vec![
        ("nominal", vec![]),
        ("fast", vec![Shift::Cruise(70.0)]),
        ("faster", vec![Shift::Cruise(80.0)]),
        ("wet", vec![Shift::Friction(0.7)]),
        (
            "offset-start",
            vec![Shift::Start {
                offset_m: 1.0,
                heading_deg: 5.0,
                speed_mps: 20.0,
            }],
        ),
        ("noisy", vec![Shift::Noise(1.0)]),
    ]
}

/// Resolves a scenario name (`wet`, `wet+fast`) against the built-ins and
/// the config's own definitions (which win over built-ins of the same
/// name).
pub fn resolve(name: &str, defined: &[(String, Vec<Shift>)]) -> Result<Scenario> {
    let known = builtin();
    let mut shifts = Vec::new();
    for part in name.split('+') {
        if let Some((_, s)) = defined.iter().find(|(n, _)| n == part) {
            shifts.extend(s.iter().copied());
        } else if let Some((_, s)) = known.iter().find(|(n, _)| *n == part) {
            shifts.extend(s.iter().copied());
        } else {
            let mut names: Vec<String> = known.iter().map(|(n, _)| n.to_string()).collect();
            names.extend(defined.iter().map(|(n, _)| n.clone()));
            bail!(
                "unknown scenario `{part}` (in `{name}`): known are {}",
                names.join(", ")
            );
        }
    }
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_+".contains(c))
    {
        bail!("scenario name `{name}` must be letters, digits, - and _ (joined by +)");
    }
    Ok(Scenario {
        name: name.to_string(),
        shifts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifts_read_back_what_they_write() {
        for t in ["cruise:70", "start:0.5:5:20", "friction:0.7", "noise:1"] {
            assert_eq!(t.parse::<Shift>().unwrap().to_string(), t);
        }
    }

    #[test]
    fn bad_shifts_name_the_parameter() {
        for (t, what) in [
            ("cruise:0", "cruise speed"),
            ("friction:nan", "friction scale"),
            ("noise:-1", "noise scale"),
            ("start:0:120:10", "start heading"),
            ("gravity:2", "unknown shift"),
        ] {
            let e = t.parse::<Shift>().unwrap_err().to_string();
            assert!(e.contains(what), "{t}: {e}");
        }
    }

    #[test]
    fn scenarios_compose_and_unknown_ones_are_named() {
        let s = resolve("wet+fast", &[]).unwrap();
        assert_eq!(s.shifts, vec![Shift::Friction(0.7), Shift::Cruise(70.0)]);
        let mut job = DriveJob::default();
        s.apply(&mut job);
        assert_eq!(job.cruise_mph, 70.0);
        assert!((job.world.car.tire_friction - 1.6 * 0.7).abs() < 1e-12);
        let e = resolve("wet+icy", &[]).unwrap_err().to_string();
        assert!(e.contains("`icy`"), "{e}");
        let own = vec![("icy".to_string(), vec![Shift::Friction(0.3)])];
        assert_eq!(resolve("icy", &own).unwrap().shifts, own[0].1);
    }
}
