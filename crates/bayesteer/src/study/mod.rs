//! `bayesteer study`: does handing over on uncertainty buy safety? A grid
//! of scenarios x tracks x controllers x repeats, one drive per cell,
//! described by one TOML file, with failures, repeats and intervals.
//!
//! - [`config`]: the TOML configuration, field by field;
//! - [`scenario`]: named, composable shifts of a drive;
//! - [`controller`]: model + estimator + trigger + hand-back + safety
//!   driver, named;
//! - [`grid`]: validation tracks (to choose on) and test tracks (to measure
//!   on);
//! - [`cell`]: one drive as a pure function of a JSON-serialisable spec;
//! - [`runner`]: the checks before anything runs, the models, the cells'
//!   specs; [`models`]: training the models the study trains itself
//!   (`train` and `dagger`); [`local`]: the local threads (the Ray runner is
//!   `python/bayesteer/study/`);
//! - [`store`]: the study folder's finished and failed cells (resume,
//!   across runners) and the merge and report every runner ends with;
//! - [`table`]: merging cells into the tables (one function for every
//!   runner); [`metrics`]: Wilson intervals, AUROC, lead times;
//! - [`report`] and [`figures`]: README.md, results.csv, results.json,
//!   figures/.

pub mod cell;
pub mod config;
pub mod controller;
pub mod detection;
pub mod figures;
pub mod grid;
pub mod local;
pub mod metrics;
pub mod model_source;
pub mod models;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod store;
pub mod table;

pub use cell::{CellFailure, CellResult, CellSpec, run_cell, run_cell_in};
pub use config::StudyConfig;
pub use grid::Grid;
pub use local::study;
pub use runner::{StudyJob, StudyOutcome, StudyPlan, prepare};
pub use table::{StudyTable, merge};
