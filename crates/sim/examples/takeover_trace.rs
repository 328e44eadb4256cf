//! Prints one takeover tick by tick: a car placed on a track in a moving
//! state is handed to a safety driver (as a supervisor hands it) and the
//! trace shows what it does with the speed and the wheel.
//!
//! ```text
//! cargo run --release -p bayesteer-sim --example takeover_trace -- \
//!     TRACK S_M TRACK_POS HEADING_RAD SPEED_MPS [mpc|pid] [CRUISE_MPH] [FRICTION_SCALE] \
//!     [LATERAL_SPEED_MPS YAW_RATE_RADPS STEER]
//! ```
//!
//! TRACK is a project track name or `torcs:NAME` (with BAYESTEER_TORCS_DIR).
//! The last three (0 when left out) complete a state of takeover-check's
//! states.csv (its `lateral_speed_mps`, `yaw_rate_radps` and `steer`), so
//! that any row can be traced as the check drove it.
//! `MPC_PARAMS='{"weight_yaw_rate": 0.5}'` overrides the MPC's settings
//! (JSON, the fields of `MpcParams`).
//! One line every 50 ticks (0.1 s) until 10 s or the car leaves the track.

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

fn arg(args: &[String], i: usize, name: &str) -> Result<f64, String> {
    let a = args
        .get(i)
        .ok_or_else(|| format!("missing argument {name}"))?;
    a.parse::<f64>()
        .map_err(|_| format!("{name} must be a number, got {a:?}"))
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().ok_or("missing argument TRACK")?;
    let s = arg(&args, 1, "S_M")?;
    let tp = arg(&args, 2, "TRACK_POS")?;
    let heading = arg(&args, 3, "HEADING_RAD")?;
    let speed = arg(&args, 4, "SPEED_MPS")?;
    let kind = args.get(5).map_or("mpc", String::as_str);
    let cruise = args
        .get(6)
        .map_or(Ok(80.0), |_| arg(&args, 6, "CRUISE_MPH"))?;
    let friction = args
        .get(7)
        .map_or(Ok(1.0), |_| arg(&args, 7, "FRICTION_SCALE"))?;
    let optional = |i: usize, name: &str| args.get(i).map_or(Ok(0.0), |_| arg(&args, i, name));
    let lateral_speed = optional(8, "LATERAL_SPEED_MPS")?;
    let yaw_rate = optional(9, "YAW_RATE_RADPS")?;
    let steer = optional(10, "STEER")?;
    let track = Arc::new(catalog::load_track(name).map_err(|e| e.to_string())?);
    let mut params = WorldParams::default();
    params.car.tire_friction *= friction;
    let mut w = World::new(Arc::clone(&track), params.clone()).map_err(|e| e.to_string())?;
    let vel = BodyVelocity {
        u: speed,
        v: lateral_speed,
        r: yaw_rate,
    };
    w.reset_moving(s, 0.5 * tp * track.width(), heading, vel, steer)
        .map_err(|e| e.to_string())?;
    let drivers = CarDrivers::for_car(&params.car, mph(cruise));
    let mut driver: Box<dyn Driver> = match kind {
        "mpc" => {
            let base: MpcParams = match std::env::var("MPC_PARAMS") {
                Ok(j) => serde_json::from_str(&j).map_err(|e| format!("MPC_PARAMS: {e}"))?,
                Err(_) => MpcParams::default(),
            };
            Box::new(MpcDriver::new(drivers.mpc_params_from(base)).map_err(|e| e.to_string())?)
        }
        "pid" => Box::new(drivers.pid().map_err(|e| e.to_string())?),
        other => return Err(format!("driver must be mpc or pid, got {other:?}")),
    };
    driver.take_over();
    println!(
        "t_s s_m track_pos angle_rad speed_mps vy_mps yaw_radps steer throttle brake recovering responding"
    );
    while w.time() < 10.0 {
        let (line, action, off) = {
            let obs = w.observation();
            let a = driver.act(&obs);
            let line = format!(
                "{:.2} {:.1} {:+.3} {:+.3} {:.2} {:+.2} {:+.3} {:+.3} {:.2} {:.2} {} {}",
                obs.time,
                obs.s,
                obs.track_pos,
                obs.angle,
                obs.speed,
                obs.lateral_speed,
                obs.yaw_rate,
                a.steer,
                a.throttle,
                a.brake,
                driver.recovering(),
                driver.responding()
            );
            (line, a, obs.track_pos.abs() > 1.0)
        };
        if w.steps() % 50 == 0 || off {
            println!("{line}");
        }
        if off {
            println!("left the track");
            break;
        }
        let ev = w.step(action).map_err(|e| e.to_string())?;
        if ev.crash.is_some() {
            println!("crashed");
            break;
        }
    }
    Ok(())
}
