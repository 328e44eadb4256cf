//! # bayesteer._core
//!
//! The Python extension module of bayesteer: thin pyo3 wrappers over the
//! `bayesteer` pipelines and the simulator, network and supervisor types.
//! The typed Python package around it lives in `python/bayesteer`.
//!
//! One file per concept: [`errors`] (the exception hierarchy and the mapping
//! of every Rust error onto it), [`json`] (dicts to and from serde structs),
//! [`track`] (`Track`, `list_tracks`), [`arrays`] (array and action
//! arguments), [`world`] (`World`), [`lateral`] (the lateral-control task
//! of the Gymnasium env, `LateralSim`), [`ints`] (every integer argument,
//! checked into its range), [`renamed`] (old keywords kept, deprecated), [`batch`] (`WorldBatch`, N worlds
//! stepped on threads), [`drivers`] (`Driver`: PID, MPC, Python callables),
//! [`model`] (`Model`: train, predict, files), [`pipelines`] (`collect`,
//! `read_dataset`, `train`, `train_risk`), [`supervisor`] (`Supervisor`), [`drive`]
//! (`drive`, `eval`: reports and per-tick logs), [`session`] (`DriveSession`,
//! a drive tick by tick), [`study`] (`study`: a grid of drives and its table),
//! [`study_cells`] (a study's stages for the Ray runner in Python),
//! [`animate`] (`animate`: a drive log to a GIF).

pub mod animate;
pub mod arrays;
pub mod batch;
pub mod drive;
pub mod drivers;
pub mod errors;
pub mod ints;
pub mod json;
pub mod lateral;
pub mod model;
pub mod pipelines;
pub mod renamed;
pub mod reproduce;
pub mod session;
pub mod study;
pub mod study_cells;
pub mod supervisor;
pub mod track;
pub mod world;

use pyo3::prelude::*;

/// The extension module `bayesteer._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<track::PyTrack>()?;
    m.add_function(wrap_pyfunction!(track::list_tracks, m)?)?;
    m.add_class::<world::PyWorld>()?;
    m.add_class::<lateral::LateralSim>()?;
    m.add_class::<batch::WorldBatch>()?;
    m.add_class::<drivers::PyDriver>()?;
    m.add_class::<model::PyModel>()?;
    m.add_function(wrap_pyfunction!(pipelines::collect, m)?)?;
    m.add_function(wrap_pyfunction!(pipelines::dagger, m)?)?;
    m.add_function(wrap_pyfunction!(pipelines::takeover_check, m)?)?;
    m.add_function(wrap_pyfunction!(pipelines::read_dataset, m)?)?;
    m.add_function(wrap_pyfunction!(pipelines::train, m)?)?;
    m.add_function(wrap_pyfunction!(pipelines::train_risk, m)?)?;
    m.add_class::<supervisor::PySupervisor>()?;
    m.add_function(wrap_pyfunction!(drive::drive, m)?)?;
    m.add_function(wrap_pyfunction!(drive::eval, m)?)?;
    m.add_function(wrap_pyfunction!(drive::recommended_controller, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce::reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(animate::animate, m)?)?;
    m.add_function(wrap_pyfunction!(study::study, m)?)?;
    m.add_function(wrap_pyfunction!(study_cells::study_prepare, m)?)?;
    m.add_function(wrap_pyfunction!(study_cells::study_cell, m)?)?;
    m.add_function(wrap_pyfunction!(study_cells::study_fail, m)?)?;
    m.add_function(wrap_pyfunction!(study_cells::study_finish, m)?)?;
    m.add_class::<session::PyDriveSession>()?;
    Ok(())
}
