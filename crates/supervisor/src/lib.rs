//! # bayesteer-supervisor
//!
//! Watches the Monte Carlo spread of the network's steering and decides who
//! drives: per-tick uncertainty metrics (mean, std, coefficient of variation,
//! odd counts), named triggers, and the handover state machine with
//! hysteresis. Pure: it sees numbers per tick and the tick index, never a
//! clock or a model.
//!
//! - [`metrics`]: [`TickMetrics`] from a slice of samples (population std,
//!   signed CoV clamped near a zero mean, odd counts).
//! - [`trigger`]: [`Trigger`], `cov:3`, `std:0.05`, `relstd:0.03:0.02`,
//!   `calibrated:0.01` (resolved against a model), `never`, `any(A,B)`, `prefer(A,B)`,
//!   parsed from and written to strings.
//! - [`hand_back`]: [`HandBack`], when a manual tick counts towards giving
//!   the wheel back (`clear`, `agree:TOL:CURV`), and the [`TickContext`]
//!   the caller passes (the safety driver's steering, the road ahead, its
//!   veto while it recovers).
//! - [`state`]: the [`HandoverMachine`] and its [`State`] enum, with the
//!   diagram.
//! - [`sensor_health`]: [`SensorHealth`], whether a scan is possible at all
//!   (checked before the network is asked; an impossible one hands over at
//!   once, [`Supervisor::sensor_fault`]).
//! - [`supervisor`]: [`Supervisor::tick`] per tick, [`Supervisor::finish`]
//!   for the [`Summary`].

pub mod config;
pub mod error;
pub mod hand_back;
pub mod metrics;
pub mod sensor_health;
pub mod state;
pub mod summary;
pub mod supervisor;
pub mod trigger;

pub use config::{PAPER_HYSTERESIS_TICKS, SupervisorConfig};
pub use error::{Result, SupervisorError};
pub use hand_back::{DEFAULT_MAX_CURVATURE, HandBack, TickContext};
pub use metrics::{COV_CAP, MIN_SAMPLES, Sample, TickMetrics, check_sample_count};
pub use sensor_health::{ScanFault, SensorHealth};
pub use state::{HandoverEvent, HandoverMachine, Input, Mode, Reason, State};
pub use summary::{ManualSpell, Summary};
pub use supervisor::{Supervisor, TickOutcome};
pub use trigger::{DEFAULT_ALPHA, PAPER_COV_THRESHOLD, Trigger};
