//! The Python exception hierarchy of bayesteer and the mapping from every
//! Rust error enum onto it.
//!
//! ```text
//! BayesteerError
//!  ├─ TrackError         bad track file or name (SimError::Track, ::TrackNotFound)
//!  ├─ ConfigError        a parameter or configuration out of range (also a ValueError)
//!  ├─ ShapeError         an array of the wrong shape or with non-finite entries (also a ValueError)
//!  ├─ ArgumentTypeError  an argument of the wrong type (also a TypeError)
//!  ├─ SimulationError    an action the world cannot take
//!  ├─ DatasetError       a log or dataset file that is malformed or not ours (LogError::Log)
//!  ├─ ModelError         a model file that cannot be used (also one without the
//!  │                     calibration a `calibrated` trigger needs)
//!  └─ SupervisorError    ticks out of order, a finished run
//! ```
//!
//! So `except BayesteerError` catches every error bayesteer raises on
//! purpose, and `except ValueError` / `except TypeError` still work as
//! Python users expect. The three classes with two bases are built with
//! Python's `type()` at first use (pyo3's `create_exception!` takes one
//! base). Operating-system errors become the matching `OSError` subclass (a
//! missing file is `FileNotFoundError`) with the file name set.
//! [`shape_error`] and [`type_error`] name what was expected.

use std::path::Path;

use bayesteer::overrides::OverrideError;
use bayesteer_bnn::BnnError;
use bayesteer_log::LogError;
use bayesteer_sim::SimError;
use bayesteer_supervisor::SupervisorError as SupError;
use pyo3::create_exception;
use pyo3::exceptions::{
    PyException, PyFileExistsError, PyFileNotFoundError, PyOSError, PyPermissionError, PyTypeError,
    PyValueError,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

create_exception!(
    bayesteer,
    BayesteerError,
    PyException,
    "The root of every error bayesteer raises on purpose (besides OSError for files)."
);
create_exception!(
    bayesteer,
    TrackError,
    BayesteerError,
    "A track file is malformed or geometrically wrong, or no track has that name."
);
/// An exception class of bayesteer that is also one of Python's own.
struct TwoBased {
    name: &'static str,
    doc: &'static str,
    cell: PyOnceLock<Py<PyType>>,
}

impl TwoBased {
    const fn new(name: &'static str, doc: &'static str) -> Self {
        TwoBased {
            name,
            doc,
            cell: PyOnceLock::new(),
        }
    }

    /// The class: `name(BayesteerError, python_base)` in module `bayesteer`.
    fn get<'py>(
        &self,
        py: Python<'py>,
        python_base: Bound<'py, PyType>,
    ) -> PyResult<Bound<'py, PyType>> {
        let t = self.cell.get_or_try_init(py, || {
            let bases = PyTuple::new(py, [py.get_type::<BayesteerError>(), python_base])?;
            let dict = PyDict::new(py);
            dict.set_item("__module__", "bayesteer")?;
            dict.set_item("__doc__", self.doc)?;
            let t = py
                .get_type::<PyType>()
                .call1((self.name, bases, dict))?
                .cast_into::<PyType>()?;
            Ok::<_, PyErr>(t.unbind())
        })?;
        Ok(t.bind(py).clone())
    }
}

static CONFIG_ERROR: TwoBased = TwoBased::new(
    "ConfigError",
    "A parameter or configuration value is out of range, or names nothing bayesteer knows.",
);
static SHAPE_ERROR: TwoBased = TwoBased::new(
    "ShapeError",
    "An array argument has the wrong shape, or entries that are not finite.",
);
static ARGUMENT_TYPE_ERROR: TwoBased =
    TwoBased::new("ArgumentTypeError", "An argument has the wrong type.");

/// `ConfigError(BayesteerError, ValueError)`.
pub struct ConfigError;
/// `ShapeError(BayesteerError, ValueError)`.
pub struct ShapeError;
/// `ArgumentTypeError(BayesteerError, TypeError)`.
pub struct ArgumentTypeError;

/// An instance of `kind` with message `msg` (the bare Python base if the
/// class cannot be built).
fn two_based_err(kind: &'static TwoBased, type_base: bool, msg: String) -> PyErr {
    Python::attach(|py| {
        let base = if type_base {
            py.get_type::<PyTypeError>()
        } else {
            py.get_type::<PyValueError>()
        };
        match kind.get(py, base) {
            Ok(t) => PyErr::from_type(t, msg),
            Err(e) => e,
        }
    })
}

impl ConfigError {
    /// The exception with message `msg`.
    pub fn new_err(msg: impl Into<String>) -> PyErr {
        two_based_err(&CONFIG_ERROR, false, msg.into())
    }
}

impl ShapeError {
    /// The exception with message `msg`.
    pub fn new_err(msg: impl Into<String>) -> PyErr {
        two_based_err(&SHAPE_ERROR, false, msg.into())
    }
}

impl ArgumentTypeError {
    /// The exception with message `msg`.
    pub fn new_err(msg: impl Into<String>) -> PyErr {
        two_based_err(&ARGUMENT_TYPE_ERROR, true, msg.into())
    }
}
create_exception!(
    bayesteer,
    SimulationError,
    BayesteerError,
    "The world cannot do what was asked (an action out of range, a step before reset)."
);
create_exception!(
    bayesteer,
    DatasetError,
    BayesteerError,
    "A dataset or log file is malformed, truncated or not bayesteer's."
);
create_exception!(
    bayesteer,
    ModelError,
    BayesteerError,
    "A model file cannot be read, or a model cannot be trained or used."
);
create_exception!(
    bayesteer,
    SupervisorError,
    BayesteerError,
    "The supervisor was fed ticks out of order or used after it finished."
);

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("BayesteerError", py.get_type::<BayesteerError>())?;
    m.add("TrackError", py.get_type::<TrackError>())?;
    m.add(
        "ConfigError",
        CONFIG_ERROR.get(py, py.get_type::<PyValueError>())?,
    )?;
    m.add(
        "ShapeError",
        SHAPE_ERROR.get(py, py.get_type::<PyValueError>())?,
    )?;
    m.add(
        "ArgumentTypeError",
        ARGUMENT_TYPE_ERROR.get(py, py.get_type::<PyTypeError>())?,
    )?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("DatasetError", py.get_type::<DatasetError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("SupervisorError", py.get_type::<SupervisorError>())?;
    Ok(())
}

/// An error of one of the Rust crates that has a Python exception.
pub trait ToPyErr {
    /// The Python exception for this error.
    fn to_py(self) -> PyErr;
}

/// `result.py()?` turns any crate's `Result` into a `PyResult`.
pub trait OrPyErr<T> {
    /// The value, or the error as its Python exception.
    fn py(self) -> PyResult<T>;
}

impl<T, E: ToPyErr> OrPyErr<T> for Result<T, E> {
    fn py(self) -> PyResult<T> {
        self.map_err(ToPyErr::to_py)
    }
}

impl ToPyErr for SimError {
    fn to_py(self) -> PyErr {
        sim_kind(&self, self.to_string())
    }
}

/// The exception for a [`SimError`], with message `msg`.
fn sim_kind(e: &SimError, msg: String) -> PyErr {
    match e {
        SimError::Io { path, source } => io_error_msg(path, source, msg),
        SimError::Track { .. } | SimError::TrackNotFound { .. } => TrackError::new_err(msg),
        SimError::InvalidParam { .. } => ConfigError::new_err(msg),
        SimError::InvalidAction(_) => SimulationError::new_err(msg),
    }
}

impl ToPyErr for LogError {
    fn to_py(self) -> PyErr {
        log_kind(&self, self.to_string())
    }
}

/// The exception for a [`LogError`], with message `msg`.
fn log_kind(e: &LogError, msg: String) -> PyErr {
    match e {
        LogError::Io { path, source } => io_error_msg(path, source, msg),
        LogError::Log { .. } => DatasetError::new_err(msg),
        LogError::InvalidParam { .. } => ConfigError::new_err(msg),
    }
}

impl ToPyErr for SupError {
    fn to_py(self) -> PyErr {
        sup_kind(&self, self.to_string())
    }
}

/// The exception for a [`SupError`], with message `msg`.
fn sup_kind(e: &SupError, msg: String) -> PyErr {
    match e {
        SupError::UnknownTrigger { .. }
        | SupError::BadTrigger { .. }
        | SupError::BadHandBack { .. }
        | SupError::BadContext { .. }
        | SupError::BadSensor { .. }
        | SupError::ZeroTicks { .. }
        | SupError::UnresolvedCalibrated { .. }
        | SupError::UnresolvedRisk { .. }
        | SupError::UnresolvedPrefer { .. }
        | SupError::TooFewSamples { .. } => ConfigError::new_err(msg),
        SupError::NonFiniteSample { .. }
        | SupError::InvalidMetric { .. }
        | SupError::NonFiniteS { .. } => ShapeError::new_err(msg),
        SupError::TickOutOfOrder { .. }
        | SupError::FinalTickBeforeLast { .. }
        | SupError::Finished { .. } => SupervisorError::new_err(msg),
    }
}

impl ToPyErr for BnnError {
    fn to_py(self) -> PyErr {
        bnn_kind(&self, self.to_string())
    }
}

/// The exception for a [`BnnError`], with message `msg`.
fn bnn_kind(e: &BnnError, msg: String) -> PyErr {
    match e {
        BnnError::EmptyDataset
        | BnnError::DatasetShape(_)
        | BnnError::NonFinite { .. }
        | BnnError::TooSmallToSplit { .. } => DatasetError::new_err(msg),
        BnnError::Config { .. }
        | BnnError::LayerSizes { .. }
        | BnnError::Calibration { .. }
        | BnnError::Classifier { .. } => ConfigError::new_err(msg),
        BnnError::PredictInput(_) => ShapeError::new_err(msg),
        BnnError::Io { path, source } => io_error_msg(path, source, msg),
        BnnError::FileExists { .. } => PyFileExistsError::new_err(msg),
        _ => ModelError::new_err(msg),
    }
}

impl ToPyErr for OverrideError {
    fn to_py(self) -> PyErr {
        ConfigError::new_err(self.to_string())
    }
}

impl ToPyErr for anyhow::Error {
    /// The exception of the first bayesteer (or OS) error in the chain,
    /// with the whole chain as its message; `BayesteerError` when none is.
    fn to_py(self) -> PyErr {
        let msg = format!("{self:#}");
        for cause in self.chain() {
            if let Some(e) = cause.downcast_ref::<SimError>() {
                return sim_kind(e, msg);
            }
            if let Some(e) = cause.downcast_ref::<LogError>() {
                return log_kind(e, msg);
            }
            if let Some(e) = cause.downcast_ref::<BnnError>() {
                return bnn_kind(e, msg);
            }
            if let Some(e) = cause.downcast_ref::<SupError>() {
                return sup_kind(e, msg);
            }
            if cause.downcast_ref::<OverrideError>().is_some() {
                return ConfigError::new_err(msg);
            }
            if let Some(e) = cause.downcast_ref::<std::io::Error>() {
                return io_error_msg(Path::new(""), e, msg);
            }
        }
        BayesteerError::new_err(msg)
    }
}

/// The `OSError` subclass Python itself would raise for `err` on `path`,
/// with `filename` set (when known): `FileNotFoundError` for a missing file.
pub fn io_error_msg(path: &Path, err: &std::io::Error, msg: String) -> PyErr {
    let file = path.display().to_string();
    if let Some(errno) = err.raw_os_error() {
        // OSError(errno, strerror, filename) picks the subclass from errno.
        if file.is_empty() {
            return PyOSError::new_err((errno, msg));
        }
        return PyOSError::new_err((errno, msg, file));
    }
    match err.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
        std::io::ErrorKind::AlreadyExists => PyFileExistsError::new_err(msg),
        _ => PyOSError::new_err(msg),
    }
}

/// A `ShapeError` saying what shape `what` must have and what it had.
pub fn shape_error(what: &str, expected: &str, found: &[usize]) -> PyErr {
    ShapeError::new_err(format!("{what}: expected shape {expected}, got {found:?}"))
}

/// An `ArgumentTypeError` saying what `what` must be and what it was.
pub fn type_error(what: &str, expected: &str, found: &Bound<'_, PyAny>) -> PyErr {
    let ty = found
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    ArgumentTypeError::new_err(format!("{what}: expected {expected}, got {ty}"))
}
