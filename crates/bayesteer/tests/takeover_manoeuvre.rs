//! The takeover check's manoeuvre search (`--search`): a state the MPC
//! safety driver fails from, a spinning car where the network crashed on
//! adder-pass at 60 mph, is recovered by a simple manoeuvre (so there the driver, not the physics,
//! is at fault); a state heading for the near edge far beyond the grip is
//! recovered by none; and `takeover-check --search` reports both in its
//! summary and states.csv.

use crate::cli_common;

use std::sync::Arc;

use bayesteer::expert::ExpertKind;
use bayesteer::takeover_check::manoeuvre::{family, search};
use bayesteer::takeover_check::{Origin, TakeoverCheckJob, TakeoverState, recover};
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::world::WorldParams;
use cli_common::{ok, path};

fn state(s_m: f64, track_pos: f64, heading_error_rad: f64, speed_mps: f64) -> TakeoverState {
    TakeoverState {
        origin: Origin::Perturbed,
        s_m,
        track_pos,
        heading_error_rad,
        speed_mps,
        lateral_speed_mps: 0.0,
        yaw_rate_radps: 0.0,
        steer: 0.0,
    }
}

#[test]
fn a_manoeuvre_saves_a_state_the_mpc_fails_from_and_none_a_lost_one() {
    let world = WorldParams::default();
    let job = TakeoverCheckJob::default(); // 60 mph, 10 s
    // Where the network crashed on adder-pass: at 12.4 m/s, 0.71 of the
    // half width right of the centre, yawing right at 1.15 rad/s with the
    // wheel at full right lock (a state of takeover-check at 60 mph the MPC
    // still loses, first response and all).
    let adder = Arc::new(load_track("adder-pass").unwrap());
    let handed = TakeoverState {
        lateral_speed_mps: -0.840,
        yaw_rate_radps: -1.1543,
        steer: -1.0,
        ..state(1213.883, -0.7079, -0.1006, 12.350)
    };
    let mpc = recover(&adder, &world, ExpertKind::Mpc, &job, &handed).unwrap();
    assert!(!mpc.recovered, "the MPC recovers it now: {mpc:?}");
    let m = search(&adder, &world, &job, &handed)
        .unwrap()
        .expect("a manoeuvre recovers it");
    assert!(family().contains(&m));
    assert!(m.steer > 0.0, "it steers back towards the line: {m}");

    // On oakfield at trackPos 0.8 heading 0.3 rad further left at 50 m/s:
    // 1.2 m of room against 15 m/s towards the edge.
    let track = Arc::new(load_track("oakfield").unwrap());
    let lost = state(1257.57, 0.8, 0.3, 50.0);
    let grip = bayesteer_sim::driver::HandedCar::grip_mps2(&world.car, &track);
    assert!(lost.grip_check(&track, grip).beyond);
    assert_eq!(search(&track, &world, &job, &lost).unwrap(), None);
}

#[test]
fn takeover_check_search_reports_what_it_found() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let model = path("bnn.safetensors");
    let printed = ok(&[
        "takeover-check",
        "--track",
        "oakfield",
        "--model",
        &model,
        "--out",
        out.to_str().unwrap(),
        "--every",
        "100",
        "--perturbed",
        "4",
        "--speed",
        "80",
        "--horizon",
        "3",
        "--samples",
        "10",
        "--drivers",
        "pid",
        "--search",
    ]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let d = &summary["drivers"][0];
    let failed = d["failed_states"].as_array().unwrap().len();
    let recoverable = d["failed_recoverable"].as_u64().expect("searched") as usize;
    // At 80 mph with perturbed states the PID fails from some, so the
    // search runs.
    assert!(failed >= 1 && recoverable <= failed, "{d}");
    let csv = std::fs::read_to_string(out.join("states.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(
        csv.lines().next().unwrap().split(',').next_back(),
        Some("manoeuvre")
    );
    // Every failed row was searched, every recovered one was not; the found
    // ones are the summary's count.
    for r in &rows {
        let (recovered, m) = (r[10] == "true", *r.last().unwrap());
        assert_eq!(m.is_empty(), recovered, "{r:?}");
    }
    let found = rows
        .iter()
        .filter(|r| r[10] == "false" && *r.last().unwrap() != "none")
        .count();
    assert_eq!(found, recoverable, "{csv}");
    assert!(printed.contains("a manoeuvre recovers"), "{printed}");
}
