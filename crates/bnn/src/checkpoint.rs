//! Per-epoch training checkpoints: everything the training loop of
//! `train.rs` carries from one epoch to the next (parameters, Adam's
//! moments, the shuffling and weight-noise streams, the shuffled order, the
//! best epoch so far and the history), written after every epoch so a
//! killed run resumes where it stopped and ends with the same bytes as a
//! run that was never stopped.
//!
//! One file per network, `DIR/member-M.safetensors` (`M` = 0 for a single
//! network): tensors `params`, `adam_m`, `adam_v`, `best_params` (f32) and
//! `order` (u32), and a `state` metadata entry (JSON: the next epoch, Adam's
//! step count, both RNG states, best loss and epoch, epochs since the best,
//! the history so far, why the fit stopped if it has, and the fingerprint).
//! Each file is written to a temporary file and renamed into place, so a
//! kill leaves the previous epoch's checkpoint whole.
//!
//! The fingerprint (FNV-1a over the kind, layer sizes, settings other than
//! `threads`, the network's seed, the standardised training and validation
//! rows and the warm start's parameters) ties a checkpoint to its run: one
//! written for other data or settings is refused, never silently mixed in.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use rand::rngs::Xoshiro256PlusPlus;
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};

use crate::error::{BnnError, Result};
use crate::history::{EpochStats, StopReason};

/// Where a training run keeps its checkpoints, and whether it continues
/// from the ones there.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Checkpointing {
    /// The folder of the run's checkpoint files (created when needed).
    pub dir: PathBuf,
    /// Continue from the checkpoints in `dir` where they exist (a network
    /// without one starts from the beginning); otherwise start over and
    /// replace them.
    pub resume: bool,
}

impl Checkpointing {
    /// The checkpoint file of network `member`.
    pub fn file(&self, member: usize) -> PathBuf {
        self.dir.join(format!("member-{member}.safetensors"))
    }
}

/// The state of one network's training between two epochs.
#[derive(Clone, Debug)]
pub(crate) struct FitState {
    /// The epoch to run next.
    pub next_epoch: usize,
    pub params: Vec<f32>,
    pub adam_m: Vec<f32>,
    pub adam_v: Vec<f32>,
    pub adam_t: i32,
    pub shuffle_rng: Xoshiro256PlusPlus,
    pub noise_rng: Xoshiro256PlusPlus,
    /// The training rows in their current shuffled order.
    pub order: Vec<usize>,
    pub best_loss: f64,
    pub best_epoch: usize,
    pub best_params: Vec<f32>,
    pub since_best: usize,
    pub epochs: Vec<EpochStats>,
    /// Why the fit ended, once it has.
    pub stop: Option<StopReason>,
}

/// The scalar part of a [`FitState`], stored as JSON.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Scalars {
    fingerprint: String,
    next_epoch: usize,
    adam_t: i32,
    shuffle_rng: Xoshiro256PlusPlus,
    noise_rng: Xoshiro256PlusPlus,
    best_loss: f64,
    best_epoch: usize,
    since_best: usize,
    epochs: Vec<EpochStats>,
    stop: Option<StopReason>,
}

/// FNV-1a, 64 bits: a fingerprint of a run's inputs (not a security hash).
#[derive(Clone, Copy)]
pub(crate) struct Fnv(u64);

impl Fnv {
    pub fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    pub fn bytes(mut self, b: &[u8]) -> Self {
        for &x in b {
            self.0 = (self.0 ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
        self
    }

    pub fn floats(self, v: &[f32]) -> Self {
        v.iter().fold(self, |h, x| h.bytes(&x.to_le_bytes()))
    }

    pub fn hex(self) -> String {
        format!("{:016x}", self.0)
    }
}

fn bad(path: &Path, reason: impl Into<String>) -> BnnError {
    BnnError::Checkpoint {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Writes `state` (of the run `fingerprint`) to `path`, replacing the file
/// there in one rename.
pub(crate) fn save(path: &Path, fingerprint: &str, state: &FitState) -> Result<()> {
    let io = |source| BnnError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io)?;
    let order: Vec<u8> = state
        .order
        .iter()
        .flat_map(|&r| (r as u32).to_le_bytes())
        .collect();
    let floats = [
        ("params", f32_bytes(&state.params)),
        ("adam_m", f32_bytes(&state.adam_m)),
        ("adam_v", f32_bytes(&state.adam_v)),
        ("best_params", f32_bytes(&state.best_params)),
    ];
    let mut views = Vec::new();
    for (name, b) in &floats {
        let view = TensorView::new(Dtype::F32, vec![b.len() / 4], b)
            .map_err(|e| bad(path, e.to_string()))?;
        views.push((name.to_string(), view));
    }
    let view = TensorView::new(Dtype::U32, vec![state.order.len()], &order)
        .map_err(|e| bad(path, e.to_string()))?;
    views.push(("order".to_string(), view));
    let scalars = Scalars {
        fingerprint: fingerprint.to_string(),
        next_epoch: state.next_epoch,
        adam_t: state.adam_t,
        shuffle_rng: state.shuffle_rng.clone(),
        noise_rng: state.noise_rng.clone(),
        best_loss: state.best_loss,
        best_epoch: state.best_epoch,
        since_best: state.since_best,
        epochs: state.epochs.clone(),
        stop: state.stop,
    };
    let json = serde_json::to_string(&scalars).map_err(|e| bad(path, e.to_string()))?;
    let header = HashMap::from([("state".to_string(), json)]);
    let bytes =
        safetensors::serialize(views, Some(header)).map_err(|e| bad(path, e.to_string()))?;
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(io)?;
    tmp.write_all(&bytes).map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// Reads the checkpoint at `path` of the run `fingerprint`, with `params`
/// parameters per vector and `rows` training rows; `Ok(None)` when there is
/// no file. A file of another run, or damaged, is an error naming it.
pub(crate) fn load(
    path: &Path,
    fingerprint: &str,
    params: usize,
    rows: usize,
) -> Result<Option<FitState>> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(BnnError::Io {
                path: path.to_path_buf(),
                source,
            });
        }
    };
    let st = SafeTensors::deserialize(&bytes).map_err(|e| bad(path, e.to_string()))?;
    let (_, header) = SafeTensors::read_metadata(&bytes).map_err(|e| bad(path, e.to_string()))?;
    let json = header
        .metadata()
        .as_ref()
        .and_then(|m| m.get("state"))
        .ok_or_else(|| bad(path, "no `state` entry: not a bayesteer checkpoint"))?;
    let s: Scalars = serde_json::from_str(json).map_err(|e| bad(path, e.to_string()))?;
    if s.fingerprint != fingerprint {
        return Err(bad(
            path,
            "it was written by a training run on other data or settings; \
             start over without resuming to replace it",
        ));
    }
    let tensor = |name: &str, dtype: Dtype, len: usize| -> Result<Vec<u8>> {
        let t = st
            .tensor(name)
            .map_err(|_| bad(path, format!("no tensor `{name}`")))?;
        if t.dtype() != dtype || t.shape() != [len] {
            return Err(bad(
                path,
                format!(
                    "tensor `{name}` is {:?} {:?}, not {dtype:?} [{len}]",
                    t.dtype(),
                    t.shape()
                ),
            ));
        }
        Ok(t.data().to_vec())
    };
    let floats = |name: &str| -> Result<Vec<f32>> {
        Ok(tensor(name, Dtype::F32, params)?
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    };
    let order: Vec<usize> = tensor("order", Dtype::U32, rows)?
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as usize)
        .collect();
    if order.iter().any(|&r| r >= rows) {
        return Err(bad(path, "tensor `order` names a row beyond the data"));
    }
    Ok(Some(FitState {
        next_epoch: s.next_epoch,
        params: floats("params")?,
        adam_m: floats("adam_m")?,
        adam_v: floats("adam_v")?,
        adam_t: s.adam_t,
        shuffle_rng: s.shuffle_rng,
        noise_rng: s.noise_rng,
        order,
        best_loss: s.best_loss,
        best_epoch: s.best_epoch,
        best_params: floats("best_params")?,
        since_best: s.since_best,
        epochs: s.epochs,
        stop: s.stop,
    }))
}
