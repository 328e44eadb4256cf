//! The error type of bayesteer-log: a log file that cannot be written or
//! read, or a record that cannot be logged, each naming the file or the
//! field at fault.

use std::path::PathBuf;

/// Result alias of bayesteer-log.
pub type Result<T, E = LogError> = std::result::Result<T, E>;

/// Everything that can go wrong writing or reading a log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A log or dataset file is malformed, truncated or not ours, or cannot
    /// be written.
    #[error("{path}: {message}")]
    Log {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A record, a writer setting or an argument is out of range.
    #[error("invalid {what}: {message}")]
    InvalidParam {
        /// The field or argument, e.g. `TickRecord.ranges`.
        what: String,
        /// Why it is wrong.
        message: String,
    },
}

impl LogError {
    /// A [`LogError::InvalidParam`] for `what`.
    pub fn param(what: impl Into<String>, message: impl Into<String>) -> Self {
        LogError::InvalidParam {
            what: what.into(),
            message: message.into(),
        }
    }
}
