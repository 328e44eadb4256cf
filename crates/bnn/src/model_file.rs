//! Model files: one safetensors file per model, tensors in little-endian
//! f32, metadata in the header's `__metadata__` string map.
//!
//! Tensors, for each layer `i` (0 = first, `y = x W + b`, W stored
//! `[n_in, n_out]`):
//!
//! | kind | tensor | shape |
//! |---|---|---|
//! | bnn | `layers.{i}.weight_mu`, `layers.{i}.weight_rho` | `[n_in, n_out]` |
//! | bnn | `layers.{i}.bias_mu`, `layers.{i}.bias_rho` | `[n_out]` |
//! | dnn, dropout | `layers.{i}.weight` | `[n_in, n_out]` |
//! | dnn, dropout | `layers.{i}.bias` | `[n_out]` |
//! | ensemble | `members.{m}.layers.{i}.weight` | `[n_in, n_out]` |
//! | ensemble | `members.{m}.layers.{i}.bias` | `[n_out]` |
//! | all | `input_mean`, `input_std` | `[n_inputs]` |
//! | all, with novelty | `novelty.mean` | `[n_inputs]` |
//! | all, with novelty | `novelty.inverse_cholesky` (lower-triangular) | `[n_inputs, n_inputs]` |
//! | all, with novelty | `novelty.scans` (standardised training scans) | `[rows, n_inputs]` |
//!
//! Posterior std = softplus(rho) = ln(1 + e^rho). Metadata keys (values are
//! strings; JSON where structured): `format` = `bayesteer-model`,
//! `format_version` = `1`, `kind` (`bnn`/`dnn`/`dropout`/`ensemble`),
//! `members` (networks: the ensemble's M, else 1), `dropout_rate` (0
//! unless dropout), `layer_sizes` (JSON array), `prior` (JSON
//! `{"distribution": "normal", "mean": 0, "std": s}`), `noise_std`,
//! `input_standardisation` (JSON `{"mean": [..], "std": [..]}`, equal to
//! the tensors), `novelty` (JSON `{"k", "fit_rows", "subsample_rows",
//! "ridge"}`, present with the novelty tensors), `sensor_config` (JSON,
//! opaque), `train_config` (JSON), `seed`, `epochs_run`, `best_val_loss`,
//! `program_version`, `train_tracks` (JSON array of track names; optional
//! on reading), `calibration` (JSON of a [`Calibration`]: the sorted spread
//! signal on the validation split per estimator, with its sample count and
//! seed; optional on reading, absent for a DNN), `risk` (JSON of a
//! [`RiskPredictor`]: the learned failure predictor; optional). Files written before `members`, `dropout_rate` and
//! `novelty` existed hold a `bnn` or `dnn` and load with 1, 0 and no
//! novelty statistics.
//!
//! Writing goes to a temporary file in the target folder, then a rename;
//! an existing file is only replaced when asked.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensorError, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::calibration::Calibration;
use crate::config::TrainConfig;
use crate::error::{BnnError, Result};
use crate::history::History;
use crate::layout::{Kind, ParamLayout, validate_layer_sizes};
use crate::model::Model;
use crate::novelty::{Novelty, RIDGE};
use crate::risk::RiskPredictor;
use crate::standardise::Standardiser;

/// The `format` metadata value that marks a bayesteer model.
pub const FORMAT: &str = "bayesteer-model";
/// The `format_version` this crate writes and reads.
pub const FORMAT_VERSION: &str = "1";
/// Headers longer than this are not taken for safetensors (bytes).
const MAX_HEADER: u64 = 100_000_000;

/// What a model file records besides the network itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelMetadata {
    /// The sensor configuration the training data came from (opaque JSON
    /// from the caller; driving with another one is the caller's error).
    pub sensor_config: Value,
    /// The training configuration (JSON of a [`TrainConfig`]).
    pub train_config: Value,
    /// The training seed.
    pub seed: u64,
    /// Epochs that ran.
    pub epochs_run: usize,
    /// Best validation loss (the epoch whose weights are stored).
    pub best_val_loss: f64,
    /// Version of the program that wrote the file.
    pub program_version: String,
    /// Names of the tracks the training data was recorded on (empty when
    /// the file predates this key or the caller did not say); a study
    /// refuses to test a model on them.
    pub train_tracks: Vec<String>,
    /// The spread signal's distribution on the validation split, per
    /// estimator, that `calibrated` triggers read (`None` in files written
    /// before it existed, and for a DNN).
    pub calibration: Option<Calibration>,
    /// The learned failure predictor `risk` triggers read (`bayesteer
    /// train-risk`; `None` until one is trained).
    pub risk: Option<RiskPredictor>,
}

impl ModelMetadata {
    /// Metadata of a finished training run; `program_version` is this
    /// crate's version (overwrite it with the binary's if preferred).
    pub fn from_training(config: &TrainConfig, history: &History, sensor_config: Value) -> Self {
        ModelMetadata {
            sensor_config,
            train_config: serde_json::to_value(config).unwrap_or(Value::Null),
            seed: config.seed,
            epochs_run: history.epochs_run(),
            best_val_loss: history.best_val_loss,
            program_version: env!("CARGO_PKG_VERSION").to_string(),
            train_tracks: Vec::new(),
            calibration: None,
            risk: None,
        }
    }
}

/// (name, shape, offset into params) of every network tensor.
fn tensor_specs(layout: &ParamLayout, members: usize) -> Vec<(String, Vec<usize>, usize)> {
    let d = layout.dense_len;
    let mut v = Vec::new();
    for m in 0..members {
        let (prefix, base) = match layout.kind {
            Kind::Ensemble => (format!("members.{m}."), m * layout.len),
            _ => (String::new(), 0),
        };
        for (i, s) in layout.slots.iter().enumerate() {
            let ws = vec![s.n_in, s.n_out];
            let bs = vec![s.n_out];
            if layout.kind.is_bayesian() {
                v.push((format!("layers.{i}.weight_mu"), ws.clone(), s.w));
                v.push((format!("layers.{i}.weight_rho"), ws, d + s.w));
                v.push((format!("layers.{i}.bias_mu"), bs.clone(), s.b));
                v.push((format!("layers.{i}.bias_rho"), bs, d + s.b));
            } else {
                v.push((format!("{prefix}layers.{i}.weight"), ws, base + s.w));
                v.push((format!("{prefix}layers.{i}.bias"), bs, base + s.b));
            }
        }
    }
    v
}

fn le_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

impl Model {
    /// Writes the model and `meta` to `path` (safetensors). Fails with
    /// [`BnnError::FileExists`] if the file exists and `force` is false.
    pub fn save(&self, path: &Path, meta: &ModelMetadata, force: bool) -> Result<()> {
        let io = |source| BnnError::Io {
            path: path.to_path_buf(),
            source,
        };
        if !force && path.exists() {
            return Err(BnnError::FileExists {
                path: path.to_path_buf(),
            });
        }
        let mut owned: Vec<(String, Vec<usize>, Vec<u8>)> =
            tensor_specs(&self.layout, self.members)
                .into_iter()
                .map(|(name, shape, off)| {
                    let len: usize = shape.iter().product();
                    (name, shape, le_bytes(&self.params[off..off + len]))
                })
                .collect();
        let n_in = self.n_inputs();
        owned.push((
            "input_mean".into(),
            vec![n_in],
            le_bytes(&self.standardiser.mean),
        ));
        owned.push((
            "input_std".into(),
            vec![n_in],
            le_bytes(&self.standardiser.std),
        ));
        if let Some(nv) = &self.novelty {
            owned.push(("novelty.mean".into(), vec![n_in], le_bytes(&nv.mean)));
            owned.push((
                "novelty.inverse_cholesky".into(),
                vec![n_in, n_in],
                le_bytes(&nv.inv_chol),
            ));
            owned.push((
                "novelty.scans".into(),
                vec![nv.subsample_rows(), n_in],
                le_bytes(&nv.scans),
            ));
        }
        let ser = |reason: String| BnnError::Serialise {
            path: path.to_path_buf(),
            reason,
        };
        let views = owned
            .iter()
            .map(|(n, s, b)| TensorView::new(Dtype::F32, s.clone(), b).map(|v| (n.clone(), v)))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| ser(e.to_string()))?;
        let j = |v: &Value| v.to_string();
        let mut header: HashMap<String, String> = [
            ("format", FORMAT.to_string()),
            ("format_version", FORMAT_VERSION.to_string()),
            ("kind", self.kind().as_str().to_string()),
            ("members", self.members.to_string()),
            ("dropout_rate", self.dropout_rate.to_string()),
            ("layer_sizes", j(&json!(self.layer_sizes()))),
            (
                "prior",
                j(&json!({"distribution": "normal", "mean": 0.0, "std": self.prior_std})),
            ),
            ("noise_std", self.noise_std.to_string()),
            (
                "input_standardisation",
                j(&json!({"mean": self.standardiser.mean, "std": self.standardiser.std})),
            ),
            ("sensor_config", j(&meta.sensor_config)),
            ("train_config", j(&meta.train_config)),
            ("seed", meta.seed.to_string()),
            ("epochs_run", meta.epochs_run.to_string()),
            ("best_val_loss", meta.best_val_loss.to_string()),
            ("program_version", meta.program_version.clone()),
            ("train_tracks", j(&json!(meta.train_tracks))),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        if let Some(c) = &meta.calibration {
            header.insert(
                "calibration".into(),
                serde_json::to_string(c).map_err(|e| ser(e.to_string()))?,
            );
        }
        if let Some(r) = &meta.risk {
            header.insert(
                "risk".into(),
                serde_json::to_string(r).map_err(|e| ser(e.to_string()))?,
            );
        }
        if let Some(nv) = &self.novelty {
            header.insert(
                "novelty".into(),
                j(&json!({"k": nv.k, "fit_rows": nv.fit_rows,
                          "subsample_rows": nv.subsample_rows(), "ridge": RIDGE})),
            );
        }
        let bytes = safetensors::serialize(views, Some(header)).map_err(|e| ser(e.to_string()))?;
        let bytes = crate::model_header::canonical(&bytes).map_err(ser)?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(io)?;
        tmp.write_all(&bytes).map_err(io)?;
        tmp.as_file().sync_all().map_err(io)?;
        if force {
            tmp.persist(path).map_err(|e| io(e.error))?;
        } else {
            tmp.persist_noclobber(path).map_err(|e| {
                if e.error.kind() == std::io::ErrorKind::AlreadyExists {
                    BnnError::FileExists {
                        path: path.to_path_buf(),
                    }
                } else {
                    io(e.error)
                }
            })?;
        }
        Ok(())
    }

    /// Reads a model file written by [`Model::save`], which must hold a
    /// `kind` model: another kind is [`BnnError::WrongKind`].
    pub fn load_kind(path: &Path, kind: Kind) -> Result<(Model, ModelMetadata)> {
        let (model, meta) = Self::load(path)?;
        if model.kind() != kind {
            return Err(BnnError::WrongKind {
                path: path.to_path_buf(),
                expected: kind.to_string(),
                found: model.kind().to_string(),
            });
        }
        Ok((model, meta))
    }

    /// Reads a model file written by [`Model::save`] (of any kind).
    pub fn load(path: &Path) -> Result<(Model, ModelMetadata)> {
        let bytes = std::fs::read(path).map_err(|source| BnnError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Parses model-file bytes; `path` only names the source in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<(Model, ModelMetadata)> {
        let st = open(bytes, path)?;
        let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| corrupt(path, e))?;
        let empty = HashMap::new();
        let md = header.metadata().as_ref().unwrap_or(&empty);
        if md.get("format").map(String::as_str) != Some(FORMAT) {
            return Err(BnnError::ForeignFile {
                path: path.to_path_buf(),
                expected: FORMAT,
            });
        }
        let r = MetaReader { path, md };
        let version = r.str("format_version")?;
        if version != FORMAT_VERSION {
            return Err(r.bad(
                "format_version",
                format!("version {version} is not supported (this build reads {FORMAT_VERSION})"),
            ));
        }
        let kind: Kind = r
            .str("kind")?
            .parse()
            .map_err(|e: BnnError| r.bad("kind", e.to_string()))?;
        let single = matches!(kind, Kind::Bnn | Kind::Dnn);
        let members: usize = match r.md.get("members") {
            None if single => 1,
            _ => r.num("members")?,
        };
        let dropout_rate: f32 = match r.md.get("dropout_rate") {
            None if single => 0.0,
            _ => r.num("dropout_rate")?,
        };
        match kind {
            Kind::Ensemble if members < 2 => {
                return Err(r.bad("members", format!("an ensemble of {members} member(s)")));
            }
            Kind::Ensemble => {}
            _ if members != 1 => {
                return Err(r.bad(
                    "members",
                    format!("{members} for a `{kind}` model (1 expected)"),
                ));
            }
            _ => {}
        }
        let rate_ok = match kind {
            Kind::Dropout => dropout_rate > 0.0 && dropout_rate < 1.0,
            _ => dropout_rate == 0.0,
        };
        if !rate_ok {
            return Err(r.bad(
                "dropout_rate",
                format!("{dropout_rate} does not fit a `{kind}` model"),
            ));
        }
        let sizes: Vec<usize> = r.json("layer_sizes")?;
        validate_layer_sizes(&sizes).map_err(|e| r.bad("layer_sizes", e.to_string()))?;
        let prior: Value = r.json("prior")?;
        let prior_std = prior
            .get("std")
            .and_then(Value::as_f64)
            .ok_or_else(|| r.bad("prior", "no numeric `std`".into()))?
            as f32;
        let noise_std: f32 = r.num("noise_std")?;
        let stand: Standardiser = r.json("input_standardisation")?;
        let meta = ModelMetadata {
            sensor_config: r.json("sensor_config")?,
            train_config: r.json("train_config")?,
            seed: r.num("seed")?,
            epochs_run: r.num("epochs_run")?,
            best_val_loss: r.num("best_val_loss")?,
            program_version: r.str("program_version")?.to_string(),
            train_tracks: match md.get("train_tracks") {
                Some(_) => r.json("train_tracks")?,
                None => Vec::new(),
            },
            calibration: match md.get("calibration") {
                Some(_) => {
                    let c: Calibration = r.json("calibration")?;
                    c.validate().map_err(|e| r.bad("calibration", e))?;
                    Some(c)
                }
                None => None,
            },
            risk: match md.get("risk") {
                Some(_) => {
                    let p: RiskPredictor = r.json("risk")?;
                    p.validate().map_err(|e| r.bad("risk", e))?;
                    Some(p)
                }
                None => None,
            },
        };
        if let Some(p) = &meta.risk
            && p.classifier.inputs() != RiskPredictor::inputs_for(sizes[0])
        {
            return Err(r.bad(
                "risk",
                format!(
                    "the failure predictor reads {} inputs, a model of {} inputs gives {}",
                    p.classifier.inputs(),
                    sizes[0],
                    RiskPredictor::inputs_for(sizes[0])
                ),
            ));
        }
        let layout = ParamLayout::new(kind, &sizes, false)
            .map_err(|e| r.bad("layer_sizes", e.to_string()))?;
        let total = members
            .checked_mul(layout.len)
            .filter(|&t| t.saturating_mul(4) <= bytes.len())
            .ok_or_else(|| r.bad("members", format!("{members} members do not fit the file")))?;
        let mut params = vec![0.0f32; total];
        for (name, shape, off) in tensor_specs(&layout, members) {
            let v = read_tensor(&st, path, &name, &shape)?;
            params[off..off + v.len()].copy_from_slice(&v);
        }
        let n_in = sizes[0];
        let standardiser = Standardiser {
            mean: read_tensor(&st, path, "input_mean", &[n_in])?,
            std: read_tensor(&st, path, "input_std", &[n_in])?,
        };
        if standardiser != stand {
            return Err(r.bad(
                "input_standardisation",
                "does not match the `input_mean` / `input_std` tensors".into(),
            ));
        }
        if let Some(i) = standardiser
            .std
            .iter()
            .position(|&s| s.is_nan() || s <= 0.0)
        {
            return Err(r.bad(
                "input_standardisation",
                format!("std of input {i} is not positive"),
            ));
        }
        let mut model = Model::from_parts(
            kind,
            &sizes,
            params,
            members,
            dropout_rate,
            standardiser,
            prior_std,
            noise_std,
        )?;
        if r.md.contains_key("novelty") {
            let nv: Value = r.json("novelty")?;
            let field = |k: &str| {
                nv.get(k)
                    .and_then(Value::as_u64)
                    .map(|v| v as usize)
                    .ok_or_else(|| r.bad("novelty", format!("no whole number `{k}`")))
            };
            let (k, fit_rows, rows) = (field("k")?, field("fit_rows")?, field("subsample_rows")?);
            if rows == 0 || k == 0 || k > rows {
                return Err(r.bad(
                    "novelty",
                    format!("k = {k} neighbours of {rows} subsample rows"),
                ));
            }
            if rows.saturating_mul(n_in).saturating_mul(4) > bytes.len() {
                return Err(r.bad("novelty", format!("{rows} rows do not fit the file")));
            }
            model.novelty = Some(Novelty {
                n_in,
                mean: read_tensor(&st, path, "novelty.mean", &[n_in])?,
                inv_chol: read_tensor(&st, path, "novelty.inverse_cholesky", &[n_in, n_in])?,
                scans: read_tensor(&st, path, "novelty.scans", &[rows, n_in])?,
                k,
                fit_rows,
            });
        }
        Ok((model, meta))
    }
}

fn corrupt(path: &Path, e: SafeTensorError) -> BnnError {
    let p = path.to_path_buf();
    match e {
        SafeTensorError::MetadataIncompleteBuffer => BnnError::Truncated {
            path: p,
            reason: "the tensor data does not match the header's offsets".into(),
        },
        other => BnnError::CorruptHeader {
            path: p,
            reason: other.to_string(),
        },
    }
}

/// Frames the bytes as safetensors, telling "not safetensors", "truncated"
/// and "corrupted header" apart.
fn open<'a>(bytes: &'a [u8], path: &Path) -> Result<SafeTensors<'a>> {
    let p = || path.to_path_buf();
    let Some(head) = bytes.get(..8) else {
        return Err(BnnError::NotSafetensors {
            path: p(),
            reason: format!(
                "{} bytes, shorter than the 8-byte header length",
                bytes.len()
            ),
        });
    };
    let n = u64::from_le_bytes(head.try_into().unwrap_or([0; 8]));
    if !(2..=MAX_HEADER).contains(&n) {
        return Err(BnnError::NotSafetensors {
            path: p(),
            reason: format!("implausible header length {n}"),
        });
    }
    if bytes.get(8) != Some(&b'{') {
        return Err(BnnError::NotSafetensors {
            path: p(),
            reason: "the header does not start with `{`".into(),
        });
    }
    if 8 + n > bytes.len() as u64 {
        return Err(BnnError::Truncated {
            path: p(),
            reason: format!(
                "the header claims {n} bytes but the file has {}",
                bytes.len()
            ),
        });
    }
    SafeTensors::deserialize(bytes).map_err(|e| corrupt(path, e))
}

fn read_tensor(st: &SafeTensors<'_>, path: &Path, name: &str, shape: &[usize]) -> Result<Vec<f32>> {
    let t = st.tensor(name).map_err(|_| BnnError::MissingTensor {
        path: path.to_path_buf(),
        name: name.into(),
    })?;
    let mismatch = |expected: String, found: String| BnnError::TensorMismatch {
        path: path.to_path_buf(),
        name: name.into(),
        expected,
        found,
    };
    if t.dtype() != Dtype::F32 {
        return Err(mismatch(
            "dtype F32".into(),
            format!("dtype {:?}", t.dtype()),
        ));
    }
    if t.shape() != shape {
        return Err(mismatch(
            format!("shape {shape:?}"),
            format!("shape {:?}", t.shape()),
        ));
    }
    let v: Vec<f32> = t
        .data()
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(mismatch(
            "finite values".into(),
            format!("{} at element {i}", v[i]),
        ));
    }
    Ok(v)
}

/// Typed access to the metadata map with errors naming the key.
struct MetaReader<'a> {
    path: &'a Path,
    md: &'a HashMap<String, String>,
}

impl MetaReader<'_> {
    fn bad(&self, key: &str, reason: String) -> BnnError {
        BnnError::Metadata {
            path: PathBuf::from(self.path),
            key: key.into(),
            reason,
        }
    }
    fn str(&self, key: &str) -> Result<&str> {
        self.md
            .get(key)
            .map(String::as_str)
            .ok_or_else(|| self.bad(key, "missing".into()))
    }
    fn json<T: serde::de::DeserializeOwned>(&self, key: &str) -> Result<T> {
        serde_json::from_str(self.str(key)?).map_err(|e| self.bad(key, e.to_string()))
    }
    fn num<T: std::str::FromStr>(&self, key: &str) -> Result<T>
    where
        T::Err: std::fmt::Display,
    {
        let s = self.str(key)?;
        s.parse()
            .map_err(|e: T::Err| self.bad(key, format!("`{s}`: {e}")))
    }
}
