//! A study's stages for a runner written in Python (the Ray runner of
//! `bayesteer.study`): `study_prepare` (checks, models, the cells' specs as
//! JSON), `study_cell` (one cell, a pure function of its spec and the
//! model's bytes, the GIL released), `study_fail` (a cell's failure
//! record) and `study_finish` (the one merge and report, from the study
//! folder). The local `study` runs the same Rust code.

use std::path::PathBuf;

use bayesteer::study::store::{failures_error, finish, load};
use bayesteer::study::{CellSpec, StudyJob, StudyPlan, prepare, run_cell_in};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use crate::errors::{BayesteerError, ConfigError, OrPyErr};
use crate::study::{config_of, rows};

fn to_json<T: serde::Serialize>(value: &T, pretty: bool) -> PyResult<String> {
    let text = if pretty {
        serde_json::to_string_pretty(value)
    } else {
        serde_json::to_string(value)
    };
    text.map_err(|e| BayesteerError::new_err(format!("cannot write JSON: {e}")))
}

fn parse<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| ConfigError::new_err(format!("{what}: {e}")))
}

/// Checks the study, prepares `out`, trains its models and writes
/// study.toml, as `study` does before its first cell. Returns a dict:
/// `plan` (the plan as JSON, for `study_finish`), `cells` (per cell of the
/// grid, in grid order: `id`, `spec` as JSON, `model_file`,
/// `model_digest`) and `pending` (indices of the cells to run: all, or
/// with `resume` those without a finished result).
#[pyfunction]
#[pyo3(signature = (config, *, out, force=false, resume=false, verbose=false))]
pub fn study_prepare<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    out: PathBuf,
    force: bool,
    resume: bool,
    verbose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let job = StudyJob {
        config: config_of(config)?,
        out,
        jobs: 1,
        force,
        resume,
    };
    let (plan, pending) = py
        .detach(|| -> anyhow::Result<_> {
            let plan = prepare(&job, &mut |line| {
                if verbose {
                    eprintln!("{line}");
                }
            })?;
            let slots = bayesteer::study::store::slots(&job.out, &plan, job.resume);
            let pending: Vec<usize> = (0..slots.len()).filter(|&i| slots[i].is_none()).collect();
            Ok((plan, pending))
        })
        .py()?;
    let cells = PyList::empty(py);
    for spec in &plan.cells {
        let c = PyDict::new(py);
        c.set_item("id", spec.id())?;
        c.set_item("spec", to_json(spec, false)?)?;
        c.set_item("model_file", &spec.model_file)?;
        c.set_item("model_digest", &spec.model_digest)?;
        cells.append(c)?;
    }
    let d = PyDict::new(py);
    d.set_item("plan", to_json(&plan, false)?)?;
    d.set_item("cells", cells)?;
    d.set_item("pending", pending)?;
    Ok(d)
}

/// Runs one cell (`spec`, JSON, from `study_prepare`) with the model's
/// bytes, writing its files into `<scratch>/cells/<id>/` while they record
/// `out` as the study folder; returns the text of its result.json (also
/// written there, last). The GIL is released while it drives.
#[pyfunction]
#[pyo3(signature = (spec, model, *, out, scratch))]
pub fn study_cell(
    py: Python<'_>,
    spec: &str,
    model: &Bound<'_, PyBytes>,
    out: PathBuf,
    scratch: PathBuf,
) -> PyResult<String> {
    let spec: CellSpec = parse(spec, "cell spec")?;
    let bytes = model.as_bytes().to_vec();
    let result = py
        .detach(|| run_cell_in(&spec, &bytes, &out, &scratch))
        .py()?;
    to_json(&result, true)
}

/// Records that the cell `spec` (JSON) failed `attempts` times, the last
/// with `error`: `<out>/cells/<id>/failed.json`, which resume runs again.
#[pyfunction]
#[pyo3(signature = (spec, error, attempts, *, out))]
pub fn study_fail(spec: &str, error: &str, attempts: u32, out: PathBuf) -> PyResult<()> {
    let spec: CellSpec = parse(spec, "cell spec")?;
    bayesteer::study::cell::record_failure(&out, &spec, error, attempts).py()
}

/// Merges the cells the study folder holds for `plan` (JSON, from
/// `study_prepare`) and writes README.md, results.csv, results.json and
/// figures/; returns the rows as `study` does. Raises, after writing the
/// report, when some cells failed, naming them.
#[pyfunction]
#[pyo3(signature = (plan, *, out))]
pub fn study_finish<'py>(
    py: Python<'py>,
    plan: &str,
    out: PathBuf,
) -> PyResult<Bound<'py, PyList>> {
    let plan: StudyPlan = parse(plan, "study plan")?;
    let table = py
        .detach(|| -> anyhow::Result<_> {
            let (cells, failures) = load(&out, &plan)?;
            let table = finish(&out, &plan, &cells, &failures)?;
            if !failures.is_empty() {
                return Err(failures_error(&failures, plan.cells.len()));
            }
            Ok(table)
        })
        .py()?;
    rows(py, &table)
}
