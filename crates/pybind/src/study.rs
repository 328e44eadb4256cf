//! `bayesteer._core.study`: a study as `bayesteer study` runs it, with the
//! GIL released while the cells run.

use std::path::PathBuf;

use bayesteer::study::{StudyConfig, StudyJob, StudyTable};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{ConfigError, OrPyErr};
use crate::ints;
use crate::json;

/// Runs the study described by `config` (a TOML file's path or a dict of
/// the same fields) into `out` and returns its table: one dict per
/// grid, scenario and controller (as in results.json); the rows of network-alone
/// controllers carry `curves`, per trigger family, numpy arrays
/// `threshold`, `crash_rate` and `autonomy_share` of the offline sweep.
#[pyfunction]
#[pyo3(signature = (config, *, out, jobs=0, force=false, resume=false, verbose=false))]
pub fn study<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    out: PathBuf,
    #[pyo3(from_py_with = ints::jobs)] jobs: usize,
    force: bool,
    resume: bool,
    verbose: bool,
) -> PyResult<Bound<'py, PyList>> {
    let config = config_of(config)?;
    let job = StudyJob {
        config,
        out,
        jobs,
        force,
        resume,
    };
    let outcome = py
        .detach(|| {
            bayesteer::study::study(&job, &mut |line| {
                if verbose {
                    eprintln!("{line}");
                }
            })
        })
        .py()?;
    rows(py, &outcome.table)
}

/// The study config of a TOML file's path or a dict of its fields.
pub fn config_of(config: &Bound<'_, PyAny>) -> PyResult<StudyConfig> {
    if config.is_instance_of::<PyDict>() {
        return json::from_py(config, "study config");
    }
    let path: PathBuf = config.extract()?;
    let text = std::fs::read_to_string(&path)?;
    StudyConfig::from_toml(&text, &path.display().to_string())
        .map_err(|e| ConfigError::new_err(format!("{e:#}")))
}

/// The rows of a study's table as `study` returns them, with the curves
/// of the network-alone rows.
pub fn rows<'py>(py: Python<'py>, table: &StudyTable) -> PyResult<Bound<'py, PyList>> {
    let rows = PyList::empty(py);
    for r in &table.rows {
        let d = json::to_py(py, r)?;
        let curves = PyDict::new(py);
        for family in ["cov", "std"] {
            let pts: Vec<_> = table
                .sweeps
                .iter()
                .filter(|p| {
                    p.grid == r.grid
                        && p.scenario == r.scenario
                        && p.controller == r.controller
                        && p.family == family
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            let c = PyDict::new(py);
            let col = |f: &dyn Fn(&bayesteer::study::table::SweepRow) -> f64| -> Vec<f64> {
                pts.iter().map(|p| f(p)).collect()
            };
            c.set_item("threshold", col(&|p| p.threshold).into_pyarray(py))?;
            c.set_item("crash_rate", col(&|p| p.crash_rate).into_pyarray(py))?;
            c.set_item(
                "autonomy_share",
                col(&|p| p.autonomy_share).into_pyarray(py),
            )?;
            curves.set_item(family, c)?;
        }
        if !curves.is_empty() {
            d.set_item("curves", curves)?;
        }
        rows.append(d)?;
    }
    Ok(rows)
}
