//! `bayesteer.Model`: a BNN or DNN trained from numpy arrays, its Monte
//! Carlo predictions (mean, std, samples) as numpy, and its model files.

use std::path::PathBuf;
use std::sync::Arc;

use bayesteer_bnn::{History, Kind, Model, ModelMetadata, TrainConfig, paper_layer_sizes};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::f64_array;
use crate::errors::{ConfigError, OrPyErr, shape_error};
use crate::json;

/// Most MC samples per prediction.
pub const MAX_SAMPLES: usize = 1_000_000;

/// `"bnn"`, `"dnn"`, `"dropout"` or `"ensemble"` (the names of `Kind`).
pub fn kind_arg(kind: &str) -> PyResult<Kind> {
    kind.parse()
        .map_err(|e| PyValueError::new_err(format!("kind: {e}")))
}

/// A float32 copy of a 2-D (or, with `allow_1d`, 1-D) array argument, with
/// its rows and columns.
fn f32_matrix(
    obj: &Bound<'_, PyAny>,
    what: &str,
    allow_1d: bool,
) -> PyResult<(Vec<f32>, usize, usize, bool)> {
    let (v, shape) = f64_array(obj, what)?;
    let (rows, cols, one) = match shape.as_slice() {
        [r, c] => (*r, *c, false),
        [c] if allow_1d => (1, *c, true),
        _ => {
            let expected = if allow_1d {
                "(n_inputs,) or (rows, n_inputs)"
            } else {
                "(rows, n_inputs)"
            };
            return Err(shape_error(what, expected, &shape));
        }
    };
    Ok((v.into_iter().map(|x| x as f32).collect(), rows, cols, one))
}

/// A trained network with its model-file metadata.
#[pyclass(name = "Model", module = "bayesteer._core", frozen)]
pub struct PyModel {
    pub(crate) model: Arc<Model>,
    pub(crate) meta: ModelMetadata,
    history: Option<History>,
}

#[pymethods]
impl PyModel {
    /// Trains a `kind` network (`"bnn"` or `"dnn"`) on `inputs` `(rows,
    /// n_inputs)` and `targets` `(rows,)` with the GIL released. `hidden`
    /// are the hidden layer sizes (default the paper's 256, 128, 64, 32, 16);
    /// `config` and the keyword arguments are `TrainConfig` fields (`epochs`,
    /// `seed`, ...); `sensor_config` is recorded in the model file.
    #[staticmethod]
    #[pyo3(signature = (inputs, targets, *, kind="bnn", hidden=None, config=None, sensor_config=None, **kwargs))]
    #[allow(clippy::too_many_arguments)]
    fn fit(
        py: Python<'_>,
        inputs: &Bound<'_, PyAny>,
        targets: &Bound<'_, PyAny>,
        kind: &str,
        hidden: Option<Vec<usize>>,
        config: Option<&Bound<'_, PyAny>>,
        sensor_config: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let kind = kind_arg(kind)?;
        let (x, rows, cols, _) = f32_matrix(inputs, "inputs", false)?;
        let (y, yshape) = f64_array(targets, "targets")?;
        if !(yshape == [rows] || yshape == [rows, 1]) {
            return Err(shape_error(
                "targets",
                &format!("({rows},) to match inputs"),
                &yshape,
            ));
        }
        let y: Vec<f32> = y.into_iter().map(|v| v as f32).collect();
        let mut layers = Vec::new();
        if let Some(c) = config.filter(|c| !c.is_none()) {
            layers.push(json::dict_value(c, "TrainConfig")?);
        }
        if let Some(k) = kwargs {
            layers.push(json::dict_value(k.as_any(), "TrainConfig")?);
        }
        let cfg: TrainConfig = json::layered(layers, "TrainConfig")?;
        let sizes = match hidden {
            None => paper_layer_sizes(cols),
            Some(h) => std::iter::once(cols)
                .chain(h)
                .chain(std::iter::once(1))
                .collect(),
        };
        let sensor = match sensor_config.filter(|s| !s.is_none()) {
            Some(s) => json::to_value(s, "sensor_config")?,
            None => serde_json::Value::Null,
        };
        let (model, history) = py
            .detach(|| bayesteer_bnn::train(&x, cols, &y, kind, &sizes, &cfg, &mut |_| true))
            .py()?;
        let meta = ModelMetadata::from_training(&cfg, &history, sensor);
        Ok(PyModel {
            model: Arc::new(model),
            meta,
            history: Some(history),
        })
    }

    /// Loads a model file (`.safetensors` written by bayesteer).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (model, meta) = py.detach(|| Model::load(&path)).py()?;
        Ok(PyModel {
            model: Arc::new(model),
            meta,
            history: None,
        })
    }

    /// Writes the model file; an existing file is an error unless `force`.
    #[pyo3(signature = (path, *, force=false))]
    fn save(&self, py: Python<'_>, path: PathBuf, force: bool) -> PyResult<()> {
        py.detach(|| self.model.save(&path, &self.meta, force)).py()
    }

    /// `n` Monte Carlo predictions per input (seeded by `seed`): for `x` of
    /// shape `(n_inputs,)` a dict of `mean` and `std` (floats) and `samples`
    /// `(n,)`; for `(rows, n_inputs)` arrays `mean`, `std` `(rows,)` and
    /// `samples` `(rows, n)`. float32 throughout; the GIL is released.
    #[pyo3(signature = (x, n=100, *, seed=0))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        n: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(1..=MAX_SAMPLES).contains(&n) {
            return Err(PyValueError::new_err(format!(
                "n = {n}: must be in [1, {MAX_SAMPLES}]"
            )));
        }
        let (v, rows, cols, one) = f32_matrix(x, "x", true)?;
        if cols != self.model.n_inputs() {
            return Err(shape_error(
                "x",
                &format!("(..., {}) (the model's inputs)", self.model.n_inputs()),
                &[rows, cols],
            ));
        }
        if rows.saturating_mul(n) > 100_000_000 {
            return Err(PyValueError::new_err(format!(
                "{rows} inputs x {n} samples: at most 1e8 samples per call"
            )));
        }
        let model = self.model.clone();
        let preds = py
            .detach(move || model.predictor(seed).predict_batch(&v, rows, n))
            .py()?;
        let d = PyDict::new(py);
        if one {
            let p = &preds[0];
            d.set_item("mean", p.mean)?;
            d.set_item("std", p.std)?;
            d.set_item("samples", PyArray1::from_slice(py, &p.samples))?;
        } else {
            let mean: Vec<f32> = preds.iter().map(|p| p.mean).collect();
            let std: Vec<f32> = preds.iter().map(|p| p.std).collect();
            let flat: Vec<f32> = preds
                .iter()
                .flat_map(|p| p.samples.iter().copied())
                .collect();
            let samples = Array2::from_shape_vec((rows, n), flat)
                .map_err(|e| ConfigError::new_err(format!("samples: {e}")))?;
            d.set_item("mean", mean.into_pyarray(py))?;
            d.set_item("std", std.into_pyarray(py))?;
            d.set_item("samples", samples.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// `"bnn"` or `"dnn"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.model.kind().as_str()
    }
    /// Layer sizes, inputs first, 1 output last.
    #[getter]
    fn layer_sizes(&self) -> Vec<usize> {
        self.model.layer_sizes().to_vec()
    }
    /// Number of inputs (LIDAR beams).
    #[getter]
    fn n_inputs(&self) -> usize {
        self.model.n_inputs()
    }
    /// Number of trainable numbers.
    #[getter]
    fn parameter_count(&self) -> usize {
        self.model.parameter_count()
    }
    /// The model file's metadata (sensor and training configuration, seed,
    /// epochs, best validation loss, program version) as a dict.
    #[getter]
    fn metadata<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_py(py, &self.meta)
    }
    /// The training history (per-epoch losses, best epoch, stop reason) as a
    /// dict; None for a loaded model.
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.history
            .as_ref()
            .map(|h| json::to_py(py, h))
            .transpose()
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(kind={:?}, layer_sizes={:?})",
            self.kind(),
            self.model.layer_sizes()
        )
    }
}
