//! # bayesteer-log
//!
//! MCAP logs with Foxglove schemas, in protobuf (the default) or JSON:
//! datasets and drive logs, and the dataset reader. The crate knows records, not the rules
//! that make them: it depends on no other bayesteer crate, and the records
//! in the supervisor's language (uncertainty, handovers) are defined and
//! registered by the code that writes them, through
//! [`LogWriter::write_message`] with their own [`Topic`].
//!
//! `bayesteer collect` writes a *dataset* log, `bayesteer drive` a *drive*
//! log; both are MCAP files (LZ4-compressed chunks, indexed, with a summary)
//! that Foxglove opens and any MCAP reader reads. A log's channels all have
//! one [`LogEncoding`]: `protobuf` (schema encoding `protobuf`, Foxglove's
//! official descriptors for its types, [`encoding::descriptor_set`] for
//! ours; the compact one, see the README for measured sizes) or `json`
//! (schema encoding `jsonschema`). The readers ([`read_dataset`],
//! [`decode`]) read both. Log times are simulated time in ns since the
//! start of the run, and message timestamps are the same time as
//! `{sec, nsec}`.
//!
//! # Topics
//!
//! | topic | schema | when | content |
//! |---|---|---|---|
//! | `/scan` | `foxglove.LaserScan` | every logged tick | the sensor's ranges in beam order, frame `car`, `start_angle` / `end_angle` the first and last beam |
//! | `/tf` | `foxglove.FrameTransform` | every logged tick | pose of `car` in `track` (z = 0, yaw about +z) |
//! | `/command` | `bayesteer.Command` | every logged tick | the driver's command and the state it saw ([`CommandRecord`]) |
//! | `/rays` | `foxglove.SceneUpdate` | every [`LogParams::rays_every`] ticks | the beams as line segments in frame `car` (Foxglove draws `/scan` at equal spacing, SCR's beams are not) |
//! | `/track` | `foxglove.SceneUpdate` | once, t = 0 | the track's lines ([`TrackLine`]) in frame `track` |
//! | `/log` | `foxglove.Log` | events | text, e.g. each handover |
//!
//! A drive log adds `/uncertainty` (`bayesteer.Uncertainty`) and
//! `/handover` (`bayesteer.Handover`); the `bayesteer` crate's drive owns
//! those records and their schemas.
//!
//! `/scan`, `/tf` and `/command` of one tick share its log time; that is
//! how the dataset reader pairs a scan with its steering.
//!
//! # Metadata
//!
//! One MCAP metadata record named `bayesteer` ([`LogMetadata`]): `format`,
//! `kind` (`dataset` or `drive`), `sensor` (JSON), `car` (JSON), `track`,
//! `seed`, `program_version`, and free-form extras (`speeds`, `driver`, ...).
//!
//! # Safety of files
//!
//! [`LogWriter`] writes `<path>.partial` and renames it to `<path>` in
//! [`LogWriter::finish`]: a file at `<path>` is always complete. It refuses
//! to overwrite `<path>` unless forced. [`read_dataset`] reports a cut-off
//! file with the byte of the cut and the complete samples before it;
//! [`read_dataset_recover`] keeps those samples.

mod channels;
mod chunk_check;
mod dataset;
pub mod decode;
pub mod encoding;
pub mod error;
pub mod foxglove;
mod foxglove_proto;
mod metadata;
mod reader;
mod recover;
mod scene;
pub mod schemas;
mod validate;
mod writer;

pub use channels::{
    CAR_FRAME, COMMAND, COMMAND_FIELDS, CommandRecord, LOG, RAYS, SCAN, TF, TRACK, TRACK_FRAME,
    Topic,
};
pub use dataset::{Dataset, FileRows, read_dataset};
pub use encoding::{LogEncoding, LogMessage, ProtoField, ProtoType};
pub use error::{LogError, Result};
pub use metadata::{FORMAT, LogKind, LogMetadata, METADATA_NAME};
pub use reader::{End as LogEnd, Event as LogEvent, walk as walk_log};
pub use recover::{Truncation, read_dataset_recover};
pub use scene::TrackLine;
pub use schemas::{ProtoSchema, SchemaDef};
pub use validate::schema_violations;
pub use writer::{LogParams, LogSummary, LogWriter, TickRecord, partial_path};
