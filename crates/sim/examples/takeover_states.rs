//! Reruns the takeover states of a `bayesteer takeover-check` (its
//! states.csv) with a safety driver of other settings, and prints how many
//! it recovers: the quick loop for tuning the safety driver on the
//! validation tracks' states before a full check.
//!
//! ```text
//! cargo run --release -p bayesteer-sim --example takeover_states -- \
//!     TRACK STATES_CSV [mpc|pid] [CRUISE_MPH] [FRICTION_SCALE] [EVERY]
//! ```
//!
//! `MPC_PARAMS='{"weight_yaw_rate": 0.5}'` overrides the MPC's settings
//! (JSON, the fields of `MpcParams`). EVERY keeps every EVERY-th state.
//! Recovered: on the main track and off the walls for 10 s.

use std::sync::Arc;

use bayesteer_sim::car::BodyVelocity;
use bayesteer_sim::driver::{CarDrivers, Driver, MpcDriver, MpcParams, mph};
use bayesteer_sim::track::catalog;
use bayesteer_sim::world::{World, WorldParams};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn num(args: &[String], i: usize, name: &str, default: f64) -> Result<f64, String> {
    match args.get(i) {
        None => Ok(default),
        Some(a) => a
            .parse::<f64>()
            .map_err(|_| format!("{name} must be a number, got {a:?}")),
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().ok_or("missing argument TRACK")?;
    let csv = args.get(1).ok_or("missing argument STATES_CSV")?;
    let kind = args.get(2).map_or("mpc", String::as_str);
    let cruise = num(&args, 3, "CRUISE_MPH", 80.0)?;
    let friction = num(&args, 4, "FRICTION_SCALE", 1.0)?;
    let every = num(&args, 5, "EVERY", 1.0)?.max(1.0) as usize;
    let track = Arc::new(catalog::load_track(name).map_err(|e| e.to_string())?);
    let mut params = WorldParams::default();
    params.car.tire_friction *= friction;
    let drivers = CarDrivers::for_car(&params.car, mph(cruise));
    let base: MpcParams = match std::env::var("MPC_PARAMS") {
        Ok(j) => serde_json::from_str(&j).map_err(|e| format!("MPC_PARAMS: {e}"))?,
        Err(_) => MpcParams::default(),
    };
    let text = std::fs::read_to_string(csv).map_err(|e| format!("{csv}: {e}"))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or("empty states file")?
        .split(',')
        .collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| *h == n)
            .ok_or(format!("{csv} has no column {n}"))
    };
    let (c_driver, c_s, c_tp, c_head) = (
        col("driver")?,
        col("s_m")?,
        col("track_pos")?,
        col("heading_error_rad")?,
    );
    let (c_v, c_vy, c_r, c_steer) = (
        col("speed_mps")?,
        col("lateral_speed_mps")?,
        col("yaw_rate_radps")?,
        col("steer")?,
    );
    let (mut n, mut ok) = (0, 0);
    let mut failed = Vec::new();
    for (i, line) in lines
        .filter(|l| l.split(',').nth(c_driver) == Some("mpc"))
        .enumerate()
    {
        if i % every != 0 {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let get = |c: usize| f[c].parse::<f64>().map_err(|e| format!("row {i}: {e}"));
        let mut w = World::new(Arc::clone(&track), params.clone()).map_err(|e| e.to_string())?;
        let vel = BodyVelocity {
            u: get(c_v)?,
            v: get(c_vy)?,
            r: get(c_r)?,
        };
        w.reset_moving(
            get(c_s)?,
            0.5 * get(c_tp)? * track.width(),
            get(c_head)?,
            vel,
            get(c_steer)?,
        )
        .map_err(|e| e.to_string())?;
        let mut driver: Box<dyn Driver> = match kind {
            "mpc" => {
                Box::new(MpcDriver::new(drivers.mpc_params_from(base)).map_err(|e| e.to_string())?)
            }
            "pid" => Box::new(drivers.pid().map_err(|e| e.to_string())?),
            other => return Err(format!("driver must be mpc or pid, got {other:?}")),
        };
        driver.take_over();
        let mut good = true;
        while w.time() < 10.0 {
            let action = {
                let obs = w.observation();
                if obs.track_pos.abs() > 1.0 {
                    good = false;
                    break;
                }
                driver.act(&obs)
            };
            if w.step(action).map_err(|e| e.to_string())?.crash.is_some() {
                good = false;
                break;
            }
        }
        n += 1;
        if good {
            ok += 1;
        } else {
            failed.push(i);
        }
    }
    println!("{name}: {ok}/{n} recovered; failed rows {failed:?}");
    Ok(())
}
