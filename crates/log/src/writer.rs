//! [`LogWriter`]: writes a dataset or drive log as MCAP, safely.
//!
//! The log is written to `<path>.partial` and renamed to `<path>` only by
//! [`LogWriter::finish`], so a file at `<path>` is always complete. Dropping
//! the writer without `finish` (an error, a panic) leaves the `.partial`
//! as a killed process would: cut off after the last flushed chunk, readable
//! by [`crate::read_dataset_recover`].
//!
//! Per tick the writer serialises into one reused buffer: in JSON a tick
//! costs no allocation beyond the MCAP message index; in protobuf each
//! Foxglove message is first built as the `foxglove` crate's owned type (its
//! frame names and the scan's ranges copied: a few small allocations).

use std::ffi::OsString;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};

use crate::channels::{self, CommandRecord, Topic};
use crate::encoding::{LogEncoding, LogMessage};
use crate::error::{LogError, Result};
use crate::foxglove::{
    Color, FrameTransform, LaserScan, LinePrimitive, LineType, Log, LogLevel, Point3, Pose,
    Quaternion, SceneEntity, SceneUpdate, Time, Vector3,
};
use crate::metadata::{LogMetadata, METADATA_NAME};
use crate::scene::{TrackLine, with_track_scene};

/// The MCAP header's `library` field. The writer was part of bayesteer-sim
/// when the log format was fixed; the name stays so that a log is byte for
/// byte what it was (same seed, same bytes).
const LIBRARY: &str = concat!("bayesteer-sim/", env!("CARGO_PKG_VERSION"));

/// How a log is written.
#[derive(Debug, Clone, PartialEq)]
pub struct LogParams {
    /// Target size of an MCAP chunk, bytes. A killed writer loses at most
    /// the chunk being written; smaller chunks lose less and index more.
    pub chunk_size: u64,
    /// Write the beams as `/rays` line segments every this many ticks
    /// (0: never). Foxglove draws `/scan` at equally spaced bearings, which
    /// SCR's beams are not; `/rays` shows them where they are.
    pub rays_every: u32,
    /// Size of the file buffer, bytes.
    pub buffer_bytes: usize,
    /// Compress chunks with LZ4 (JSON shrinks several times; Foxglove and
    /// the Python `mcap` reader read it).
    pub compress: bool,
    /// How messages are encoded: protobuf (compact, the default) or JSON.
    pub encoding: LogEncoding,
}

impl Default for LogParams {
    fn default() -> Self {
        LogParams {
            chunk_size: 256 * 1024,
            rays_every: 10,
            buffer_bytes: 1 << 20,
            compress: true,
            encoding: LogEncoding::default(),
        }
    }
}

/// Everything logged at one control tick: `/scan`, `/tf`, `/command` (and
/// `/rays` every [`LogParams::rays_every`] ticks), all at `time_ns`.
#[derive(Debug, Clone, Copy)]
pub struct TickRecord<'a> {
    /// Simulated time, ns. Must increase from tick to tick: a dataset pairs
    /// a scan with the command of the same log time.
    pub time_ns: u64,
    /// x of the car's centre in the track frame, m.
    pub x: f64,
    /// y of the car's centre in the track frame, m.
    pub y: f64,
    /// Heading of the car, rad, counter-clockwise from +x.
    pub yaw: f64,
    /// Bearing of each beam in the car frame, rad, counter-clockwise from
    /// forward.
    pub beam_angles: &'a [f32],
    /// Range of each beam, m (-1 when off the track, as SCR does).
    pub ranges: &'a [f32],
    /// What the driver commanded.
    pub command: &'a CommandRecord,
}

/// What [`LogWriter::finish`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct LogSummary {
    /// The finished file.
    pub path: PathBuf,
    /// Ticks written.
    pub ticks: u64,
    /// Messages written, on all channels.
    pub messages: u64,
}

/// Writes one MCAP log; see the [module](super) docs for topics and
/// metadata.
pub struct LogWriter {
    path: PathBuf,
    partial: PathBuf,
    force: bool,
    params: LogParams,
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    channels: Vec<(Topic, u16)>,
    buf: Vec<u8>,
    points: Vec<Point3>,
    sequence: u32,
    last_tick_ns: Option<u64>,
    ticks: u64,
}

/// `<path>.partial`: where a log is written until it is finished.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name: OsString = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

impl LogWriter {
    /// Starts a log at `path` (written to `<path>.partial` until
    /// [`finish`](Self::finish)) with its metadata record. An existing
    /// `path`, or a `<path>.partial` left by an unfinished run, is an error
    /// unless `force`.
    pub fn create(
        path: &Path,
        metadata: &LogMetadata,
        force: bool,
        params: &LogParams,
    ) -> Result<Self> {
        let err = |message: String| LogError::Log {
            path: path.to_path_buf(),
            message,
        };
        if params.chunk_size == 0 || params.buffer_bytes == 0 {
            return Err(LogError::param(
                "LogParams",
                "chunk_size and buffer_bytes must be positive",
            ));
        }
        if path.is_dir() {
            return Err(err("is a folder, not a file name".into()));
        }
        if path.exists() && !force {
            return Err(err(
                "already exists; refusing to overwrite it (use force / --force)".into(),
            ));
        }
        let map = metadata.to_map()?;
        let partial = partial_path(path);
        if partial.exists() && !force {
            return Err(err(format!(
                "{} is left from an unfinished run (its complete samples can be recovered); \
                 refusing to overwrite it (use force / --force)",
                partial.display()
            )));
        }
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if !parent.is_dir() {
            return Err(err(format!("folder {} does not exist", parent.display())));
        }
        let file = File::create(&partial).map_err(|e| {
            err(format!(
                "cannot create {}: {e} (is the folder writable?)",
                partial.display()
            ))
        })?;
        let options = mcap::WriteOptions::new()
            .compression(params.compress.then_some(mcap::Compression::Lz4))
            .profile("")
            .library(LIBRARY)
            .chunk_size(Some(params.chunk_size));
        let mcap = options
            .create(BufWriter::with_capacity(params.buffer_bytes, file))
            .map_err(|e| mcap_error(&partial, e))?;
        let mut writer = LogWriter {
            path: path.to_path_buf(),
            partial,
            force,
            params: params.clone(),
            mcap: Some(mcap),
            channels: Vec::with_capacity(8),
            buf: Vec::with_capacity(4096),
            points: Vec::new(),
            sequence: 0,
            last_tick_ns: None,
            ticks: 0,
        };
        let record = Metadata {
            name: METADATA_NAME.into(),
            metadata: map,
        };
        if let Some(mcap) = writer.mcap.as_mut() {
            mcap.write_metadata(&record)
                .map_err(|e| mcap_error(&writer.partial, e))?;
        }
        Ok(writer)
    }

    /// The final path of the log.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where the log is written until finished (`<path>.partial`).
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Writes the track's lines to `/track` at t = 0.
    pub fn write_track(&mut self, lines: &[TrackLine]) -> Result<()> {
        with_track_scene(lines, |scene| self.write_message(channels::TRACK, 0, scene))
    }

    /// Writes one tick: `/scan`, `/tf`, `/command` (and `/rays` every
    /// [`LogParams::rays_every`] ticks).
    pub fn write_tick(&mut self, tick: &TickRecord<'_>) -> Result<()> {
        let n = tick.ranges.len();
        if n == 0 || n != tick.beam_angles.len() {
            return Err(LogError::param(
                "TickRecord.ranges",
                format!(
                    "{n} ranges for {} beam angles (need as many, at least one)",
                    tick.beam_angles.len()
                ),
            ));
        }
        if let Some(i) = tick.ranges.iter().position(|r| !r.is_finite()) {
            return Err(LogError::param(
                "TickRecord.ranges",
                format!("range {i} is {} (must be finite)", tick.ranges[i]),
            ));
        }
        if let Some((name, v, allowed)) = tick.command.first_invalid() {
            return Err(LogError::param(
                format!("CommandRecord.{name}"),
                format!("{v} at tick {} (must be {allowed})", tick.command.tick),
            ));
        }
        let (x, y, yaw) = (tick.x, tick.y, tick.yaw);
        if !(x.is_finite() && y.is_finite() && yaw.is_finite()) {
            return Err(LogError::param(
                "TickRecord pose",
                format!("x = {x}, y = {y}, yaw = {yaw} is not finite"),
            ));
        }
        if let Some(last) = self.last_tick_ns
            && tick.time_ns <= last
        {
            return Err(LogError::param(
                "TickRecord.time_ns",
                format!(
                    "{} ns is not after the previous tick's {last} ns",
                    tick.time_ns
                ),
            ));
        }
        let t = tick.time_ns;
        let timestamp = Time::from_nanos(t);
        let scan = LaserScan {
            timestamp,
            frame_id: channels::CAR_FRAME,
            pose: Pose::IDENTITY,
            start_angle: f64::from(tick.beam_angles[0]),
            end_angle: f64::from(tick.beam_angles[n - 1]),
            ranges: tick.ranges,
            intensities: &[],
        };
        self.write_message(channels::SCAN, t, &scan)?;
        let tf = FrameTransform {
            timestamp,
            parent_frame_id: channels::TRACK_FRAME,
            child_frame_id: channels::CAR_FRAME,
            translation: Vector3 { x, y, z: 0.0 },
            rotation: Quaternion::from_yaw(yaw),
        };
        self.write_message(channels::TF, t, &tf)?;
        self.write_message(channels::COMMAND, t, tick.command)?;
        let every = u64::from(self.params.rays_every);
        if every > 0 && self.ticks.is_multiple_of(every) {
            self.write_rays(t, tick.beam_angles, tick.ranges)?;
        }
        self.last_tick_ns = Some(t);
        self.ticks += 1;
        Ok(())
    }

    /// Writes a text message to `/log`.
    pub fn write_log(
        &mut self,
        time_ns: u64,
        level: LogLevel,
        name: &str,
        message: &str,
    ) -> Result<()> {
        let log = Log {
            timestamp: Time::from_nanos(time_ns),
            level,
            message,
            name,
            file: "",
            line: 0,
        };
        self.write_message(channels::LOG, time_ns, &log)
    }

    /// Writes a message on `topic` at `time_ns`, in the log's
    /// [`LogParams::encoding`]: the channel (and its schema) is registered
    /// on first use, so a caller adds a channel of its own by naming a
    /// [`Topic`] with its [`SchemaDef`](crate::SchemaDef). The message must
    /// follow the topic's schema; a topic name is registered once, with the
    /// schema it first came with.
    pub fn write_message<T: LogMessage + ?Sized>(
        &mut self,
        topic: Topic,
        time_ns: u64,
        message: &T,
    ) -> Result<()> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let encoded = match self.params.encoding {
            LogEncoding::Json => {
                serde_json::to_writer(&mut buf, message).map_err(|e| e.to_string())
            }
            LogEncoding::Protobuf => message.encode_protobuf(&mut buf).map_err(|e| e.to_string()),
        };
        let res = encoded
            .map_err(|e| LogError::Log {
                path: self.partial.clone(),
                message: format!("cannot encode a {} message: {e}", topic.name),
            })
            .and_then(|()| self.write_raw(topic, time_ns, &buf));
        self.buf = buf;
        res
    }

    /// Finishes the log (summary, index, footer), syncs it to disk and
    /// renames `<path>.partial` to `<path>`.
    pub fn finish(mut self) -> Result<LogSummary> {
        let partial = self.partial.clone();
        let mut mcap = self.mcap.take().ok_or_else(|| failed(&partial))?;
        let summary = mcap.finish().map_err(|e| mcap_error(&partial, e))?;
        let file = mcap
            .into_inner()
            .into_inner()
            .map_err(|e| io_error(&partial, e.into_error()))?;
        file.sync_all().map_err(|e| io_error(&partial, e))?;
        drop(file);
        if !self.force && self.path.exists() {
            return Err(LogError::Log {
                path: self.path.clone(),
                message: format!(
                    "appeared while the log was written; refusing to overwrite it (left {})",
                    partial.display()
                ),
            });
        }
        std::fs::rename(&partial, &self.path).map_err(|e| LogError::Log {
            path: self.path.clone(),
            message: format!("cannot rename {} to it: {e}", partial.display()),
        })?;
        Ok(LogSummary {
            path: self.path.clone(),
            ticks: self.ticks,
            messages: summary.stats.map_or(0, |s| s.message_count),
        })
    }

    fn write_rays(&mut self, t: u64, angles: &[f32], ranges: &[f32]) -> Result<()> {
        let mut points = std::mem::take(&mut self.points);
        points.clear();
        let origin = Point3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        };
        for (&a, &r) in angles.iter().zip(ranges) {
            if r >= 0.0 {
                let (s, c) = f64::from(a).sin_cos();
                let r = f64::from(r);
                points.push(origin);
                points.push(Point3 {
                    x: r * c,
                    y: r * s,
                    z: 0.0,
                });
            }
        }
        let lines = [LinePrimitive {
            kind: LineType::LineList,
            pose: Pose::IDENTITY,
            thickness: 0.05,
            scale_invariant: false,
            points: &points,
            color: Color {
                r: 0.2,
                g: 0.9,
                b: 0.3,
                a: 0.6,
            },
            colors: &[],
            indices: &[],
        }];
        let entities = [SceneEntity {
            timestamp: Time::from_nanos(t),
            frame_id: channels::CAR_FRAME,
            id: "rays",
            lifetime: Time::default(),
            frame_locked: true,
            metadata: &[],
            arrows: [],
            cubes: [],
            spheres: [],
            cylinders: [],
            lines: &lines,
            triangles: [],
            texts: [],
            models: [],
        }];
        let res = self.write_message(
            channels::RAYS,
            t,
            &SceneUpdate {
                deletions: [],
                entities: &entities,
            },
        );
        self.points = points;
        res
    }

    fn write_raw(&mut self, topic: Topic, time_ns: u64, data: &[u8]) -> Result<()> {
        let channel_id = self.channel(topic)?;
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let Some(mcap) = self.mcap.as_mut() else {
            return Err(failed(&self.partial));
        };
        mcap.write_to_known_channel(&header, data)
            .map_err(|e| mcap_error(&self.partial, e))
    }

    fn channel(&mut self, topic: Topic) -> Result<u16> {
        if let Some(&(known, id)) = self.channels.iter().find(|(t, _)| t.name == topic.name) {
            if known.schema.name != topic.schema.name {
                return Err(LogError::param(
                    format!("topic {}", topic.name),
                    format!(
                        "already written with schema {}, not {}",
                        known.schema.name, topic.schema.name
                    ),
                ));
            }
            return Ok(id);
        }
        let Some(mcap) = self.mcap.as_mut() else {
            return Err(failed(&self.partial));
        };
        let partial = &self.partial;
        let encoding = self.params.encoding;
        let schema = mcap
            .add_schema(
                topic.schema.name,
                encoding.schema_encoding(),
                &topic.schema.data(encoding),
            )
            .map_err(|e| mcap_error(partial, e))?;
        let id = mcap
            .add_channel(
                schema,
                topic.name,
                encoding.message_encoding(),
                &Default::default(),
            )
            .map_err(|e| mcap_error(partial, e))?;
        self.channels.push((topic, id));
        Ok(id)
    }
}

impl Drop for LogWriter {
    /// Leaves the `.partial` as it is on disk plus the buffered bytes,
    /// without a summary: an unfinished log must not look finished.
    fn drop(&mut self) {
        if let Some(mcap) = self.mcap.take() {
            let mut inner = mcap.into_inner();
            let _ = inner.flush();
        }
    }
}

fn failed(partial: &Path) -> LogError {
    LogError::Log {
        path: partial.to_path_buf(),
        message: "the log writer was already finished or failed".into(),
    }
}

fn io_error(partial: &Path, e: std::io::Error) -> LogError {
    LogError::Log {
        path: partial.to_path_buf(),
        message: format!("writing the log failed: {e}"),
    }
}

fn mcap_error(partial: &Path, e: mcap::McapError) -> LogError {
    let message = match e {
        mcap::McapError::Io(io) => format!("writing the log failed: {io}"),
        other => format!("writing the log failed: {other}"),
    };
    LogError::Log {
        path: partial.to_path_buf(),
        message,
    }
}
