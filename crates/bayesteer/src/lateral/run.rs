//! A world driven for many ticks in one call: by a [`Driver`]
//! ([`run_driver`], the engine of `Driver.run`) or by a fixed sequence of
//! actions ([`step_actions`], the engine of `World.step_many`), each with
//! its per-tick record.

use bayesteer_sim::Result;
use bayesteer_sim::driver::{Action, Driver};
use bayesteer_sim::world::{StepEvents, World};
use serde::Serialize;

/// Most ticks one call may take (bounds the per-tick records).
pub const MAX_TICKS_PER_CALL: usize = 10_000_000;

/// The per-tick record of [`run_driver`].
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RunLog {
    /// Simulated time after the tick, s.
    pub time: Vec<f64>,
    /// Arc length, m.
    pub s: Vec<f64>,
    /// Offset from the centreline, m (+ left).
    pub lateral: Vec<f64>,
    /// Speed over ground, m/s.
    pub speed: Vec<f64>,
    /// The driver's steering command, [-1, 1].
    pub steer: Vec<f64>,
    /// The driver's throttle, [0, 1].
    pub throttle: Vec<f64>,
    /// The driver's brake, [0, 1].
    pub brake: Vec<f64>,
    /// A wall contact began during the tick.
    pub crash: Vec<bool>,
    /// The car is off the main track.
    pub off_track: Vec<bool>,
}

impl RunLog {
    /// Ticks recorded.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether no tick was recorded.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

/// Drives `world` with `driver` for up to `steps` ticks; stops after a
/// crash when `stop_on_crash`, and before a tick's step when `stop()` says
/// so after the driver acted (a Python driver that raised).
pub fn run_driver<D: Driver + ?Sized>(
    driver: &mut D,
    world: &mut World,
    steps: usize,
    stop_on_crash: bool,
    stop: &dyn Fn() -> bool,
) -> Result<RunLog> {
    let mut log = RunLog::default();
    for _ in 0..steps {
        let a = driver.act(&world.observation());
        if stop() {
            break;
        }
        let ev = world.step(a)?;
        log.time.push(world.time());
        log.s.push(world.s());
        log.lateral.push(world.lateral());
        log.speed.push(world.speed());
        log.steer.push(a.steer);
        log.throttle.push(a.throttle);
        log.brake.push(a.brake);
        log.crash.push(ev.crash.is_some());
        log.off_track.push(ev.off_track);
        if stop_on_crash && ev.crash.is_some() {
            break;
        }
    }
    Ok(log)
}

/// The per-step record of [`step_actions`].
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct StepLog {
    /// Arc length, m.
    pub s: Vec<f64>,
    /// Offset from the centreline, m (+ left).
    pub lateral: Vec<f64>,
    /// Speed over ground, m/s.
    pub speed: Vec<f64>,
    /// A wall contact began during the step.
    pub crash: Vec<bool>,
    /// The car is off the main track.
    pub off_track: Vec<bool>,
    /// A lap was completed during the step.
    pub lap: Vec<bool>,
}

impl StepLog {
    fn push(&mut self, w: &World, ev: &StepEvents) {
        self.s.push(w.s());
        self.lateral.push(w.lateral());
        self.speed.push(w.speed());
        self.crash.push(ev.crash.is_some());
        self.off_track.push(ev.off_track);
        self.lap.push(ev.lap.is_some());
    }
}

/// Steps `world` `n` times, step `i` with `rows[i % rows.len()]`; stops
/// after the first crash when `stop_on_crash`. No rows, no steps.
pub fn step_actions(
    world: &mut World,
    rows: &[Action],
    n: usize,
    stop_on_crash: bool,
) -> Result<StepLog> {
    let mut log = StepLog::default();
    if rows.is_empty() {
        return Ok(log);
    }
    for i in 0..n {
        let ev = world.step(rows[i % rows.len()])?;
        log.push(world, &ev);
        if stop_on_crash && ev.crash.is_some() {
            break;
        }
    }
    Ok(log)
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;
    use std::sync::Arc;

    use bayesteer_sim::driver::{PidDriver, PidParams};
    use bayesteer_sim::track::catalog::load_track;
    use bayesteer_sim::world::WorldParams;

    use super::*;

    fn world() -> World {
        let mut w = World::new(
            Arc::new(load_track("oakfield").unwrap()),
            WorldParams::default(),
        )
        .unwrap();
        w.reset(0.0, 0.0, 0.0, 10.0).unwrap();
        w
    }

    #[test]
    fn the_expert_laps_and_every_tick_is_recorded() {
        let mut w = world();
        let mut pid = PidDriver::new(PidParams::default()).unwrap();
        let log = run_driver(&mut pid, &mut w, 2000, true, &|| false).unwrap();
        assert_eq!(log.len(), 2000);
        assert_eq!(w.steps(), 2000);
        assert!((log.time[1999] - w.time()).abs() < 1e-12);
        assert!(!log.crash.iter().any(|&c| c));
        assert!(log.s[1999] > log.s[0] + 10.0, "the car moved on");
        for v in [&log.time, &log.s, &log.speed, &log.steer, &log.throttle] {
            assert_eq!(v.len(), log.len());
        }
    }

    #[test]
    fn a_crash_or_the_stop_signal_ends_the_run() {
        struct FullLeft;
        impl Driver for FullLeft {
            fn name(&self) -> &str {
                "left"
            }
            fn act(&mut self, _: &bayesteer_sim::driver::Observation<'_>) -> Action {
                Action {
                    steer: 1.0,
                    throttle: 0.5,
                    brake: 0.0,
                }
            }
        }
        let mut w = world();
        let log = run_driver(&mut FullLeft, &mut w, 100_000, true, &|| false).unwrap();
        assert!(log.len() < 100_000 && log.crash.last() == Some(&true));

        let mut w = world();
        let calls = Cell::new(0);
        let stop = || {
            calls.set(calls.get() + 1);
            calls.get() > 7
        };
        let log = run_driver(&mut FullLeft, &mut w, 100, true, &stop).unwrap();
        assert_eq!(log.len(), 7);
        assert_eq!(w.steps(), 7);
    }

    #[test]
    fn actions_repeat_and_a_bad_one_is_an_error() {
        let mut w = world();
        let rows = [
            Action {
                steer: 0.1,
                throttle: 0.3,
                brake: 0.0,
            },
            Action::default(),
        ];
        let log = step_actions(&mut w, &rows, 5, false).unwrap();
        assert_eq!(log.s.len(), 5);
        assert_eq!(w.steps(), 5);
        let bad = [Action {
            steer: f64::NAN,
            ..Action::default()
        }];
        assert!(step_actions(&mut w, &bad, 3, false).is_err());
    }
}
