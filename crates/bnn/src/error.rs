//! The crate's error type: every bad input (dataset, configuration, model
//! file, prediction input) becomes one of these variants, never a panic.

use std::path::PathBuf;

/// Everything that can go wrong in `bayesteer-bnn`.
#[derive(Debug, thiserror::Error)]
pub enum BnnError {
    /// The dataset holds no rows.
    #[error("the dataset is empty: no rows to train on")]
    EmptyDataset,
    /// The flat input or target buffers do not fit the stated shape.
    #[error("dataset shape mismatch: {0}")]
    DatasetShape(String),
    /// NaN or infinite values in the dataset.
    #[error(
        "the dataset holds {count} NaN or infinite value(s); the first is in row {row}, {column}"
    )]
    NonFinite {
        /// How many values are not finite (inputs and targets together).
        count: usize,
        /// Row of the first one (0-based).
        row: usize,
        /// Where in that row: `input column J` (0-based) or `target`.
        column: String,
    },
    /// Too few rows for a train/validation split.
    #[error(
        "the dataset has {rows} row(s): too small to split into training and validation \
         (validation fraction {val_fraction}); need at least one row in each and two for training"
    )]
    TooSmallToSplit {
        /// Rows in the dataset.
        rows: usize,
        /// The configured validation fraction.
        val_fraction: f64,
    },
    /// A stored failure predictor cannot answer what was asked.
    #[error("failure predictor: {reason}")]
    Risk {
        /// What is wrong.
        reason: String,
    },
    /// A classifier's settings or data cannot be used.
    #[error("classifier {field}: {reason}")]
    Classifier {
        /// The setting (`classifier.hidden`, ...) or `data`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A configuration value is out of range.
    #[error("invalid configuration: `{field}` = {value}: {reason}")]
    Config {
        /// The configuration field.
        field: &'static str,
        /// Its value, as text.
        value: String,
        /// What is required.
        reason: &'static str,
    },
    /// The layer sizes do not describe a usable network.
    #[error("invalid layer sizes {sizes:?}: {reason}")]
    LayerSizes {
        /// The sizes given.
        sizes: Vec<usize>,
        /// What is wrong with them.
        reason: String,
    },
    /// A model kind name that is none of the known ones.
    #[error("unknown model kind `{0}`; expected one of bnn, dnn, dropout, ensemble")]
    UnknownKind(String),
    /// The file holds another kind of model than the caller asked for.
    #[error("{path}: the file holds a `{found}` model, not a `{expected}` one")]
    WrongKind {
        /// The file.
        path: PathBuf,
        /// The kind asked for.
        expected: String,
        /// The kind the file holds.
        found: String,
    },
    /// An estimator that does not apply to the model's kind.
    #[error("the `{estimator}` estimator does not apply to a `{kind}` model: {reason}")]
    Estimator {
        /// The estimator asked for.
        estimator: String,
        /// The model's kind.
        kind: String,
        /// Which estimators do apply.
        reason: &'static str,
    },
    /// A prediction input has the wrong length or bad values.
    #[error("invalid prediction input: {0}")]
    PredictInput(String),
    /// Training diverged (a loss became NaN or infinite).
    #[error("training diverged at epoch {epoch}: the {what} became {value}")]
    Diverged {
        /// The epoch (0-based) where it happened.
        epoch: usize,
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The output file exists and overwriting was not requested.
    #[error("{path}: the file exists; pass force = true to overwrite it")]
    FileExists {
        /// The file.
        path: PathBuf,
    },
    /// The file is not a safetensors file at all.
    #[error("{path}: not a safetensors file: {reason}")]
    NotSafetensors {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The file ends before the data its header promises.
    #[error("{path}: truncated safetensors file: {reason}")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// The safetensors header cannot be parsed.
    #[error("{path}: corrupted safetensors header: {reason}")]
    CorruptHeader {
        /// The file.
        path: PathBuf,
        /// The parser's complaint.
        reason: String,
    },
    /// A valid safetensors file that was not written by bayesteer.
    #[error(
        "{path}: a safetensors file without bayesteer model metadata (no `format` = `{expected}` key)"
    )]
    ForeignFile {
        /// The file.
        path: PathBuf,
        /// The format tag looked for.
        expected: &'static str,
    },
    /// A bayesteer metadata entry is missing or malformed.
    #[error("{path}: metadata `{key}`: {reason}")]
    Metadata {
        /// The file.
        path: PathBuf,
        /// The metadata key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A tensor the metadata requires is absent.
    #[error("{path}: missing tensor `{name}`")]
    MissingTensor {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        name: String,
    },
    /// A tensor has the wrong shape or dtype for the metadata.
    #[error("{path}: tensor `{name}`: expected {expected}, found {found}")]
    TensorMismatch {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        name: String,
        /// What the metadata implies.
        expected: String,
        /// What the file holds.
        found: String,
    },
    /// Serialising the model failed.
    #[error("{path}: cannot serialise the model: {reason}")]
    Serialise {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A stored calibration cannot answer what was asked of it (an alpha
    /// outside (0, 1) or finer than its rows).
    #[error("calibration of the `{estimator}` estimator: {reason}")]
    Calibration {
        /// The estimator whose calibration was asked.
        estimator: String,
        /// What is wrong.
        reason: String,
    },
    /// A training checkpoint that cannot be used: damaged, or written by a
    /// run on other data or settings.
    #[error("training checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint file.
        path: std::path::PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A warm start from a model that does not fit the data or the
    /// configuration (inputs, member count).
    #[error("cannot warm-start from the given model: {0}")]
    WarmStart(String),
    /// A `calibrated` trigger was asked of a model without the stored
    /// calibration it needs.
    #[error("{model}: no stored calibration for the `{estimator}` estimator: {reason}")]
    NoCalibration {
        /// The model file (or `<in memory>`).
        model: String,
        /// The estimator asked for.
        estimator: String,
        /// Why there is none and what to do.
        reason: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, BnnError>;
