//! Reading a drive log (`bayesteer drive`'s `drive.mcap`) into what an
//! animation draws: per logged tick the car's pose (`/tf`), its ranges
//! (`/scan`), the applied steering (`/command`) and the network's
//! statistics and mode (`/uncertainty`), the handovers (`/handover`), the
//! track the drive was on and the sensor's beam bearings (the `bayesteer`
//! metadata record).
//!
//! A log cut off in the middle (a killed drive leaves `drive.mcap.partial`)
//! gives the complete ticks before the cut and says where it was cut
//! ([`DriveTrace::truncation`]); a log that is not a drive log, or holds no
//! complete tick, is an error naming the file.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context as _, Result, bail};
use bayesteer_log::{
    COMMAND, CommandRecord, LogEncoding, LogEnd, LogEvent, LogKind, LogMetadata, METADATA_NAME,
    SCAN, TF, Truncation, decode, partial_path, walk_log,
};
use bayesteer_sim::Track;
use bayesteer_sim::lidar::LidarParams;
use bayesteer_sim::track::catalog::load_track;
use serde::Deserialize;
use serde::de::DeserializeOwned;

use crate::drive::{HANDOVER, HandoverRecord, UNCERTAINTY, UncertaintyRecord};

/// A handover as the animation marks it.
#[derive(Debug, Clone, PartialEq)]
pub struct Handover {
    /// Drive time of the transition, s.
    pub time_s: f64,
    /// Control tick of the transition.
    pub tick: u64,
    /// Whether the safety driver took the wheel (`false`: handed back).
    pub to_manual: bool,
}

/// A drive log's logged ticks, column by column (index `i` is the i-th
/// logged tick, in time order), and what else the animation needs.
#[derive(Debug, Clone)]
pub struct DriveTrace {
    /// The track the drive was on.
    pub track: Track,
    /// How the log names the track (a project track, `torcs:NAME` or a file).
    pub track_name: String,
    /// Bearing of each beam in the car frame, rad, counter-clockwise from
    /// forward (the sensor of the log's metadata).
    pub beam_angles_rad: Vec<f64>,
    /// The trigger's CoV threshold, percent, when the trigger is the
    /// paper's `cov:T`.
    pub cov_threshold: Option<f64>,
    /// Control tick of each logged tick.
    pub tick: Vec<u64>,
    /// Drive time, s.
    pub time_s: Vec<f64>,
    /// x of the car in the track frame, m.
    pub x: Vec<f64>,
    /// y of the car in the track frame, m.
    pub y: Vec<f64>,
    /// Heading of the car, rad, counter-clockwise from +x.
    pub yaw: Vec<f64>,
    /// Ranges of the beams, m (-1: off the track).
    pub ranges: Vec<Vec<f32>>,
    /// Steering applied (the network's or the safety driver's).
    pub steer: Vec<f64>,
    /// Mean of the network's MC steering samples (NaN: not measured).
    pub mean: Vec<f64>,
    /// Their standard deviation (NaN: not measured).
    pub std: Vec<f64>,
    /// Their coefficient of variation, percent (NaN: undefined).
    pub cov: Vec<f64>,
    /// Samples beyond 2 std at the tick.
    pub odd_count: Vec<u32>,
    /// Running total of odd counts.
    pub odd_total: Vec<u64>,
    /// Whether the safety driver had the wheel.
    pub manual: Vec<bool>,
    /// The handovers, in time order.
    pub handovers: Vec<Handover>,
    /// Where the log is cut off, if it is.
    pub truncation: Option<Truncation>,
}

impl DriveTrace {
    /// Logged ticks.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether no tick was logged (never for a trace [`read_trace`] gave).
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Drive time of the first and the last logged tick, s.
    pub fn span_s(&self) -> (f64, f64) {
        (
            self.time_s.first().copied().unwrap_or(0.0),
            self.time_s.last().copied().unwrap_or(0.0),
        )
    }

    /// The last logged tick at or before drive time `t` (the first tick
    /// before the log starts).
    pub fn index_at(&self, t: f64) -> usize {
        self.time_s.partition_point(|&ts| ts <= t).saturating_sub(1)
    }
}

#[derive(Deserialize)]
struct CommandIn {
    tick: u64,
    steer: f64,
}

#[derive(Deserialize)]
struct UncertaintyIn {
    mean: Option<f64>,
    std: Option<f64>,
    cov: Option<f64>,
    odd_count: u32,
    odd_total: u64,
    mode: String,
}

impl From<UncertaintyRecord> for UncertaintyIn {
    fn from(u: UncertaintyRecord) -> Self {
        UncertaintyIn {
            mean: Some(u.mean),
            std: Some(u.std),
            cov: Some(u.cov),
            odd_count: u.odd_count,
            odd_total: u.odd_total,
            mode: u.mode,
        }
    }
}

/// A record of a drive log's own channels, from either encoding.
fn record<J: DeserializeOwned, P: prost::Message + Default + Into<J>>(
    encoding: LogEncoding,
    data: &[u8],
) -> std::result::Result<J, String> {
    match encoding {
        LogEncoding::Json => decode::json(data),
        LogEncoding::Protobuf => decode::prost_message::<P>(data).map(Into::into),
    }
}

impl From<CommandRecord> for CommandIn {
    fn from(c: CommandRecord) -> Self {
        CommandIn {
            tick: c.tick,
            steer: c.steer,
        }
    }
}

/// What one log time has gathered.
#[derive(Default)]
struct Gathered {
    pose: Option<(f64, f64, f64)>,
    ranges: Option<Vec<f32>>,
    command: Option<CommandIn>,
    uncertainty: Option<UncertaintyIn>,
}

#[derive(Deserialize)]
struct JobIn {
    track: String,
}

/// Reads the drive log at `path`.
pub fn read_trace(path: &Path) -> Result<DriveTrace> {
    let shown = path.display();
    if !path.exists() {
        let partial = partial_path(path);
        if partial.exists() {
            bail!(
                "{shown} does not exist, but {} does: the drive did not finish (killed?); \
                 animate that file to see the ticks it holds",
                partial.display()
            );
        }
        let missing = std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("{shown} does not exist"),
        );
        return Err(missing.into());
    }
    if path.is_dir() {
        bail!("{shown} is a folder; give the drive log in it (drive.mcap)");
    }
    let mut metadata: Option<LogMetadata> = None;
    let mut ticks: BTreeMap<u64, Gathered> = BTreeMap::new();
    let mut handovers: Vec<(u64, HandoverRecord)> = Vec::new();
    let not_drive = |what: &str| -> bayesteer_log::LogError {
        bayesteer_log::LogError::Log {
            path: path.to_path_buf(),
            message: format!("is not a drive log: {what}"),
        }
    };
    let end = walk_log(path, |event| {
        match event {
            LogEvent::Metadata { name, map } if name == METADATA_NAME => {
                let m = LogMetadata::from_map(path, map)?;
                if m.kind != LogKind::Drive {
                    return Err(not_drive(&format!(
                        "its kind is `{}` (a dataset from `bayesteer collect`); animate draws \
                         a drive written by `bayesteer drive`",
                        m.kind.as_str()
                    )));
                }
                metadata = Some(m);
            }
            LogEvent::Metadata { .. } => {}
            LogEvent::Message {
                topic,
                schema,
                encoding,
                log_time,
                data,
            } => {
                if metadata.is_none() {
                    return Err(not_drive(&format!(
                        "a message on `{topic}` comes before any `{METADATA_NAME}` metadata \
                         record"
                    )));
                }
                let expected = [
                    (TF.name, TF.schema.name),
                    (SCAN.name, SCAN.schema.name),
                    (COMMAND.name, COMMAND.schema.name),
                    (UNCERTAINTY.name, UNCERTAINTY.schema.name),
                    (HANDOVER.name, HANDOVER.schema.name),
                ];
                let Some(&(_, want)) = expected.iter().find(|(t, _)| *t == topic) else {
                    return Ok(());
                };
                if schema != want {
                    return Err(not_drive(&format!(
                        "topic `{topic}` has schema `{schema}`, not `{want}`"
                    )));
                }
                let bad = |e: String| {
                    not_drive(&format!(
                        "the `{topic}` message at log time {log_time} ns cannot be read: {e}"
                    ))
                };
                let encoding = decode::encoding_of(encoding).map_err(bad)?;
                let g = ticks.entry(log_time);
                match topic {
                    t if t == TF.name => {
                        g.or_default().pose = Some(decode::car_pose(encoding, data).map_err(bad)?);
                    }
                    t if t == SCAN.name => {
                        g.or_default().ranges =
                            Some(decode::scan_ranges(encoding, data).map_err(bad)?);
                    }
                    t if t == COMMAND.name => {
                        g.or_default().command =
                            Some(record::<CommandIn, CommandRecord>(encoding, data).map_err(bad)?);
                    }
                    t if t == UNCERTAINTY.name => {
                        g.or_default().uncertainty = Some(
                            record::<UncertaintyIn, UncertaintyRecord>(encoding, data)
                                .map_err(bad)?,
                        );
                    }
                    _ => {
                        let h = record::<HandoverRecord, HandoverRecord>(encoding, data)
                            .map_err(bad)?;
                        handovers.push((log_time, h));
                    }
                }
            }
        }
        Ok(())
    })
    .with_context(|| format!("reading {shown}"))?;
    let Some(metadata) = metadata else {
        bail!(
            "{shown} is not a drive log: it has no `{METADATA_NAME}` metadata record \
             (it was not written by bayesteer)"
        );
    };
    let mut trace = empty_trace(path, &metadata)?;
    let mut manual = false;
    for (time_ns, g) in ticks {
        let (Some((x, y, yaw)), Some(command)) = (g.pose, g.command) else {
            continue;
        };
        if !(x.is_finite() && y.is_finite() && yaw.is_finite()) {
            bail!("{shown}: the car's pose at log time {time_ns} ns is not finite");
        }
        let nan = f64::NAN;
        let (mean, std, cov, odd_count, odd_total) = match &g.uncertainty {
            Some(u) => {
                manual = u.mode != "autonomous";
                (
                    u.mean.unwrap_or(nan),
                    u.std.unwrap_or(nan),
                    u.cov.unwrap_or(nan),
                    u.odd_count,
                    u.odd_total,
                )
            }
            None => (
                nan,
                nan,
                nan,
                0,
                trace.odd_total.last().copied().unwrap_or(0),
            ),
        };
        trace.tick.push(command.tick);
        trace.time_s.push(time_ns as f64 * 1e-9);
        trace.x.push(x);
        trace.y.push(y);
        trace.yaw.push(yaw);
        trace.ranges.push(g.ranges.unwrap_or_default());
        trace.steer.push(command.steer);
        trace.mean.push(mean);
        trace.std.push(std);
        trace.cov.push(cov);
        trace.odd_count.push(odd_count);
        trace.odd_total.push(odd_total);
        trace.manual.push(manual);
    }
    if trace.is_empty() {
        bail!("{shown} holds no complete logged tick (a pose with its command): nothing to draw");
    }
    trace.handovers = handovers
        .into_iter()
        .map(|(t, h)| Handover {
            time_s: t as f64 * 1e-9,
            tick: h.tick,
            to_manual: h.to != "autonomous",
        })
        .collect();
    if let LogEnd::Cut {
        file_len,
        valid_up_to,
        truncated,
        detail,
    } = end
    {
        trace.truncation = Some(Truncation {
            file_len,
            valid_up_to,
            truncated,
            detail,
            samples: trace.len(),
        });
    }
    Ok(trace)
}

/// A trace with the metadata's track, sensor and trigger and no ticks.
fn empty_trace(path: &Path, m: &LogMetadata) -> Result<DriveTrace> {
    let shown = path.display();
    let track_name = match m.extra.get("job") {
        Some(job) => {
            serde_json::from_str::<JobIn>(job)
                .with_context(|| format!("{shown}: the `job` metadata entry cannot be read"))?
                .track
        }
        None => m.track.clone(),
    };
    let track = load_track(&track_name).with_context(|| {
        format!("{shown} was driven on `{track_name}`, which cannot be loaded here")
    })?;
    let sensor: LidarParams = serde_json::from_value(m.sensor.clone())
        .with_context(|| format!("{shown}: the `sensor` metadata entry cannot be read"))?;
    let cov_threshold = m
        .extra
        .get("trigger")
        .and_then(|t| t.strip_prefix("cov:"))
        .and_then(|v| v.parse::<f64>().ok());
    Ok(DriveTrace {
        track,
        track_name,
        beam_angles_rad: sensor.angles_deg.iter().map(|a| a.to_radians()).collect(),
        cov_threshold,
        tick: Vec::new(),
        time_s: Vec::new(),
        x: Vec::new(),
        y: Vec::new(),
        yaw: Vec::new(),
        ranges: Vec::new(),
        steer: Vec::new(),
        mean: Vec::new(),
        std: Vec::new(),
        cov: Vec::new(),
        odd_count: Vec::new(),
        odd_total: Vec::new(),
        manual: Vec::new(),
        handovers: Vec::new(),
        truncation: None,
    })
}
