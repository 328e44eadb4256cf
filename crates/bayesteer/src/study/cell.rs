//! A cell: one drive of the grid, a pure function from a JSON-serialisable
//! [`CellSpec`] to a [`CellResult`]. The local runner (threads) and any
//! other runner (Ray workers) call [`run_cell`] and merge the results with
//! the same [`super::table::merge`], so both give the same bytes.
//!
//! A cell writes its drive (drive.mcap, report.json, ticks.csv, job.json)
//! and, last and atomically, `result.json` under `cells/<id>/` of the study
//! folder; a cell with a `result.json` whose spec matches is finished. A
//! cell that failed twice leaves `failed.json` ([`CellFailure`]) instead,
//! and runs again on resume. A runner whose workers cannot write the study
//! folder (Ray on other machines) runs [`run_cell_in`] into a scratch
//! folder, ships the files back and writes them into the study folder: the
//! files record the study folder, so they are the same bytes either way.
//!
//! For the network-alone cells the result also holds an [`AloneTrace`]: the
//! uncertainty signals every `trace_every` ticks with the time to the
//! drive's failure (for trigger-free failure prediction), and the offline
//! sweep of each trigger family replayed on the full-rate signals.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use bayesteer_log::LogEncoding;
use bayesteer_sim::lidar::LidarParams;
use bayesteer_supervisor::{
    COV_CAP, Mode, ScanFault, Supervisor, SupervisorConfig, TickMetrics, Trigger,
};
use serde::{Deserialize, Serialize};

use super::config::SweepConfig;
use super::controller::Controller;
use super::grid::Grid;
use super::scenario::Scenario;
use crate::drive::{DriveJob, DriveReport, TickLog, drive_model};
use crate::eval::track_folder;
use crate::outputs::write_atomic;

/// Everything one drive of the grid needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    /// Track name or path.
    pub track: String,
    /// The track's grid: validation (to choose on) or test (to measure on).
    pub grid: Grid,
    /// The scenario, resolved.
    pub scenario: Scenario,
    /// The controller, resolved.
    pub controller: Controller,
    /// The model file (for `expert`: a model of the study, only for its
    /// sensor configuration).
    pub model_file: PathBuf,
    /// FNV-1a 64 digest of the model file's bytes, hex.
    pub model_digest: String,
    /// Repeat index, 0-based.
    pub repeat: u32,
    /// Seed of the drive (MC draws, LIDAR noise).
    pub seed: u64,
    /// Laps.
    pub laps: u32,
    /// Simulated time limit, s.
    pub time_limit_s: Option<f64>,
    /// MC samples per tick.
    pub samples: usize,
    /// drive.mcap gets every this many ticks.
    pub log_every: u32,
    /// drive.mcap's message encoding.
    #[serde(default)]
    pub log_encoding: LogEncoding,
    /// The study's sensor; the model's must equal it.
    pub sensor: LidarParams,
    /// Thresholds of the offline sweep (network-alone cells).
    pub sweep: SweepConfig,
    /// Hysteresis of the offline sweep, ticks.
    pub hysteresis: u32,
    /// The alone trace keeps every this many ticks.
    pub trace_every: u32,
}

impl CellSpec {
    /// The cell's id and folder under `cells/`:
    /// `scenario/track/controller/rN`.
    pub fn id(&self) -> String {
        format!(
            "{}/{}/{}/r{}",
            self.scenario.name,
            track_folder(&self.track),
            self.controller.name,
            self.repeat
        )
    }
}

/// One point of a trigger family's offline sweep on an alone drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// `cov` or `std`.
    pub family: String,
    /// The threshold.
    pub threshold: f64,
    /// The replay handed over before the alone drive crashed (or the drive
    /// did not crash): counted as no crash.
    pub crashed: bool,
    /// Share of the alone drive's distance before the first handover of
    /// the replay, and after each hand-back.
    pub autonomy_share: f64,
}

/// What failure prediction and the sweep need from a network-alone drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AloneTrace {
    /// Tick times, s, every `trace_every` ticks up to the failure.
    pub time: Vec<f64>,
    /// MC std at those ticks.
    pub std: Vec<f64>,
    /// |CoV| at those ticks, percent.
    pub abs_cov: Vec<f64>,
    /// The estimator's own signals at those ticks, where it gives them
    /// (ensemble: `disagreement`; BNN: `mutual_information`; any model
    /// with novelty statistics: `novelty_mahalanobis`, `novelty_knn`), in
    /// that order; absent signals are left out.
    #[serde(default)]
    pub signals: Vec<TraceSignal>,
    /// The first time the car crashed or left the track (|trackPos| > 1),
    /// s; none if it did neither.
    pub failure_time: Option<f64>,
    /// The offline sweep.
    pub sweep: Vec<SweepPoint>,
}

/// One of an estimator's own signals along an alone drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceSignal {
    /// Its name, a ticks.csv column.
    pub name: String,
    /// Its value at the trace's ticks.
    pub values: Vec<f64>,
}

/// A finished cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    /// The cell's id.
    pub id: String,
    /// What ran.
    pub spec: CellSpec,
    /// The drive's report.
    pub report: DriveReport,
    /// The drive's folder, relative to the study folder.
    pub folder: String,
    /// Network-alone cells only.
    pub trace: Option<AloneTrace>,
}

/// A cell that failed on every try: what `failed.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellFailure {
    /// The cell's id.
    pub id: String,
    /// What was tried.
    pub spec: CellSpec,
    /// The last try's error, with its causes.
    pub error: String,
    /// Tries made.
    pub attempts: u32,
}

/// FNV-1a, 64 bit, as hex: a model file's identity in the specs.
pub fn digest(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The path of a cell's result under the study folder.
pub fn result_path(study_dir: &Path, id: &str) -> PathBuf {
    study_dir.join("cells").join(id).join("result.json")
}

/// The path of a failed cell's record under the study folder.
pub fn failure_path(study_dir: &Path, id: &str) -> PathBuf {
    study_dir.join("cells").join(id).join("failed.json")
}

/// Records that `spec` failed `attempts` times, the last with `error`.
pub fn record_failure(study_dir: &Path, spec: &CellSpec, error: &str, attempts: u32) -> Result<()> {
    let id = spec.id();
    let failure = CellFailure {
        id: id.clone(),
        spec: spec.clone(),
        error: error.to_string(),
        attempts,
    };
    write_atomic(
        &failure_path(study_dir, &id),
        serde_json::to_string_pretty(&failure)?.as_bytes(),
    )
}

/// Runs one cell into `study_dir` (its drive folder is replaced) and
/// writes its `result.json` last.
pub fn run_cell(spec: &CellSpec, study_dir: &Path) -> Result<CellResult> {
    let bytes = std::fs::read(&spec.model_file)
        .with_context(|| format!("cannot read the model {}", spec.model_file.display()))?;
    run_cell_in(spec, &bytes, study_dir, study_dir)
}

/// Runs one cell with the model's bytes (`spec.model_file`'s, checked
/// against `spec.model_digest`), writing its files, `result.json` last,
/// into `<write_root>/cells/<id>/` while they record `study_dir` as their
/// folder. With `write_root == study_dir` this is [`run_cell`].
pub fn run_cell_in(
    spec: &CellSpec,
    model_bytes: &[u8],
    study_dir: &Path,
    write_root: &Path,
) -> Result<CellResult> {
    let bytes = model_bytes;
    let found = digest(bytes);
    if found != spec.model_digest {
        bail!(
            "{}: the model's digest is {found}, the cell asks for {}; the file changed since the \
             study was planned",
            spec.model_file.display(),
            spec.model_digest
        );
    }
    let (model, meta) = bayesteer_bnn::Model::from_bytes(bytes, &spec.model_file)
        .with_context(|| format!("loading the model {}", spec.model_file.display()))?;
    let id = spec.id();
    let folder = format!("cells/{id}");
    let c = &spec.controller;
    let mut job = DriveJob {
        model: spec.model_file.clone(),
        track: spec.track.clone(),
        supervisor: SupervisorConfig {
            trigger: c.trigger.clone(),
            on_ticks: c.on_ticks,
            off_ticks: c.off_ticks,
            hand_back: c.hand_back,
            min_manual_ticks: c.min_manual_ticks,
        },
        samples: spec.samples,
        estimator: c.estimator,
        laps: spec.laps,
        time_limit_s: spec.time_limit_s,
        safety: c.safety,
        seed: spec.seed,
        lidar: Some(spec.sensor.clone()),
        out: Some(study_dir.join(&folder)),
        write_to: (write_root != study_dir).then(|| write_root.join(&folder)),
        log_every: spec.log_every,
        log_encoding: spec.log_encoding,
        force: true,
        safety_only: c.is_expert(),
        // a network-alone drive's trace scores the scans' novelty too
        novelty: c.is_alone() && model.novelty_stats().is_some(),
        ..DriveJob::default()
    };
    spec.scenario.apply(&mut job);
    let stale = failure_path(write_root, &id);
    if stale.is_file() {
        std::fs::remove_file(&stale)
            .with_context(|| format!("cannot remove {}", stale.display()))?;
    }
    let outcome =
        drive_model(&job, &model, &meta, &mut |_| {}).with_context(|| format!("cell {id}"))?;
    let trace = if c.is_alone() {
        Some(alone_trace(
            &outcome.ticks,
            &outcome.report,
            &spec.sweep,
            spec.hysteresis,
            spec.trace_every,
        )?)
    } else {
        None
    };
    let result = CellResult {
        id: id.clone(),
        spec: spec.clone(),
        report: outcome.report,
        folder,
        trace,
    };
    write_atomic(
        &result_path(write_root, &id),
        serde_json::to_string_pretty(&result)?.as_bytes(),
    )?;
    Ok(result)
}

/// The index of the first failing tick (off the track), or the number of
/// ticks when the drive crashed, or none.
fn failure_index(ticks: &TickLog, report: &DriveReport) -> Option<usize> {
    ticks
        .track_pos
        .iter()
        .position(|tp| tp.abs() > 1.0)
        .or(report.crashed.then_some(ticks.len()))
}

/// The alone trace of a drive: signals up to its failure, and the sweep.
pub fn alone_trace(
    ticks: &TickLog,
    report: &DriveReport,
    sweep: &SweepConfig,
    hysteresis: u32,
    every: u32,
) -> Result<AloneTrace> {
    let fail = failure_index(ticks, report);
    let failure_time = fail.map(|i| match ticks.time.get(i) {
        Some(t) => *t,
        None => report.crash.map_or(report.time, |c| c.time),
    });
    let end = fail.unwrap_or(ticks.len()).min(ticks.len());
    let step = every.max(1) as usize;
    // ticks whose scan was impossible (the network held its command,
    // unmeasured: NaN) have no signal to score
    let picked = (0..end).step_by(step).filter(|&i| ticks.std[i].is_finite());
    let mut points = Vec::new();
    for (family, list) in [("cov", &sweep.cov), ("std", &sweep.std)] {
        for &threshold in list {
            let trigger = if family == "cov" {
                Trigger::Cov { threshold }
            } else {
                Trigger::Std { threshold }
            };
            points.push(replay(
                ticks, report, trigger, hysteresis, family, threshold,
            )?);
        }
    }
    let picked: Vec<usize> = picked.collect();
    // a signal the estimator gives is finite wherever the std is
    let signals = ticks
        .signals()
        .into_iter()
        .filter(|(_, column)| {
            !picked.is_empty()
                && picked
                    .iter()
                    .all(|&i| column.get(i).is_some_and(|v| v.is_finite()))
        })
        .map(|(name, column)| TraceSignal {
            name: name.into(),
            values: picked.iter().map(|&i| column[i]).collect(),
        })
        .collect();
    Ok(AloneTrace {
        time: picked.iter().map(|&i| ticks.time[i]).collect(),
        std: picked.iter().map(|&i| ticks.std[i]).collect(),
        abs_cov: picked.iter().map(|&i| ticks.cov[i].abs()).collect(),
        signals,
        failure_time,
        sweep: points,
    })
}

/// Replays the supervisor's state machine with `trigger` on the logged
/// signals of an alone drive. After a handover the replay keeps reading the
/// alone drive's signals (what the network would have seen had it kept
/// the wheel): an approximation, stated in the README.
fn replay(
    ticks: &TickLog,
    report: &DriveReport,
    trigger: Trigger,
    hysteresis: u32,
    family: &'static str,
    threshold: f64,
) -> Result<SweepPoint> {
    let mut sup = Supervisor::new(SupervisorConfig {
        trigger,
        on_ticks: hysteresis,
        off_ticks: hysteresis,
        ..SupervisorConfig::default()
    })?;
    let (mut auto, mut total) = (0.0, 0.0);
    let mut handed_over = false;
    for i in 0..ticks.len() {
        let (tick, s) = (ticks.tick[i], ticks.s[i]);
        let out = if ticks.mean[i].is_finite() {
            let m = TickMetrics {
                mean: ticks.mean[i],
                std: ticks.std[i],
                cov: ticks.cov[i],
                cov_saturated: ticks.cov[i].abs() >= COV_CAP,
                odd_count: 0,
            };
            sup.tick_metrics(tick, s, m)?
        } else {
            // An impossible scan the network alone held its command
            // through: a supervisor's sensor check hands over. The log
            // does not say which check failed; the modes do not depend on it.
            sup.sensor_fault(tick, s, ScanFault::Missing)?
        };
        let ds = ticks.speed[i].max(0.0);
        total += ds;
        if out.mode == Mode::Autonomous {
            auto += ds;
        } else {
            handed_over = true;
        }
    }
    Ok(SweepPoint {
        family: family.to_string(),
        threshold,
        crashed: report.crashed && !handed_over,
        autonomy_share: if total > 0.0 { auto / total } else { 1.0 },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digest_is_fnv1a() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(digest(b""), "cbf29ce484222325");
        assert_eq!(digest(b"a"), "af63dc4c8601ec8c");
    }
}
