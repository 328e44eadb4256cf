//! The dataset reader: dataset logs in, training arrays out.
//!
//! Each `/scan` is paired with the `/command` of the same log time; the
//! scan's ranges are a row of inputs, the command's steer is the target.
//! Rows are in log-time order, file after file.
//!
//! Only logs of kind `dataset` are accepted. A drive log (kind `drive`) is
//! refused: its `/command` is the network's own steering (or the safety
//! driver's), so training on it would teach the model itself.
//!
//! All files must have the same sensor configuration (the `sensor`
//! metadata, compared as JSON) and scan size. A file cut off in the middle
//! is an error for [`read_dataset`]; [`crate::read_dataset_recover`] keeps
//! the complete samples before the cut.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::channels::{self, CommandRecord};
use crate::decode;
use crate::encoding::LogEncoding;
use crate::error::{LogError, Result};
use crate::metadata::{LogKind, LogMetadata, METADATA_NAME};
use crate::reader::{End, Event, walk};
use crate::recover::Truncation;
use crate::writer::partial_path;

/// Training arrays read from one or more dataset logs.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Inputs, row-major: `rows x n_inputs` ranges, m.
    pub inputs: Vec<f32>,
    /// Targets: one steer per row, in [-1, 1].
    pub targets: Vec<f32>,
    /// Ranges per row (beams of the sensor).
    pub n_inputs: usize,
    /// The sensor configuration all files share.
    pub sensor: serde_json::Value,
    /// Where the rows came from, in order.
    pub rows_per_file: Vec<FileRows>,
}

impl Dataset {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.targets.len()
    }
}

/// The rows one file contributed.
#[derive(Debug, Clone, PartialEq)]
pub struct FileRows {
    /// The file.
    pub path: PathBuf,
    /// Rows read from it.
    pub rows: usize,
    /// Its `bayesteer` metadata.
    pub metadata: LogMetadata,
    /// Where it was cut off, if it was (only with recovery).
    pub truncation: Option<Truncation>,
}

/// One file's samples.
pub(crate) struct FileSamples {
    pub(crate) metadata: LogMetadata,
    pub(crate) n_inputs: usize,
    pub(crate) inputs: Vec<f32>,
    pub(crate) targets: Vec<f32>,
    pub(crate) truncation: Option<Truncation>,
}

#[derive(Deserialize)]
struct SteerIn {
    steer: f64,
}

/// Reads and concatenates dataset logs; any damage is an error.
pub fn read_dataset(paths: &[PathBuf]) -> Result<Dataset> {
    read(paths, false)
}

/// Reads `paths` with or without recovery of cut-off files.
pub(crate) fn read(paths: &[PathBuf], recover: bool) -> Result<Dataset> {
    let Some((first, _)) = paths.split_first() else {
        return Err(LogError::param("dataset paths", "no dataset file given"));
    };
    let mut ds: Option<Dataset> = None;
    for path in paths {
        let f = read_file(path, recover)?;
        let ds = ds.get_or_insert_with(|| Dataset {
            inputs: Vec::new(),
            targets: Vec::new(),
            n_inputs: f.n_inputs,
            sensor: f.metadata.sensor.clone(),
            rows_per_file: Vec::new(),
        });
        if f.metadata.sensor != ds.sensor {
            return Err(LogError::Log {
                path: path.clone(),
                message: format!(
                    "sensor configuration differs from that of {}: {} here, {} there",
                    first.display(),
                    clip(&f.metadata.sensor.to_string()),
                    clip(&ds.sensor.to_string())
                ),
            });
        }
        if f.n_inputs != ds.n_inputs {
            return Err(LogError::Log {
                path: path.clone(),
                message: format!(
                    "scans have {} ranges here but {} in {}",
                    f.n_inputs,
                    ds.n_inputs,
                    first.display()
                ),
            });
        }
        ds.inputs.extend_from_slice(&f.inputs);
        ds.targets.extend_from_slice(&f.targets);
        ds.rows_per_file.push(FileRows {
            path: path.clone(),
            rows: f.targets.len(),
            metadata: f.metadata,
            truncation: f.truncation,
        });
    }
    ds.ok_or_else(|| LogError::param("dataset paths", "no dataset file given"))
}

/// Shortens long JSON for an error message.
fn clip(s: &str) -> String {
    const MAX: usize = 300;
    if s.len() <= MAX {
        return s.to_string();
    }
    let mut end = MAX;
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}...", &s[..end])
}

/// Reads one dataset log.
pub(crate) fn read_file(path: &Path, recover: bool) -> Result<FileSamples> {
    let err = |message: String| LogError::Log {
        path: path.to_path_buf(),
        message,
    };
    if !path.exists() {
        let partial = partial_path(path);
        return Err(if partial.exists() {
            err(format!(
                "does not exist, but {} does: the writer did not finish (killed?); \
                 read that file with recovery to keep its complete samples",
                partial.display()
            ))
        } else {
            err("does not exist".into())
        });
    }
    let mut metadata: Option<LogMetadata> = None;
    let mut scans: BTreeMap<u64, Vec<f32>> = BTreeMap::new();
    let mut steers: BTreeMap<u64, f32> = BTreeMap::new();
    let mut samples: BTreeMap<u64, (Vec<f32>, f32)> = BTreeMap::new();
    let mut n_inputs: Option<usize> = None;
    let secs = |t: u64| t as f64 * 1e-9;
    let end = walk(path, |event| {
        match event {
            Event::Metadata { name, map } if name == METADATA_NAME => {
                if metadata.is_some() {
                    return Err(err(format!("has two `{METADATA_NAME}` metadata records")));
                }
                let m = LogMetadata::from_map(path, map)?;
                if m.kind == LogKind::Drive {
                    return Err(err(
                        "is a drive log (kind = drive), not a dataset: its commands are the \
                         network's own steering, so it is not training data"
                            .into(),
                    ));
                }
                metadata = Some(m);
            }
            Event::Metadata { .. } => {}
            Event::Message {
                topic,
                schema,
                encoding,
                log_time,
                data,
            } => {
                let t = log_time;
                let want = if topic == channels::SCAN.name {
                    channels::SCAN.schema.name
                } else if topic == channels::COMMAND.name {
                    channels::COMMAND.schema.name
                } else {
                    return Ok(());
                };
                if metadata.is_none() {
                    return Err(err(format!(
                        "has a {topic} message before its `{METADATA_NAME}` metadata record \
                         (not a bayesteer log)"
                    )));
                }
                if schema != want {
                    return Err(err(format!(
                        "channel {topic} has schema `{schema}`, expected `{want}`"
                    )));
                }
                let bad = |e: String| err(format!("{topic} message at t = {:.6} s: {e}", secs(t)));
                let encoding = decode::encoding_of(encoding).map_err(bad)?;
                if topic == channels::SCAN.name {
                    let ranges = decode::scan_ranges(encoding, data).map_err(bad)?;
                    let n = *n_inputs.get_or_insert(ranges.len());
                    if ranges.len() != n || n == 0 {
                        return Err(err(format!(
                            "/scan at t = {:.6} s has {} ranges, earlier scans {n}",
                            secs(t),
                            ranges.len()
                        )));
                    }
                    if let Some(steer) = steers.remove(&t) {
                        pair(&mut samples, t, ranges, steer, &err)?;
                    } else if scans.insert(t, ranges).is_some() {
                        return Err(err(format!("two /scan messages at t = {:.6} s", secs(t))));
                    }
                } else {
                    let steer = match encoding {
                        LogEncoding::Json => decode::json::<SteerIn>(data).map(|c| c.steer),
                        LogEncoding::Protobuf => {
                            decode::prost_message::<CommandRecord>(data).map(|c| c.steer)
                        }
                    }
                    .map_err(bad)? as f32;
                    if !(-1.0..=1.0).contains(&steer) {
                        return Err(err(format!(
                            "/command at t = {:.6} s has steer {steer}, outside [-1, 1]",
                            secs(t)
                        )));
                    }
                    if let Some(ranges) = scans.remove(&t) {
                        pair(&mut samples, t, ranges, steer, &err)?;
                    } else if steers.insert(t, steer).is_some() {
                        return Err(err(format!(
                            "two /command messages at t = {:.6} s",
                            secs(t)
                        )));
                    }
                }
            }
        }
        Ok(())
    })?;
    let truncation = match end {
        End::Complete => None,
        End::Cut {
            file_len,
            valid_up_to,
            truncated,
            detail,
        } => Some(Truncation {
            file_len,
            valid_up_to,
            truncated,
            detail,
            samples: samples.len(),
        }),
    };
    if let Some(cut) = &truncation
        && (!recover || metadata.is_none() || samples.is_empty())
    {
        let mut message = cut.describe();
        if metadata.is_none() {
            message.push_str(
                "; the cut comes before the bayesteer metadata record: nothing to recover",
            );
        } else if samples.is_empty() {
            message.push_str("; no complete sample before it: nothing to recover");
        } else {
            message.push_str("; read it with recovery (read_dataset_recover) to keep them");
        }
        return Err(err(message));
    }
    let Some(metadata) = metadata else {
        return Err(err(format!(
            "is an MCAP file but not a bayesteer log (no `{METADATA_NAME}` metadata record)"
        )));
    };
    if truncation.is_none() {
        if let Some((&t, _)) = scans.iter().next() {
            return Err(err(format!(
                "{} /scan messages have no /command at the same log time (first at t = {:.6} s)",
                scans.len(),
                secs(t)
            )));
        }
        if let Some((&t, _)) = steers.iter().next() {
            return Err(err(format!(
                "{} /command messages have no /scan at the same log time (first at t = {:.6} s)",
                steers.len(),
                secs(t)
            )));
        }
    }
    if samples.is_empty() {
        return Err(err(
            "has no samples (no /scan with a /command at the same log time)".into(),
        ));
    }
    let n = n_inputs.unwrap_or(0);
    let mut inputs = Vec::with_capacity(samples.len() * n);
    let mut targets = Vec::with_capacity(samples.len());
    for (ranges, steer) in samples.into_values() {
        inputs.extend_from_slice(&ranges);
        targets.push(steer);
    }
    Ok(FileSamples {
        metadata,
        n_inputs: n,
        inputs,
        targets,
        truncation,
    })
}

fn pair(
    samples: &mut BTreeMap<u64, (Vec<f32>, f32)>,
    t: u64,
    ranges: Vec<f32>,
    steer: f32,
    err: &impl Fn(String) -> LogError,
) -> Result<()> {
    if samples.insert(t, (ranges, steer)).is_some() {
        return Err(err(format!(
            "two scan/command pairs at t = {:.6} s",
            t as f64 * 1e-9
        )));
    }
    Ok(())
}
