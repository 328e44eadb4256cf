//! Mutations for the fuzz tests: a valid file damaged by a few edits
//! (bytes overwritten, inserted, cut, the file truncated, hostile snippets
//! spliced in), as proptest strategies. The case count is proptest's
//! (`PROPTEST_CASES`, 256 by default); scripts/fuzz runs 100,000.

use proptest::prelude::*;
use proptest::sample::Index;

/// Snippets that trip parsers: numbers out of range, signs alone, quotes,
/// markup, brackets, control bytes.
pub const HOSTILE: [&[u8]; 16] = [
    b"nan",
    b"-inf",
    b"1e999",
    b"-1e308",
    b"0x",
    b"99999999999999999999999",
    b"-",
    b"\"",
    b"<",
    b"&",
    b"[",
    b"]]",
    b"=",
    b"\0",
    b"\xff\xfe",
    b"0",
];

/// `seed` with one to eight random edits.
pub fn mutated(seed: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(
        (
            0..5u8,
            any::<Index>(),
            any::<u8>(),
            0usize..64,
            0..HOSTILE.len(),
        ),
        1..8,
    )
    .prop_map(move |ops| {
        let mut b = seed.clone();
        for (op, at, byte, len, h) in ops {
            let i = if b.is_empty() { 0 } else { at.index(b.len()) };
            match op {
                0 if !b.is_empty() => b[i] = byte,
                1 => b.insert(i, byte),
                2 => {
                    let end = (i + len).min(b.len());
                    b.drain(i..end);
                }
                3 => b.truncate(i),
                _ => {
                    let end = (i + len % 8).min(b.len());
                    b.splice(i..end, HOSTILE[h].iter().copied());
                }
            }
        }
        b
    })
}

/// Any bytes at all, up to `max` long.
pub fn noise(max: usize) -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(any::<u8>(), 0..max)
}
