//! Recovery of cut-off dataset logs: what a killed `collect` left behind.
//!
//! The writer flushes whole MCAP chunks, so a killed writer leaves a file
//! that holds complete chunks followed by a partial one (and no summary or
//! end magic). [`read_dataset_recover`] keeps every sample in the complete
//! records before the cut and says where the cut is; a file with no
//! complete sample (or cut before its metadata) is still an error.

use std::path::PathBuf;

use crate::dataset::{Dataset, read};
use crate::error::Result;

/// Where and why a log stops being readable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Truncation {
    /// Size of the file, bytes.
    pub file_len: u64,
    /// Bytes from the start of the file that hold complete records; the
    /// record starting there is incomplete or damaged.
    pub valid_up_to: u64,
    /// `true` if the file is cut off (it lacks the MCAP end magic, as a
    /// killed writer leaves it), `false` if it is complete but damaged.
    pub truncated: bool,
    /// What the MCAP reader reported at the cut.
    pub detail: String,
    /// Complete samples (scan and command pairs) before the cut.
    pub samples: usize,
}

impl Truncation {
    /// A one-line description for error messages and reports.
    pub fn describe(&self) -> String {
        let what = if self.truncated {
            format!(
                "truncated: the file ends at byte {} inside a record that starts at byte {} \
                 (the writer was probably killed)",
                self.file_len, self.valid_up_to
            )
        } else {
            format!(
                "damaged: the record at byte {} of {} cannot be read",
                self.valid_up_to, self.file_len
            )
        };
        format!(
            "{what} [{}]; {} complete samples before it",
            self.detail, self.samples
        )
    }
}

/// Like [`crate::read_dataset`], but a file cut off in the middle (or
/// damaged after its start) contributes the complete samples before the
/// cut instead of failing; [`crate::FileRows::truncation`] says where each
/// was cut. Still an error: a file that is not a dataset, disagrees on the
/// sensor, or has no complete sample.
pub fn read_dataset_recover(paths: &[PathBuf]) -> Result<Dataset> {
    read(paths, true)
}
