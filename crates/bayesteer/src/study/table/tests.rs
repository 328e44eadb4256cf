//! The merge's tests: hand-made cells and tick logs with known answers.

use super::*;
use crate::drive::{CrashInfo, DriveReport, TickLog};
use crate::study::cell::{CellSpec, alone_trace};
use crate::study::config::SweepConfig;
use crate::study::controller::resolve;
use crate::study::scenario::Scenario;
use bayesteer_supervisor::{ManualSpell, Reason};

/// A built-in controller whose triggers need no model file.
fn builtin(name: &str) -> Controller {
    let none = |_: &str,
                _: &bayesteer_supervisor::Trigger,
                _: bayesteer_bnn::Estimator|
     -> anyhow::Result<bayesteer_supervisor::Trigger> { anyhow::bail!("none") };
    resolve(name, &[], 50, &none).unwrap()
}

/// A report of `ticks` ticks, crashed or not, with handovers
/// (start_tick, end_tick).
fn report(ticks: u64, crashed: bool, handovers: &[(u64, Option<u64>)]) -> DriveReport {
    let t = ticks as f64 * DT;
    let handovers: Vec<_> = handovers
        .iter()
        .map(|&(start_tick, end_tick)| ManualSpell {
            start_tick,
            start_s: 0.0,
            end_tick,
            end_s: end_tick.map(|_| 0.0),
            ticks: end_tick.unwrap_or(ticks) - start_tick,
            reason: Reason::TriggerHeld { ticks: 50 },
        })
        .collect();
    DriveReport {
        track: "t".into(),
        track_length_m: 1000.0,
        samples: 10,
        laps_completed: u32::from(!crashed),
        completed: !crashed,
        lap_time_s: None,
        crashed,
        crash: crashed.then_some(CrashInfo {
            s: 100.0,
            speed: 20.0,
            time: t,
        }),
        mean_abs_track_pos: 0.0,
        max_abs_track_pos: 0.0,
        mean_std: 0.0,
        max_std: 0.0,
        distance_m: 1000.0,
        time: t,
        ticks,
        handover_count: handovers.len(),
        handovers,
        ..crate::drive::clean_lap_report()
    }
}

fn cell(ctl: &Controller, repeat: u32, report: DriveReport) -> CellResult {
    let spec = CellSpec {
        track: "t".into(),
        grid: Grid::Test,
        scenario: Scenario {
            name: "nominal".into(),
            shifts: vec![],
        },
        controller: ctl.clone(),
        model_file: "m".into(),
        model_digest: String::new(),
        repeat,
        seed: 0,
        laps: 1,
        time_limit_s: None,
        samples: 10,
        log_every: 1,
        log_encoding: Default::default(),
        sensor: Default::default(),
        sweep: SweepConfig::default(),
        hysteresis: 50,
        trace_every: 1,
    };
    CellResult {
        id: spec.id(),
        spec,
        report,
        folder: String::new(),
        trace: None,
    }
}

#[test]
fn recall_lead_time_and_unneeded_handovers_against_the_alone_twin() {
    let sup = builtin("bnn-cov");
    let alone = builtin("bnn-alone");
    // Repeat 0: alone crashes at tick 5000 (10 s); supervised handed
    // over at tick 1000 (2 s) and back, then crashed in autonomous mode
    // at tick 3000, 1 s after the hand-back at 2500.
    // Repeat 1: alone crashes at tick 1000; supervised first handed over
    // at tick 2000 (too late).
    // Repeat 2: alone completes; supervised handed over twice in 1 km.
    let cells = vec![
        cell(&alone, 0, report(5000, true, &[])),
        cell(&sup, 0, report(3000, true, &[(1000, Some(2500))])),
        cell(&alone, 1, report(1000, true, &[])),
        cell(&sup, 1, report(6000, false, &[(2000, None)])),
        cell(&alone, 2, report(6000, false, &[])),
        cell(
            &sup,
            2,
            report(6000, false, &[(100, Some(200)), (300, Some(400))]),
        ),
    ];
    let t = merge(&["nominal".into()], &[sup, alone], &[1.0], &cells);
    let row = &t.rows[0];
    let recall = row.recall.unwrap();
    assert_eq!((recall.k, recall.n), (1, 2));
    assert!((row.lead_median_s.unwrap() - 8.0).abs() < 1e-9);
    assert_eq!(row.unneeded_handovers_per_km, Some(2.0));
    assert_eq!(row.crash.unwrap().k, 1);
    let c = t
        .crashes
        .iter()
        .find(|c| c.cell == "nominal/t/bnn-cov/r0")
        .unwrap();
    assert_eq!(c.mode, "autonomous");
    assert!((c.since_transition_s.unwrap() - 0.998).abs() < 1e-9);
    assert!(
        t.rows[1].recall.is_none(),
        "no recall for the network alone"
    );
}

#[test]
fn the_strict_recall_counts_a_safety_driver_at_the_wheel_near_the_crash_place_only() {
    let sup = builtin("bnn-cov");
    let alone = builtin("bnn-alone");
    // The alone twin crashes at 10 s on a 1000 m lap, at 20 m/s: the
    // stretch is its last 60 m. Repeat 0: crash at s = 500; manual from
    // 100 m to 300 m (recalled by time, not strictly). Repeat 1: crash at
    // 500, manual from 470 m to 480 m. Repeat 2: crash at 500, handed over
    // at 200 m, never back (the spell lasts to the lap's end). Repeat 3:
    // crash at s = 20 after 520 m (past the line): manual from 980 m to
    // 990 m, on the stretch across the line. Repeat 4: crash at 500,
    // manual from 600 m to 700 m (further on: not before the place).
    let spells: [(f64, (f64, Option<f64>)); 5] = [
        (500.0, (100.0, Some(300.0))),
        (500.0, (470.0, Some(480.0))),
        (500.0, (200.0, None)),
        (20.0, (980.0, Some(990.0))),
        (500.0, (600.0, Some(700.0))),
    ];
    let mut cells = Vec::new();
    for (r, &(crash_s, (start_s, end_s))) in spells.iter().enumerate() {
        let mut a = report(5000, true, &[]);
        a.crash = Some(CrashInfo {
            s: crash_s,
            speed: 20.0,
            time: 10.0,
        });
        a.distance_m = if crash_s < 100.0 { 1020.0 } else { crash_s };
        let mut c = report(6000, false, &[(1000, end_s.map(|_| 2000))]);
        c.handovers[0].start_s = start_s;
        c.handovers[0].end_s = end_s;
        cells.push(cell(&alone, r as u32, a));
        cells.push(cell(&sup, r as u32, c));
    }
    let t = merge(&["nominal".into()], &[sup, alone], &[1.0], &cells);
    let (recall, strict) = (t.rows[0].recall.unwrap(), t.rows[0].recall_recent.unwrap());
    assert_eq!((recall.k, recall.n), (5, 5), "every spell began at 2 s");
    assert_eq!((strict.k, strict.n), (3, 5));
    assert!(
        t.rows[1].recall_recent.is_none(),
        "none for the network alone"
    );
}

/// 2000 ticks (4 s); std 0.01 until tick 1500, then 0.1; the car
/// leaves the track at tick 1800 (3.6 s).
fn drifting_log() -> TickLog {
    let n = 2000;
    let mut log = TickLog::default();
    for i in 0..n {
        log.tick.push(i as u64);
        log.time.push(i as f64 * DT);
        log.s.push(i as f64 * 0.05);
        log.x.push(0.0);
        log.y.push(0.0);
        log.track_pos.push(if i >= 1800 { 1.2 } else { 0.0 });
        log.speed.push(25.0);
        log.steer.push(0.1);
        log.mean.push(0.1);
        let sd = if i >= 1500 { 0.1 } else { 0.01 };
        log.std.push(sd);
        log.cov.push(100.0 * sd / 0.1);
        log.odd_count.push(0);
        log.odd_total.push(0);
        log.triggered.push(false);
        log.manual.push(false);
    }
    log
}

#[test]
fn failure_prediction_on_a_hand_made_tick_log() {
    let log = drifting_log();
    let n = log.len();
    let rep = report(n as u64, false, &[]);
    let sweep = SweepConfig {
        cov: vec![50.0],
        std: vec![0.05, 0.5],
    };
    let trace = alone_trace(&log, &rep, &sweep, 50, 1).unwrap();
    assert_eq!(trace.failure_time, Some(1800.0 * DT));
    assert_eq!(trace.time.len(), 1800);
    // std:0.05 hands over at tick 1549 (50 ticks on): autonomy share
    // 1549 / 2000 of the distance; std:0.5 never.
    assert!((trace.sweep[1].autonomy_share - 1549.0 / 2000.0).abs() < 1e-12);
    assert_eq!(trace.sweep[2].autonomy_share, 1.0);
    let t = merged_alone(trace, rep, 0.501);
    // Within 0.501 s of the failure: ticks 1550..1800, all with std
    // 0.1. Ticks 1500..1550 score as high but are further out, so
    // AUROC = P(pos > neg) + P(tie) / 2: each of the 250 positives
    // beats 1500 negatives and ties 50.
    let p = &t.prediction[0];
    assert_eq!((p.positives, p.ticks), (250, 1800));
    let want = (250.0 * 1500.0 + 0.5 * 250.0 * 50.0) / (250.0 * 1550.0);
    assert!((p.auroc.unwrap() - want).abs() < 1e-12, "{:?}", p.auroc);
    // At 90 % precision the alarm is std >= 0.1 (250 of 300 = 83 %
    // misses it): no threshold reaches 90 %.
    assert_eq!(p.threshold, None);
}

/// The table of one `bnn-alone` cell with `trace`, scored at `horizon_s`.
fn merged_alone(trace: AloneTrace, rep: DriveReport, horizon_s: f64) -> StudyTable {
    let alone = builtin("bnn-alone");
    let mut c = cell(&alone, 0, rep);
    c.trace = Some(trace);
    merge(&["nominal".into()], &[alone], &[horizon_s], &[c])
}

#[test]
fn an_estimators_own_signals_are_scored_beside_the_std() {
    // the novelty is 5 on the 250 ticks within 0.501 s of the failure
    // and 1 before: a perfect predictor; no ensemble, so no
    // disagreement column
    let mut log = drifting_log();
    let n = log.len();
    log.novelty_mahalanobis = (0..n).map(|i| if i >= 1550 { 5.0 } else { 1.0 }).collect();
    log.mutual_information = vec![f64::NAN; n];
    let rep = report(n as u64, false, &[]);
    let sweep = SweepConfig {
        cov: vec![],
        std: vec![],
    };
    let trace = alone_trace(&log, &rep, &sweep, 50, 1).unwrap();
    let names: Vec<_> = trace.signals.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["novelty_mahalanobis"]);
    assert_eq!(trace.signals[0].values.len(), trace.time.len());
    let t = merged_alone(trace, rep, 0.501);
    let rows: Vec<_> = t.prediction.iter().map(|p| p.signal.as_str()).collect();
    assert_eq!(rows, ["std", "abs_cov", "novelty_mahalanobis"]);
    let p = &t.prediction[2];
    assert_eq!((p.positives, p.ticks), (250, 1800));
    assert_eq!(p.auroc, Some(1.0));
    // every alarm at novelty 5 is within the horizon: 100 % precision,
    // raised 0.5 s before the failure
    assert_eq!(p.threshold, Some(5.0));
    assert_eq!(p.warned, 1);
    assert!(
        (p.lead_median_s.unwrap() - 0.5).abs() < 1e-9,
        "{:?}",
        p.lead_median_s
    );
}
