//! The safety driver in a supervised drive: every tick its MPC falls back
//! to the PID is counted in the report and marked in the tick log, not
//! silently absorbed.

use bayesteer::drive::{DriveJob, DriveSession, TickStatus};
use bayesteer_bnn::{Model, ModelMetadata};
use bayesteer_sim::driver::{CarDrivers, MpcParams, mph};
use bayesteer_sim::world::WorldParams;
use bayesteer_supervisor::{SupervisorConfig, Trigger};
use synthetic_model::synthetic_bnn;

use crate::synthetic_model;

/// A small BNN: it only has to produce a spread for the trigger.
fn model() -> (Model, ModelMetadata) {
    synthetic_bnn(128, &[19, 8, 1])
}

/// A job whose trigger holds from the first tick (any spread), so the
/// safety driver has the wheel after `on_ticks`.
fn job(takeover: bool) -> DriveJob {
    DriveJob {
        track: "oakfield".into(),
        supervisor: SupervisorConfig {
            trigger: Trigger::Std { threshold: 0.0 },
            on_ticks: 5,
            off_ticks: 1_000_000,
            ..SupervisorConfig::default()
        },
        samples: 5,
        time_limit_s: Some(1.0),
        takeover,
        ..DriveJob::default()
    }
}

/// An MPC whose every solve fails (one interior-point iteration).
fn failing_mpc() -> Box<dyn bayesteer_sim::driver::Driver + Send> {
    let d = CarDrivers::for_car(&WorldParams::default().car, mph(60.0));
    let params = MpcParams {
        max_iterations: 1,
        ..d.mpc_params_from(MpcParams::default())
    };
    Box::new(bayesteer_sim::driver::MpcDriver::new(params).expect("mpc"))
}

fn drive(session: &mut DriveSession) {
    while session.tick().expect("tick") == TickStatus::Running {}
}

#[test]
fn every_fallback_is_counted_in_the_report_and_marked_per_tick() {
    let (model, meta) = model();
    let mut session =
        DriveSession::with_safety(&job(true), &model, &meta, failing_mpc()).expect("session");
    drive(&mut session);
    let out = session.finish().expect("finish");
    let marked = out.ticks.safety_fallback.iter().filter(|&&f| f).count() as u64;
    let manual = out.ticks.manual.iter().filter(|&&m| m).count() as u64;
    assert!(
        manual > 100,
        "the safety driver never drove ({manual} ticks)"
    );
    assert_eq!(out.report.safety_fallbacks, manual, "every solve fails");
    assert_eq!(out.report.safety_fallbacks, marked);
    assert!(
        out.ticks
            .to_csv()
            .lines()
            .next()
            .unwrap()
            .split(',')
            .any(|c| c == "safety_fallback")
    );
    assert!(out.report.takeover, "takeover mode is on by default");
}

#[test]
fn a_working_mpc_reports_no_fallbacks() {
    let (model, meta) = model();
    let mut session = DriveSession::new(&job(true), &model, &meta).expect("session");
    drive(&mut session);
    let out = session.finish().expect("finish");
    assert!(out.ticks.manual.iter().any(|&m| m));
    assert_eq!(out.report.safety_fallbacks, 0);
    assert!(out.ticks.safety_fallback.iter().all(|&f| !f));
}

/// A safety driver that makes a first response of `hold` ticks at each
/// takeover, steering straight.
struct Responder {
    takeovers: u64,
    left: u32,
    hold: u32,
}

impl bayesteer_sim::driver::Driver for Responder {
    fn name(&self) -> &str {
        "responder"
    }
    fn act(
        &mut self,
        _obs: &bayesteer_sim::driver::Observation<'_>,
    ) -> bayesteer_sim::driver::Action {
        self.left = self.left.saturating_sub(1);
        bayesteer_sim::driver::Action {
            steer: 0.0,
            throttle: 0.0,
            brake: 0.0,
        }
    }
    fn take_over(&mut self) -> bool {
        self.takeovers += 1;
        self.left = self.hold + 1;
        false
    }
    fn first_responses(&self) -> u64 {
        self.takeovers
    }
    fn responding(&self) -> bool {
        self.left > 0
    }
}

#[test]
fn the_safety_drivers_first_responses_reach_the_report() {
    let (model, meta) = model();
    let responder = Responder {
        takeovers: 0,
        left: 0,
        hold: 20,
    };
    let mut session =
        DriveSession::with_safety(&job(true), &model, &meta, Box::new(responder)).expect("session");
    drive(&mut session);
    let out = session.finish().expect("finish");
    assert_eq!(
        out.report.handover_count, 1,
        "the trigger holds from the start"
    );
    assert_eq!(out.report.safety_first_responses, 1);
    // Its ticks are marked, the first `hold` after the takeover.
    let marked: Vec<usize> = (0..out.ticks.len())
        .filter(|&i| out.ticks.safety_first_response[i])
        .collect();
    let first_manual = out.ticks.manual.iter().position(|&m| m).unwrap();
    assert_eq!(
        marked,
        (first_manual..first_manual + 20).collect::<Vec<_>>()
    );
    let csv = out.ticks.to_csv();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = head
        .iter()
        .position(|&c| c == "safety_first_response")
        .expect("a safety_first_response column");
    let ones = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(col) == Some("1"))
        .count();
    assert_eq!(ones, 20);
}
