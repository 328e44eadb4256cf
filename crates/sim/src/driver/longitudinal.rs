//! Longitudinal control shared by every driver, so that lateral controllers
//! are compared at the same speeds: a cruise speed capped by a curve speed
//! from the track's curvature ahead, tracked by throttle and brake.
//!
//! The speed limit at a point of curvature `k` is `sqrt(m mu g / |k|)`
//! (lateral acceleration within a margin `m` of the friction limit, grip
//! `mu` = tire friction times the track's surface friction). The speed now
//! must allow braking down to every such limit ahead at a deceleration
//! `b mu g` (a fraction `b` of the friction budget, leaving the rest for
//! cornering): the target is `min(cruise, min_d sqrt(v_lim(d)^2 + 2 b mu g d))`
//! over the distances `d` within braking distance. The curvature is piecewise
//! constant over the track's sub-segments, so the minimum is taken at each
//! sub-segment's start (or at the car, for the one it is on). Distances are
//! shortened by `lead_time * speed` to make up for the speed loop's lag.
//!
//! A PI controller on the speed error gives one signed command; positive is
//! throttle, negative is brake (times a brake gain), each clamped to [0, 1].
//! The integrator only runs while the command is unsaturated (anti-windup).
//! Traction control caps the drive force to a share of what the rear
//! tyres' friction circle leaves after the lateral acceleration
//! (`LongitudinalParams::traction_control`).

use serde::{Deserialize, Serialize};

use super::Observation;
use super::tick_clock::tick_dt;
use crate::car::{CarParams, GRAVITY};
use crate::error::{Result, SimError};
use crate::track::Track;

/// 60 mph in m/s, the paper's target speed.
pub const MPH_60: f64 = 26.8224;

/// Converts miles per hour to metres per second.
pub fn mph(v: f64) -> f64 {
    v * 0.44704
}

/// Parameters of the [`SpeedController`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LongitudinalParams {
    /// Cruise speed on straights, m/s (default 60 mph).
    pub cruise_speed: f64,
    /// Tire friction coefficient; the grip is this times the track's
    /// surface friction (default: [`CarParams::default`]'s, 1.6).
    pub tire_friction: f64,
    /// Fraction of the friction limit the lateral acceleration may use in a
    /// curve, in (0, 1].
    pub lateral_margin: f64,
    /// Fraction of the friction limit the planned braking may use, in (0, 1].
    pub brake_margin: f64,
    /// The curvature look-ahead starts this far ahead of the car, s (times
    /// the speed), to make up for the speed loop's lag.
    pub lead_time: f64,
    /// Extra look-ahead distance beyond the braking distance, m.
    pub extra_lookahead: f64,
    /// Proportional gain, throttle per m/s of speed error.
    pub kp: f64,
    /// Integral gain, throttle per (m/s * s) of speed error.
    pub ki: f64,
    /// Brake per unit of negative command (brake = -gain * command).
    pub brake_gain: f64,
    /// Largest magnitude of the integral term, throttle units.
    pub integral_limit: f64,
    /// Traction control: the drive force (throttle times the car's drive
    /// force at this speed, `min(max_drive_force, max_drive_power / v)`)
    /// is at most `traction_share` of what the rear axle's friction circle
    /// leaves after its part of the lateral acceleration, `sqrt((mu
    /// F_zr)^2 - (F_zr a / g)^2)` with `a = |speed * yaw rate|`. Without
    /// it, full throttle while a safety driver corrects a heading error at
    /// speed saturates the rear tyres and spins the car; and on a wet track
    /// full throttle at low speed alone asks more of the rear tyres than
    /// they have (70 % grip: 5.8 kN against the default car's 7.2 kN of
    /// drive), so the car spun accelerating out of the corner a takeover
    /// had braked it for.
    pub traction_control: bool,
    /// Share of the rear tyres' grip left after cornering that the drive
    /// may use, in (0, 1].
    pub traction_share: f64,
    /// The car's static rear axle load, N.
    pub rear_axle_load: f64,
    /// The car's largest drive force, N.
    pub max_drive_force: f64,
    /// The car's largest drive power, W.
    pub max_drive_power: f64,
}

impl Default for LongitudinalParams {
    fn default() -> Self {
        LongitudinalParams {
            cruise_speed: MPH_60,
            tire_friction: CarParams::default().tire_friction,
            lateral_margin: 0.7,
            brake_margin: 0.5,
            lead_time: 0.3,
            extra_lookahead: 10.0,
            kp: 0.5,
            ki: 0.3,
            brake_gain: 0.6,
            integral_limit: 0.5,
            traction_control: true,
            traction_share: 0.8,
            rear_axle_load: CarParams::default().axle_loads().1,
            max_drive_force: CarParams::default().max_drive_force,
            max_drive_power: CarParams::default().max_drive_power,
        }
    }
}

impl LongitudinalParams {
    /// The defaults with the tire friction of `car`.
    pub fn for_car(car: &CarParams) -> Self {
        LongitudinalParams {
            tire_friction: car.tire_friction,
            rear_axle_load: car.axle_loads().1,
            max_drive_force: car.max_drive_force,
            max_drive_power: car.max_drive_power,
            ..Default::default()
        }
    }

    /// The defaults at another cruise speed, m/s.
    pub fn with_cruise(cruise_speed: f64) -> Self {
        LongitudinalParams {
            cruise_speed,
            ..Default::default()
        }
    }

    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, v: f64, why: &str| {
            Err(SimError::param(
                format!("LongitudinalParams.{name}"),
                format!("{why}, got {v}"),
            ))
        };
        for (name, v) in [
            ("cruise_speed", self.cruise_speed),
            ("tire_friction", self.tire_friction),
            ("kp", self.kp),
            ("brake_gain", self.brake_gain),
            ("rear_axle_load", self.rear_axle_load),
            ("max_drive_force", self.max_drive_force),
            ("max_drive_power", self.max_drive_power),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, v, "must be positive and finite");
            }
        }
        for (name, v) in [
            ("lateral_margin", self.lateral_margin),
            ("brake_margin", self.brake_margin),
            ("traction_share", self.traction_share),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return bad(name, v, "must be in (0, 1]");
            }
        }
        for (name, v) in [
            ("lead_time", self.lead_time),
            ("extra_lookahead", self.extra_lookahead),
            ("ki", self.ki),
            ("integral_limit", self.integral_limit),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v, "must be zero or positive and finite");
            }
        }
        Ok(())
    }
}

/// Margins of one target-speed look-ahead
/// ([`SpeedController::target_speed_within`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLimits {
    /// Fraction of the friction limit the lateral acceleration may use.
    pub lateral_margin: f64,
    /// Fraction of the friction limit the planned braking may use.
    pub brake_margin: f64,
    /// Path curvature added to the track's, 1/m, ...
    pub extra_curvature: f64,
    /// ... over this distance from the car, m.
    pub extra_distance: f64,
}

/// The shared speed controller: target speed from the track ahead, PI on
/// the speed error.
#[derive(Debug, Clone)]
pub struct SpeedController {
    params: LongitudinalParams,
    integral: f64,
    last_time: Option<f64>,
    last_target: f64,
}

impl SpeedController {
    /// A controller with checked parameters.
    pub fn new(params: LongitudinalParams) -> Result<Self> {
        params.validate()?;
        Ok(SpeedController {
            params,
            integral: 0.0,
            last_time: None,
            last_target: params.cruise_speed,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &LongitudinalParams {
        &self.params
    }

    /// The target speed of the last call to [`SpeedController::longitudinal`], m/s.
    pub fn last_target(&self) -> f64 {
        self.last_target
    }

    /// Forgets the integrator and the time of the last tick.
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.last_time = None;
        self.last_target = self.params.cruise_speed;
    }

    /// Grip on `track`: tire friction times surface friction.
    pub fn grip(&self, track: &Track) -> f64 {
        self.params.tire_friction * track.friction()
    }

    /// Highest speed, m/s, on a curvature `k` (1/m) at grip `mu`.
    pub fn curve_speed(&self, mu: f64, k: f64) -> f64 {
        let a = self.params.lateral_margin * mu * GRAVITY;
        if k.abs() < 1e-9 {
            f64::INFINITY
        } else {
            (a / k.abs()).sqrt()
        }
    }

    /// The target speed, m/s, at arc length `s` moving at `speed` (m/s):
    /// the cruise speed capped by the curves within braking distance.
    pub fn target_speed(&self, track: &Track, s: f64, speed: f64) -> f64 {
        let p = &self.params;
        let limits = SpeedLimits {
            lateral_margin: p.lateral_margin,
            brake_margin: p.brake_margin,
            extra_curvature: 0.0,
            extra_distance: 0.0,
        };
        self.target_speed_within(track, s, speed, &limits)
    }

    /// As [`SpeedController::target_speed`] with other margins and an
    /// extra path curvature near the car (a takeover's correction).
    pub fn target_speed_within(
        &self,
        track: &Track,
        s: f64,
        speed: f64,
        limits: &SpeedLimits,
    ) -> f64 {
        let p = &self.params;
        let mu = self.grip(track);
        let decel = limits.brake_margin * mu * GRAVITY;
        let lateral = limits.lateral_margin * mu * GRAVITY;
        let curve_speed = |k: f64| {
            if k < 1e-9 {
                f64::INFINITY
            } else {
                (lateral / k).sqrt()
            }
        };
        let v = speed.max(p.cruise_speed);
        let lead = p.lead_time * speed.max(0.0);
        let horizon = lead + v * v / (2.0 * decel) + p.extra_lookahead;
        let subs = track.subsegments();
        let n = subs.len();
        let s0 = track.wrap_s(s);
        let mut i = track.sub_index(s0);
        // Distance from the car to the start of sub-segment i (0 for the
        // one the car is on); braking is planned as if the car were `lead`
        // metres further on.
        let mut d = 0.0;
        let mut target = p.cruise_speed;
        let mut dist_to_next = subs[i].s0 + subs[i].length - s0;
        for _ in 0..n {
            let extra = if d <= limits.extra_distance {
                limits.extra_curvature
            } else {
                0.0
            };
            let vc = curve_speed(subs[i].curvature.abs() + extra);
            target = target.min((vc * vc + 2.0 * decel * (d - lead).max(0.0)).sqrt());
            d += dist_to_next;
            if d > horizon {
                break;
            }
            i += 1;
            if i == n {
                if !track.is_closed() {
                    break;
                }
                i = 0;
            }
            dist_to_next = subs[i].length;
        }
        target
    }

    /// Throttle and brake, each in [0, 1], for this tick.
    pub fn longitudinal(&mut self, obs: &Observation<'_>) -> (f64, f64) {
        let target = self.target_speed(obs.track, obs.s, obs.speed);
        self.track_speed(obs, target, 1.0)
    }

    /// Throttle and brake, each in [0, 1], that track `target` (m/s) this
    /// tick with the brake at most `max_brake`.
    pub fn track_speed(
        &mut self,
        obs: &Observation<'_>,
        target: f64,
        max_brake: f64,
    ) -> (f64, f64) {
        self.last_target = target;
        let dt = tick_dt(&mut self.last_time, &mut self.integral, obs.time);
        let err = target - obs.speed;
        let p = &self.params;
        let u = p.kp * err + self.integral;
        let saturated = !(-1.0 / p.brake_gain..=1.0).contains(&u);
        let unwinding = (u > 1.0 && err < 0.0) || (u < -1.0 / p.brake_gain && err > 0.0);
        if !saturated || unwinding {
            self.integral =
                (self.integral + p.ki * err * dt).clamp(-p.integral_limit, p.integral_limit);
        }
        let u = p.kp * err + self.integral;
        if !u.is_finite() {
            return (0.0, 1.0);
        }
        if u >= 0.0 {
            let cap = if p.traction_control {
                let grip = p.tire_friction * obs.track.friction() * p.rear_axle_load;
                let lateral = p.rear_axle_load * (obs.speed * obs.yaw_rate).abs() / GRAVITY;
                let left = (grip * grip - lateral * lateral).max(0.0).sqrt();
                let drive = p
                    .max_drive_force
                    .min(p.max_drive_power / obs.speed.abs().max(1.0));
                p.traction_share * left / drive
            } else {
                1.0
            };
            (u.min(1.0).min(cap), 0.0)
        } else {
            (0.0, (-u * p.brake_gain).min(max_brake.clamp(0.0, 1.0)))
        }
    }
}
