//! What a run amounts to: the handovers, the ticks in each mode and the
//! uncertainty totals, ready to go into a report (serde `Serialize`).
//!
//! Tick counting follows the state machine: a tick counts in the mode that
//! was in force for its action, so the tick of a handover counts as manual
//! and the tick of the return as autonomous, and a handover's `ticks` is
//! `end_tick - start_tick`.

use serde::{Deserialize, Serialize};

use crate::metrics::TickMetrics;
use crate::state::{HandoverEvent, Mode, Reason};
use crate::trigger::Trigger;

/// One spell of manual driving: the safety driver at the wheel from a
/// handover to the network's return (or the end of the run).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ManualSpell {
    /// The tick the safety driver took over.
    pub start_tick: u64,
    /// The car's arc length at that tick, m.
    pub start_s: f64,
    /// The tick the network drove again; `None` while (or if the run ended)
    /// still in manual.
    pub end_tick: Option<u64>,
    /// The car's arc length at `end_tick`, m.
    pub end_s: Option<f64>,
    /// Ticks driven by the safety driver in this spell.
    pub ticks: u64,
    /// Why the safety driver took over (`trigger_held` or `sensor`).
    pub reason: Reason,
}

/// The summary of a run (or of the run so far).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The trigger used, as its string.
    pub trigger: Trigger,
    /// Consecutive triggered ticks that hand over, ticks.
    pub on_ticks: u32,
    /// Consecutive clear ticks that hand back, ticks.
    pub off_ticks: u32,
    /// Ticks processed.
    pub ticks: u64,
    /// Ticks with the network at the wheel.
    pub autonomous_ticks: u64,
    /// Ticks with the safety driver at the wheel.
    pub manual_ticks: u64,
    /// Ticks on which the trigger held (whoever drove).
    pub triggered_ticks: u64,
    /// Ticks whose CoV was clamped (mean near zero).
    pub cov_saturated_ticks: u64,
    /// Ticks whose scan was impossible (the network was not asked).
    pub sensor_fault_ticks: u64,
    /// Number of handovers to the safety driver.
    pub handover_count: usize,
    /// Every handover, in order.
    pub handovers: Vec<ManualSpell>,
    /// Every transition, in order (a handover and its return are two).
    pub events: Vec<HandoverEvent>,
    /// The mode in force at the end.
    pub final_mode: Mode,
    /// True when the run ended with the safety driver at the wheel (the last
    /// handover is then open).
    pub ended_in_manual: bool,
    /// Sum of the per-tick odd counts.
    pub odd_total: u64,
    /// Mean over the ticks the network was asked of the per-tick std,
    /// steering units; `None` without such ticks.
    pub mean_std: Option<f64>,
    /// Largest per-tick std, steering units; `None` without ticks.
    pub max_std: Option<f64>,
    /// The first tick processed.
    pub first_tick: Option<u64>,
    /// The last tick processed.
    pub last_tick: Option<u64>,
    /// The final tick given to `finish`; `None` before.
    pub final_tick: Option<u64>,
    /// The car's arc length given to `finish`, m.
    pub final_s: Option<f64>,
}

/// The running summary, updated once per tick without allocating (a
/// transition pushes one record, amortised); the fields only known at the
/// end (means, the last and final ticks) are filled by the supervisor.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Totals {
    /// The counts, handovers and events so far.
    pub run: Summary,
    /// Sum of the per-tick std over the measured ticks.
    std_sum: f64,
    /// Largest per-tick std so far (0 before any).
    max_std: f64,
}

impl Totals {
    /// Nothing counted yet, for a supervisor with `trigger` and the tick
    /// counts of its hysteresis.
    pub fn new(trigger: Trigger, on_ticks: u32, off_ticks: u32) -> Self {
        Totals {
            run: Summary {
                trigger,
                on_ticks,
                off_ticks,
                ticks: 0,
                autonomous_ticks: 0,
                manual_ticks: 0,
                triggered_ticks: 0,
                cov_saturated_ticks: 0,
                sensor_fault_ticks: 0,
                handover_count: 0,
                handovers: Vec::new(),
                events: Vec::new(),
                final_mode: Mode::Autonomous,
                ended_in_manual: false,
                odd_total: 0,
                mean_std: None,
                max_std: None,
                first_tick: None,
                last_tick: None,
                final_tick: None,
                final_s: None,
            },
            std_sum: 0.0,
            max_std: 0.0,
        }
    }

    /// Counts one processed tick.
    pub fn record(
        &mut self,
        tick: u64,
        metrics: &TickMetrics,
        triggered: bool,
        mode: Mode,
        event: Option<&HandoverEvent>,
    ) {
        let run = &mut self.run;
        run.triggered_ticks += u64::from(triggered);
        run.cov_saturated_ticks += u64::from(metrics.cov_saturated);
        run.odd_total += u64::from(metrics.odd_count);
        self.std_sum += metrics.std;
        self.max_std = self.max_std.max(metrics.std);
        self.count(tick, mode, event);
    }

    /// Counts one tick whose scan was impossible (no metrics).
    pub fn record_sensor_fault(&mut self, tick: u64, mode: Mode, event: Option<&HandoverEvent>) {
        self.run.sensor_fault_ticks += 1;
        self.count(tick, mode, event);
    }

    /// The counts every tick adds to: ticks, modes, handovers, events.
    fn count(&mut self, tick: u64, mode: Mode, event: Option<&HandoverEvent>) {
        let run = &mut self.run;
        run.first_tick.get_or_insert(tick);
        run.ticks += 1;
        if let Some(e) = event {
            match e.to {
                Mode::Manual => run.handovers.push(ManualSpell {
                    start_tick: e.tick,
                    start_s: e.s,
                    end_tick: None,
                    end_s: None,
                    ticks: 0,
                    reason: e.reason,
                }),
                Mode::Autonomous => {
                    if let Some(open) = run.handovers.last_mut() {
                        open.end_tick = Some(e.tick);
                        open.end_s = Some(e.s);
                    }
                }
            }
            run.events.push(*e);
        }
        match mode {
            Mode::Autonomous => run.autonomous_ticks += 1,
            Mode::Manual => {
                run.manual_ticks += 1;
                if let Some(open) = run.handovers.last_mut() {
                    open.ticks += 1;
                }
            }
        }
    }

    /// Ticks with metrics (the network was asked).
    fn measured(&self) -> u64 {
        self.run.ticks - self.run.sensor_fault_ticks
    }

    /// Mean of the per-tick std, `None` without measured ticks.
    pub fn mean_std(&self) -> Option<f64> {
        (self.measured() > 0).then(|| self.std_sum / self.measured() as f64)
    }

    /// Largest per-tick std, `None` without measured ticks.
    pub fn max_std(&self) -> Option<f64> {
        (self.measured() > 0).then_some(self.max_std)
    }
}
