//! A bounded look at a chunk before the mcap crate reads it: the mcap
//! crate's chunk reader reserves memory for a record as long as the
//! record's own length field says, before it checks that length against
//! the chunk, so one damaged length in a chunk made the reader ask for
//! 2^58 bytes and abort the process (found by the log fuzzing). Here the
//! chunk's content is decompressed into at most its declared size (itself
//! bounded by the compressed size), and every record's length is checked
//! against what is left of the chunk, so only a chunk whose records fit is
//! handed on.

use std::io::Read;

use mcap::records::ChunkHeader;

/// LZ4 expands at most about 255 times; a larger claim is damage.
const LZ4_MAX_RATIO: u64 = 255;
/// Slack for frame headers and tiny chunks, bytes.
const SLACK_BYTES: u64 = 1024;
/// An opcode byte and a u64 length precede every record.
const RECORD_PREFIX: usize = 9;

/// Checks that the chunk's records fit in it; the error says why not.
pub(crate) fn check_chunk(header: &ChunkHeader, data: &[u8]) -> Result<(), String> {
    let compressed = data.len() as u64;
    let declared = header.uncompressed_size;
    let content = match header.compression.as_str() {
        "" => {
            if declared != compressed {
                return Err(format!(
                    "uncompressed chunk declares {declared} bytes but holds {compressed}"
                ));
            }
            std::borrow::Cow::Borrowed(data)
        }
        "lz4" => {
            if declared > compressed * LZ4_MAX_RATIO + SLACK_BYTES {
                return Err(format!(
                    "chunk declares {declared} uncompressed bytes from {compressed} compressed"
                ));
            }
            let decoder = lz4::Decoder::new(data).map_err(|e| format!("bad lz4 chunk: {e}"))?;
            let mut out = Vec::with_capacity(declared as usize);
            decoder
                .take(declared)
                .read_to_end(&mut out)
                .map_err(|e| format!("bad lz4 chunk: {e}"))?;
            std::borrow::Cow::Owned(out)
        }
        other => return Err(format!("chunk compressed with `{other}`")),
    };
    let mut off = 0;
    while off < content.len() {
        let left = content.len() - off;
        if left < RECORD_PREFIX {
            return Err(format!("{left} stray bytes at the end of a chunk"));
        }
        let mut len = [0u8; 8];
        len.copy_from_slice(&content[off + 1..off + RECORD_PREFIX]);
        let len = u64::from_le_bytes(len);
        let room = (left - RECORD_PREFIX) as u64;
        if len > room {
            return Err(format!(
                "a record in a chunk claims {len} bytes, {room} are left"
            ));
        }
        off += RECORD_PREFIX + len as usize;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(compression: &str, uncompressed_size: u64, compressed_size: u64) -> ChunkHeader {
        ChunkHeader {
            message_start_time: 0,
            message_end_time: 0,
            uncompressed_size,
            uncompressed_crc: 0,
            compression: compression.to_string(),
            compressed_size,
        }
    }

    /// One record: opcode 0x05 (message), `len` claimed, `body` given.
    fn record(len: u64, body: &[u8]) -> Vec<u8> {
        let mut r = vec![0x05];
        r.extend_from_slice(&len.to_le_bytes());
        r.extend_from_slice(body);
        r
    }

    #[test]
    fn records_that_fit_pass_and_a_huge_length_is_refused() {
        let ok = [record(3, b"abc"), record(0, b"")].concat();
        assert!(check_chunk(&header("", ok.len() as u64, ok.len() as u64), &ok).is_ok());
        let bad = record(1 << 58, b"abc");
        let e = check_chunk(&header("", bad.len() as u64, bad.len() as u64), &bad).unwrap_err();
        assert!(e.contains("claims"), "{e}");
    }

    #[test]
    fn declared_sizes_that_cannot_be_are_refused() {
        let data = record(3, b"abc");
        let e = check_chunk(&header("", 999, data.len() as u64), &data).unwrap_err();
        assert!(e.contains("declares"), "{e}");
        let e = check_chunk(&header("lz4", u64::MAX, 12), &data).unwrap_err();
        assert!(e.contains("declares"), "{e}");
        assert!(check_chunk(&header("zstd", 12, 12), &data).is_err());
    }
}
