//! [`LateralConfig`]: the settings of the lateral task (env step length,
//! penalty, truncation limits, start states), and the speed controller's
//! parameters for the car being driven ([`speed_params`]).

use bayesteer_sim::car::CarParams;
use bayesteer_sim::driver::LongitudinalParams;
use bayesteer_sim::{Result, SimError};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::lateral::start::StartConfig;
use crate::overrides::{OverrideError, layered};

/// Configuration of the lateral task.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LateralConfig {
    /// Physics steps (of `WorldParams::dt`) per env step, at least 1.
    pub physics_steps: u32,
    /// Penalty per second off the main track, in metres of progress.
    pub off_track_penalty: f64,
    /// Episode time limit, s (truncation); 0 for none.
    pub max_time: f64,
    /// Lap limit (truncation when reached); 0 for none.
    pub max_laps: u32,
    /// Where episodes start.
    pub start: StartConfig,
}

impl Default for LateralConfig {
    fn default() -> Self {
        LateralConfig {
            physics_steps: 1,
            off_track_penalty: 50.0,
            max_time: 120.0,
            max_laps: 1,
            start: StartConfig::default(),
        }
    }
}

impl LateralConfig {
    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        if !(1..=10_000).contains(&self.physics_steps) {
            return Err(SimError::param(
                "LateralConfig.physics_steps",
                format!("must be in [1, 10000], got {}", self.physics_steps),
            ));
        }
        for (name, v) in [
            ("off_track_penalty", self.off_track_penalty),
            ("max_time", self.max_time),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::param(
                    format!("LateralConfig.{name}"),
                    format!("must be a finite number >= 0, got {v}"),
                ));
            }
        }
        self.start.validate()
    }

    /// Env step length, s, for physics steps of `dt` s.
    pub fn step_time(&self, dt: f64) -> f64 {
        f64::from(self.physics_steps) * dt
    }
}

/// The speed controller's parameters: the fields of `overrides` over the
/// defaults; it plans with `car`'s own tire friction unless `overrides`
/// names one.
pub fn speed_params(
    overrides: Option<Map<String, Value>>,
    car: &CarParams,
) -> std::result::Result<LongitudinalParams, OverrideError> {
    let names_friction = overrides
        .as_ref()
        .is_some_and(|m| m.contains_key("tire_friction"));
    let mut p: LongitudinalParams = layered(overrides.into_iter().collect(), "LongitudinalParams")?;
    if !names_friction {
        p.tire_friction = LongitudinalParams::for_car(car).tire_friction;
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bad_number_is_named() {
        let bad = [
            (
                LateralConfig {
                    physics_steps: 0,
                    ..LateralConfig::default()
                },
                "physics_steps",
            ),
            (
                LateralConfig {
                    max_time: f64::NAN,
                    ..LateralConfig::default()
                },
                "max_time",
            ),
            (
                LateralConfig {
                    off_track_penalty: -1.0,
                    ..LateralConfig::default()
                },
                "off_track_penalty",
            ),
        ];
        for (cfg, name) in bad {
            let e = cfg.validate().unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
        LateralConfig::default().validate().unwrap();
    }

    #[test]
    fn the_controller_plans_with_the_cars_friction_unless_told() {
        let car = CarParams {
            tire_friction: 0.7,
            ..CarParams::default()
        };
        let p = speed_params(None, &car).unwrap();
        assert_eq!(
            p.tire_friction,
            LongitudinalParams::for_car(&car).tire_friction
        );
        let mut m = Map::new();
        m.insert("tire_friction".into(), Value::from(1.3));
        assert_eq!(speed_params(Some(m), &car).unwrap().tire_friction, 1.3);
        let mut m = Map::new();
        m.insert("cruise_sped".into(), Value::from(1.3));
        let e = speed_params(Some(m), &car).unwrap_err().to_string();
        assert!(e.contains("cruise_sped"), "{e}");
    }
}
