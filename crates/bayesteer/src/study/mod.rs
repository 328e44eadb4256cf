//! `bayesteer study`: does handing over on uncertainty buy safety? A grid
//! of scenarios x tracks x controllers x repeats, one drive per cell,
//! described by one TOML file, with failures, repeats and intervals.
//!
//! - [`config`]: the TOML configuration, field by field;
//! - [`scenario`]: named, composable shifts of a drive;
//! - [`controller`]: model + trigger + hand-back + safety driver, named;
//! - [`cell`]: one drive as a pure function of a JSON-serialisable spec;
//! - [`runner`]: the checks before anything runs, the models, the local
//!   threads, resume;
//! - [`table`]: merging cells into the tables (one function for every
//!   runner); [`metrics`]: Wilson intervals, AUROC, lead times;
//! - [`report`] and [`figures`]: README.md, results.csv, results.json,
//!   figures/.

pub mod cell;
pub mod config;
pub mod controller;
pub mod figures;
pub mod metrics;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod table;

pub use cell::{CellResult, CellSpec, run_cell};
pub use config::StudyConfig;
pub use runner::{StudyJob, StudyOutcome, StudyPlan, study};
pub use table::{StudyTable, merge};
