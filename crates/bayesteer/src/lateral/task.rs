//! [`LateralCore`]: one world of the lateral task with the speed controller
//! and the episode's bookkeeping: the reward (progress along the track, m,
//! minus `off_track_penalty` m per second off it), termination (a wall
//! contact, or the end of an open track) and truncation (the time or lap
//! limit).

use std::sync::Arc;

use bayesteer_sim::driver::{Action, LongitudinalParams, Observation, SpeedController};
use bayesteer_sim::world::{World, WorldParams};
use bayesteer_sim::{Result, SimError, Track};
use rand::{Rng, RngExt};
use serde::Serialize;

use crate::lateral::config::LateralConfig;
use crate::lateral::start::StartState;

/// The result of one env step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LateralStep {
    /// Progress along the track (m) minus the off-track penalty.
    pub reward: f64,
    /// The car touched a wall, or reached the end of an open track.
    pub terminated: bool,
    /// The time or lap limit was reached.
    pub truncated: bool,
    /// The car is off the main track at the end of the step.
    pub off_track: bool,
    /// A wall contact began during the step.
    pub crash: bool,
    /// A lap was completed during the step.
    pub lap: bool,
}

/// The state after a step, as the Gymnasium env's `info`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LateralInfo {
    /// Arc length of the car, m.
    pub s: f64,
    /// Speed over ground, m/s.
    pub speed: f64,
    /// Offset from the centreline, m (+ left).
    pub lateral: f64,
    /// Simulated time since the reset, s.
    pub time: f64,
    /// Completed laps.
    pub laps: u32,
    /// The car is off the main track.
    pub off_track: bool,
    /// A wall contact began during the step.
    pub crash: bool,
}

/// One world with the speed controller and the task's bookkeeping.
#[derive(Debug)]
pub struct LateralCore {
    /// The world.
    pub world: World,
    speed: SpeedController,
    cfg: LateralConfig,
    last_progress: f64,
}

impl LateralCore {
    /// A task on `track`.
    pub fn new(
        track: Arc<Track>,
        params: WorldParams,
        speed: LongitudinalParams,
        cfg: LateralConfig,
    ) -> Result<Self> {
        cfg.validate()?;
        Ok(LateralCore {
            world: World::new(track, params)?,
            speed: SpeedController::new(speed)?,
            cfg,
            last_progress: 0.0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LateralConfig {
        &self.cfg
    }

    /// Env step length, s.
    pub fn step_time(&self) -> f64 {
        self.cfg.step_time(self.world.params().dt)
    }

    /// The speed controller's target at arc length `s` from rest, m/s (0
    /// for a non-finite `s`).
    pub fn start_speed(&self, s: f64) -> f64 {
        if !s.is_finite() {
            return 0.0;
        }
        let track = self.world.track();
        self.speed.target_speed(track, track.wrap_s(s), 0.0)
    }

    /// The start of the next episode as the configuration says, drawn from
    /// `rng` when random.
    pub fn draw_start<R: Rng + ?Sized>(&self, rng: &mut R) -> StartState {
        self.cfg.start.draw(self.world.track(), rng)
    }

    /// Starts an episode: the car at `s`, `offset` m left of the
    /// centreline, `heading_error` rad, at `speed` m/s (the controller's
    /// target speed there when `None`); the LIDAR noise from `seed`.
    pub fn reset(
        &mut self,
        s: f64,
        offset: f64,
        heading_error: f64,
        speed: Option<f64>,
        seed: u64,
    ) -> Result<()> {
        let v = speed.unwrap_or_else(|| self.start_speed(s));
        self.world.reset(s, offset, heading_error, v)?;
        self.world.reseed(seed);
        self.speed.reset();
        self.last_progress = 0.0;
        Ok(())
    }

    /// Starts an episode where the configuration says, drawing the start
    /// and then the LIDAR noise seed from `rng`.
    pub fn reset_from<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Result<()> {
        let st = self.draw_start(rng);
        let seed = rng.random::<u64>();
        self.reset(st.s, st.offset, 0.0, None, seed)
    }

    /// One env step with steering `steer` (clipped to [-1, 1]; NaN is an
    /// error).
    pub fn step(&mut self, steer: f64) -> Result<LateralStep> {
        if !steer.is_finite() {
            return Err(SimError::InvalidAction(format!(
                "steer is not finite ({steer})"
            )));
        }
        let steer = steer.clamp(-1.0, 1.0);
        let mut out = LateralStep::default();
        let dt = self.world.params().dt;
        let mut off_time = 0.0;
        for _ in 0..self.cfg.physics_steps {
            let (throttle, brake) = self.speed.longitudinal(&privileged(&self.world));
            let ev = self.world.step(Action {
                steer,
                throttle,
                brake,
            })?;
            if ev.off_track {
                off_time += dt;
            }
            out.crash |= ev.crash.is_some();
            out.lap |= ev.lap.is_some();
            if ev.crash.is_some() || ev.reached_end {
                out.terminated = true;
                break;
            }
        }
        let w = &self.world;
        let progress = w.progress();
        out.reward = progress - self.last_progress - self.cfg.off_track_penalty * off_time;
        self.last_progress = progress;
        out.off_track = w.is_off_track();
        let c = &self.cfg;
        out.truncated = !out.terminated
            && ((c.max_time > 0.0 && w.time() >= c.max_time - 1e-9)
                || (c.max_laps > 0 && w.laps() >= c.max_laps));
        Ok(out)
    }

    /// The state after `step` as the env's `info`.
    pub fn info(&self, step: &LateralStep) -> LateralInfo {
        let w = &self.world;
        LateralInfo {
            s: w.s(),
            speed: w.speed(),
            lateral: w.lateral(),
            time: w.time(),
            laps: w.laps(),
            off_track: step.off_track,
            crash: step.crash,
        }
    }
}

/// What the speed controller sees (no scan: it needs none).
fn privileged(w: &World) -> Observation<'_> {
    let v = w.velocity();
    Observation {
        time: w.time(),
        s: w.s(),
        lateral: w.lateral(),
        track_pos: w.track_pos(),
        angle: w.angle(),
        speed: v.u,
        lateral_speed: v.v,
        yaw_rate: v.r,
        steer: w.steer(),
        scan: &[],
        track: w.track(),
    }
}

#[cfg(test)]
mod tests {
    use bayesteer_sim::track::catalog::load_track;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    use super::*;

    fn core(cfg: LateralConfig) -> LateralCore {
        let track = Arc::new(load_track("oakfield").unwrap());
        LateralCore::new(
            track,
            WorldParams::default(),
            LongitudinalParams::default(),
            cfg,
        )
        .unwrap()
    }

    #[test]
    fn the_reward_is_the_progress_on_track() {
        let mut c = core(LateralConfig::default());
        c.reset(10.0, 0.0, 0.0, None, 0).unwrap();
        let mut total = 0.0;
        for _ in 0..500 {
            let r = c.step(0.0).unwrap();
            assert!(!r.off_track && !r.terminated && !r.truncated);
            total += r.reward;
        }
        assert!(total > 1.0, "{total}");
        assert!((total - c.world.progress()).abs() < 1e-9);
    }

    #[test]
    fn time_off_the_track_costs_the_penalty() {
        let mut c = core(LateralConfig::default());
        // Near the left edge, heading out of the track.
        let half = 0.5 * c.world.track().width();
        c.reset(10.0, half - 0.5, 0.3, Some(10.0), 0).unwrap();
        let dt = c.world.params().dt;
        for _ in 0..2000 {
            let before = c.world.progress();
            let r = c.step(0.0).unwrap();
            assert!(
                !r.terminated,
                "the car reached the wall before leaving the track"
            );
            let progress = c.world.progress() - before;
            if r.off_track {
                let expected = progress - 50.0 * dt;
                assert!(
                    (r.reward - expected).abs() < 1e-9,
                    "{} vs {expected}",
                    r.reward
                );
                return;
            }
            assert!((r.reward - progress).abs() < 1e-12);
        }
        panic!("the car never left the track");
    }

    #[test]
    fn a_wall_terminates_and_the_time_limit_truncates() {
        let mut c = core(LateralConfig::default());
        c.reset(10.0, 0.0, 0.0, None, 0).unwrap();
        let mut ended = None;
        for _ in 0..20_000 {
            let r = c.step(1.0).unwrap();
            if r.terminated || r.truncated {
                ended = Some(r);
                break;
            }
        }
        let r = ended.expect("full lock must reach a wall");
        assert!(r.terminated && r.crash && !r.truncated, "{r:?}");

        let mut c = core(LateralConfig {
            max_time: 0.1,
            physics_steps: 5,
            ..LateralConfig::default()
        });
        c.reset(10.0, 0.0, 0.0, None, 0).unwrap();
        let steps = (0..100)
            .position(|_| c.step(0.0).unwrap().truncated)
            .expect("the time limit truncates");
        assert_eq!(steps + 1, 10, "0.1 s in steps of 5 x 2 ms");
    }

    #[test]
    fn a_nan_steer_is_an_error_not_a_step() {
        let mut c = core(LateralConfig::default());
        c.reset(0.0, 0.0, 0.0, None, 0).unwrap();
        let e = c.step(f64::NAN).unwrap_err();
        assert!(matches!(e, SimError::InvalidAction(_)), "{e}");
        assert_eq!(c.world.steps(), 0);
    }

    #[test]
    fn a_reset_from_a_seeded_generator_is_reproducible() {
        let run = |seed: u64| {
            let mut c = core(LateralConfig::default());
            let mut rng = StdRng::seed_from_u64(seed);
            c.reset_from(&mut rng).unwrap();
            for _ in 0..50 {
                c.step(0.1).unwrap();
            }
            c.world.state_bytes()
        };
        assert_eq!(run(4), run(4));
        assert_ne!(run(4), run(5));
    }
}
