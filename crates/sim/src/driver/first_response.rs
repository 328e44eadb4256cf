//! The MPC's first response to a takeover: a check of its first plan on a
//! model whose tyres saturate, and a fixed steer in its place when the
//! check says the plan leaves the track and a fixed steer does not.
//!
//! Why. The QP plans with tyres that are straight lines at their present
//! slip ([`super::mpc_model`]): handed a car heading for an edge at speed,
//! with its tyres near zero slip, the plan expects the force of the
//! tangent at zero slip and ramps the wheel in gently; the tyres saturate
//! before that force comes and the car leaves the track 0.3-0.7 s after the
//! handover. takeover-check's manoeuvre search found that the same states
//! are saved by the wheel turned at once, at the actuator's rate, to lock
//! away from the edge for 0.3 s, then the PID (and, tried by hand, then the
//! MPC): docs/takeover-check/first-response.
//!
//! What. At the first tick after [`Driver::take_over`] the MPC solves as
//! always, then rolls its plan out on the single-track model with the car's
//! tyre law `F = D tanh(C alpha / D)` (each axle's share of `mu g`, the
//! wheel angle moving at most at the car's steering rate, the speed falling
//! as the takeover's braking plans and the friction circle leaving the
//! tyres the rest), in track coordinates with the track's curvature, for
//! the longest hold plus
//! `settle_s`. The rollout's score is the least room between the car's
//! centre and the nearer main-track edge along it, and at its end the room
//! left once the velocity towards the edge has been stopped at the full
//! grip (`v_n^2 / (2 mu g)`). A plan scoring at least `edge_margin_m` is
//! followed, as without this check. Otherwise the fixed steers (every
//! `steer_step` of lock from full right to full left, each held
//! `hold_min_s` to `hold_max_s` by `hold_step_s`, then the wheel back to
//! the curve's steady-state angle) are rolled out the same way, and the
//! shortest hold at which one of them scores at least `edge_margin_m` is
//! driven at the best steer of that hold, with the takeover's own throttle
//! and brake (as the rollouts brake), before the MPC plans again. When none
//! does, the plan is followed.
//!
//! The model is the car's own force law (`crate::car::bicycle`) but for
//! drag and rolling, with small-angle slips and the takeover's braking taken from
//! both axles in proportion to their loads (the car brakes 60/40): the
//! check is only as good as that model. Handed adder-pass's car
//! spinning at 12 m/s (yaw rate -1.15 rad/s, takeover-check's validation
//! state at s 1214 m), it says the plan stays on the track, and the car
//! leaves it 0.7 s later (docs/takeover-check/first-response).
//!
//! [`Driver::take_over`]: super::Driver::take_over

use serde::{Deserialize, Serialize};

use super::Observation;
use super::takeover::SpeedPlan;
use super::vehicle::BicycleParams;
use crate::error::{Result, SimError};
use crate::track::Track;

/// Settings of the first response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FirstResponseParams {
    /// Whether the MPC checks its first plan after a takeover at all.
    pub enabled: bool,
    /// The fixed steers tried: -1 to 1 (of lock) by this step.
    pub steer_step: f64,
    /// Shortest hold tried, s.
    pub hold_min_s: f64,
    /// Longest hold tried, s.
    pub hold_max_s: f64,
    /// Step between the holds, s.
    pub hold_step_s: f64,
    /// The rollouts run this long after the longest hold, s.
    pub settle_s: f64,
    /// Integration step of the rollouts, s.
    pub step_s: f64,
    /// Room between the car's centre and the edge a rollout must keep, m.
    pub edge_margin_m: f64,
}

impl Default for FirstResponseParams {
    fn default() -> Self {
        FirstResponseParams {
            enabled: true,
            steer_step: 0.25,
            hold_min_s: 0.1,
            hold_max_s: 0.5,
            hold_step_s: 0.1,
            settle_s: 0.5,
            step_s: 0.005,
            edge_margin_m: 0.0,
        }
    }
}

impl FirstResponseParams {
    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, why: String| {
            Err(SimError::param(
                format!("MpcParams.first_response.{name}"),
                why,
            ))
        };
        if !(self.steer_step.is_finite() && self.steer_step > 0.0 && self.steer_step <= 1.0) {
            return bad(
                "steer_step",
                format!("must be in (0, 1], got {}", self.steer_step),
            );
        }
        for (name, v) in [
            ("hold_min_s", self.hold_min_s),
            ("hold_max_s", self.hold_max_s),
            ("hold_step_s", self.hold_step_s),
            ("settle_s", self.settle_s),
            ("step_s", self.step_s),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 10.0) {
                return bad(name, format!("must be in (0, 10] s, got {v}"));
            }
        }
        if self.hold_max_s < self.hold_min_s {
            return bad(
                "hold_max_s",
                format!(
                    "must be at least hold_min_s ({}), got {}",
                    self.hold_min_s, self.hold_max_s
                ),
            );
        }
        if !(self.edge_margin_m.is_finite() && self.edge_margin_m >= 0.0) {
            return bad(
                "edge_margin_m",
                format!("must be a finite number >= 0, got {}", self.edge_margin_m),
            );
        }
        Ok(())
    }

    /// The holds tried, s, shortest first.
    fn holds(&self) -> Vec<f64> {
        let n = ((self.hold_max_s - self.hold_min_s) / self.hold_step_s + 1e-9).floor() as usize;
        (0..=n)
            .map(|i| self.hold_min_s + i as f64 * self.hold_step_s)
            .collect()
    }

    /// The steering commands tried, full right first.
    fn steers(&self) -> Vec<f64> {
        let n = (2.0 / self.steer_step + 1e-9).floor() as usize;
        (0..=n)
            .map(|i| (-1.0 + i as f64 * self.steer_step).min(1.0))
            .collect()
    }

    /// How long every rollout runs, s.
    fn duration(&self) -> f64 {
        self.hold_max_s + self.settle_s
    }
}

/// A fixed steer held from the takeover.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedSteer {
    /// Steering command, -1..1 (+1 full left).
    pub steer: f64,
    /// Seconds it is held.
    pub hold_s: f64,
}

/// The car at the takeover, as the rollouts start it.
#[derive(Debug, Clone, Copy)]
struct Start {
    s: f64,
    n: f64,
    psi: f64,
    u: f64,
    v: f64,
    r: f64,
    delta: f64,
}

/// The single-track model with saturating tyres the rollouts use.
struct Model<'a> {
    car: &'a BicycleParams,
    track: &'a Track,
    /// `mu g`, m/s^2.
    mu_g: f64,
    /// The takeover's speed plan: the car slows at `decel` to `target`.
    speed: SpeedPlan,
    dt: f64,
}

impl Model<'_> {
    /// The score of driving the wheel to `target(t, kappa, u)` (rad; `t`
    /// s after the start, at the curvature `kappa` under the car and its
    /// speed `u`) from `start` for `duration` s: the least room to an edge
    /// along the way and the room left at the end after stopping the drift
    /// towards the edge, m (minus infinity once off the track).
    fn score(&self, start: Start, duration: f64, target: &dyn Fn(f64, f64, f64) -> f64) -> f64 {
        let car = self.car;
        let (a, b) = (car.cg_to_front, car.cg_to_rear);
        let l = car.wheelbase();
        let half = 0.5 * self.track.width();
        let mu_g = self.mu_g;
        let law = |c: f64, d: f64, alpha: f64| d * (c * alpha / d).tanh();
        let Start {
            mut s,
            mut n,
            mut psi,
            mut u,
            mut v,
            mut r,
            mut delta,
        } = start;
        let steps = (duration / self.dt).ceil() as usize;
        let mut least = half - n.abs();
        for k in 0..steps {
            let t = k as f64 * self.dt;
            u = u.max(1.0);
            // Braking at the plan's deceleration leaves each axle the rest
            // of its friction circle.
            let ax = if u > self.speed.target {
                self.speed.decel.min(mu_g)
            } else {
                0.0
            };
            let lat = (mu_g * mu_g - ax * ax).sqrt();
            let grip = (car.mass * b / l * lat, car.mass * a / l * lat);
            let kappa = self.track.curvature_at(s);
            let want = target(t, kappa, u).clamp(-car.steer_lock, car.steer_lock);
            let max_step = car.steer_rate * self.dt;
            delta += (want - delta).clamp(-max_step, max_step);
            let alpha_f = delta - (v + a * r) / u;
            let alpha_r = (b * r - v) / u;
            let ff = law(car.cornering_front, grip.0, alpha_f);
            let fr = law(car.cornering_rear, grip.1, alpha_r);
            let dv = (ff * delta.cos() + fr) / car.mass - u * r;
            let dr = (a * ff * delta.cos() - b * fr) / car.yaw_inertia;
            let ds = (u * psi.cos() - v * psi.sin()) / (1.0 - n * kappa).max(0.1);
            let dn = u * psi.sin() + v * psi.cos();
            let dpsi = r - kappa * ds;
            v += dv * self.dt;
            r += dr * self.dt;
            s += ds * self.dt;
            n += dn * self.dt;
            psi += dpsi * self.dt;
            u -= ax * self.dt;
            least = least.min(half - n.abs());
            if least < 0.0 || !least.is_finite() {
                return f64::NEG_INFINITY;
            }
        }
        // The drift towards the edge the car heads for, stopped at the
        // full grip.
        let v_n = u * psi.sin() + v * psi.cos();
        let room = half - n * v_n.signum();
        let end = room - v_n * v_n / (2.0 * mu_g);
        least.min(end)
    }
}

/// The fixed steer to drive instead of the plan whose wheel angle at `t`
/// s after `obs` is `planned(t)` (rad), if the plan scores below the edge
/// margin and a fixed steer scores at least it; `grip_mps2` is `mu g`,
/// `speed` the takeover's speed plan (both kept by the fixed steer).
pub(crate) fn choose(
    params: &FirstResponseParams,
    car: &BicycleParams,
    grip_mps2: f64,
    speed: SpeedPlan,
    obs: &Observation<'_>,
    planned: &dyn Fn(f64) -> f64,
) -> Option<FixedSteer> {
    let model = Model {
        car,
        track: obs.track,
        mu_g: grip_mps2,
        speed,
        dt: params.step_s,
    };
    let start = Start {
        s: obs.s,
        n: obs.lateral,
        psi: -obs.angle,
        u: obs.speed,
        v: obs.lateral_speed,
        r: obs.yaw_rate,
        delta: obs.steer * car.steer_lock,
    };
    let duration = params.duration();
    let plan = model.score(start, duration, &|t, _, _| planned(t));
    if plan >= params.edge_margin_m {
        return None;
    }
    // The shortest hold that some steer keeps on the track: the least
    // time without the MPC's feedback; at that hold, the best steer.
    let steers = params.steers();
    for hold_s in params.holds() {
        let mut best: Option<(f64, FixedSteer)> = None;
        for &steer in &steers {
            let fixed = steer * car.steer_lock;
            let score = model.score(start, duration, &|t, kappa, u| {
                if t < hold_s {
                    fixed
                } else {
                    car.steady_state_wheel_angle(kappa, u)
                }
            });
            if best.is_none_or(|(b, _)| score > b) {
                best = Some((score, FixedSteer { steer, hold_s }));
            }
        }
        if let Some((score, fixed)) = best
            && score >= params.edge_margin_m
            && score > plan
        {
            return Some(fixed);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::builtin;

    /// No braking: the speed held.
    const HELD: SpeedPlan = SpeedPlan {
        target: 100.0,
        decel: 0.0,
        max_brake: 1.0,
    };

    fn obs<'a>(track: &'a Track, lateral: f64, heading: f64, speed: f64) -> Observation<'a> {
        Observation {
            time: 0.0,
            s: 20.0,
            lateral,
            track_pos: lateral / (0.5 * track.width()),
            angle: -heading,
            speed,
            lateral_speed: 0.0,
            yaw_rate: 0.0,
            steer: 0.0,
            scan: &[],
            track,
        }
    }

    #[test]
    fn a_plan_that_keeps_the_car_on_the_track_is_left_alone() {
        let track = builtin::load("oakfield").unwrap();
        let car = BicycleParams::default();
        let o = obs(&track, 0.0, 0.0, 30.0);
        let straight = |_t: f64| 0.0;
        assert_eq!(
            choose(
                &FirstResponseParams::default(),
                &car,
                15.7,
                HELD,
                &o,
                &straight
            ),
            None
        );
    }

    #[test]
    fn heading_for_the_left_edge_with_a_gentle_plan_it_steers_right_at_once() {
        // oakfield's start straight, 2.6 m left of the centre, heading
        // 0.23 rad further left at 38.8 m/s (a state of takeover-check at
        // 80 mph that the MPC lost and full right lock for 0.3 s saved).
        let track = builtin::load("oakfield").unwrap();
        let car = BicycleParams::default();
        let o = obs(&track, 0.43 * 0.5 * track.width(), 0.23, 38.8);
        let gentle = |t: f64| -0.02 * t.min(1.0);
        let fixed = choose(
            &FirstResponseParams::default(),
            &car,
            15.7,
            HELD,
            &o,
            &gentle,
        )
        .expect("a fixed steer is found");
        assert!(fixed.steer < -0.4, "steers right: {fixed:?}");
        // A margin no rollout keeps: the plan is followed.
        let unreachable = FirstResponseParams {
            edge_margin_m: 100.0,
            ..FirstResponseParams::default()
        };
        assert_eq!(choose(&unreachable, &car, 15.7, HELD, &o, &gentle), None);
    }

    #[test]
    fn bad_settings_are_named() {
        let p = FirstResponseParams {
            hold_max_s: 0.05,
            ..FirstResponseParams::default()
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("first_response.hold_max_s"), "{e}");
        let p = FirstResponseParams {
            steer_step: f64::NAN,
            ..FirstResponseParams::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("steer_step"));
    }

    #[test]
    fn the_family_spans_full_right_to_full_left() {
        let p = FirstResponseParams::default();
        let steers = p.steers();
        assert_eq!(steers.first(), Some(&-1.0));
        assert_eq!(steers.last(), Some(&1.0));
        assert_eq!(steers.len(), 9);
        let holds = p.holds();
        assert_eq!(holds.len(), 5);
        assert!((holds[4] - 0.5).abs() < 1e-12);
    }
}
