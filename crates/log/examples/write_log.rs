//! Writes a small synthetic dataset log: a car driving round a circular
//! track (radius 50 m, 12 m wide) with a 19-beam SCR-style scan computed
//! exactly against the two edge circles, steering with a slight weave.
//!
//! ```text
//! cargo run -p bayesteer-log --example write_log -- out.mcap [ticks] [--force]
//! ```
//!
//! A real use of the `bayesteer_log` API, and the file the Python MCAP
//! test reads.

use std::collections::BTreeMap;
use std::path::PathBuf;

use bayesteer_log::{
    CommandRecord, LogKind, LogMetadata, LogParams, LogWriter, TickRecord, TrackLine,
};

/// Centreline radius, m.
const RADIUS: f64 = 50.0;
/// Track width, m.
const WIDTH: f64 = 12.0;
/// Maximum range, m.
const RANGE: f64 = 200.0;
/// Control step, s.
const DT: f64 = 0.002;
/// Speed, m/s.
const SPEED: f64 = 20.0;

fn main() {
    if let Err(e) = run() {
        eprintln!("write_log: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut path: Option<PathBuf> = None;
    let mut ticks: u64 = 2000;
    let mut force = false;
    for a in args.by_ref() {
        match a.as_str() {
            "--force" => force = true,
            _ if path.is_none() => path = Some(a.into()),
            _ => {
                ticks = a
                    .parse()
                    .map_err(|_| format!("ticks `{a}` is not a count"))?
            }
        }
    }
    let path = path.ok_or("usage: write_log <out.mcap> [ticks] [--force]")?;

    let angles_deg: [f32; 19] = [
        -90., -75., -60., -45., -30., -20., -15., -10., -5., 0., 5., 10., 15., 20., 30., 45., 60.,
        75., 90.,
    ];
    let angles: Vec<f32> = angles_deg.iter().map(|a| a.to_radians()).collect();
    let metadata = LogMetadata {
        kind: LogKind::Dataset,
        sensor: serde_json::json!({ "angles_deg": angles_deg, "range": RANGE, "noise": 0.0 }),
        car: serde_json::json!({ "wheelbase": 2.6 }),
        track: "example:circle".into(),
        seed: 0,
        program_version: env!("CARGO_PKG_VERSION").into(),
        extra: BTreeMap::from([
            ("driver".to_string(), "example".to_string()),
            ("speeds".to_string(), SPEED.to_string()),
        ]),
    };
    let mut log = LogWriter::create(&path, &metadata, force, &LogParams::default())?;

    let circle = |r: f64, n: usize| -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    };
    let line = |name: &str, r: f64, color: [f64; 4]| TrackLine {
        name: name.into(),
        points: circle(r, 360),
        color,
        thickness: 0.2,
        closed: true,
    };
    log.write_track(&[
        line("edge_left", RADIUS - WIDTH / 2.0, [1.0, 1.0, 1.0, 1.0]),
        line("edge_right", RADIUS + WIDTH / 2.0, [1.0, 1.0, 1.0, 1.0]),
        line(
            "wall_left",
            RADIUS - WIDTH / 2.0 - 3.0,
            [0.8, 0.2, 0.2, 1.0],
        ),
        line(
            "wall_right",
            RADIUS + WIDTH / 2.0 + 3.0,
            [0.8, 0.2, 0.2, 1.0],
        ),
    ])?;

    let mut ranges = vec![0f32; angles.len()];
    let mut command = CommandRecord {
        driver: "example".into(),
        target_speed: SPEED,
        speed: SPEED,
        throttle: 0.3,
        ..Default::default()
    };
    for tick in 0..ticks {
        let t = tick as f64 * DT;
        // Counter-clockwise round the circle, weaving 1 m either side.
        let phi = SPEED * t / RADIUS;
        let lateral = (0.5 * t).sin();
        let r = RADIUS - lateral;
        let (x, y) = (r * phi.cos(), r * phi.sin());
        let yaw = phi + std::f64::consts::FRAC_PI_2 + 0.02 * (0.5 * t).cos();
        for (out, &a) in ranges.iter_mut().zip(&angles) {
            let bearing = yaw + f64::from(a);
            *out = ray_to_edges([x, y], [bearing.cos(), bearing.sin()]) as f32;
        }
        command.tick = tick;
        command.s = RADIUS * phi;
        command.track_pos = lateral / (WIDTH / 2.0);
        command.angle = phi + std::f64::consts::FRAC_PI_2 - yaw;
        command.steer = (0.1 - 0.3 * command.track_pos + 0.5 * command.angle).clamp(-1.0, 1.0);
        log.write_tick(&TickRecord {
            time_ns: tick * 2_000_000,
            x,
            y,
            yaw,
            beam_angles: &angles,
            ranges: &ranges,
            command: &command,
        })?;
    }
    let summary = log.finish()?;
    println!(
        "wrote {} ({} ticks, {} messages)",
        summary.path.display(),
        summary.ticks,
        summary.messages
    );
    Ok(())
}

/// Distance from `p` along unit `d` to the nearer edge circle, capped at
/// the range.
fn ray_to_edges(p: [f64; 2], d: [f64; 2]) -> f64 {
    let pd = p[0] * d[0] + p[1] * d[1];
    let pp = p[0] * p[0] + p[1] * p[1];
    let mut best = RANGE;
    for r in [RADIUS - WIDTH / 2.0, RADIUS + WIDTH / 2.0] {
        // |p + t d| = r  <=>  t^2 + 2 pd t + pp - r^2 = 0
        let disc = pd * pd - (pp - r * r);
        if disc >= 0.0 {
            for t in [-pd - disc.sqrt(), -pd + disc.sqrt()] {
                if t > 0.0 && t < best {
                    best = t;
                }
            }
        }
    }
    best
}
