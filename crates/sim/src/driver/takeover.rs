//! [`Takeover`]: a safety driver handed the wheel mid-drive owns the speed
//! until it has recovered the line. The shared speed controller plans for
//! a car on the centreline; a network hands over a car that may be off it,
//! heading for an edge, yawing, at or above the cruise speed. From that
//! state the takeover brakes to a speed from which the track ahead is
//! feasible, holds it while the lateral controller recovers the line, and
//! only then lets the shared controller's cruise resume.
//!
//! The feasible speed. With `psi` the direction of travel relative to the
//! track (heading error plus sideslip `v_y / v`) after the yaw rate's
//! excess over the track's `r - v kappa` has acted for `reaction_time`
//! seconds, and `room` the lateral distance from the car to the edge it
//! heads for, less `edge_margin` and less the `v sin(psi) reaction_time`
//! it drifts before the steering and the tyres have built up, turning the path back parallel to the track
//! within that room takes an extra path curvature
//! `k_c = (1 - cos psi) / room` over about `room / sin(psi / 2)` metres.
//! The target is the shared controller's look-ahead with that extra
//! curvature near the car, `lateral_margin` of the friction limit for the
//! corner, and braking at `brake_margin` of it:
//! `min_d sqrt(lat mu g / (|kappa(d)| + k_c [d near]) + 2 b mu g d)`. It is
//! recomputed every tick and only ever falls while the takeover lasts (the
//! car does not speed up again before it has recovered). The brake is
//! capped at `max_brake` times what the friction circle leaves after the
//! lateral acceleration, so the front tyres keep the grip to steer.
//!
//! Recovered: `|trackPos| <= recovered_track_pos` and `|angle| <=
//! recovered_angle` for `recovered_time` seconds; from then on the shared
//! speed controller alone.

use serde::{Deserialize, Serialize};

use super::Observation;
use super::longitudinal::{SpeedController, SpeedLimits};
use crate::car::GRAVITY;
use crate::error::{Result, SimError};

/// Settings of the takeover.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TakeoverParams {
    /// Fraction of the friction limit the planned lateral acceleration may
    /// use while recovering, in (0, 1].
    pub lateral_margin: f64,
    /// Fraction of the friction limit the planned braking may use, in (0, 1].
    pub brake_margin: f64,
    /// Time the steering and the tyres take to build up a correction, s:
    /// the yaw rate's excess over the track's acts this long, and the car
    /// drifts this long towards the edge.
    pub reaction_time: f64,
    /// Room kept between the car's centre and the main track edge, m.
    pub edge_margin: f64,
    /// Least room to the edge the correction is planned with, m.
    pub min_room: f64,
    /// Largest brake command, as a fraction of what the friction circle
    /// leaves after the lateral acceleration, in (0, 1].
    pub max_brake: f64,
    /// Recovered when |trackPos| is at most this ...
    pub recovered_track_pos: f64,
    /// ... and |angle| at most this, rad ...
    pub recovered_angle: f64,
    /// ... for this long, s.
    pub recovered_time: f64,
}

impl Default for TakeoverParams {
    fn default() -> Self {
        TakeoverParams {
            lateral_margin: 0.45,
            brake_margin: 0.4,
            reaction_time: 0.2,
            edge_margin: 1.0,
            min_room: 0.5,
            max_brake: 0.6,
            recovered_track_pos: 0.3,
            recovered_angle: 0.06,
            recovered_time: 1.0,
        }
    }
}

impl TakeoverParams {
    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, why: &str, v: f64| {
            Err(SimError::param(
                format!("TakeoverParams.{name}"),
                format!("{why}, got {v}"),
            ))
        };
        for (name, v) in [
            ("lateral_margin", self.lateral_margin),
            ("brake_margin", self.brake_margin),
            ("max_brake", self.max_brake),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return bad(name, "must be in (0, 1]", v);
            }
        }
        for (name, v) in [
            ("min_room", self.min_room),
            ("recovered_track_pos", self.recovered_track_pos),
            ("recovered_angle", self.recovered_angle),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, "must be positive and finite", v);
            }
        }
        for (name, v) in [
            ("reaction_time", self.reaction_time),
            ("edge_margin", self.edge_margin),
            ("recovered_time", self.recovered_time),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, "must be zero or positive and finite", v);
            }
        }
        Ok(())
    }
}

/// The speed decision of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedPlan {
    /// Target speed, m/s.
    pub target: f64,
    /// Planned deceleration while above the target, m/s^2 (0 once the
    /// takeover is over).
    pub decel: f64,
    /// Largest brake command, 0..1.
    pub max_brake: f64,
}

/// The takeover's state: active from a handover until recovered.
#[derive(Debug, Clone)]
pub struct Takeover {
    params: TakeoverParams,
    active: bool,
    held_target: f64,
    recovered_since: Option<f64>,
}

impl Takeover {
    /// An inactive takeover with checked parameters.
    pub fn new(params: TakeoverParams) -> Result<Self> {
        params.validate()?;
        Ok(Takeover {
            params,
            active: false,
            held_target: f64::INFINITY,
            recovered_since: None,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &TakeoverParams {
        &self.params
    }

    /// Whether the takeover owns the speed now.
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// Starts a takeover (on a handover).
    pub fn engage(&mut self) {
        self.active = true;
        self.held_target = f64::INFINITY;
        self.recovered_since = None;
    }

    /// Ends any takeover (on a reset).
    pub fn disengage(&mut self) {
        self.active = false;
        self.held_target = f64::INFINITY;
        self.recovered_since = None;
    }

    /// The extra path curvature (1/m) and the distance (m) over which the
    /// car at `obs` needs it to turn back parallel to the track.
    pub fn correction(&self, obs: &Observation<'_>) -> (f64, f64) {
        let p = &self.params;
        let v = obs.speed.max(1.0);
        let kappa = obs.track.curvature_at(obs.s);
        let psi = -obs.angle + obs.lateral_speed / v + (obs.yaw_rate - v * kappa) * p.reaction_time;
        let half = 0.5 * obs.track.width() - p.edge_margin;
        let side = psi.signum();
        let psi = psi.abs().min(std::f64::consts::FRAC_PI_2);
        let drift = v * psi.sin() * p.reaction_time;
        let room = (half - obs.lateral * side - drift).max(p.min_room);
        let k = (1.0 - psi.cos()) / room;
        let d = if psi > 1e-6 {
            room / (0.5 * psi).sin()
        } else {
            0.0
        };
        (k, d)
    }

    /// The speed decision for `obs`; advances the recovery check. When no
    /// takeover is active: the shared controller's target, unbounded brake.
    pub fn plan(&mut self, speed: &SpeedController, obs: &Observation<'_>) -> SpeedPlan {
        if self.active {
            let p = self.params;
            let recovered = obs.track_pos.abs() <= p.recovered_track_pos
                && obs.angle.abs() <= p.recovered_angle;
            match (recovered, self.recovered_since) {
                (true, None) => self.recovered_since = Some(obs.time),
                (true, Some(t0)) if obs.time - t0 >= p.recovered_time => self.disengage(),
                (false, _) => self.recovered_since = None,
                _ => {}
            }
        }
        if !self.active {
            return SpeedPlan {
                target: speed.target_speed(obs.track, obs.s, obs.speed),
                decel: 0.0,
                max_brake: 1.0,
            };
        }
        let p = &self.params;
        let (extra_curvature, extra_distance) = self.correction(obs);
        let limits = SpeedLimits {
            lateral_margin: p.lateral_margin,
            brake_margin: p.brake_margin,
            extra_curvature,
            extra_distance,
        };
        let feasible = speed.target_speed_within(obs.track, obs.s, obs.speed, &limits);
        let shared = speed.target_speed(obs.track, obs.s, obs.speed);
        if feasible.is_finite() {
            self.held_target = self.held_target.min(feasible);
        }
        let mu_g = speed.grip(obs.track) * GRAVITY;
        let a = (obs.speed * obs.yaw_rate).abs() / mu_g;
        let circle = (1.0 - a * a).max(0.0).sqrt();
        SpeedPlan {
            target: self.held_target.min(shared),
            decel: p.brake_margin * mu_g,
            max_brake: (p.max_brake * circle).clamp(0.0, 1.0),
        }
    }

    /// Throttle and brake for this tick through `speed` (its PI loop).
    pub fn longitudinal(
        &mut self,
        speed: &mut SpeedController,
        obs: &Observation<'_>,
    ) -> (f64, f64) {
        let plan = self.plan(speed, obs);
        speed.track_speed(obs, plan.target, plan.max_brake)
    }
}
