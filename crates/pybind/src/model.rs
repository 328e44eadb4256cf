//! `bayesteer.Model`: a model of any kind (BNN, DNN, dropout, ensemble)
//! trained from numpy arrays, its predictions by any estimator (mean, std,
//! samples, signals) as numpy, its novelty score and its model files.

use std::path::PathBuf;
use std::sync::Arc;

use bayesteer_bnn::{
    Estimator, History, Kind, Model, ModelMetadata, NoveltyScore, Prediction, TrainConfig,
    paper_layer_sizes,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::f64_array;
use crate::errors::{ConfigError, OrPyErr, shape_error};
use crate::ints;
use crate::json;

/// Most MC samples per prediction.
pub const MAX_SAMPLES: usize = 1_000_000;

/// `"bnn"`, `"dnn"`, `"dropout"` or `"ensemble"` (the names of `Kind`).
pub fn kind_arg(kind: &str) -> PyResult<Kind> {
    kind.parse()
        .map_err(|e| crate::errors::ConfigError::new_err(format!("kind: {e}")))
}

/// `"mc"` or `"moments"`.
fn estimator_arg(estimator: &str) -> PyResult<Estimator> {
    estimator
        .parse()
        .map_err(|e| crate::errors::ConfigError::new_err(format!("estimator: {e}")))
}

/// A novelty score as a dict.
fn novelty_dict<'py>(py: Python<'py>, s: &NoveltyScore) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mahalanobis", s.mahalanobis)?;
    d.set_item("knn", s.knn)?;
    Ok(d)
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
    /// Trains a `kind` model (`"bnn"`, `"dnn"`, `"dropout"` or
    /// `"ensemble"`) on `inputs` `(rows,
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
        // Trained, then calibrated for `calibrated` triggers as `train` does.
        let (model, history, calibration) = py
            .detach(|| -> anyhow::Result<_> {
                let (m, h) = bayesteer_bnn::train(&x, cols, &y, kind, &sizes, &cfg, &mut |_| true)?;
                let c = bayesteer::calibrate::measure_on_validation(
                    &m,
                    &x,
                    cols,
                    &cfg,
                    bayesteer::drive::DEFAULT_SAMPLES,
                )?;
                Ok((m, h, c))
            })
            .py()?;
        let mut meta = ModelMetadata::from_training(&cfg, &history, sensor);
        meta.calibration = calibration;
        Ok(PyModel {
            model: Arc::new(model),
            meta,
            history: Some(history),
        })
    }

    /// Loads a model file (`.safetensors` written by bayesteer); with
    /// `kind`, a file holding another kind is an error.
    #[staticmethod]
    #[pyo3(signature = (path, *, kind=None))]
    fn load(py: Python<'_>, path: PathBuf, kind: Option<&str>) -> PyResult<Self> {
        let kind = kind.map(kind_arg).transpose()?;
        let (model, meta) = py
            .detach(|| match kind {
                Some(k) => Model::load_kind(&path, k),
                None => Model::load(&path),
            })
            .py()?;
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

    /// Predictions per input (seeded by `seed`) with `estimator` (`"mc"`,
    /// or `"moments"` for a BNN): for `x` of shape `(n_inputs,)` a dict of
    /// `mean` and `std` (floats), `samples` `(k,)` and the signals
    /// `disagreement`, `mutual_information` (floats or None) and, with
    /// `novelty=True`, `novelty` (a dict of `mahalanobis` and `knn`); for
    /// `(rows, n_inputs)` arrays `mean`, `std` `(rows,)`, `samples` `(rows,
    /// k)`, the signals as `(rows,)` arrays (NaN where they do not apply)
    /// and `novelty` a dict of `(rows,)` arrays. `k` is `n` (BNN and
    /// dropout MC; the DNN repeats its output), the ensemble's member count,
    /// or 0 for moments. float32 throughout; the GIL is released.
    #[pyo3(signature = (x, n=100, *, seed=0, estimator="mc", novelty=false))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = ints::samples)] n: usize,
        #[pyo3(from_py_with = ints::seed)] seed: u64,
        estimator: &str,
        novelty: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let estimator = estimator_arg(estimator)?;
        let (v, rows, cols, one) = f32_matrix(x, "x", true)?;
        if cols != self.model.n_inputs() {
            return Err(shape_error(
                "x",
                &format!("(..., {}) (the model's inputs)", self.model.n_inputs()),
                &[rows, cols],
            ));
        }
        if rows.saturating_mul(n) > 100_000_000 {
            return Err(crate::errors::ConfigError::new_err(format!(
                "{rows} inputs x {n} samples: at most 1e8 samples per call"
            )));
        }
        let model = self.model.clone();
        let preds: Vec<Prediction> = py
            .detach(move || {
                let mut p = model.predictor_with(seed, estimator)?;
                p.set_novelty(&model, novelty)?;
                p.predict_batch(&v, rows, n)
            })
            .py()?;
        let d = PyDict::new(py);
        let opt = |o: Option<f32>| o.unwrap_or(f32::NAN);
        if one {
            let p = &preds[0];
            d.set_item("mean", p.mean)?;
            d.set_item("std", p.std)?;
            d.set_item("samples", PyArray1::from_slice(py, &p.samples))?;
            d.set_item("disagreement", p.signals.disagreement)?;
            d.set_item("mutual_information", p.signals.mutual_information)?;
            if let Some(s) = &p.signals.novelty {
                d.set_item("novelty", novelty_dict(py, s)?)?;
            }
        } else {
            let col =
                |f: &dyn Fn(&Prediction) -> f32| -> Vec<f32> { preds.iter().map(f).collect() };
            let k = preds.first().map_or(0, |p| p.samples.len());
            let flat: Vec<f32> = preds
                .iter()
                .flat_map(|p| p.samples.iter().copied())
                .collect();
            let samples = Array2::from_shape_vec((rows, k), flat)
                .map_err(|e| ConfigError::new_err(format!("samples: {e}")))?;
            d.set_item("mean", col(&|p| p.mean).into_pyarray(py))?;
            d.set_item("std", col(&|p| p.std).into_pyarray(py))?;
            d.set_item("samples", samples.into_pyarray(py))?;
            d.set_item(
                "disagreement",
                col(&|p| opt(p.signals.disagreement)).into_pyarray(py),
            )?;
            d.set_item(
                "mutual_information",
                col(&|p| opt(p.signals.mutual_information)).into_pyarray(py),
            )?;
            if novelty {
                let nv = PyDict::new(py);
                let score = |p: &Prediction| p.signals.novelty.unwrap_or_default();
                nv.set_item(
                    "mahalanobis",
                    col(&|p| score(p).mahalanobis).into_pyarray(py),
                )?;
                nv.set_item("knn", col(&|p| score(p).knn).into_pyarray(py))?;
                d.set_item("novelty", nv)?;
            }
        }
        Ok(d)
    }

    /// The input-novelty score of one scan `x` `(n_inputs,)`: a dict of
    /// `mahalanobis` and `knn` (standardised units).
    fn novelty<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let (v, rows, cols, one) = f32_matrix(x, "x", true)?;
        if !one || cols != self.model.n_inputs() {
            return Err(shape_error(
                "x",
                &format!("({},) (one scan)", self.model.n_inputs()),
                &[rows, cols],
            ));
        }
        let s = self.model.novelty(&v).py()?;
        novelty_dict(py, &s)
    }

    /// Networks in the model: the ensemble's members, else 1.
    #[getter]
    fn members(&self) -> usize {
        self.model.members()
    }
    /// Probability of dropping a hidden unit (dropout kind; else 0).
    #[getter]
    fn dropout_rate(&self) -> f32 {
        self.model.dropout_rate()
    }
    /// `"bnn"`, `"dnn"`, `"dropout"` or `"ensemble"`.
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
