//! [`PidDriver`]: the paper's data generator. Steering from SCR's
//! `trackPos` and `angle` and their rates, an integral of `trackPos`, and a
//! curvature feed-forward; speed from the shared [`SpeedController`].
//!
//! ```text
//! steer = ff + kp_angle * angle + kd_angle * d(angle)/dt
//!            - g(v) * (kp_pos * trackPos + kd_pos * d(trackPos)/dt + ki_pos * I)
//! ff    = feedforward * (L + K_us v^2) * kappa(s + v * preview_time) / steer_lock
//! g(v)  = min(1, schedule_speed / v)
//! ```
//!
//! The rates are computed from the privileged state, not by differencing:
//! `d(lateral)/dt = -v sin(angle) + v_y cos(angle)` and
//! `d(angle)/dt = kappa * ds/dt - yaw_rate` with
//! `ds/dt = (v cos(angle) + v_y sin(angle)) / (1 - kappa * lateral)`. The
//! feed-forward is the bicycle model's steady-state wheel angle for the
//! centreline's curvature a little ahead, so the feedback terms only correct
//! errors; `feedforward = 0` turns it off. The position gains fall as `1/v`
//! above `schedule_speed`, because the same wheel angle turns the car's
//! path faster at speed. The output is clamped to [-1, 1] (the controller's
//! own saturation; the integrator stops while saturated).
//!
//! Taking over mid-drive ([`Driver::take_over`]) the [`Takeover`] owns the
//! speed until the line is recovered (see `takeover`).

use serde::{Deserialize, Serialize};

use super::longitudinal::{LongitudinalParams, SpeedController};
use super::takeover::{Takeover, TakeoverParams};
use super::vehicle::BicycleParams;
use super::{Action, Driver, Observation};
use crate::error::{Result, SimError};

/// Gains and settings of the [`PidDriver`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidParams {
    /// Steer per unit of `trackPos`.
    pub kp_pos: f64,
    /// Steer per unit of `trackPos` rate, per (1/s).
    pub kd_pos: f64,
    /// Steer per unit of integrated `trackPos`, per (s).
    pub ki_pos: f64,
    /// Largest magnitude of the integral term, steer units.
    pub integral_limit: f64,
    /// Steer per rad of `angle`.
    pub kp_angle: f64,
    /// Steer per rad/s of `angle` rate.
    pub kd_angle: f64,
    /// Gain of the curvature feed-forward, 0 (off) to 1 (full steady-state
    /// wheel angle).
    pub feedforward: f64,
    /// How far ahead the feed-forward reads the curvature, s (times speed).
    pub preview_time: f64,
    /// Speed above which the position gains fall as `1/v`, m/s (0: never).
    pub schedule_speed: f64,
    /// The car as the feed-forward models it (steer lock, wheelbase, understeer).
    pub vehicle: BicycleParams,
    /// Speed control.
    pub longitudinal: LongitudinalParams,
    /// The takeover after a handover.
    pub takeover: TakeoverParams,
}

impl Default for PidParams {
    fn default() -> Self {
        PidParams {
            kp_pos: 0.5,
            kd_pos: 0.1,
            ki_pos: 0.1,
            integral_limit: 0.2,
            kp_angle: 2.0,
            kd_angle: 0.1,
            feedforward: 1.0,
            preview_time: 0.1,
            schedule_speed: 15.0,
            vehicle: BicycleParams::default(),
            longitudinal: LongitudinalParams::default(),
            takeover: TakeoverParams::default(),
        }
    }
}

impl PidParams {
    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("kp_pos", self.kp_pos),
            ("kd_pos", self.kd_pos),
            ("ki_pos", self.ki_pos),
            ("integral_limit", self.integral_limit),
            ("kp_angle", self.kp_angle),
            ("kd_angle", self.kd_angle),
            ("feedforward", self.feedforward),
            ("preview_time", self.preview_time),
            ("schedule_speed", self.schedule_speed),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::param(
                    format!("PidParams.{name}"),
                    format!("must be zero or positive and finite, got {v}"),
                ));
            }
        }
        self.vehicle.validate()?;
        self.longitudinal.validate()?;
        self.takeover.validate()
    }
}

/// The expert PID driver.
#[derive(Debug, Clone)]
pub struct PidDriver {
    params: PidParams,
    speed: SpeedController,
    takeover: Takeover,
    integral: f64,
    last_time: Option<f64>,
}

impl PidDriver {
    /// A driver with checked parameters.
    pub fn new(params: PidParams) -> Result<Self> {
        params.validate()?;
        Ok(PidDriver {
            params,
            speed: SpeedController::new(params.longitudinal)?,
            takeover: Takeover::new(params.takeover)?,
            integral: 0.0,
            last_time: None,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PidParams {
        &self.params
    }

    /// The speed controller (for its last target speed).
    pub fn speed_controller(&self) -> &SpeedController {
        &self.speed
    }

    /// The takeover (whether it owns the speed now).
    pub fn takeover(&self) -> &Takeover {
        &self.takeover
    }

    /// The steering command in [-1, 1] for this tick (lateral control only;
    /// advances the integrator).
    pub fn steer(&mut self, obs: &Observation<'_>) -> f64 {
        let p = &self.params;
        let dt = match self.last_time {
            Some(t) if obs.time > t && obs.time - t < 1.0 => obs.time - t,
            Some(t) if obs.time < t => {
                self.integral = 0.0;
                0.0
            }
            _ => 0.0,
        };
        self.last_time = Some(obs.time);
        let track = obs.track;
        let half_width = 0.5 * track.width();
        let (v, vy, a, e) = (obs.speed, obs.lateral_speed, obs.angle, obs.lateral);
        let (sa, ca) = a.sin_cos();
        let k_here = track.curvature_at(obs.s);
        let pos_rate = (-v * sa + vy * ca) / half_width;
        let s_dot = (v * ca + vy * sa) / (1.0 - k_here * e).max(0.2);
        let angle_rate = k_here * s_dot - obs.yaw_rate;
        let vehicle = &p.vehicle;
        let k_ahead = track.curvature_at(obs.s + v.max(0.0) * p.preview_time);
        let ff = p.feedforward * vehicle.steady_state_wheel_angle(k_ahead, v) / vehicle.steer_lock;
        let g = if p.schedule_speed > 0.0 && v > p.schedule_speed {
            p.schedule_speed / v
        } else {
            1.0
        };
        let tp = obs.track_pos;
        let raw = ff + p.kp_angle * a + p.kd_angle * angle_rate
            - g * (p.kp_pos * tp + p.kd_pos * pos_rate + p.ki_pos * self.integral);
        if raw.abs() < 1.0 {
            let limit = p.integral_limit / p.ki_pos.max(1e-12);
            self.integral = (self.integral + tp * dt).clamp(-limit, limit);
        }
        if raw.is_finite() {
            raw.clamp(-1.0, 1.0)
        } else {
            0.0
        }
    }
}

impl Driver for PidDriver {
    fn name(&self) -> &str {
        "pid"
    }

    fn act(&mut self, obs: &Observation<'_>) -> Action {
        let steer = self.steer(obs);
        let (throttle, brake) = self.takeover.longitudinal(&mut self.speed, obs);
        Action {
            steer,
            throttle,
            brake,
        }
    }

    fn take_over(&mut self) -> bool {
        self.reset();
        self.takeover.engage();
        true
    }

    fn recovering(&self) -> bool {
        self.takeover.is_active()
    }

    fn reset(&mut self) {
        self.integral = 0.0;
        self.last_time = None;
        self.speed.reset();
        self.takeover.disengage();
    }
}
