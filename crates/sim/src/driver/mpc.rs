//! [`MpcDriver`]: the safety driver. Every `solve_every` ticks it solves a
//! QP over a horizon of the linear bicycle model along the centreline (see
//! `mpc_model` and `mpc_qp`): the speed of the observation held over the
//! horizon, the curvature of the track ahead as the disturbance, hard
//! steering and steering-rate bounds, soft track-edge constraints. Between
//! solves it commands the planned wheel angle. Speed comes from the shared
//! [`SpeedController`].
//!
//! Taking over mid-drive ([`Driver::take_over`]) the [`Takeover`] owns the
//! speed until the line is recovered: it brakes to a feasible speed, and
//! the QP plans with that deceleration: each step's model is discretised
//! at the speed the car will have then (`v_k = max(target, v_0 - a t_k)`),
//! the curvature preview is read where the car will be.
//!
//! The tyres' envelope. The linear model's tyre force grows without bound
//! with the slip angle; the car's saturates at the grip. A plan that uses
//! slip beyond the grip expects yaw the tyres do not give, and corrects
//! the miss too late: handed a car with a large heading error at speed,
//! it steered into a growing oscillation and spun. So the slip angles of
//! both axles (`alpha_f = delta - (v_y + a r) / v_x`, `alpha_r = (b r -
//! v_y) / v_x`, linear in the state) are soft-bounded at every block end
//! by `MpcParams::front_slip_factor` and `rear_slip_factor` times the axle's linear-range slip `D / C`,
//! where `D = sqrt((mu F_z)^2 - F_x^2)` is what the friction circle leaves
//! the axle after the planned braking and `C` its cornering stiffness:
//! the front bound keeps the plan where the model is true, the rear one
//! keeps the car from spinning (the stable handling envelope of Beal and
//! Gerdes, 2013). The envelope's other side, the yaw rate, is soft-bounded
//! at `MpcParams::yaw_rate_factor` times `lat / v_x`, the rate at which
//! the lateral grip `lat` (per unit mass, after the planned braking) can
//! turn the path: handed a car at 30-37 m/s heading for an edge, a plan
//! without it turned the car faster than its path could follow (`u r` of
//! 23-30 m/s^2 against 15.7 of grip) and the rear slid out.
//!
//! The first plan after a takeover is checked on a model whose tyres
//! saturate, and replaced by a fixed steer for a few tenths of a second
//! when the check says the plan leaves the track and the fixed steer does
//! not ([`super::first_response`]).
//!
//! A solve that fails (clarabel refuses the data, or ends with any status
//! but `Solved`) leaves no plan: that tick is steered by the fallback
//! [`PidDriver`], counted in [`MpcDriver::fallbacks`], and the next tick
//! tries again. Nothing here panics on a bad observation.

use super::first_response::{self, FixedSteer};
use super::longitudinal::SpeedController;
use super::mpc_model::{self, Discrete, E, NX, State, TyreLine, YAW_RATE};
pub use super::mpc_params::MpcParams;
use super::mpc_qp::{self, QpFailure, QpSpec, QpWorkspace, SoftBound};
use super::pid::{PidDriver, PidParams};
use super::takeover::{SpeedPlan, Takeover};
use super::{Action, Driver, Observation};
use crate::car::GRAVITY;
use crate::error::Result;
use crate::track::Track;

/// An axle of the car.
#[derive(Debug, Clone, Copy)]
enum Axle {
    Front,
    Rear,
}

/// A plan: wheel-angle rates from a start angle at a start time.
#[derive(Debug, Clone)]
struct Plan {
    time: f64,
    delta0: f64,
    rates: Vec<f64>,
}

/// The MPC safety driver.
#[derive(Debug, Clone)]
pub struct MpcDriver {
    params: MpcParams,
    speed: SpeedController,
    takeover: Takeover,
    speed_plan: Option<SpeedPlan>,
    fallback: PidDriver,
    fell_back: bool,
    plan: Option<Plan>,
    ticks_since_solve: u32,
    last_time: Option<f64>,
    solves: u64,
    failures: u64,
    fallbacks: u64,
    last_failure: Option<String>,
    last_iterations: u32,
    last_max_slack: f64,
    kappa: Vec<f64>,
    qp: QpWorkspace,
    /// The next solve is the takeover's first: check it.
    check_first_plan: bool,
    /// The fixed steer being driven and the time it ends, s.
    response: Option<(FixedSteer, f64)>,
    responses: u64,
}

impl MpcDriver {
    /// A driver with checked parameters.
    pub fn new(params: MpcParams) -> Result<Self> {
        params.validate()?;
        let fallback = PidParams {
            vehicle: params.vehicle,
            longitudinal: params.longitudinal,
            ..params.fallback
        };
        Ok(MpcDriver {
            params,
            speed: SpeedController::new(params.longitudinal)?,
            takeover: Takeover::new(params.takeover)?,
            speed_plan: None,
            fallback: PidDriver::new(fallback)?,
            fell_back: false,
            plan: None,
            ticks_since_solve: 0,
            last_time: None,
            solves: 0,
            failures: 0,
            fallbacks: 0,
            last_failure: None,
            last_iterations: 0,
            last_max_slack: 0.0,
            kappa: Vec::with_capacity(params.horizon),
            qp: QpWorkspace::default(),
            check_first_plan: false,
            response: None,
            responses: 0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &MpcParams {
        &self.params
    }

    /// Ticks steered by the fallback PID because a solve failed.
    pub fn fallbacks(&self) -> u64 {
        self.fallbacks
    }

    /// Whether the last tick was steered by the fallback PID.
    pub fn fell_back(&self) -> bool {
        self.fell_back
    }

    /// The takeover (whether it owns the speed now).
    pub fn takeover(&self) -> &Takeover {
        &self.takeover
    }

    /// QPs attempted.
    pub fn solves(&self) -> u64 {
        self.solves
    }

    /// QPs that did not end `Solved`.
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// Why the last failed solve failed.
    pub fn last_failure(&self) -> Option<&str> {
        self.last_failure.as_deref()
    }

    /// The speed controller (for its last target speed).
    pub fn speed_controller(&self) -> &SpeedController {
        &self.speed
    }

    /// Interior-point iterations of the last successful solve.
    pub fn last_iterations(&self) -> u32 {
        self.last_iterations
    }

    /// Largest track-edge slack of the last successful solve, m (0 when the
    /// plan keeps the car inside the margins).
    pub fn last_max_slack(&self) -> f64 {
        self.last_max_slack
    }

    /// Solves the QP for `obs` now and keeps the plan; false (and no plan)
    /// when the solve failed.
    pub fn solve(&mut self, obs: &Observation<'_>) -> bool {
        self.solves += 1;
        match self.build_and_solve(obs) {
            Ok(plan) => {
                self.plan = Some(plan);
                true
            }
            Err(why) => {
                self.failures += 1;
                self.last_failure = Some(why);
                self.plan = None;
                false
            }
        }
    }

    fn build_and_solve(&mut self, obs: &Observation<'_>) -> std::result::Result<Plan, String> {
        let p = &self.params;
        let car = &p.vehicle;
        let finite = [obs.time, obs.s, obs.lateral, obs.angle, obs.speed]
            .into_iter()
            .chain([obs.lateral_speed, obs.yaw_rate, obs.steer])
            .all(f64::is_finite);
        if !finite {
            return Err("the observation holds a non-finite number".into());
        }
        let vx = obs.speed.max(p.min_speed);
        let delta_max = car.steer_lock;
        let delta0 = (obs.steer * car.steer_lock).clamp(-delta_max, delta_max);
        let x0 = State::from([
            obs.lateral,
            -obs.angle,
            obs.lateral_speed,
            obs.yaw_rate,
            delta0,
        ]);
        let track = obs.track;
        let n = p.horizon;
        // The speed over the horizon: held, or braking at the takeover's
        // deceleration down to its target.
        let braking = self
            .speed_plan
            .filter(|sp| sp.decel > 0.0 && obs.speed > sp.target);
        let speed_at = |k: usize| match braking {
            Some(sp) => (obs.speed - sp.decel * p.step * k as f64)
                .max(sp.target)
                .max(p.min_speed),
            None => vx,
        };
        self.kappa.clear();
        let mut s_ahead = obs.s;
        for k in 0..n {
            let ds = speed_at(k) * p.step;
            let s0 = match braking {
                None => obs.s + ds * k as f64,
                Some(_) => s_ahead,
            };
            s_ahead += ds;
            let mean = (0..4)
                .map(|i| track.curvature_at(s0 + ds * (i as f64 + 0.5) / 4.0))
                .sum::<f64>()
                / 4.0;
            self.kappa.push(mean);
        }
        let nb = n.div_ceil(p.block);
        let u_max = p.rate_fraction * car.steer_rate;
        // The tyres at their present slip: the plan starts from where the
        // car's tyres are, saturated or not.
        let tyres = if p.tangent_tyres {
            let (a, b) = (car.cg_to_front, car.cg_to_rear);
            let alpha_f = delta0 - (obs.lateral_speed + a * obs.yaw_rate) / vx;
            let alpha_r = (b * obs.yaw_rate - obs.lateral_speed) / vx;
            let lat = self.lateral_grip(track, braking.map_or(0.0, |sp| sp.decel));
            let l = car.wheelbase();
            let grip = (car.mass * b / l * lat, car.mass * a / l * lat);
            TyreLine::at_slip(car, (alpha_f, alpha_r), grip)
        } else {
            TyreLine::linear(car)
        };
        let (free, gamma) = match braking {
            None => {
                let model = mpc_model::discretise_with(car, &tyres, vx, p.step);
                let pred = mpc_model::predict(&model, &x0, &self.kappa);
                let gamma = mpc_model::blocked_gamma(&pred, p.block);
                (pred.free, gamma)
            }
            Some(_) => {
                let models: Vec<Discrete> = (0..n)
                    .map(|k| mpc_model::discretise_with(car, &tyres, speed_at(k), p.step))
                    .collect();
                mpc_model::predict_varying(&models, &x0, &self.kappa, p.block)
            }
        };
        let ends: Vec<usize> = (0..nb).map(|b| ((b + 1) * p.block).min(n) - 1).collect();
        let mut soft = vec![
            SoftBound {
                w: vec![State::from_fn(|i, _| if i == E { 1.0 } else { 0.0 }); nb],
                bound: vec![0.5 * track.width() - p.edge_margin; nb],
                rho_1: p.slack_linear,
                rho_2: p.slack_quadratic,
            },
            self.slip_bound(&ends, &speed_at, braking, track, Axle::Front),
            self.slip_bound(&ends, &speed_at, braking, track, Axle::Rear),
        ];
        if p.yaw_rate_factor > 0.0 {
            soft.push(self.yaw_rate_bound(&ends, &speed_at, braking, track));
        }
        let mut q = [0.0; NX];
        q[0] = p.weight_lateral;
        q[1] = p.weight_heading;
        q[2] = p.weight_lateral_speed;
        q[3] = p.weight_yaw_rate;
        let spec = QpSpec {
            q,
            terminal_factor: p.terminal_factor,
            r_u: p.weight_steer_rate,
            u_max,
            delta_max: vec![delta_max; nb],
            soft,
            block: p.block,
            max_iterations: p.max_iterations,
        };
        match mpc_qp::solve(&free, &gamma, &spec, &mut self.qp) {
            Ok(sol) => {
                self.last_iterations = sol.iterations;
                self.last_max_slack = sol.max_slack;
                Ok(Plan {
                    time: obs.time,
                    delta0,
                    rates: sol.u,
                })
            }
            Err(QpFailure::Setup(e)) => Err(format!("clarabel setup: {e}")),
            Err(QpFailure::Status(s)) => Err(format!("clarabel status {s:?}")),
            Err(QpFailure::NotFinite) => Err("clarabel returned a non-finite solution".into()),
        }
    }

    /// The soft bound on `axle`'s slip angle at each block end (`ends`,
    /// steps), at the speed the plan has there.
    fn slip_bound(
        &self,
        ends: &[usize],
        speed_at: &dyn Fn(usize) -> f64,
        braking: Option<SpeedPlan>,
        track: &Track,
        axle: Axle,
    ) -> SoftBound {
        let p = &self.params;
        let car = &p.vehicle;
        let l = car.wheelbase();
        let (w, bound) = ends
            .iter()
            .map(|&k| {
                let v = speed_at(k);
                let lat = self.planned_lateral_grip(track, braking, v);
                let (factor, mass_share, stiffness, w) = match axle {
                    Axle::Front => (
                        p.front_slip_factor,
                        car.cg_to_rear / l,
                        car.cornering_front,
                        State::from([0.0, 0.0, -1.0 / v, -car.cg_to_front / v, 1.0]),
                    ),
                    Axle::Rear => (
                        p.rear_slip_factor,
                        car.cg_to_front / l,
                        car.cornering_rear,
                        State::from([0.0, 0.0, -1.0 / v, car.cg_to_rear / v, 0.0]),
                    ),
                };
                (w, factor * car.mass * mass_share * lat / stiffness)
            })
            .unzip();
        SoftBound {
            w,
            bound,
            rho_1: p.slip_slack_linear,
            rho_2: p.slip_slack_quadratic,
        }
    }

    /// The soft bound on the yaw rate at each block end (`ends`, steps):
    /// `yaw_rate_factor` times the rate `lat / v` at which the lateral
    /// grip the friction circle leaves can turn the path at the plan's
    /// speed there. A car yawing faster than its path can turn slides.
    fn yaw_rate_bound(
        &self,
        ends: &[usize],
        speed_at: &dyn Fn(usize) -> f64,
        braking: Option<SpeedPlan>,
        track: &Track,
    ) -> SoftBound {
        let p = &self.params;
        let bound = ends
            .iter()
            .map(|&k| {
                let v = speed_at(k);
                p.yaw_rate_factor * self.planned_lateral_grip(track, braking, v)
                    / v.max(p.min_speed)
            })
            .collect();
        SoftBound {
            w: vec![State::from_fn(|i, _| if i == YAW_RATE { 1.0 } else { 0.0 }); ends.len()],
            bound,
            rho_1: p.slip_slack_linear,
            rho_2: p.slip_slack_quadratic,
        }
    }

    /// The lateral grip (m/s^2) the plan has at speed `v` (m/s): what the
    /// friction circle leaves after the takeover's deceleration while the
    /// plan is still above its target, all of it once there.
    fn planned_lateral_grip(&self, track: &Track, braking: Option<SpeedPlan>, v: f64) -> f64 {
        let ax = match braking {
            Some(sp) if v > sp.target => sp.decel,
            _ => 0.0,
        };
        self.lateral_grip(track, ax)
    }

    /// The lateral grip per unit of axle mass the friction circle leaves
    /// at a deceleration `ax` (m/s^2), m/s^2.
    fn lateral_grip(&self, track: &Track, ax: f64) -> f64 {
        let mu_g = self.speed.grip(track) * GRAVITY;
        (mu_g * mu_g - ax * ax).max(0.0).sqrt()
    }

    /// The fixed steer to drive instead of the plan just solved, if the
    /// first-response check finds one ([`first_response::choose`]).
    fn first_response(&self, obs: &Observation<'_>) -> Option<FixedSteer> {
        let p = &self.params;
        if !p.first_response.enabled {
            return None;
        }
        let plan = self.plan.as_ref()?;
        let grip = self.speed.grip(obs.track) * GRAVITY;
        let speed = self.speed_plan?;
        first_response::choose(&p.first_response, &p.vehicle, grip, speed, obs, &|t| {
            self.planned_angle(plan, obs.time + t)
        })
    }

    /// The planned wheel angle at `time`, rad.
    fn planned_angle(&self, plan: &Plan, time: f64) -> f64 {
        let dt = self.params.step;
        let tau = (time - plan.time).max(0.0);
        let mut delta = plan.delta0;
        for (j, u) in plan.rates.iter().enumerate() {
            let t0 = j as f64 * dt;
            if tau <= t0 {
                break;
            }
            delta += u * (tau - t0).min(dt);
        }
        delta
    }
}

impl Driver for MpcDriver {
    fn name(&self) -> &str {
        "mpc"
    }

    fn act(&mut self, obs: &Observation<'_>) -> Action {
        if self.last_time.is_some_and(|t| obs.time < t) {
            self.reset();
        }
        self.last_time = Some(obs.time);
        let plan = self.takeover.plan(&self.speed, obs);
        self.speed_plan = Some(plan);
        let (throttle, brake) = self.speed.track_speed(obs, plan.target, plan.max_brake);
        let pid_steer = self.fallback.steer(obs);
        // Over at its end (and on a time that is not a number).
        if self
            .response
            .is_some_and(|(_, until)| obs.time >= until || obs.time.is_nan())
        {
            self.response = None;
            self.plan = None;
        }
        if self.response.is_none() {
            if self.plan.is_none() || self.ticks_since_solve >= self.params.solve_every {
                self.ticks_since_solve = 0;
                self.solve(obs);
                if std::mem::take(&mut self.check_first_plan)
                    && let Some(fixed) = self.first_response(obs)
                {
                    self.responses += 1;
                    self.response = Some((fixed, obs.time + fixed.hold_s));
                }
            }
            self.ticks_since_solve += 1;
        }
        if let Some((fixed, _)) = self.response {
            self.fell_back = false;
            return Action {
                steer: fixed.steer,
                throttle,
                brake,
            };
        }
        let steer = match &self.plan {
            Some(plan) => {
                self.fell_back = false;
                let delta = self.planned_angle(plan, obs.time + self.params.control_step);
                (delta / self.params.vehicle.steer_lock).clamp(-1.0, 1.0)
            }
            None => {
                self.fell_back = true;
                self.fallbacks += 1;
                pid_steer
            }
        };
        Action {
            steer,
            throttle,
            brake,
        }
    }

    fn fallbacks(&self) -> u64 {
        self.fallbacks
    }

    fn fell_back(&self) -> bool {
        self.fell_back
    }

    fn first_responses(&self) -> u64 {
        self.responses
    }

    fn responding(&self) -> bool {
        self.response.is_some()
    }

    fn take_over(&mut self) -> bool {
        self.reset();
        self.takeover.engage();
        self.check_first_plan = true;
        true
    }

    fn recovering(&self) -> bool {
        self.takeover.is_active()
    }

    fn reset(&mut self) {
        self.speed.reset();
        self.takeover.disengage();
        self.speed_plan = None;
        self.fell_back = false;
        self.fallback.reset();
        self.plan = None;
        self.ticks_since_solve = 0;
        self.last_time = None;
        self.check_first_plan = false;
        self.response = None;
    }
}
