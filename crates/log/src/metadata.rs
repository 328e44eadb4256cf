//! The `bayesteer` MCAP metadata record: what a log is and how it was made.
//!
//! Every log holds one metadata record named [`METADATA_NAME`], written
//! before the first message, with string values:
//!
//! | key | value |
//! |---|---|
//! | `format` | [`FORMAT`] (the layout of the log, bumped on incompatible change) |
//! | `kind` | `dataset` (from `collect`) or `drive` (from `drive`) |
//! | `sensor` | the sensor configuration, JSON |
//! | `car` | the car parameters, JSON |
//! | `track` | the track's name |
//! | `seed` | the run's seed, decimal |
//! | `program_version` | version of the program that wrote it |
//! | anything else | free-form extras, e.g. `speeds`, `driver` |

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{LogError, Result};

/// Name of the metadata record.
pub const METADATA_NAME: &str = "bayesteer";
/// Value of the `format` key this version writes and reads.
pub const FORMAT: &str = "bayesteer-log/1";

/// Keys the [`LogMetadata`] fields own; extras may not use them.
const RESERVED: [&str; 7] = [
    "format",
    "kind",
    "sensor",
    "car",
    "track",
    "seed",
    "program_version",
];

/// What a log holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogKind {
    /// Expert driving recorded for training (`bayesteer collect`).
    Dataset,
    /// A supervised drive of a model (`bayesteer drive`).
    Drive,
}

impl LogKind {
    /// The string stored under `kind`.
    pub fn as_str(self) -> &'static str {
        match self {
            LogKind::Dataset => "dataset",
            LogKind::Drive => "drive",
        }
    }
}

/// The contents of the `bayesteer` metadata record.
#[derive(Debug, Clone, PartialEq)]
pub struct LogMetadata {
    /// Dataset or drive log.
    pub kind: LogKind,
    /// Sensor configuration (opaque to the log; compared for equality when
    /// datasets are combined).
    pub sensor: serde_json::Value,
    /// Car parameters.
    pub car: serde_json::Value,
    /// Track name, e.g. `torcs:forza`.
    pub track: String,
    /// Seed of the run.
    pub seed: u64,
    /// Version of the program that wrote the log.
    pub program_version: String,
    /// Further string entries (e.g. `speeds`, `driver`); keys must not be
    /// one of the fields above.
    pub extra: BTreeMap<String, String>,
}

impl LogMetadata {
    /// The record's key-value map.
    pub fn to_map(&self) -> Result<BTreeMap<String, String>> {
        if let Some(key) = self.extra.keys().find(|k| RESERVED.contains(&k.as_str())) {
            return Err(LogError::param(
                "LogMetadata.extra",
                format!("key `{key}` is reserved for the field of that name"),
            ));
        }
        let mut map = self.extra.clone();
        map.insert("format".into(), FORMAT.into());
        map.insert("kind".into(), self.kind.as_str().into());
        map.insert("sensor".into(), self.sensor.to_string());
        map.insert("car".into(), self.car.to_string());
        map.insert("track".into(), self.track.clone());
        map.insert("seed".into(), self.seed.to_string());
        map.insert("program_version".into(), self.program_version.clone());
        Ok(map)
    }

    /// Parses the record of the log at `path` (named in errors).
    pub fn from_map(path: &Path, map: &BTreeMap<String, String>) -> Result<Self> {
        let bad = |message: String| LogError::Log {
            path: path.to_path_buf(),
            message,
        };
        let get = |key: &str| {
            map.get(key).ok_or_else(|| {
                bad(format!(
                    "the `{METADATA_NAME}` metadata record has no `{key}` entry"
                ))
            })
        };
        let format = get("format")?;
        if format != FORMAT {
            return Err(bad(format!(
                "log format `{format}` is not the one this program reads (`{FORMAT}`)"
            )));
        }
        let kind = match get("kind")?.as_str() {
            "dataset" => LogKind::Dataset,
            "drive" => LogKind::Drive,
            other => {
                return Err(bad(format!(
                    "metadata `kind` is `{other}`, expected `dataset` or `drive`"
                )));
            }
        };
        let json = |key: &str| -> Result<serde_json::Value> {
            serde_json::from_str(get(key)?)
                .map_err(|e| bad(format!("metadata `{key}` is not valid JSON: {e}")))
        };
        let seed = get("seed")?;
        let seed = seed
            .parse()
            .map_err(|_| bad(format!("metadata `seed` is `{seed}`, not an integer")))?;
        Ok(LogMetadata {
            kind,
            sensor: json("sensor")?,
            car: json("car")?,
            track: get("track")?.clone(),
            seed,
            program_version: get("program_version")?.clone(),
            extra: map
                .iter()
                .filter(|(k, _)| !RESERVED.contains(&k.as_str()))
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> LogMetadata {
        LogMetadata {
            kind: LogKind::Drive,
            sensor: serde_json::json!({"angles": [-1.0, 0.0, 1.0]}),
            car: serde_json::json!({"mass": 1150.0}),
            track: "torcs:forza".into(),
            seed: 7,
            program_version: "0.1.0".into(),
            extra: [("speeds".to_string(), "40,50".to_string())].into(),
        }
    }

    #[test]
    fn round_trips_through_the_map() {
        let m = sample();
        let back = LogMetadata::from_map(Path::new("x"), &m.to_map().unwrap()).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn reserved_extra_and_missing_keys_are_errors() {
        let mut m = sample();
        m.extra.insert("seed".into(), "1".into());
        assert!(m.to_map().unwrap_err().to_string().contains("reserved"));
        let mut map = sample().to_map().unwrap();
        map.remove("car");
        let e = LogMetadata::from_map(Path::new("f.mcap"), &map).unwrap_err();
        assert!(e.to_string().contains("f.mcap") && e.to_string().contains("`car`"));
    }
}
