//! The error type of bayesteer-sim: every way user input can be wrong, each
//! naming the file, segment or parameter at fault.

use std::path::PathBuf;

/// Result alias of bayesteer-sim.
pub type Result<T, E = SimError> = std::result::Result<T, E>;

/// Everything that can go wrong in the simulator crate.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A track file or track description is malformed or geometrically wrong.
    #[error("{origin}: {message}")]
    Track {
        /// The file (or track name) the problem is in.
        origin: String,
        /// What is wrong, naming the segment where there is one.
        message: String,
    },
    /// No track of that name exists.
    #[error("track not found: {name} ({hint})")]
    TrackNotFound {
        /// The name that was asked for.
        name: String,
        /// Where it was looked for.
        hint: String,
    },
    /// A parameter (of the car, the LIDAR, a driver, the world) is out of range.
    #[error("invalid {what}: {message}")]
    InvalidParam {
        /// The parameter, e.g. `CarParams.mass`.
        what: String,
        /// Why it is wrong.
        message: String,
    },
    /// An action is out of range or not finite.
    #[error("invalid action: {0}")]
    InvalidAction(String),
}

impl SimError {
    /// A [`SimError::Track`] for `origin`.
    pub fn track(origin: impl Into<String>, message: impl Into<String>) -> Self {
        SimError::Track {
            origin: origin.into(),
            message: message.into(),
        }
    }

    /// A [`SimError::InvalidParam`] for parameter `what`.
    pub fn param(what: impl Into<String>, message: impl Into<String>) -> Self {
        SimError::InvalidParam {
            what: what.into(),
            message: message.into(),
        }
    }
}
