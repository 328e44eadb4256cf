//! The supervisor: per tick, metrics from the MC samples, the trigger, the
//! handover state machine and the running totals, in one call.
//!
//! ```
//! use bayesteer_supervisor::{Mode, Supervisor, SupervisorConfig};
//!
//! let config = SupervisorConfig {
//!     trigger: "std:0.1".parse()?,
//!     on_ticks: 2,
//!     off_ticks: 2,
//!     ..SupervisorConfig::default()
//! };
//! let mut sup = Supervisor::new(config)?;
//! let wide = [0.0_f32, 0.5, -0.5];
//! let narrow = [0.30_f32, 0.31, 0.29];
//! assert_eq!(sup.tick(0, 0.0, &wide)?.mode, Mode::Autonomous);
//! let out = sup.tick(1, 0.05, &wide)?; // second consecutive triggered tick
//! assert_eq!(out.mode, Mode::Manual);
//! assert!(out.event.is_some());
//! sup.tick(2, 0.10, &narrow)?;
//! assert_eq!(sup.tick(3, 0.15, &narrow)?.mode, Mode::Autonomous);
//! let summary = sup.finish(3, 0.15)?;
//! assert_eq!(summary.handover_count, 1);
//! assert_eq!(summary.handovers[0].end_tick, Some(3));
//! # Ok::<(), bayesteer_supervisor::SupervisorError>(())
//! ```

use serde::{Deserialize, Serialize};

use crate::config::SupervisorConfig;
use crate::error::{Result, SupervisorError};
use crate::hand_back::TickContext;
use crate::metrics::{Sample, TickMetrics};
use crate::sensor_health::ScanFault;
use crate::state::{HandoverEvent, HandoverMachine, Input, Mode, State};
use crate::summary::{Summary, Totals};

/// What one tick decided.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TickOutcome {
    /// The tick index.
    pub tick: u64,
    /// The car's arc length along the track, m, as passed in.
    pub s: f64,
    /// The uncertainty metrics of this tick's samples; all zero on a tick
    /// whose scan was impossible (`sensor` is set, the network was not
    /// asked, nothing was measured).
    pub metrics: TickMetrics,
    /// Why this tick's scan was impossible, if it was.
    pub sensor: Option<ScanFault>,
    /// Whether the trigger held on this tick.
    pub triggered: bool,
    /// On a manual tick, whether it counted towards giving the wheel back
    /// (the trigger clear and the hand-back rule satisfied); `None` on an
    /// autonomous one.
    pub ready: Option<bool>,
    /// Who steers this tick (after any transition on it).
    pub mode: Mode,
    /// The transition made on this tick, if any.
    pub event: Option<HandoverEvent>,
    /// Running total of odd counts, this tick included.
    pub odd_total: u64,
}

/// Watches the MC spread tick by tick and decides who drives.
#[derive(Debug, Clone, PartialEq)]
pub struct Supervisor {
    config: SupervisorConfig,
    machine: HandoverMachine,
    totals: Totals,
    final_tick_s: Option<(u64, f64)>,
}

impl Supervisor {
    /// A supervisor in autonomous mode; errors if the configuration is
    /// invalid (a bad trigger parameter, a zero tick count).
    pub fn new(config: SupervisorConfig) -> Result<Self> {
        config.validate()?;
        let machine = HandoverMachine::new(config.on_ticks, config.off_ticks)?
            .with_min_manual(config.min_manual_ticks);
        Ok(Self {
            totals: Totals::new(config.trigger.clone(), config.on_ticks, config.off_ticks),
            config,
            machine,
            final_tick_s: None,
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &SupervisorConfig {
        &self.config
    }

    /// The mode in force (the one the last tick decided).
    pub fn mode(&self) -> Mode {
        self.machine.mode()
    }

    /// The state machine's state, counts included.
    pub fn state(&self) -> State {
        self.machine.state()
    }

    /// Every transition so far, in order.
    pub fn events(&self) -> &[HandoverEvent] {
        &self.totals.run.events
    }

    /// Running total of odd counts.
    pub fn odd_total(&self) -> u64 {
        self.totals.run.odd_total
    }

    /// One tick from its MC samples (`f32` or `f64`, at least 2, finite).
    ///
    /// `tick` must follow the previous one by exactly 1; `s` is the car's arc
    /// length, m, recorded only. On error nothing changes. Allocates nothing
    /// except one event and one handover record when the mode changes.
    pub fn tick<S: Sample>(&mut self, tick: u64, s: f64, samples: &[S]) -> Result<TickOutcome> {
        let metrics = TickMetrics::from_samples(samples)?;
        self.tick_metrics(tick, s, metrics)
    }

    /// One tick from metrics computed elsewhere; they are validated first.
    /// The context is empty: a supervisor whose hand-back rule needs one
    /// (`agree`) errors on its first manual tick; use
    /// [`Supervisor::tick_with`].
    pub fn tick_metrics(&mut self, tick: u64, s: f64, metrics: TickMetrics) -> Result<TickOutcome> {
        self.tick_with(tick, s, metrics, &TickContext::default())
    }

    /// One tick from metrics computed elsewhere, with what the caller knows
    /// of the safety driver and the road ahead (the hand-back rule reads it
    /// on manual ticks). On error nothing changes.
    pub fn tick_with(
        &mut self,
        tick: u64,
        s: f64,
        metrics: TickMetrics,
        ctx: &TickContext,
    ) -> Result<TickOutcome> {
        metrics.validate()?;
        match ctx.risk {
            Some(p) if !(0.0..=1.0).contains(&p) => {
                return Err(SupervisorError::BadContext {
                    field: "risk",
                    reason: format!("a probability in [0, 1] is needed, got {p}"),
                });
            }
            None if self.config.trigger.needs_risk() => {
                return Err(SupervisorError::BadContext {
                    field: "risk",
                    reason: format!(
                        "the trigger `{}` compares the failure predictor's probability, and \
                         the tick has none",
                        self.config.trigger
                    ),
                });
            }
            _ => {}
        }
        let triggered = self.config.trigger.holds(&metrics, ctx.risk);
        let ready = match self.machine.mode() {
            Mode::Manual if !triggered => Some(self.config.hand_back.ready(metrics.mean, ctx)?),
            Mode::Manual => Some(false),
            Mode::Autonomous => None,
        };
        let input = match ready {
            Some(true) => Input::Clear,
            Some(false) => Input::Held,
            None if triggered => Input::Held,
            None => Input::Clear,
        };
        let event = self.machine.transition(input, tick, s)?;
        let mode = self.machine.mode();
        self.totals
            .record(tick, &metrics, triggered, mode, event.as_ref());
        Ok(TickOutcome {
            tick,
            s,
            metrics,
            triggered,
            ready,
            mode,
            event,
            odd_total: self.totals.run.odd_total,
            sensor: None,
        })
    }

    /// A tick whose scan was impossible ([`crate::SensorHealth::check`]):
    /// the network was not asked, the safety driver takes over on this
    /// tick (reason `sensor`) or keeps the wheel. The tick counts in the
    /// mode totals and [`Summary::sensor_fault_ticks`], not in the
    /// uncertainty totals. Same time rules as [`Supervisor::tick`].
    pub fn sensor_fault(&mut self, tick: u64, s: f64, fault: ScanFault) -> Result<TickOutcome> {
        let before = self.machine.mode();
        let event = self.machine.transition(Input::Sensor(fault), tick, s)?;
        let mode = self.machine.mode();
        self.totals.record_sensor_fault(tick, mode, event.as_ref());
        Ok(TickOutcome {
            tick,
            s,
            metrics: TickMetrics {
                mean: 0.0,
                std: 0.0,
                cov: 0.0,
                cov_saturated: false,
                odd_count: 0,
            },
            triggered: false,
            // A manual tick with a broken scan never counts towards giving back.
            ready: (before == Mode::Manual).then_some(false),
            mode,
            event,
            odd_total: self.totals.run.odd_total,
            sensor: Some(fault),
        })
    }

    /// Ends the run at `final_tick` (not before the last tick processed) and
    /// arc length `final_s`, m, and returns its summary. A run ending in
    /// manual leaves its last handover open. No tick may follow.
    pub fn finish(&mut self, final_tick: u64, final_s: f64) -> Result<Summary> {
        self.machine.finish(final_tick, final_s)?;
        self.final_tick_s = Some((final_tick, final_s));
        Ok(self.summary())
    }

    /// The summary so far (allocates: it copies the handovers and events).
    pub fn summary(&self) -> Summary {
        let final_mode = self.machine.mode();
        Summary {
            handover_count: self.totals.run.handovers.len(),
            final_mode,
            ended_in_manual: final_mode == Mode::Manual,
            mean_std: self.totals.mean_std(),
            max_std: self.totals.max_std(),
            last_tick: self.machine.last_tick(),
            final_tick: self.final_tick_s.map(|(tick, _)| tick),
            final_s: self.final_tick_s.map(|(_, s)| s),
            ..self.totals.run.clone()
        }
    }
}
