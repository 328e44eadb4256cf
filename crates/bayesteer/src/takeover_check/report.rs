//! A takeover check's outputs: summary.json (per driver: `states`,
//! `recovered`, `recovered_fraction`, the failures), states.csv (a row per
//! state and driver) and `figures/recovered_<driver>.png` (the track
//! coloured by the fraction of recovered states in each 10 m stretch).

use std::fmt::Write as _;

use anyhow::Result;
use bayesteer_sim::Track;
use serde::{Deserialize, Serialize};

use super::states::NetworkDrive;
use super::{GripCheck, Manoeuvre, Origin, Recovery, TakeoverCheckJob, TakeoverState};
use crate::figures::recovery_map;
use crate::outputs::write_atomic;

/// Length of a stretch of the map, m.
const MAP_BIN_M: f64 = 10.0;

/// One safety driver's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriverSummary {
    /// `mpc` or `pid`.
    pub driver: String,
    /// States handed over.
    pub states: usize,
    /// Of those, recovered.
    pub recovered: usize,
    /// `recovered / states`.
    pub recovered_fraction: f64,
    /// Of the network's own states, recovered.
    pub recovered_network_states: usize,
    /// Network states.
    pub network_states: usize,
    /// Ticks the MPC fell back to its PID, over every state.
    pub fallbacks: u64,
    /// States at which the MPC's first plan would have left the track and
    /// it drove a fixed steer first (its first response).
    #[serde(default)]
    pub first_responses: usize,
    /// Index (states.csv's `state`) of every state it did not recover.
    pub failed_states: Vec<usize>,
    /// States beyond any driver's grip (`TakeoverState::grip_check`):
    /// heading for an edge too fast to stop in the room left.
    #[serde(default)]
    pub beyond_grip_states: usize,
    /// Of the states within grip, recovered.
    #[serde(default)]
    pub recovered_within_grip: usize,
    /// `recovered_within_grip / (states - beyond_grip_states)`.
    #[serde(default)]
    pub recovered_within_grip_fraction: f64,
    /// Of the states it failed from, those a manoeuvre of the search
    /// recovers: there the driver, not the state, is at fault (only with
    /// `search`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed_recoverable: Option<usize>,
}

/// summary.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TakeoverSummary {
    /// Track name.
    pub track: String,
    /// Model file.
    pub model: String,
    /// Cruise speed, mph.
    pub cruise_mph: f64,
    /// How long a recovery must last, s.
    pub horizon_s: f64,
    /// Tyre friction scale of the car.
    pub friction_scale: f64,
    /// Distance the network drove, m.
    pub network_distance_m: f64,
    /// Whether the network hit a wall.
    pub network_crashed: bool,
    /// Whether it completed the lap.
    pub network_completed: bool,
    /// The first driver's: states handed over.
    pub states: usize,
    /// The first driver's: recovered.
    pub recovered: usize,
    /// The first driver's: `recovered / states`.
    pub recovered_fraction: f64,
    /// Every driver's figures, in the job's order.
    pub drivers: Vec<DriverSummary>,
}

/// The summary of a finished check.
pub fn summarise(
    job: &TakeoverCheckJob,
    track: &Track,
    drive: &NetworkDrive,
    states: &[TakeoverState],
    grips: &[GripCheck],
    recoveries: &[Vec<Recovery>],
    searched: &[Option<Option<Manoeuvre>>],
) -> TakeoverSummary {
    let drivers: Vec<DriverSummary> = job
        .drivers
        .iter()
        .zip(recoveries)
        .map(|(kind, rs)| {
            let recovered = rs.iter().filter(|r| r.recovered).count();
            let network: Vec<bool> = states
                .iter()
                .zip(rs)
                .filter(|(s, _)| s.origin == Origin::Network)
                .map(|(_, r)| r.recovered)
                .collect();
            let within = grips.iter().filter(|g| !g.beyond).count();
            let within_ok = rs
                .iter()
                .zip(grips)
                .filter(|(r, g)| r.recovered && !g.beyond)
                .count();
            DriverSummary {
                beyond_grip_states: grips.len() - within,
                recovered_within_grip: within_ok,
                recovered_within_grip_fraction: if within == 0 {
                    0.0
                } else {
                    within_ok as f64 / within as f64
                },
                driver: kind.to_string(),
                states: rs.len(),
                recovered,
                recovered_fraction: if rs.is_empty() {
                    0.0
                } else {
                    recovered as f64 / rs.len() as f64
                },
                recovered_network_states: network.iter().filter(|r| **r).count(),
                network_states: network.len(),
                fallbacks: rs.iter().map(|r| r.fallbacks).sum(),
                first_responses: rs.iter().filter(|r| r.first_response).count(),
                failed_states: (0..rs.len()).filter(|&i| !rs[i].recovered).collect(),
                failed_recoverable: job.search.then(|| {
                    rs.iter()
                        .zip(searched)
                        .filter(|(r, m)| !r.recovered && matches!(m, Some(Some(_))))
                        .count()
                }),
            }
        })
        .collect();
    let first = &drivers[0];
    TakeoverSummary {
        track: track.name().to_string(),
        model: job.model.display().to_string(),
        cruise_mph: job.cruise_mph,
        horizon_s: job.horizon_s,
        friction_scale: job.friction_scale,
        network_distance_m: drive.distance_m,
        network_crashed: drive.crashed,
        network_completed: drive.completed,
        states: first.states,
        recovered: first.recovered,
        recovered_fraction: first.recovered_fraction,
        drivers: drivers.clone(),
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v:.3}"))
}

/// states.csv: a row per state and driver. `manoeuvre` is empty where no
/// search ran, `none` where it found none, else the one found.
pub fn states_csv(
    job: &TakeoverCheckJob,
    states: &[TakeoverState],
    grips: &[GripCheck],
    rs: &[Vec<Recovery>],
    searched: &[Option<Option<Manoeuvre>>],
) -> String {
    let mut s = String::from(
        "state,driver,origin,s_m,track_pos,heading_error_rad,speed_mps,lateral_speed_mps,\
         yaw_rate_radps,steer,recovered,crashed,fail_s_m,fail_after_s,max_abs_track_pos,\
         min_speed_mps,fallbacks,first_response,beyond_grip,room_needed,manoeuvre\n",
    );
    for (kind, rs) in job.drivers.iter().zip(rs) {
        for (i, (((st, r), g), m)) in states.iter().zip(rs).zip(grips).zip(searched).enumerate() {
            let m = match m {
                None => String::new(),
                Some(None) => "none".into(),
                Some(Some(m)) => m.to_string(),
            };
            let origin = match st.origin {
                Origin::Network => "network",
                Origin::Perturbed => "perturbed",
            };
            let _ = writeln!(
                s,
                "{i},{kind},{origin},{:.3},{:.4},{:.4},{:.3},{:.3},{:.4},{:.4},{},{},{},{},{:.4},{:.3},{},{},{},{:.4},{m}",
                st.s_m,
                st.track_pos,
                st.heading_error_rad,
                st.speed_mps,
                st.lateral_speed_mps,
                st.yaw_rate_radps,
                st.steer,
                r.recovered,
                r.crashed,
                opt(r.fail_s_m),
                opt(r.fail_after_s),
                r.max_abs_track_pos,
                r.min_speed_mps,
                r.fallbacks,
                r.first_response,
                g.beyond,
                g.room_needed
            );
        }
    }
    s
}

/// The fraction of recovered states per stretch of `MAP_BIN_M` metres:
/// (stretch start s, fraction), stretches without a state left out.
pub fn recovered_by_stretch(
    track: &Track,
    states: &[TakeoverState],
    rs: &[Recovery],
) -> Vec<(f64, f64)> {
    let bins = (track.length() / MAP_BIN_M).ceil().max(1.0) as usize;
    let mut counts = vec![(0usize, 0usize); bins];
    for (st, r) in states.iter().zip(rs) {
        let b = ((track.wrap_s(st.s_m) / MAP_BIN_M) as usize).min(bins - 1);
        counts[b].0 += usize::from(r.recovered);
        counts[b].1 += 1;
    }
    counts
        .iter()
        .enumerate()
        .filter(|(_, c)| c.1 > 0)
        .map(|(b, c)| (b as f64 * MAP_BIN_M, c.0 as f64 / c.1 as f64))
        .collect()
}

/// Writes states.csv, figures/ and, last, summary.json.
pub fn write(
    job: &TakeoverCheckJob,
    track: &Track,
    summary: &TakeoverSummary,
    states: &[TakeoverState],
    grips: &[GripCheck],
    rs: &[Vec<Recovery>],
    searched: &[Option<Option<Manoeuvre>>],
) -> Result<()> {
    std::fs::create_dir_all(job.out.join("figures"))?;
    write_atomic(
        &job.out.join("states.csv"),
        states_csv(job, states, grips, rs, searched).as_bytes(),
    )?;
    for (d, r) in summary.drivers.iter().zip(rs) {
        let bins = recovered_by_stretch(track, states, r);
        let title = format!(
            "{}: {} recovered {} of {} takeover states at {} mph",
            track.name(),
            d.driver,
            d.recovered,
            d.states,
            job.cruise_mph
        );
        recovery_map(track, &bins, MAP_BIN_M, &title, 900)
            .save_png(&job.out.join(format!("figures/recovered_{}.png", d.driver)))?;
    }
    write_atomic(
        &job.out.join("summary.json"),
        serde_json::to_string_pretty(summary)?.as_bytes(),
    )
}
