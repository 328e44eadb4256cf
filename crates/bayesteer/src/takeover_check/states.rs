//! The takeover states of a check: the network's own states along its
//! drive, and states drawn around each within the envelope a supervisor
//! must be able to hand over from.

use anyhow::{Context, Result};
use bayesteer_bnn::{Model, ModelMetadata};
use bayesteer_sim::Track;
use bayesteer_sim::car::BodyVelocity;
use bayesteer_sim::driver::{CarDrivers, HandedCar, mph};
use bayesteer_sim::world::WorldParams;
use bayesteer_supervisor::{SupervisorConfig, Trigger};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use super::TakeoverCheckJob;
use crate::drive::{DriveJob, DriveSession, TickStatus};

/// Largest |trackPos| of the envelope.
pub const ENVELOPE_TRACK_POS: f64 = 0.8;
/// Largest |heading error| of the envelope, rad.
pub const ENVELOPE_HEADING_RAD: f64 = 0.3;
/// The envelope's speeds reach this factor over the network's speed and
/// over the cruise speed.
pub const ENVELOPE_SPEED_FACTOR: f64 = 1.1;

/// Where a state comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Origin {
    /// The network's own state at that point of its drive.
    Network,
    /// Drawn around a network state within the envelope.
    Perturbed,
}

/// One state a safety driver is handed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TakeoverState {
    /// Where it comes from.
    pub origin: Origin,
    /// Arc length, m.
    pub s_m: f64,
    /// SCR trackPos (2 lateral / width).
    pub track_pos: f64,
    /// Car heading minus track heading, rad (+ left).
    pub heading_error_rad: f64,
    /// Forward speed, m/s.
    pub speed_mps: f64,
    /// Lateral speed, m/s (+ left).
    pub lateral_speed_mps: f64,
    /// Yaw rate, rad/s (+ counter-clockwise).
    pub yaw_rate_radps: f64,
    /// Wheel angle, [-1, 1].
    pub steer: f64,
}

/// What the grip bound says of a state ([`TakeoverState::grip_check`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripCheck {
    /// Beyond any driver's grip ([`HandedCar::beyond_grip`]).
    pub beyond: bool,
    /// The share of the room to the edge the bound's stop needs
    /// ([`HandedCar::room_needed`]).
    pub room_needed: f64,
}

/// The network's drive: its states every `every_m` metres.
#[derive(Debug, Clone)]
pub struct NetworkDrive {
    /// The sampled states.
    pub points: Vec<TakeoverState>,
    /// Distance driven, m.
    pub distance_m: f64,
    /// Whether it hit a wall.
    pub crashed: bool,
    /// Whether it completed the lap.
    pub completed: bool,
}

/// Drives the network alone for a lap and samples its states.
pub fn network_drive(
    job: &TakeoverCheckJob,
    model: &Model,
    meta: &ModelMetadata,
    world: &WorldParams,
) -> Result<NetworkDrive> {
    let drive = DriveJob {
        model: job.model.clone(),
        track: job.track.clone(),
        supervisor: SupervisorConfig {
            trigger: Trigger::Never,
            ..SupervisorConfig::default()
        },
        samples: job.samples,
        cruise_mph: job.cruise_mph,
        seed: job.seed,
        world: world.clone(),
        out: None,
        ..DriveJob::default()
    };
    let mut session =
        DriveSession::new(&drive, model, meta).context("starting the network's drive")?;
    let mut points = Vec::new();
    let mut next = job.every_m;
    while session.tick()? == TickStatus::Running {
        let w = session.world();
        if w.distance() < next || w.crashed() {
            continue;
        }
        next += job.every_m;
        if w.track_pos().abs() > 1.0 {
            // Off the main track already: no state a supervisor should
            // have waited for.
            continue;
        }
        let v = w.velocity();
        points.push(TakeoverState {
            origin: Origin::Network,
            s_m: w.s(),
            track_pos: w.track_pos(),
            heading_error_rad: -w.angle(),
            speed_mps: v.u,
            lateral_speed_mps: v.v,
            yaw_rate_radps: v.r,
            steer: w.steer(),
        });
    }
    let w = session.world();
    Ok(NetworkDrive {
        points,
        distance_m: w.distance(),
        crashed: w.crashed(),
        completed: w.laps() >= 1,
    })
}

/// The states to check: each network state, then `job.perturbed` drawn
/// around it (offset and heading uniform over the envelope, the yaw rate,
/// sideslip and wheel angle as the network left them, the speed up to 10 %
/// above the network's and at most 10 % above the cruise speed).
pub fn takeover_states(
    job: &TakeoverCheckJob,
    world: &WorldParams,
    points: &[TakeoverState],
) -> Vec<TakeoverState> {
    let cruise = CarDrivers::for_car(&world.car, mph(job.cruise_mph))
        .longitudinal
        .cruise_speed;
    let top = ENVELOPE_SPEED_FACTOR * cruise;
    let mut rng = StdRng::seed_from_u64(job.seed ^ 0x7A4E_0C4E_C4EC_0001);
    let mut out = Vec::with_capacity(points.len() * (1 + job.perturbed));
    for p in points {
        out.push(*p);
        for _ in 0..job.perturbed {
            let tp = rng.random_range(-ENVELOPE_TRACK_POS..=ENVELOPE_TRACK_POS);
            let head = rng.random_range(-ENVELOPE_HEADING_RAD..=ENVELOPE_HEADING_RAD);
            let speed = (p.speed_mps * rng.random_range(1.0..=ENVELOPE_SPEED_FACTOR))
                .min(top.max(p.speed_mps));
            out.push(TakeoverState {
                origin: Origin::Perturbed,
                track_pos: tp,
                heading_error_rad: head,
                speed_mps: speed,
                ..*p
            });
        }
    }
    out
}

impl TakeoverState {
    /// The state's lateral offset on `track`, m (+ left).
    pub fn lateral_m(&self, track: &Track) -> f64 {
        0.5 * self.track_pos * track.width()
    }

    /// The grip bound's verdict on this state ([`HandedCar`]).
    pub fn grip_check(&self, track: &Track, grip_mps2: f64) -> GripCheck {
        let car = HandedCar {
            s_m: self.s_m,
            lateral_m: self.lateral_m(track),
            heading_error_rad: self.heading_error_rad,
            speed_mps: self.speed_mps,
            lateral_speed_mps: self.lateral_speed_mps,
        };
        GripCheck {
            beyond: car.beyond_grip(track, grip_mps2),
            room_needed: car.room_needed(track, grip_mps2),
        }
    }

    /// The state's body-frame velocity.
    pub fn velocity(&self) -> BodyVelocity {
        BodyVelocity {
            u: self.speed_mps,
            v: self.lateral_speed_mps,
            r: self.yaw_rate_radps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bayesteer_sim::track::catalog::load_track;

    fn state(track_pos: f64, heading: f64, speed: f64) -> TakeoverState {
        TakeoverState {
            origin: Origin::Perturbed,
            s_m: 20.0,
            track_pos,
            heading_error_rad: heading,
            speed_mps: speed,
            lateral_speed_mps: 0.0,
            yaw_rate_radps: 0.0,
            steer: 0.0,
        }
    }

    #[test]
    fn beyond_grip_is_heading_for_a_near_edge_too_fast() {
        // oakfield's start straight; grip 1.6 g.
        let track = load_track("oakfield").unwrap();
        let grip = 1.6 * 9.81;
        // Near the right edge, heading for it at 36 m/s: 9.8 m/s towards an
        // edge 2.6 m away needs 3.1 m at 1.6 g.
        assert!(state(-0.57, -0.275, 36.3).grip_check(&track, grip).beyond);
        // The same heading away from that edge, or slowly: within grip.
        assert!(!state(-0.57, 0.275, 36.3).grip_check(&track, grip).beyond);
        assert!(!state(-0.57, -0.275, 15.0).grip_check(&track, grip).beyond);
        // On the centreline and aligned: within grip.
        assert!(!state(0.0, 0.0, 40.0).grip_check(&track, grip).beyond);
        // Less grip, more states beyond it.
        assert!(
            state(-0.3, -0.2, 36.0)
                .grip_check(&track, 0.2 * grip)
                .beyond
        );
        assert!(!state(-0.3, -0.2, 36.0).grip_check(&track, grip).beyond);
        // The share of the room the stop needs: above 1 beyond grip, below
        // it within, 0 parallel to the track; 3.1 m of 2.6 m above.
        let need = |tp, h, v| state(tp, h, v).grip_check(&track, grip).room_needed;
        assert!((1.1..1.3).contains(&need(-0.57, -0.275, 36.3)));
        assert!((0.0..1.0).contains(&need(-0.3, -0.2, 36.0)));
        assert_eq!(need(0.0, 0.0, 40.0), 0.0);
        // Heading away from the near edge: the room to the far one.
        assert!(need(-0.57, 0.275, 36.3) < need(-0.57, -0.275, 36.3) / 2.0);
    }
}
