//! `bayesteer.drive`: a model, a track and a supervisor drive laps (GIL
//! released); the report comes back as a dict and the per-tick log as
//! numpy arrays.

use std::path::PathBuf;
use std::sync::Arc;

use bayesteer::drive::{DriveJob, TickLog, drive_model};
use bayesteer::eval::EvalJob;
use bayesteer_bnn::{Model, ModelMetadata};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{ConfigError, OrPyErr, type_error};
use crate::ints;
use crate::json;
use crate::model::PyModel;

/// The per-tick log as a dict of arrays.
pub(crate) fn ticks_dict(py: Python<'_>, t: TickLog) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tick", t.tick.into_pyarray(py))?;
    for (k, v) in [
        ("time_s", t.time),
        ("s", t.s),
        ("x", t.x),
        ("y", t.y),
        ("track_pos", t.track_pos),
        ("speed_mps", t.speed),
        ("steer", t.steer),
        ("mean", t.mean),
        ("std", t.std),
        ("cov", t.cov),
        ("risk", t.risk),
        ("disagreement", t.disagreement),
        ("mutual_information", t.mutual_information),
        ("novelty_mahalanobis", t.novelty_mahalanobis),
        ("novelty_knn", t.novelty_knn),
    ] {
        d.set_item(k, v.into_pyarray(py))?;
    }
    d.set_item("odd_count", t.odd_count.into_pyarray(py))?;
    d.set_item("odd_total", t.odd_total.into_pyarray(py))?;
    d.set_item("triggered", t.triggered.into_pyarray(py))?;
    d.set_item("manual", t.manual.into_pyarray(py))?;
    d.set_item("safety_fallback", t.safety_fallback.into_pyarray(py))?;
    d.set_item(
        "safety_first_response",
        t.safety_first_response.into_pyarray(py),
    )?;
    Ok(d)
}

/// The job from keyword arguments and the model (object or file). A
/// `controller` keyword (`"recommended"`) sets the supervisor, estimator
/// and safety driver from [`bayesteer::recommended`]; giving those too is
/// a `ConfigError`.
pub(crate) fn job_and_model(
    model: &Bound<'_, PyAny>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(DriveJob, Arc<Model>, ModelMetadata)> {
    let kwargs = kwargs.map(|k| k.copy()).transpose()?;
    let mut controller = None;
    if let Some(k) = &kwargs
        && let Some(c) = k.get_item("controller")?
    {
        let name: String = c
            .extract()
            .map_err(|_| type_error("controller", "a controller name (str)", &c))?;
        k.del_item("controller")?;
        for clash in ["supervisor", "estimator", "safety"] {
            if k.contains(clash)? {
                return Err(ConfigError::new_err(format!(
                    "controller={name:?} sets `supervisor`, `estimator` and `safety`; do not \
                     give `{clash}` as well"
                )));
            }
        }
        controller = Some(
            bayesteer::recommended::named(&name)
                .map_err(|e| ConfigError::new_err(format!("controller: {e}")))?,
        );
    }
    let mut job: DriveJob = json::with_overrides(kwargs.as_ref().map(|k| k.as_any()), "DriveJob")?;
    if let Some(c) = controller {
        c.apply(&mut job);
    }
    if let Ok(m) = model.cast::<PyModel>() {
        let m = m.get();
        job.model = PathBuf::from("<in memory>");
        return Ok((job, m.model.clone(), m.meta.clone()));
    }
    let path: PathBuf = model
        .extract()
        .map_err(|_| type_error("model", "a Model or a model file path", model))?;
    if !path.exists() {
        return Err(pyo3::exceptions::PyFileNotFoundError::new_err((
            2,
            "No such model file".to_string(),
            path.display().to_string(),
        )));
    }
    let (net, meta) = model.py().detach(|| Model::load(&path)).py()?;
    job.model = path;
    Ok((job, Arc::new(net), meta))
}

/// The settings of the project's recommended controller (the ones
/// `controller="recommended"` applies): `estimator`, `trigger`,
/// `on_ticks`, `off_ticks`, `hand_back`, `min_manual_ticks`, `safety`.
#[pyfunction]
pub fn recommended_controller(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    json::to_py(py, &bayesteer::recommended::recommended())
}

/// Drives `model` (a `Model` or a model file path) with the supervisor
/// handing over to the safety driver. Keyword arguments are `DriveJob`
/// fields: `track`, `supervisor` (dict: `trigger`, `on_ticks`,
/// `off_ticks`, `hand_back`, `min_manual_ticks`; a `calibrated[:ALPHA]`
/// trigger reads the model's stored calibration), `controller`
/// (`"recommended"`, instead of `supervisor`, `estimator` and `safety`),
/// `samples`, `laps`, `time_limit_s`, `safety` (`"mpc"` /
/// `"pid"`), `cruise_mph`, `seed`, `lidar`, `world`, `out` (a folder for
/// drive.mcap, report.json, ticks.csv, job.json), `log_every`,
/// `log_encoding` (`"protobuf"`, the default, or `"json"`), `force`.
/// Returns `(report, ticks)`: the report dict and the per-tick arrays
/// (`tick`, `time_s`, `s`, `x`, `y`, `track_pos`, `speed_mps`, `steer`, `mean`,
/// `std`, `cov`, `odd_count`, `odd_total`, `triggered`, `manual`).
#[pyfunction]
#[pyo3(signature = (model, **kwargs))]
pub fn drive<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let (job, net, meta) = job_and_model(model, kwargs)?;
    let outcome = py
        .detach(|| drive_model(&job, &net, &meta, &mut |_| {}))
        .py()?;
    let report = json::to_py(py, &outcome.report)?;
    Ok((report, ticks_dict(py, outcome.ticks)?))
}

/// Drives `model` on each of `tracks` (in parallel with `jobs` workers, GIL
/// released) with the other `DriveJob` fields as keyword arguments; `out`
/// is a folder that gets one sub-folder per track. Returns the reports.
#[pyfunction]
#[pyo3(signature = (model, tracks, *, out=None, jobs=1, **kwargs))]
pub fn eval<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    tracks: Vec<String>,
    out: Option<PathBuf>,
    #[pyo3(from_py_with = ints::jobs)] jobs: usize,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if model.cast::<PyModel>().is_ok() {
        return Err(type_error(
            "model",
            "a model file path (eval loads it per worker)",
            model,
        ));
    }
    let (base, _, _) = job_and_model(model, kwargs)?;
    let job = EvalJob {
        base,
        tracks,
        out,
        jobs: jobs.clamp(1, 64),
    };
    let reports = py
        .detach(|| bayesteer::eval::eval(&job).and_then(|o| o.into_reports()))
        .py()?;
    reports.iter().map(|r| json::to_py(py, r)).collect()
}
