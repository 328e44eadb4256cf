//! # bayesteer
//!
//! The pipelines that compose the simulator, the network and the supervisor:
//! `collect` (expert laps to a dataset), `train` (dataset to a model file),
//! `drive` (a model, a track and a supervisor to a log and a report) and
//! `eval` (drive over many tracks), `train-risk` (a learned failure
//! predictor for a model), `animate` (a drive log to an animated
//! GIF), `dagger` (imitation on the states the
//! network visits), and the lateral task of the Gymnasium envs
//! ([`lateral`]). The `bayesteer` binary is a thin clap
//! front end over them.

pub mod plot;

pub mod animate;

pub mod figures;
pub mod outputs;
pub mod train;

/// The version of bayesteer written into every output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
pub mod calibrate;
pub mod collect;
pub mod dagger;
pub mod drive;
pub mod eval;
pub mod expert;
pub mod lateral;
pub mod overrides;
pub mod parallel;
pub mod recommended;
pub mod reproduce;
pub mod risk;
pub mod scene;
pub mod seen_tracks;
pub mod study;
pub mod tables;
pub mod takeover_check;
