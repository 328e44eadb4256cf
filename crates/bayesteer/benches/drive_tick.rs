//! `drive_tick_n30`: one closed-loop tick of `bayesteer drive` (scan, 30 MC
//! samples of the paper-shaped BNN, supervisor, speed control, step) on
//! E-Track 4 (from BAYESTEER_TORCS_DIR or ../shared/torcs; a project track
//! when neither has it). Real time at 500 Hz is 2 ms per tick.
//!
//! `drive_tick_n30_manual`: the same tick with the MPC safety driver at the
//! wheel (a `std:0` trigger hands over on the first tick and never back:
//! the BNN still predicts for the supervisor, the MPC solves its QP) and
//! every tick written to drive.mcap, as a supervised drive in manual does.
//!
//! The BNN is the one a user drives when `BAYESTEER_BENCH_MODELS` names a
//! folder holding `bnn.safetensors` (e.g. trained like `reproduce` does on
//! a Forza dataset, as crates/bnn's predict bench reads it); otherwise a
//! synthetic paper-shaped BNN (the kernel's speed depends a little on the
//! weights: it skips units a ReLU switched off in every sample).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bayesteer::drive::{DriveJob, DriveSession, TickStatus};
use bayesteer_bnn::{Model, ModelMetadata, paper_layer_sizes};
use bayesteer_supervisor::{SupervisorConfig, Trigger};
use criterion::{Criterion, criterion_group, criterion_main};
use synthetic_model::synthetic_bnn;

#[path = "../tests/synthetic_model/mod.rs"]
mod synthetic_model;

fn etrack4() -> String {
    let rel = "tracks/road/e-track-4/e-track-4.xml";
    let dirs = [
        std::env::var("BAYESTEER_TORCS_DIR").ok().map(PathBuf::from),
        Some(PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/torcs"
        ))),
    ];
    for d in dirs.into_iter().flatten() {
        let p = d.join(rel);
        if p.is_file() {
            return p.display().to_string();
        }
    }
    eprintln!("E-Track 4 not found; benchmarking on the project track longmere");
    "longmere".into()
}

/// The real BNN of `BAYESTEER_BENCH_MODELS`, or a synthetic paper-shaped one.
fn model() -> (Model, ModelMetadata) {
    if let Some(dir) = std::env::var_os("BAYESTEER_BENCH_MODELS") {
        let path = PathBuf::from(dir).join("bnn.safetensors");
        if path.exists() {
            eprintln!("bench model: {}", path.display());
            return Model::load(&path).expect("the bench's BNN");
        }
    }
    eprintln!("bench model: synthetic BNN (set BAYESTEER_BENCH_MODELS for a real one)");
    synthetic_bnn(512, &paper_layer_sizes(19))
}

fn bench(c: &mut Criterion) {
    let (model, meta) = model();
    let job = DriveJob {
        track: etrack4(),
        supervisor: SupervisorConfig {
            trigger: Trigger::Never,
            ..SupervisorConfig::default()
        },
        samples: 30,
        ..DriveJob::default()
    };
    let new = |job: &DriveJob| DriveSession::new(job, &model, &meta).expect("a drive session");
    let run = |job: &DriveJob, iters: u64| {
        let mut session = new(job);
        let mut total = Duration::ZERO;
        for _ in 0..iters {
            let t = Instant::now();
            let status = session.tick().expect("a tick");
            total += t.elapsed();
            if status == TickStatus::Done {
                session = new(job);
            }
        }
        total
    };
    c.bench_function("drive_tick_n30", |b| {
        b.iter_custom(|iters| run(&job, iters))
    });
    let dir = tempfile::tempdir().expect("a temporary folder");
    let manual = DriveJob {
        supervisor: SupervisorConfig {
            trigger: Trigger::Std { threshold: 0.0 },
            on_ticks: 1,
            off_ticks: u32::MAX,
            ..SupervisorConfig::default()
        },
        out: Some(dir.path().join("drive")),
        log_every: 1,
        force: true,
        ..job.clone()
    };
    c.bench_function("drive_tick_n30_manual", |b| {
        b.iter_custom(|iters| run(&manual, iters))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
