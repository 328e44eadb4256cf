//! The topics every bayesteer log has and the record of its own command
//! channel (`bayesteer.Command`).
//!
//! The records are plain data: the pipelines fill them in; the
//! [`crate::LogWriter`] serialises them as JSON or protobuf. A non-finite float
//! serialises as `null` (serde_json's rule); the writer refuses that for a
//! [`CommandRecord`]. Other channels (a drive's uncertainty and handovers)
//! are a [`Topic`] of their writer's making.

use serde::{Deserialize, Serialize};

use crate::encoding::{LogMessage, ProtoField, ProtoType, encode_prost};
use crate::error::Result;
use crate::schemas::{self, SchemaDef};

/// A topic: its name and the schema of its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Topic {
    /// Topic name, e.g. `/scan`.
    pub name: &'static str,
    /// Schema of its messages.
    pub schema: SchemaDef,
}

/// `/scan`: `foxglove.LaserScan` in frame `car`, one per logged tick. The
/// ranges are the sensor's, in beam order (the dataset's inputs).
pub const SCAN: Topic = Topic {
    name: "/scan",
    schema: schemas::LASER_SCAN,
};
/// `/tf`: `foxglove.FrameTransform`, parent `track`, child `car`, per tick.
pub const TF: Topic = Topic {
    name: "/tf",
    schema: schemas::FRAME_TRANSFORM,
};
/// `/track`: `foxglove.SceneUpdate` with the track's edges and walls, once
/// at t = 0, frame `track`.
pub const TRACK: Topic = Topic {
    name: "/track",
    schema: schemas::SCENE_UPDATE,
};
/// `/rays`: `foxglove.SceneUpdate`, the beams as line segments in frame
/// `car` (every few ticks; a LaserScan can only show equally spaced beams,
/// and SCR's are not).
pub const RAYS: Topic = Topic {
    name: "/rays",
    schema: schemas::SCENE_UPDATE,
};
/// `/command`: `bayesteer.Command`, per tick, same log time as its `/scan`.
pub const COMMAND: Topic = Topic {
    name: "/command",
    schema: schemas::COMMAND,
};
/// `/log`: `foxglove.Log`, human-readable events (handovers among them).
pub const LOG: Topic = Topic {
    name: "/log",
    schema: schemas::LOG,
};

/// Frame of the track (world) coordinates.
pub const TRACK_FRAME: &str = "track";
/// Frame of the car (x forward, y left, origin at the car's centre).
pub const CAR_FRAME: &str = "car";

/// `bayesteer.Command`: what the driver commanded at one tick and the state
/// it saw. Its protobuf form is the message of [`COMMAND_FIELDS`] (the
/// `prost` tags below are that table's numbers).
#[derive(Clone, PartialEq, Serialize, Deserialize, prost::Message)]
#[serde(deny_unknown_fields)]
pub struct CommandRecord {
    /// Control tick index.
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    /// Steering command in [-1, 1], +1 full left.
    #[prost(double, tag = "2")]
    pub steer: f64,
    /// Throttle in [0, 1].
    #[prost(double, tag = "3")]
    pub throttle: f64,
    /// Brake in [0, 1].
    #[prost(double, tag = "4")]
    pub brake: f64,
    /// Forward speed, m/s.
    #[prost(double, tag = "5")]
    pub speed: f64,
    /// SCR trackPos: 0 on the centreline, +1 at the left edge.
    #[prost(double, tag = "6")]
    pub track_pos: f64,
    /// SCR angle: track tangent heading minus car yaw, rad.
    #[prost(double, tag = "7")]
    pub angle: f64,
    /// Arc length along the centreline, m.
    #[prost(double, tag = "8")]
    pub s: f64,
    /// Speed the longitudinal controller aims for, m/s.
    #[prost(double, tag = "9")]
    pub target_speed: f64,
    /// Name of the driver that gave the command, e.g. `pid`.
    #[prost(string, tag = "10")]
    pub driver: String,
}

/// The protobuf fields of `bayesteer.Command` ([`CommandRecord`]).
pub const COMMAND_FIELDS: [ProtoField; 10] = [
    ProtoField::new("tick", 1, ProtoType::Uint64),
    ProtoField::new("steer", 2, ProtoType::Double),
    ProtoField::new("throttle", 3, ProtoType::Double),
    ProtoField::new("brake", 4, ProtoType::Double),
    ProtoField::new("speed", 5, ProtoType::Double),
    ProtoField::new("track_pos", 6, ProtoType::Double),
    ProtoField::new("angle", 7, ProtoType::Double),
    ProtoField::new("s", 8, ProtoType::Double),
    ProtoField::new("target_speed", 9, ProtoType::Double),
    ProtoField::new("driver", 10, ProtoType::String),
];

impl LogMessage for CommandRecord {
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> Result<()> {
        encode_prost(self, buf)
    }
}

impl CommandRecord {
    /// The first field that is out of range or not finite, as
    /// `(name, value, allowed)`.
    pub(crate) fn first_invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        let unit = [
            ("steer", self.steer, -1.0, 1.0),
            ("throttle", self.throttle, 0.0, 1.0),
            ("brake", self.brake, 0.0, 1.0),
        ];
        for (name, v, lo, hi) in unit {
            if !(lo..=hi).contains(&v) {
                let allowed = if lo < 0.0 { "[-1, 1]" } else { "[0, 1]" };
                return Some((name, v, allowed));
            }
        }
        let free = [
            ("speed", self.speed),
            ("track_pos", self.track_pos),
            ("angle", self.angle),
            ("s", self.s),
            ("target_speed", self.target_speed),
        ];
        free.into_iter()
            .find(|(_, v)| !v.is_finite())
            .map(|(name, v)| (name, v, "a finite number"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_table_describes_its_protobuf_bytes() {
        let c = CommandRecord {
            tick: 1,
            steer: 0.1,
            throttle: 0.2,
            brake: 0.3,
            speed: 4.0,
            track_pos: 0.5,
            angle: 0.6,
            s: 7.0,
            target_speed: 8.0,
            driver: "pid".into(),
        };
        let mut buf = Vec::new();
        c.encode_protobuf(&mut buf).unwrap();
        crate::encoding::check_table(&COMMAND_FIELDS, &buf).unwrap();
        let back = <CommandRecord as prost::Message>::decode(&buf[..]).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn invalid_command_fields_are_named() {
        let mut c = CommandRecord::default();
        assert_eq!(c.first_invalid(), None);
        c.brake = 1.5;
        assert_eq!(c.first_invalid().unwrap().0, "brake");
        c.brake = 0.0;
        c.s = f64::NAN;
        assert_eq!(c.first_invalid().unwrap().0, "s");
    }
}
