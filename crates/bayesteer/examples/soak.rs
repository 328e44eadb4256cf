//! The soak run: an hour of simulated driving (1.8 million 2 ms ticks) of
//! the network under the calibrated std supervisor with the MPC safety
//! driver, lap after lap of one track, MC samples 30, the drive.mcap log
//! on, the per-tick record off (`keep_ticks = false`, as a drive of hours
//! runs). Every simulated minute it prints the resident memory, the laps
//! and the handovers; at the end the growth after the first lap and the
//! lap times. A crash starts a new drive (counted) so the hour is driven
//! whatever the network does.
//!
//! `cargo run --release -p bayesteer --example soak -- MODEL [TRACK] [MINUTES] [OUT]`
//! (TRACK: longmere; MINUTES: 60; OUT: a temporary folder for drive.mcap).
//! `scripts/soak` trains a model first when none is given. Exits non-zero
//! when the memory grew by 1 MB or more after the first lap. Linux only
//! (reads /proc/self/statm).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use bayesteer::drive::{DriveJob, DriveSession, TickStatus};
use bayesteer::train::load_model;
use bayesteer_supervisor::{SupervisorConfig, Trigger};

/// Ticks in a simulated minute.
const TICKS_PER_MINUTE: u64 = 30_000;
/// The memory growth after the first lap that fails the soak, bytes.
const MAX_GROWTH_BYTES: i64 = 1 << 20;

/// Resident set size, bytes.
fn rss_bytes() -> Result<i64> {
    let statm = std::fs::read_to_string("/proc/self/statm").context("reading /proc/self/statm")?;
    let pages: i64 = statm
        .split_whitespace()
        .nth(1)
        .context("/proc/self/statm has no resident field")?
        .parse()
        .context("/proc/self/statm's resident field")?;
    Ok(pages * 4096)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(model_path) = args.first() else {
        bail!("usage: soak MODEL [TRACK] [MINUTES] [OUT]");
    };
    let track = args.get(1).cloned().unwrap_or_else(|| "longmere".into());
    let minutes: u64 = match args.get(2) {
        Some(m) => m.parse().with_context(|| format!("MINUTES `{m}`"))?,
        None => 60,
    };
    let tmp = tempfile::tempdir()?;
    let out = args
        .get(3)
        .map(PathBuf::from)
        .unwrap_or_else(|| tmp.path().join("soak"));
    let (model, meta) = load_model(model_path.as_ref())?;
    let total_ticks = minutes * TICKS_PER_MINUTE;
    let mut job = DriveJob {
        model: model_path.into(),
        track: track.clone(),
        supervisor: SupervisorConfig {
            trigger: "calibrated".parse::<Trigger>()?,
            ..SupervisorConfig::default()
        },
        laps: u32::MAX,
        time_limit_s: Some(minutes as f64 * 60.0),
        log_every: 10,
        keep_ticks: false,
        force: true,
        ..DriveJob::default()
    };
    println!(
        "soak: {minutes} simulated min on {track}, model {model_path}, trigger {}, samples {}",
        job.supervisor.trigger, job.samples
    );
    println!("minute,drive,laps,handovers,rss_mb,wall_s");
    let wall = Instant::now();
    let (mut driven, mut drive_no, mut laps_before) = (0u64, 0u32, 0u32);
    let mut lap_times: Vec<f64> = Vec::new();
    let mut rss_after_first_lap: Option<i64> = None;
    let mut peak_after_first_lap = 0i64;
    while driven < total_ticks {
        job.out = Some(out.join(format!("drive-{drive_no}")));
        job.seed = drive_no as u64;
        let mut session = DriveSession::new(&job, &model, &meta)?;
        let mut last_lap_time = 0.0;
        let mut laps = 0;
        loop {
            let status = session.tick()?;
            driven += 1;
            let w = session.world();
            if w.laps() > laps {
                laps = w.laps();
                lap_times.push(w.time() - last_lap_time);
                last_lap_time = w.time();
                if rss_after_first_lap.is_none() {
                    rss_after_first_lap = Some(rss_bytes()?);
                }
            }
            if driven.is_multiple_of(TICKS_PER_MINUTE) {
                let rss = rss_bytes()?;
                if rss_after_first_lap.is_some() {
                    peak_after_first_lap = peak_after_first_lap.max(rss);
                }
                println!(
                    "{},{drive_no},{},{},{:.2},{:.1}",
                    driven / TICKS_PER_MINUTE,
                    laps_before + laps,
                    session.progress().handovers,
                    rss as f64 / 1e6,
                    wall.elapsed().as_secs_f64()
                );
            }
            if status == TickStatus::Done || driven >= total_ticks {
                break;
            }
        }
        laps_before += laps;
        let crashed = session.finish()?.report.crashed;
        if crashed {
            println!("drive {drive_no} crashed after {laps} laps: a new drive starts");
            drive_no += 1;
        } else if driven < total_ticks {
            drive_no += 1;
        }
    }
    let first = rss_after_first_lap.context("no lap completed: nothing to compare with")?;
    let growth = peak_after_first_lap - first;
    let mean = lap_times.iter().sum::<f64>() / lap_times.len() as f64;
    let spread = lap_times
        .iter()
        .map(|t| (t - mean).abs())
        .fold(0.0f64, f64::max);
    println!(
        "ticks {driven}, drives {}, laps {}, lap time mean {mean:.2} s, largest deviation {spread:.2} s",
        drive_no + 1,
        lap_times.len()
    );
    println!(
        "rss after the first lap {:.2} MB, peak after it {:.2} MB: growth {:.3} MB (limit {:.3} MB)",
        first as f64 / 1e6,
        peak_after_first_lap as f64 / 1e6,
        growth as f64 / 1e6,
        MAX_GROWTH_BYTES as f64 / 1e6
    );
    if growth >= MAX_GROWTH_BYTES {
        bail!("memory grew by {growth} bytes after the first lap");
    }
    Ok(())
}
