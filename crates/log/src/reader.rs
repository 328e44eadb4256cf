//! A linear walk over an MCAP file that knows where it is: every record
//! is handed over with the byte offset after it, so a file cut off in the
//! middle (a killed writer) is reported with the byte where the last
//! complete record ends.
//!
//! Public as [`crate::walk_log`] for readers of other kinds of log (the
//! `bayesteer` crate's drive log reader); datasets use it through
//! [`crate::read_dataset`].
//!
//! Built on the mcap crate's sans-io [`LinearReader`] (chunks emitted whole
//! and read with [`mcap::read::ChunkReader`], which checks their CRC; the
//! data and summary section CRCs are checked too). Any byte sequence gives
//! either records or an error, never a panic.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::error::{LogError, Result};

/// One thing found in the file.
pub enum Event<'a> {
    /// A metadata record.
    Metadata {
        /// Its name.
        name: &'a str,
        /// Its entries.
        map: &'a BTreeMap<String, String>,
    },
    /// A message.
    Message {
        /// Topic of its channel.
        topic: &'a str,
        /// Schema name of its channel (`""` without schema).
        schema: &'a str,
        /// Message encoding of its channel (`json`, `protobuf`, ...).
        encoding: &'a str,
        /// Log time, ns.
        log_time: u64,
        /// The message bytes.
        data: &'a [u8],
    },
}

/// How the walk ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum End {
    /// Read to the end magic; all CRCs matched.
    Complete,
    /// The file stops being readable at `valid_up_to`.
    Cut {
        /// Size of the file, bytes.
        file_len: u64,
        /// Bytes from the start that hold complete records.
        valid_up_to: u64,
        /// Whether the file looks cut off (no end magic) rather than damaged.
        truncated: bool,
        /// What the MCAP reader said.
        detail: String,
    },
}

#[derive(Default)]
struct Channels {
    schemas: HashMap<u16, String>,
    /// channel id -> (topic, schema name, message encoding)
    channels: HashMap<u16, (String, String, String)>,
}

impl Channels {
    fn take(&mut self, record: &Record<'_>) {
        match record {
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name.clone());
            }
            Record::Channel(c) => {
                let schema = self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                self.channels
                    .insert(c.id, (c.topic.clone(), schema, c.message_encoding.clone()));
            }
            _ => {}
        }
    }
}

/// Walks the MCAP file at `path`, calling `visit` for each metadata record
/// and message in file order. Errors from `visit` stop the walk and are
/// returned; damage to the file ends it with [`End::Cut`].
pub fn walk(path: &Path, mut visit: impl FnMut(Event<'_>) -> Result<()>) -> Result<End> {
    let io = |e: std::io::Error| LogError::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let mut file = File::open(path).map_err(io)?;
    let file_len = file.metadata().map_err(io)?.len();
    let mut head = [0u8; 8];
    let got = read_up_to(&mut file, &mut head).map_err(io)?;
    if head[..got] != mcap::MAGIC[..got] || got == 0 {
        return Err(LogError::Log {
            path: path.to_path_buf(),
            message: if got == 0 {
                "is empty (0 bytes), not an MCAP file".into()
            } else {
                "is not an MCAP file (it does not start with the MCAP magic bytes)".into()
            },
        });
    }
    let ends_with_magic = file_len >= 16 && {
        let mut tail = [0u8; 8];
        file.seek(SeekFrom::End(-8)).map_err(io)?;
        file.read_exact(&mut tail).map_err(io)?;
        tail == mcap::MAGIC
    };
    if got < 8 {
        return Ok(cut(
            file_len,
            0,
            !ends_with_magic,
            "file ends inside the magic",
        ));
    }
    file.seek(SeekFrom::Start(0)).map_err(io)?;

    let limit = usize::try_from(file_len).unwrap_or(usize::MAX);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_check_finishes_after_end_magic(true)
            .with_record_length_limit(limit),
    );
    let mut pos: u64 = 8;
    let mut channels = Channels::default();
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(n)) => {
                let buf = reader.insert(n);
                let got = read_up_to(&mut file, buf).map_err(io)?;
                reader.notify_read(got);
            }
            Ok(LinearReadEvent::Record { data, opcode }) => {
                let end = pos + 9 + data.len() as u64;
                let record = match mcap::parse_record(opcode, data) {
                    Ok(r) => r,
                    Err(e) => return Ok(cut(file_len, pos, !ends_with_magic, &e.to_string())),
                };
                if let Err(detail) = take_record(record, &mut channels, &mut visit)? {
                    return Ok(cut(file_len, pos, !ends_with_magic, &detail));
                }
                pos = end;
            }
            Err(e) => return Ok(cut(file_len, pos, !ends_with_magic, &e.to_string())),
        }
    }
    Ok(End::Complete)
}

fn cut(file_len: u64, valid_up_to: u64, truncated: bool, detail: &str) -> End {
    End::Cut {
        file_len,
        valid_up_to,
        truncated,
        detail: detail.to_string(),
    }
}

/// Hands one top-level record to `visit`; the inner `Err` is damage in
/// the record (a bad chunk), the outer one an error of `visit`.
fn take_record(
    record: Record<'_>,
    channels: &mut Channels,
    visit: &mut impl FnMut(Event<'_>) -> Result<()>,
) -> Result<std::result::Result<(), String>> {
    match record {
        Record::Chunk { header, data } => {
            // This build reads uncompressed and LZ4 chunks (what we write).
            if !matches!(header.compression.as_str(), "" | "lz4") {
                return Ok(Err(format!(
                    "chunk compressed with `{}`, which this build cannot read",
                    header.compression
                )));
            }
            // The mcap crate trusts a record's length before it checks it
            // (chunk_check.rs): look first.
            if let Err(detail) = crate::chunk_check::check_chunk(&header, &data) {
                return Ok(Err(format!("bad chunk: {detail}")));
            }
            let inner = match mcap::read::ChunkReader::new(header, &data) {
                Ok(r) => r,
                Err(e) => return Ok(Err(e.to_string())),
            };
            for rec in inner {
                match rec {
                    Ok(rec) => {
                        if let Err(detail) = take_record(rec, channels, visit)? {
                            return Ok(Err(detail));
                        }
                    }
                    Err(e) => return Ok(Err(format!("bad chunk: {e}"))),
                }
            }
        }
        Record::Message { header, data } => {
            let Some((topic, schema, encoding)) = channels.channels.get(&header.channel_id) else {
                return Ok(Err(format!(
                    "message {} on unknown channel {}",
                    header.sequence, header.channel_id
                )));
            };
            visit(Event::Message {
                topic,
                schema,
                encoding,
                log_time: header.log_time,
                data: &data,
            })?;
        }
        Record::Metadata(m) => visit(Event::Metadata {
            name: &m.name,
            map: &m.metadata,
        })?,
        other => channels.take(&other),
    }
    Ok(Ok(()))
}

/// Reads until `buf` is full or the file ends; returns the bytes read.
fn read_up_to(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match file.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}
