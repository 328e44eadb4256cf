//! `bayesteer._core.reproduce`: the paper's experiment end to end, as
//! `bayesteer reproduce` runs it, with the GIL released.

use std::path::PathBuf;

use bayesteer::reproduce::{ReproduceJob, TrackSet};
use pyo3::prelude::*;

use crate::errors::{ConfigError, OrPyErr};
use crate::ints;
use crate::json;

/// Runs the experiment into `out` and returns its result rows (as in
/// `results.json`). `tracks` is `"auto"`, `"torcs"` or `"project"`; `jobs`
/// 0 means one drive per core; `repeats` drives per track and controller;
/// `keep_datasets` keeps the training datasets (removed once every drive
/// has run otherwise); `estimators` adds a controller per estimator (the
/// BNN's moments, MC dropout and a deep ensemble, calibrated and alone);
/// `verbose` prints each stage to stderr.
#[pyfunction]
#[pyo3(signature = (out, *, tracks="auto", quick=false, seed=0, jobs=0, force=false, verbose=false, repeats=1, keep_datasets=false, estimators=false))]
#[allow(clippy::too_many_arguments)]
pub fn reproduce<'py>(
    py: Python<'py>,
    out: PathBuf,
    tracks: &str,
    quick: bool,
    #[pyo3(from_py_with = ints::seed)] seed: u64,
    #[pyo3(from_py_with = ints::jobs)] jobs: usize,
    force: bool,
    verbose: bool,
    #[pyo3(from_py_with = ints::repeats)] repeats: u32,
    keep_datasets: bool,
    estimators: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let tracks: TrackSet = tracks
        .parse()
        .map_err(|e: anyhow::Error| ConfigError::new_err(e.to_string()))?;
    let job = ReproduceJob {
        out: out.clone(),
        tracks,
        quick,
        seed,
        jobs,
        force,
        repeats,
        keep_datasets,
        estimators,
    };
    py.detach(|| {
        bayesteer::reproduce::reproduce(&job, &mut |line| {
            if verbose {
                eprintln!("{line}");
            }
        })
    })
    .py()?;
    let text = std::fs::read_to_string(out.join("results.json"))?;
    let rows: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| ConfigError::new_err(format!("results.json: {e}")))?;
    json::from_value(py, &rows)
}
