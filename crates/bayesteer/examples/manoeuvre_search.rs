//! Was a handed-over state recoverable at all? Runs takeover-check's
//! manoeuvre search (a fixed steer and brake held, then the PID) on one
//! hand-made state, as the envelope tests hand it over (no yaw rate, no
//! sideslip):
//!
//! ```text
//! cargo run --release -p bayesteer --example manoeuvre_search -- \
//!     TRACK S_M TRACK_POS HEADING_RAD SPEED_MPS CRUISE_MPH
//! ```

use std::sync::Arc;

use bayesteer::takeover_check::manoeuvre::search;
use bayesteer::takeover_check::{Origin, TakeoverCheckJob, TakeoverState};
use bayesteer_sim::track::catalog;
use bayesteer_sim::world::WorldParams;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}

fn run() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() != 6 {
        anyhow::bail!("usage: TRACK S_M TRACK_POS HEADING_RAD SPEED_MPS CRUISE_MPH");
    }
    let num = |i: usize| -> anyhow::Result<f64> {
        args[i]
            .parse()
            .map_err(|_| anyhow::anyhow!("argument {i} must be a number, got {:?}", args[i]))
    };
    let track = Arc::new(catalog::load_track(&args[0])?);
    let state = TakeoverState {
        origin: Origin::Perturbed,
        s_m: num(1)?,
        track_pos: num(2)?,
        heading_error_rad: num(3)?,
        speed_mps: num(4)?,
        lateral_speed_mps: 0.0,
        yaw_rate_radps: 0.0,
        steer: 0.0,
    };
    let job = TakeoverCheckJob {
        track: args[0].clone(),
        cruise_mph: num(5)?,
        ..TakeoverCheckJob::default()
    };
    match search(&track, &WorldParams::default(), &job, &state)? {
        Some(m) => println!("recoverable: {m}"),
        None => println!("no manoeuvre of the family recovers it"),
    }
    Ok(())
}
