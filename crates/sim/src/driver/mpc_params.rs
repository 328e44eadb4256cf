//! [`MpcParams`]: the settings of the MPC safety driver (horizon, weights,
//! the track-edge and tyre-envelope soft constraints, the takeover, the
//! fallback), each checked by [`MpcParams::validate`].

use serde::{Deserialize, Serialize};

use super::first_response::FirstResponseParams;
use super::longitudinal::LongitudinalParams;
use super::pid::PidParams;
use super::takeover::TakeoverParams;
use super::vehicle::BicycleParams;
use crate::error::{Result, SimError};

/// Settings of the [`MpcDriver`](super::MpcDriver).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MpcParams {
    /// Number of prediction steps.
    pub horizon: usize,
    /// Length of one prediction step, s.
    pub step: f64,
    /// Steps per input move (move blocking): the QP has
    /// `2 * ceil(horizon / block)` variables (moves and edge slacks).
    pub block: usize,
    /// A QP is solved every this many ticks; the plan is followed in between.
    pub solve_every: u32,
    /// The world's tick, s: the command is the planned wheel angle at the
    /// end of the current tick.
    pub control_step: f64,
    /// Weight on the lateral offset, per m^2.
    pub weight_lateral: f64,
    /// Weight on the heading error, per rad^2.
    pub weight_heading: f64,
    /// Weight on the lateral speed, per (m/s)^2.
    pub weight_lateral_speed: f64,
    /// Weight on the yaw rate, per (rad/s)^2.
    pub weight_yaw_rate: f64,
    /// Weight on the wheel-angle rate, per (rad/s)^2.
    pub weight_steer_rate: f64,
    /// Factor on the state weights at the last step.
    pub terminal_factor: f64,
    /// The edge constraint keeps the car's centre this far inside the main
    /// track edges, m.
    pub edge_margin: f64,
    /// Linear weight of an edge violation, per m.
    pub slack_linear: f64,
    /// Quadratic weight of an edge violation, per m^2.
    pub slack_quadratic: f64,
    /// The model's speed is at least this, m/s (its 1/v terms).
    pub min_speed: f64,
    /// Largest number of interior-point iterations of one solve (a solve
    /// that needs more fails and falls back).
    pub max_iterations: u32,
    /// Fraction of the car's steering rate the plan may use, in (0, 1].
    pub rate_fraction: f64,
    /// The car as the model sees it (also the steering bounds).
    pub vehicle: BicycleParams,
    /// Speed control.
    pub longitudinal: LongitudinalParams,
    /// The front slip angle the plan may use, as a multiple of the axle's
    /// linear-range slip `D / C` (grip left after braking over cornering
    /// stiffness; the car's tyre gives `tanh` of the factor of its grip
    /// there: 76 % at 1, 91 % at 1.5). 1.5: at 1 the MPC tracked the toy
    /// chicanes less closely than the PID; 1 and 1.5 recovered the same
    /// share of the project tracks' takeover states.
    pub front_slip_factor: f64,
    /// The rear slip angle the plan may use, the same way: the bound that
    /// keeps the car from spinning.
    pub rear_slip_factor: f64,
    /// Whether the model's tyres are the tangent of the car's tyre law at
    /// the present slip (true) or the linear cornering stiffnesses.
    pub tangent_tyres: bool,
    /// Linear weight of a slip-angle violation, per rad.
    pub slip_slack_linear: f64,
    /// Quadratic weight of a slip-angle violation, per rad^2.
    pub slip_slack_quadratic: f64,
    /// Soft bound on the planned yaw rate, as a multiple of the rate the
    /// lateral grip turns the path at (`lat / v_x`); 0: none. Slacks cost
    /// as the slip angles' do.
    pub yaw_rate_factor: f64,
    /// The takeover after a handover.
    pub takeover: TakeoverParams,
    /// The check of the first plan after a handover on a model whose tyres
    /// saturate, and the fixed steer that may replace it.
    pub first_response: FirstResponseParams,
    /// The fallback's steering law (its `vehicle` and `longitudinal` are
    /// not used: the fallback plans with the MPC's).
    pub fallback: PidParams,
}

impl Default for MpcParams {
    fn default() -> Self {
        MpcParams {
            horizon: 20,
            step: 0.075,
            block: 2,
            solve_every: 10,
            control_step: 0.002,
            weight_lateral: 1.0,
            weight_heading: 4.0,
            weight_lateral_speed: 0.0,
            weight_yaw_rate: 0.0,
            weight_steer_rate: 0.02,
            terminal_factor: 5.0,
            edge_margin: 1.5,
            slack_linear: 100.0,
            slack_quadratic: 1000.0,
            min_speed: 5.0,
            max_iterations: 50,
            rate_fraction: 0.9,
            vehicle: BicycleParams::default(),
            longitudinal: LongitudinalParams::default(),
            front_slip_factor: 1.5,
            rear_slip_factor: 1.5,
            tangent_tyres: true,
            slip_slack_linear: 100.0,
            slip_slack_quadratic: 10_000.0,
            // 1 (the stable handling envelope's bound): on the envelope's
            // states of the project's tracks the MPC lost 9 with it and 12
            // without, on takeover-check's validation states at 80 mph 9 of
            // 567 against 12, none of them new.
            yaw_rate_factor: 1.0,
            takeover: TakeoverParams::default(),
            first_response: FirstResponseParams::default(),
            fallback: PidParams::default(),
        }
    }
}

impl MpcParams {
    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, why: String| Err(SimError::param(format!("MpcParams.{name}"), why));
        if !(2..=200).contains(&self.horizon) {
            return bad(
                "horizon",
                format!("must be 2 to 200 steps, got {}", self.horizon),
            );
        }
        if self.block == 0 || self.block > self.horizon {
            return bad(
                "block",
                format!(
                    "must be 1 to horizon ({}) steps, got {}",
                    self.horizon, self.block
                ),
            );
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", "must be at least 1".into());
        }
        if self.solve_every == 0 {
            return bad("solve_every", "must be at least 1 tick".into());
        }
        for (name, v) in [
            ("step", self.step),
            ("control_step", self.control_step),
            ("min_speed", self.min_speed),
            ("rate_fraction", self.rate_fraction),
            ("front_slip_factor", self.front_slip_factor),
            ("rear_slip_factor", self.rear_slip_factor),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, format!("must be positive and finite, got {v}"));
            }
        }
        if self.rate_fraction > 1.0 {
            return bad(
                "rate_fraction",
                format!("must be at most 1, got {}", self.rate_fraction),
            );
        }
        for (name, v) in [
            ("weight_lateral", self.weight_lateral),
            ("weight_heading", self.weight_heading),
            ("weight_lateral_speed", self.weight_lateral_speed),
            ("weight_yaw_rate", self.weight_yaw_rate),
            ("terminal_factor", self.terminal_factor),
            ("edge_margin", self.edge_margin),
            ("slack_linear", self.slack_linear),
            ("slip_slack_linear", self.slip_slack_linear),
            ("yaw_rate_factor", self.yaw_rate_factor),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    name,
                    format!("must be zero or positive and finite, got {v}"),
                );
            }
        }
        for (name, v) in [
            ("weight_steer_rate", self.weight_steer_rate),
            ("slack_quadratic", self.slack_quadratic),
            ("slip_slack_quadratic", self.slip_slack_quadratic),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(
                    name,
                    format!("must be positive and finite (keeps the QP strictly convex), got {v}"),
                );
            }
        }
        self.vehicle.validate()?;
        self.longitudinal.validate()?;
        self.takeover.validate()?;
        self.first_response.validate()?;
        self.fallback.validate()
    }
}
