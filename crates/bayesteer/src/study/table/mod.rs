//! Merging cell results into the study's tables: one function,
//! [`merge`], shared by every runner. Pure: the same cells (in any order)
//! give the same tables.
//!
//! Every table is per grid ([`Grid`]: validation tracks to choose on, test
//! tracks to measure on), never pooled across the two.
//!
//! - per (scenario, controller), over tracks and repeats: crash and
//!   off-track rates with Wilson intervals, laps, autonomy share by
//!   distance, handovers per km; against the network alone of the same
//!   model on the same (scenario, track, repeat): recall (a handover before
//!   the time the alone drive crashed), lead time from the first handover
//!   to that time, and handovers per km where the alone drive completed;
//! - failure prediction on the alone drives, per horizon and signal: AUROC
//!   of "crashes or leaves the track within H s", and the lead time of the
//!   alarm at 90 % precision;
//! - the offline sweep of each trigger family (trade-off curves);
//! - every crash: where, who drove, how long since the last transition.

use serde::{Deserialize, Serialize};

use super::cell::{AloneTrace, CellResult};
use super::controller::Controller;
use super::detection::detection;
use super::grid::Grid;
use super::metrics::{
    Rate, ScoredDrive, auroc, lead_times, quantile, threshold_at_precision, wilson,
};

/// Control step of every drive, s.
const DT: f64 = 0.002;
/// The window of the strict recall, s: the safety driver had the wheel
/// somewhere on the stretch the alone twin drove in its last this many
/// seconds (at its crash speed) before the crash.
pub const RECENT_S: f64 = 3.0;
/// Precision of the alarm whose lead time is reported.
pub const ALARM_PRECISION: f64 = 0.9;

/// One row of the main table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The tracks' grid.
    pub grid: Grid,
    /// Scenario.
    pub scenario: String,
    /// Controller.
    pub controller: String,
    /// Drives.
    pub drives: u64,
    /// Drives that hit a wall.
    pub crash: Option<Rate>,
    /// Drives that left the track (|trackPos| > 1 at some tick).
    pub off_track: Option<Rate>,
    /// Mean laps completed per drive.
    pub laps_mean: f64,
    /// Share of the distance the network drove.
    pub autonomy_share: f64,
    /// Handovers per km driven.
    pub handovers_per_km: f64,
    /// Of the drives whose network-alone twin crashed: handed over before
    /// that time.
    pub recall: Option<Rate>,
    /// The strict recall: of the same drives, those whose safety driver
    /// had the wheel somewhere on the stretch of track the alone twin
    /// covered in its last [`RECENT_S`] seconds before the crash (at its
    /// crash speed), by position along the lap: a handover given back long
    /// before that place does not count. By position, not time: after a
    /// takeover's braking the supervised car passes the place later.
    #[serde(default)]
    pub recall_recent: Option<Rate>,
    /// Lead time from the first handover to the alone crash, s: median.
    pub lead_median_s: Option<f64>,
    /// Lead time, 10th percentile, s.
    pub lead_p10_s: Option<f64>,
    /// Handovers per km on the drives whose alone twin completed.
    pub unneeded_handovers_per_km: Option<f64>,
    /// Scenarios with a sensor fault, supervised controllers: of the drives
    /// still going at the fault's onset, those the safety driver took over
    /// at or after it ([`detection`](super::detection)).
    #[serde(default)]
    pub detected: Option<Rate>,
    /// Detection delay from the fault's onset to the takeover, s: median
    /// over the detected drives.
    #[serde(default)]
    pub detection_median_s: Option<f64>,
    /// Detection delay, s: the longest over the detected drives.
    #[serde(default)]
    pub detection_max_s: Option<f64>,
}

/// Failure prediction by one signal at one horizon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredictionRow {
    /// The tracks' grid.
    pub grid: Grid,
    /// Scenario.
    pub scenario: String,
    /// The alone controller whose drives were scored.
    pub controller: String,
    /// Horizon, s.
    pub horizon_s: f64,
    /// `std`, `abs_cov`, or one of the estimator's own signals
    /// (`disagreement`, `mutual_information`, `novelty_mahalanobis`,
    /// `novelty_knn`).
    pub signal: String,
    /// Ticks scored.
    pub ticks: u64,
    /// Ticks within the horizon of a failure.
    pub positives: u64,
    /// AUROC.
    pub auroc: Option<f64>,
    /// Threshold of the alarm at 90 % precision.
    pub threshold: Option<f64>,
    /// Failing drives.
    pub failures: u64,
    /// Failing drives the alarm warned.
    pub warned: u64,
    /// Median lead time of the alarm, s.
    pub lead_median_s: Option<f64>,
}

/// One point of a trade-off curve (offline sweep).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// The tracks' grid.
    pub grid: Grid,
    /// Scenario.
    pub scenario: String,
    /// The alone controller replayed.
    pub controller: String,
    /// `cov` or `std`.
    pub family: String,
    /// Threshold.
    pub threshold: f64,
    /// Crash rate of the replays.
    pub crash_rate: f64,
    /// Mean autonomy share of the replays.
    pub autonomy_share: f64,
}

/// One crash.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrashRow {
    /// Cell id.
    pub cell: String,
    /// Drive folder.
    pub folder: String,
    /// Arc length, m.
    pub s: f64,
    /// Simulated time, s.
    #[serde(alias = "time")]
    pub time_s: f64,
    /// `autonomous` or `manual`.
    pub mode: String,
    /// Seconds since the last handover or hand-back; none if none.
    pub since_transition_s: Option<f64>,
}

/// Everything the study reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyTable {
    /// Per scenario and controller.
    pub rows: Vec<Row>,
    /// Failure prediction.
    pub prediction: Vec<PredictionRow>,
    /// Trade-off curves.
    pub sweeps: Vec<SweepRow>,
    /// Every crash.
    pub crashes: Vec<CrashRow>,
}

fn per_km(count: f64, metres: f64) -> f64 {
    if metres > 0.0 {
        1000.0 * count / metres
    } else {
        0.0
    }
}

/// The mode at the crash of `c` and seconds since the last transition.
fn crash_mode(c: &CellResult) -> (String, Option<f64>) {
    let r = &c.report;
    if c.spec.controller.is_expert() {
        return ("manual".into(), None);
    }
    let ct = r.ticks.saturating_sub(1);
    let manual = r
        .handovers
        .iter()
        .any(|h| h.start_tick <= ct && h.end_tick.is_none_or(|e| e > ct));
    let last = r
        .handovers
        .iter()
        .flat_map(|h| [Some(h.start_tick), h.end_tick])
        .flatten()
        .filter(|&t| t <= ct)
        .max();
    let mode = if manual { "manual" } else { "autonomous" };
    (mode.into(), last.map(|t| (ct - t) as f64 * DT))
}

/// Merges cell results (any order) into the tables, rows in the order of
/// `scenarios` and `controllers`.
pub fn merge(
    scenarios: &[String],
    controllers: &[Controller],
    horizons_s: &[f64],
    cells: &[CellResult],
) -> StudyTable {
    let mut cells: Vec<&CellResult> = cells.iter().collect();
    cells.sort_by(|a, b| a.id.cmp(&b.id));
    let twin = |c: &CellResult| -> Option<&CellResult> {
        let model = c.spec.controller.model.as_ref()?;
        // The network alone: the same model, with the same estimator if
        // the study drives one (its mean steers), else any.
        let alone_of = |same_estimator: bool| {
            controllers.iter().find(|k| {
                k.is_alone()
                    && k.model.as_ref() == Some(model)
                    && (!same_estimator || k.estimator == c.spec.controller.estimator)
            })
        };
        let alone = alone_of(true).or_else(|| alone_of(false))?;
        cells.iter().copied().find(|a| {
            a.spec.controller.name == alone.name
                && a.spec.scenario.name == c.spec.scenario.name
                && a.spec.track == c.spec.track
                && a.spec.repeat == c.spec.repeat
        })
    };
    let mut table = StudyTable {
        rows: vec![],
        prediction: vec![],
        sweeps: vec![],
        crashes: vec![],
    };
    for grid in Grid::ALL {
        if !cells.iter().any(|c| c.spec.grid == grid) {
            continue;
        }
        for sc in scenarios {
            for ctl in controllers {
                let mine: Vec<&CellResult> = cells
                    .iter()
                    .copied()
                    .filter(|c| {
                        c.spec.grid == grid
                            && &c.spec.scenario.name == sc
                            && c.spec.controller.name == ctl.name
                    })
                    .collect();
                merge_row(&mut table, grid, sc, ctl, &mine, &twin, horizons_s);
            }
        }
    }
    for c in cells.iter().filter(|c| c.report.crashed) {
        let (mode, since) = crash_mode(c);
        let crash = c.report.crash;
        table.crashes.push(CrashRow {
            cell: c.id.clone(),
            folder: c.folder.clone(),
            s: crash.map_or(f64::NAN, |k| k.s),
            time_s: crash.map_or(c.report.time, |k| k.time),
            mode,
            since_transition_s: since,
        });
    }
    table
}

/// The row of one (grid, scenario, controller) and, for a network-alone
/// controller, its failure prediction and sweep.
fn merge_row<'a>(
    table: &mut StudyTable,
    grid: Grid,
    sc: &str,
    ctl: &Controller,
    mine: &[&'a CellResult],
    twin: &dyn Fn(&CellResult) -> Option<&'a CellResult>,
    horizons_s: &[f64],
) {
    let n = mine.len() as u64;
    let crashed = mine.iter().filter(|c| c.report.crashed).count() as u64;
    let off = mine
        .iter()
        .filter(|c| c.report.off_track_time_s > 0.0)
        .count() as u64;
    let dist: f64 = mine.iter().map(|c| c.report.distance_m).sum();
    let auto: f64 = mine
        .iter()
        .map(|c| c.report.distance_m * c.report.autonomy_share_distance)
        .sum();
    let hand: usize = mine.iter().map(|c| c.report.handover_count).sum();
    let supervised = !ctl.is_alone() && !ctl.is_expert();
    let (mut hits, mut needed, mut leads) = (0u64, 0u64, Vec::new());
    let mut recent = 0u64;
    let (mut idle_hand, mut idle_dist, mut idle_cells) = (0usize, 0.0, 0);
    let detections: Vec<Option<f64>> = mine
        .iter()
        .filter(|_| supervised)
        .filter_map(|c| detection(c))
        .collect();
    let delays: Vec<f64> = detections.iter().flatten().copied().collect();
    for c in mine.iter().filter(|_| supervised) {
        let Some(a) = twin(c) else { continue };
        if let Some(crash) = a.report.crash {
            needed += 1;
            // (no longer than what the twin drove, nor than a lap)
            let stretch = (RECENT_S * crash.speed)
                .min(a.report.distance_m)
                .min(a.report.track_length_m);
            if manual_on_stretch(c, crash.s, stretch) {
                recent += 1;
            }
            if let Some(h) = c.report.handovers.first() {
                let t = h.start_tick as f64 * DT;
                if t < crash.time {
                    hits += 1;
                    leads.push(crash.time - t);
                }
            }
        } else if a.report.completed {
            idle_cells += 1;
            idle_hand += c.report.handover_count;
            idle_dist += c.report.distance_m;
        }
    }
    table.rows.push(Row {
        grid,
        scenario: sc.to_string(),
        controller: ctl.name.clone(),
        drives: n,
        crash: wilson(crashed, n),
        off_track: wilson(off, n),
        laps_mean: if n > 0 {
            mine.iter()
                .map(|c| c.report.laps_completed as f64)
                .sum::<f64>()
                / n as f64
        } else {
            0.0
        },
        autonomy_share: if dist > 0.0 { auto / dist } else { 0.0 },
        handovers_per_km: per_km(hand as f64, dist),
        recall: wilson(hits, needed),
        recall_recent: wilson(recent, needed),
        lead_median_s: quantile(&leads, 0.5),
        lead_p10_s: quantile(&leads, 0.1),
        unneeded_handovers_per_km: (idle_cells > 0).then(|| per_km(idle_hand as f64, idle_dist)),
        detected: wilson(delays.len() as u64, detections.len() as u64),
        detection_median_s: quantile(&delays, 0.5),
        detection_max_s: delays.iter().copied().reduce(f64::max),
    });
    if ctl.is_alone() {
        predict(table, grid, sc, ctl, mine, horizons_s);
        sweep(table, grid, sc, ctl, mine);
    }
}

/// Whether the safety driver of `c` had the wheel somewhere on the
/// `len` m of track that end at arc length `s`, by position along the lap
/// (arcs wrap at the lap's length). A spell the run ended in lasts to its
/// crash, or to the end of the lap.
fn manual_on_stretch(c: &CellResult, s: f64, len: f64) -> bool {
    let lap = c.report.track_length_m;
    // how far `x` lies ahead of `from`, along the lap
    let ahead = |from: f64, x: f64| (x - from).rem_euclid(lap);
    let from = s - len;
    c.report.handovers.iter().any(|h| {
        let end = h
            .end_s
            .or(c.report.crash.map(|k| k.s))
            .unwrap_or(lap - f64::EPSILON * lap);
        let spell = ahead(h.start_s, end);
        // two arcs overlap iff one starts within the other
        ahead(from, h.start_s) <= len || ahead(h.start_s, from) <= spell
    })
}

fn predict(
    t: &mut StudyTable,
    grid: Grid,
    sc: &str,
    ctl: &Controller,
    cells: &[&CellResult],
    hs: &[f64],
) {
    let traces: Vec<_> = cells.iter().filter_map(|c| c.trace.as_ref()).collect();
    // std and |CoV|, then the estimator's own signals in their order
    let mut signals = vec!["std", "abs_cov"];
    for tr in &traces {
        for sig in &tr.signals {
            if !signals.contains(&sig.name.as_str()) {
                signals.push(&sig.name);
            }
        }
    }
    for &h in hs {
        for &signal in &signals {
            let (mut scores, mut labels) = (Vec::new(), Vec::new());
            let mut drives = Vec::new();
            for tr in &traces {
                // a drive without the signal (another estimator) is left out
                let Some(s) = trace_signal(tr, signal) else {
                    continue;
                };
                for (time, score) in tr.time.iter().zip(s) {
                    scores.push(*score);
                    labels.push(tr.failure_time.is_some_and(|f| f - time <= h));
                }
                drives.push(ScoredDrive {
                    time: &tr.time,
                    score: s,
                    failure: tr.failure_time,
                });
            }
            let threshold = threshold_at_precision(&scores, &labels, ALARM_PRECISION);
            let leads = threshold.map(|thr| lead_times(&drives, thr));
            let warned: Vec<f64> = leads.iter().flatten().flatten().copied().collect();
            t.prediction.push(PredictionRow {
                grid,
                scenario: sc.into(),
                controller: ctl.name.clone(),
                horizon_s: h,
                signal: signal.into(),
                ticks: scores.len() as u64,
                positives: labels.iter().filter(|l| **l).count() as u64,
                auroc: auroc(&scores, &labels),
                threshold,
                failures: drives.iter().filter(|d| d.failure.is_some()).count() as u64,
                warned: warned.len() as u64,
                lead_median_s: quantile(&warned, 0.5),
            });
        }
    }
}

/// The values of `signal` along `tr`: `std`, `abs_cov` or one of the
/// estimator's own signals.
fn trace_signal<'a>(tr: &'a AloneTrace, signal: &str) -> Option<&'a [f64]> {
    match signal {
        "std" => Some(&tr.std),
        "abs_cov" => Some(&tr.abs_cov),
        _ => tr
            .signals
            .iter()
            .find(|s| s.name == signal)
            .map(|s| s.values.as_slice()),
    }
}

fn sweep(t: &mut StudyTable, grid: Grid, sc: &str, ctl: &Controller, cells: &[&CellResult]) {
    let traces: Vec<_> = cells.iter().filter_map(|c| c.trace.as_ref()).collect();
    let Some(first) = traces.first() else { return };
    for (i, p) in first.sweep.iter().enumerate() {
        let pts: Vec<_> = traces.iter().filter_map(|tr| tr.sweep.get(i)).collect();
        let n = pts.len() as f64;
        t.sweeps.push(SweepRow {
            grid,
            scenario: sc.into(),
            controller: ctl.name.clone(),
            family: p.family.clone(),
            threshold: p.threshold,
            crash_rate: pts.iter().filter(|q| q.crashed).count() as f64 / n,
            autonomy_share: pts.iter().map(|q| q.autonomy_share).sum::<f64>() / n,
        });
    }
}

#[cfg(test)]
mod tests;
