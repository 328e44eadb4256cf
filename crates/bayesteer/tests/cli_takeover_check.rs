//! `bayesteer takeover-check` end to end on a small project track: its
//! summary agrees with its states.csv, a state rerun by hand gives the row's
//! outcome, the same seed gives the same bytes, and bad inputs are refused
//! naming what is wrong, before anything is written.

use crate::cli_common;

use std::sync::Arc;

use bayesteer::expert::ExpertKind;
use bayesteer::takeover_check::{Origin, TakeoverCheckJob, TakeoverState, recover};
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::world::WorldParams;
use cli_common::{fails, ok, path};

/// `takeover-check` on oakfield with the test model into `out`.
fn base<'a>(model: &'a str, out: &'a str) -> [&'a str; 7] {
    [
        "takeover-check",
        "--track",
        "oakfield",
        "--model",
        model,
        "--out",
        out,
    ]
}

fn check(out: &str, jobs: &str) -> String {
    let model = path("bnn.safetensors");
    let args = [
        &base(&model, out)[..],
        &[
            "--every",
            "40",
            "--perturbed",
            "1",
            "--horizon",
            "3",
            "--samples",
            "10",
            "--jobs",
            jobs,
        ][..],
    ]
    .concat();
    ok(&args)
}

fn read(p: &std::path::Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_summary_agrees_with_its_states_and_a_state_rerun_by_hand() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let printed = check(a.to_str().unwrap(), "2");
    assert!(printed.contains("mpc: recovered"), "{printed}");
    let summary: serde_json::Value = serde_json::from_str(&read(&a.join("summary.json"))).unwrap();
    let csv = read(&a.join("states.csv"));
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let drivers = summary["drivers"].as_array().unwrap();
    assert_eq!(drivers.len(), 2, "mpc and pid by default");
    for d in drivers {
        let name = d["driver"].as_str().unwrap();
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[1] == name).collect();
        let states = d["states"].as_u64().unwrap() as usize;
        assert_eq!(mine.len(), states, "{name}");
        assert!(states > 0, "{name}: no state was checked");
        let recovered = mine.iter().filter(|r| r[10] == "true").count();
        assert_eq!(
            d["recovered"].as_u64().unwrap() as usize,
            recovered,
            "{name}"
        );
        let frac = d["recovered_fraction"].as_f64().unwrap();
        assert!((frac - recovered as f64 / states as f64).abs() < 1e-12);
        let failed: Vec<usize> = mine
            .iter()
            .filter(|r| r[10] == "false")
            .map(|r| r[0].parse().unwrap())
            .collect();
        let listed: Vec<usize> = d["failed_states"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as usize)
            .collect();
        assert_eq!(failed, listed, "{name}");
        // First responses (the MPC's only), from the rows.
        let responses = mine.iter().filter(|r| r[17] == "true").count();
        assert_eq!(d["first_responses"].as_u64().unwrap() as usize, responses);
        if name == "pid" {
            assert_eq!(responses, 0, "the PID has no first response");
        }
        // Beyond grip, and the recovered share of the rest, from the rows.
        let beyond = mine.iter().filter(|r| r[18] == "true").count();
        // Beyond grip where the stop needs more than the room (the column
        // is rounded to 4 decimals).
        for r in &mine {
            let need: f64 = r[19].parse().unwrap();
            if (need - 1.0).abs() > 1e-4 {
                assert_eq!(r[18] == "true", need > 1.0, "{r:?}");
            }
        }
        assert_eq!(d["beyond_grip_states"].as_u64().unwrap() as usize, beyond);
        let within_ok = mine
            .iter()
            .filter(|r| r[18] == "false" && r[10] == "true")
            .count();
        assert_eq!(
            d["recovered_within_grip"].as_u64().unwrap() as usize,
            within_ok
        );
        assert!(a.join(format!("figures/recovered_{name}.png")).is_file());
    }
    assert_eq!(summary["states"], drivers[0]["states"]);
    assert_eq!(drivers[0]["driver"], "mpc");
    // Every perturbed state lies in the envelope.
    for r in rows.iter().filter(|r| r[2] == "perturbed") {
        let tp: f64 = r[4].parse().unwrap();
        let head: f64 = r[5].parse().unwrap();
        assert!(tp.abs() <= 0.8 + 1e-4 && head.abs() <= 0.3 + 1e-4, "{r:?}");
    }

    // The first network state, handed to the MPC by hand: the row's outcome.
    let r = rows
        .iter()
        .find(|r| r[1] == "mpc" && r[2] == "network")
        .unwrap();
    let f = |i: usize| r[i].parse::<f64>().unwrap();
    let state = TakeoverState {
        origin: Origin::Network,
        s_m: f(3),
        track_pos: f(4),
        heading_error_rad: f(5),
        speed_mps: f(6),
        lateral_speed_mps: f(7),
        yaw_rate_radps: f(8),
        steer: f(9),
    };
    let track = Arc::new(load_track("oakfield").unwrap());
    let job = TakeoverCheckJob {
        horizon_s: 3.0,
        ..TakeoverCheckJob::default()
    };
    let again = recover(
        &track,
        &WorldParams::default(),
        ExpertKind::Mpc,
        &job,
        &state,
    )
    .unwrap();
    // The csv rounds the state; a recovery is robust to that rounding.
    assert_eq!(again.recovered.to_string(), r[10], "{r:?}: {again:?}");

    // Same seed, same bytes (one worker instead of two).
    let b = dir.path().join("b");
    check(b.to_str().unwrap(), "1");
    assert_eq!(csv, read(&b.join("states.csv")));
    // Never overwritten without --force.
    let model = path("bnn.safetensors");
    fails(&base(&model, a.to_str().unwrap()), &["--force"]);
}

#[test]
fn bad_inputs_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let o = out.to_str().unwrap();
    let model = path("bnn.safetensors");
    for (args, named) in [
        (vec!["--track", "nowhere", "--model", &model], "nowhere"),
        (
            vec!["--track", "oakfield", "--model", "/no/such.safetensors"],
            "such",
        ),
        (
            vec!["--track", "oakfield", "--model", &model, "--speed", "0"],
            "cruise_mph",
        ),
        (
            vec!["--track", "oakfield", "--model", &model, "--horizon", "nan"],
            "horizon_s",
        ),
        (
            vec![
                "--track",
                "oakfield",
                "--model",
                &model,
                "--friction-scale=-1",
            ],
            "friction_scale",
        ),
        (
            vec![
                "--track",
                "oakfield",
                "--model",
                &model,
                "--drivers",
                "human",
            ],
            "human",
        ),
    ] {
        fails(
            &[&["takeover-check", "--out", o][..], &args].concat(),
            &[named],
        );
        assert!(!out.join("summary.json").exists(), "{named}");
    }
}

/// A state that is not one (off the track, NaN) is refused by name, not
/// driven.
#[test]
fn an_impossible_state_is_refused() {
    let track = Arc::new(load_track("oakfield").unwrap());
    let job = TakeoverCheckJob::default();
    let good = TakeoverState {
        origin: Origin::Perturbed,
        s_m: 50.0,
        track_pos: 0.0,
        heading_error_rad: 0.0,
        speed_mps: 20.0,
        lateral_speed_mps: 0.0,
        yaw_rate_radps: 0.0,
        steer: 0.0,
    };
    for (bad, named) in [
        (
            TakeoverState {
                track_pos: 3.0,
                ..good
            },
            "lateral",
        ),
        (
            TakeoverState {
                yaw_rate_radps: f64::NAN,
                ..good
            },
            "yaw rate",
        ),
        (
            TakeoverState {
                s_m: f64::INFINITY,
                ..good
            },
            "s",
        ),
    ] {
        let e = recover(&track, &WorldParams::default(), ExpertKind::Mpc, &job, &bad).unwrap_err();
        let e = format!("{e:#}");
        assert!(e.contains(named), "{named}: {e}");
    }
}
