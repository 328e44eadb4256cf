//! The pipelines from Python, each with the GIL released: `collect`
//! (expert laps to a dataset file), `read_dataset` (dataset files to numpy),
//! `train` (dataset files to a model file) and `dagger` (imitation on the
//! states the network visits).

use std::path::PathBuf;

use bayesteer::collect::CollectJob;
use bayesteer::dagger::DaggerJob;
use bayesteer::train::TrainJob;
use bayesteer_bnn::{PAPER_HIDDEN, TrainConfig};
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::exceptions::PyFileNotFoundError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{DatasetError, OrPyErr, type_error};
use crate::json;
use crate::model::kind_arg;

/// Existing files: a missing one is `FileNotFoundError` naming it.
fn existing(paths: Vec<PathBuf>) -> PyResult<Vec<PathBuf>> {
    if let Some(p) = paths.iter().find(|p| !p.exists()) {
        return Err(PyFileNotFoundError::new_err((
            2,
            "No such dataset file".to_string(),
            p.display().to_string(),
        )));
    }
    Ok(paths)
}

/// One path or a list of paths.
fn paths_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<PathBuf>> {
    if let Ok(p) = obj.extract::<PathBuf>() {
        return Ok(vec![p]);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<pyo3::types::PyTuple>() {
        return obj
            .try_iter()?
            .map(|p| {
                p?.extract::<PathBuf>()
                    .map_err(|_| type_error(what, "paths", obj))
            })
            .collect();
    }
    Err(type_error(what, "a path or a list of paths", obj))
}

/// Runs a collection job: the expert drives laps at each speed and the
/// scans and steering are written to `out` (MCAP). The keyword arguments
/// are `CollectJob` fields (`track`, `speeds_mph`, `laps`, `driver`
/// (`"pid"`/`"mpc"`), `seed`, `every`, `start_offsets`, `perturb`, `world`,
/// `time_per_lap_s`, `log_encoding`: `"protobuf"`, the default, or `"json"`);
/// returns the summary as a dict.
#[pyfunction]
#[pyo3(signature = (out, *, force=false, **kwargs))]
pub fn collect<'py>(
    py: Python<'py>,
    out: PathBuf,
    force: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut job: CollectJob = json::with_overrides(kwargs.map(|k| k.as_any()), "CollectJob")?;
    job.out = out;
    job.force = force;
    let summary = py
        .detach(|| bayesteer::collect::collect(&job, &mut |_| {}))
        .py()?;
    json::to_py(py, &summary)
}

/// Runs DAgger into the folder `out` (as `bayesteer dagger`). The keyword
/// arguments are `DaggerJob` fields: `collect` (a dict of `CollectJob`
/// fields: `track`, `speeds_mph`, `width_scales`, `mirror`, `every`, ...),
/// `iterations`, `beta_decay`, `beta`, `kind`, `hidden`, `train` (a dict of
/// `TrainConfig` fields), `warm_start` (iteration i > 0 starts from
/// iteration i-1's weights), `samples`, `eval_speed_mph`, `start` (a dict
/// `{"data": dataset, "model": network trained on it}`: iteration 0 made
/// before, not collected or trained again). Returns one dict per iteration
/// (the rows of `dagger.csv`).
#[pyfunction]
#[pyo3(signature = (out, *, force=false, **kwargs))]
pub fn dagger<'py>(
    py: Python<'py>,
    out: PathBuf,
    force: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut job: DaggerJob = json::with_overrides(kwargs.map(|k| k.as_any()), "DaggerJob")?;
    job.out = out;
    job.force = force;
    let outcome = py
        .detach(|| bayesteer::dagger::dagger(&job, &mut |_| {}))
        .py()?;
    json::to_py(py, &outcome.rows)
}

/// `bayesteer takeover-check` from Python: the network drives `track`
/// alone, its states (and states around them within the envelope) are
/// handed to each safety driver. Keyword arguments are the fields of
/// `TakeoverCheckJob` (`cruise_mph`, `drivers`, `every_m`, `perturbed`,
/// `horizon_s`, `samples`, `friction_scale`, `seed`, `jobs`). Returns
/// summary.json as a dict, with `states`, `recovered` and
/// `recovered_fraction` of the first driver and `drivers` for each.
#[pyfunction]
#[pyo3(signature = (model, track, *, out, force=false, **kwargs))]
pub fn takeover_check<'py>(
    py: Python<'py>,
    model: PathBuf,
    track: String,
    out: PathBuf,
    force: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut job: bayesteer::takeover_check::TakeoverCheckJob =
        json::with_overrides(kwargs.map(|k| k.as_any()), "TakeoverCheckJob")?;
    job.model = model;
    job.track = track;
    job.out = out;
    job.force = force;
    let check = py
        .detach(|| bayesteer::takeover_check::takeover_check(&job, &mut |_| {}))
        .py()?;
    json::to_py(py, &check.summary)
}

/// `bayesteer train-risk` from Python: the model drives its training
/// tracks, a failure predictor is trained on the rollouts and written with
/// the model to `out` (beside it `<out stem>.risk.json`). Keyword arguments
/// are the fields of `TrainRiskJob` (`tracks`, `horizon_s`, `tolerance`,
/// `speeds_mph`, `starts`, `beta`, `expert`, `samples`, `estimator`,
/// `every`, `classifier` (a dict: `hidden`, `epochs`, `batch`, `lr`, `l2`),
/// `seed`, ...). Returns the summary (`rows`, `auc_test`,
/// `threshold_at_0_01`, `runs`, ...) as a dict.
#[pyfunction]
#[pyo3(signature = (model, *, out, force=false, **kwargs))]
pub fn train_risk<'py>(
    py: Python<'py>,
    model: PathBuf,
    out: PathBuf,
    force: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut job: bayesteer::risk::TrainRiskJob =
        json::with_overrides(kwargs.map(|k| k.as_any()), "TrainRiskJob")?;
    job.model = model;
    job.out = out;
    job.force = force;
    let summary = py
        .detach(|| bayesteer::risk::train_risk(&job, &mut |_| {}))
        .py()?;
    json::to_py(py, &summary)
}

/// Reads dataset files into `inputs` `(rows, n_inputs)` and `targets`
/// `(rows,)` (float32), with the shared `sensor` configuration and the
/// rows per file.
#[pyfunction]
pub fn read_dataset<'py>(
    py: Python<'py>,
    paths: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let paths = existing(paths_arg(paths, "paths")?)?;
    let ds = py.detach(|| bayesteer_log::read_dataset(&paths)).py()?;
    let rows = ds.rows();
    let inputs = Array2::from_shape_vec((rows, ds.n_inputs), ds.inputs)
        .map_err(|e| DatasetError::new_err(format!("inputs: {e}")))?;
    let d = PyDict::new(py);
    d.set_item("inputs", inputs.into_pyarray(py))?;
    d.set_item("targets", ds.targets.into_pyarray(py))?;
    d.set_item("sensor", json::from_value(py, &ds.sensor)?)?;
    let files = PyList::empty(py);
    for f in &ds.rows_per_file {
        let e = PyDict::new(py);
        e.set_item("path", f.path.to_string_lossy().into_owned())?;
        e.set_item("rows", f.rows)?;
        files.append(e)?;
    }
    d.set_item("files", files)?;
    Ok(d)
}

// The signature's literal default (pyo3 shows a path as `...` to Python)
// is the drives' sample count.
const _: () = assert!(bayesteer::drive::DEFAULT_SAMPLES == 30);

/// Trains a model on dataset files and writes it to `out` with its loss
/// CSV, PNG and resolved job beside it. `config` and the keyword arguments
/// are `TrainConfig` fields; `calibration_samples` is the MC sample count
/// of the stored calibration of `calibrated` triggers (the drives');
/// `resume` continues an interrupted training from the checkpoint it left
/// beside `out`. Returns the output paths, rows and history.
#[pyfunction]
#[pyo3(signature = (datasets, out, *, kind="bnn", hidden=None, config=None, force=false, calibration_samples=30, resume=false, **kwargs))]
#[allow(clippy::too_many_arguments)]
pub fn train<'py>(
    py: Python<'py>,
    datasets: &Bound<'py, PyAny>,
    out: PathBuf,
    kind: &str,
    hidden: Option<Vec<usize>>,
    config: Option<&Bound<'py, PyAny>>,
    force: bool,
    calibration_samples: usize,
    resume: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut layers = Vec::new();
    if let Some(c) = config.filter(|c| !c.is_none()) {
        layers.push(json::dict_value(c, "TrainConfig")?);
    }
    if let Some(k) = kwargs {
        layers.push(json::dict_value(k.as_any(), "TrainConfig")?);
    }
    let job = TrainJob {
        datasets: existing(paths_arg(datasets, "datasets")?)?,
        kind: kind_arg(kind)?,
        hidden: hidden.unwrap_or_else(|| PAPER_HIDDEN.to_vec()),
        config: json::layered::<TrainConfig>(layers, "TrainConfig")?,
        out,
        force,
        calibration_samples,
        resume,
    };
    let o = py
        .detach(|| bayesteer::train::train(&job, &mut |_| true))
        .py()?;
    let d = PyDict::new(py);
    for (k, p) in [
        ("model", &o.model),
        ("csv", &o.csv),
        ("png", &o.png),
        ("job", &o.job),
    ] {
        d.set_item(k, p.to_string_lossy().into_owned())?;
    }
    d.set_item("rows", o.rows)?;
    d.set_item("history", json::to_py(py, &o.history)?)?;
    Ok(d)
}
