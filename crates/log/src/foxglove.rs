//! Foxglove message types, as plain serde structs that serialise to JSON
//! matching the official schemas in [`crate::schemas`].
//!
//! Only the types bayesteer writes are here: `foxglove.LaserScan`,
//! `foxglove.FrameTransform`, `foxglove.SceneUpdate` (with line primitives
//! only) and `foxglove.Log`. Slices are borrowed so that a message per tick
//! costs no allocation; every field the schema requires is present (the
//! primitive lists a scene entity does not use serialise as `[]`).

use serde::Serialize;

/// A timestamp `{sec, nsec}`, in simulated time since the start of the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds, 0 ..= 999 999 999.
    pub nsec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after the start of the log (saturating at
    /// `u32::MAX` seconds, about 136 years).
    pub fn from_nanos(ns: u64) -> Self {
        let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
        Time {
            sec,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// A vector (or position) in 3D, m.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Vector3 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// z, m.
    pub z: f64,
}

/// A unit quaternion `(x, y, z, w)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Quaternion {
    /// The identity rotation.
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// A rotation by `yaw` rad counter-clockwise about +z.
    pub fn from_yaw(yaw: f64) -> Self {
        let (s, c) = (0.5 * yaw).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }
}

/// A position and orientation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Position, m.
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// The origin, unrotated.
    pub const IDENTITY: Pose = Pose {
        position: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        orientation: Quaternion::IDENTITY,
    };
}

/// `foxglove.LaserScan`: ranges at equally spaced bearings from
/// `start_angle` to `end_angle`.
#[derive(Debug, Clone, Serialize)]
pub struct LaserScan<'a> {
    /// Time of the scan.
    pub timestamp: Time,
    /// Frame the scan is in.
    pub frame_id: &'a str,
    /// Origin of the scan in that frame.
    pub pose: Pose,
    /// Bearing of the first range, rad (counter-clockwise from +x).
    pub start_angle: f64,
    /// Bearing of the last range, rad.
    pub end_angle: f64,
    /// Ranges, m.
    pub ranges: &'a [f32],
    /// Intensities (bayesteer writes none).
    pub intensities: &'a [f32],
}

/// `foxglove.FrameTransform`: the pose of a child frame in a parent frame.
#[derive(Debug, Clone, Serialize)]
pub struct FrameTransform<'a> {
    /// Time of the transform.
    pub timestamp: Time,
    /// Parent frame.
    pub parent_frame_id: &'a str,
    /// Child frame.
    pub child_frame_id: &'a str,
    /// Position of the child's origin in the parent, m.
    pub translation: Vector3,
    /// Orientation of the child in the parent.
    pub rotation: Quaternion,
}

/// A colour, each channel in 0 ..= 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Opacity.
    pub a: f64,
}

/// A point in 3D, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point3 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// z, m.
    pub z: f64,
}

/// `foxglove.LineType`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineType {
    /// Connected segments 0-1, 1-2, ...
    LineStrip = 0,
    /// A closed polygon: a strip plus n-0.
    LineLoop = 1,
    /// Independent segments 0-1, 2-3, ...
    LineList = 2,
}

impl Serialize for LineType {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(*self as u8)
    }
}

/// `foxglove.LinePrimitive`.
#[derive(Debug, Clone, Serialize)]
pub struct LinePrimitive<'a> {
    /// How the points are joined.
    #[serde(rename = "type")]
    pub kind: LineType,
    /// Origin of the points in the entity's frame.
    pub pose: Pose,
    /// Line thickness, m (or pixels if `scale_invariant`).
    pub thickness: f64,
    /// Whether `thickness` is in screen pixels.
    pub scale_invariant: bool,
    /// The points, m.
    pub points: &'a [Point3],
    /// Colour of the whole line.
    pub color: Color,
    /// Per-point colours (bayesteer writes none).
    pub colors: &'a [Color],
    /// Indices into `points` (bayesteer writes none: all points in order).
    pub indices: &'a [u32],
}

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, Serialize)]
pub struct KeyValuePair<'a> {
    /// Key.
    pub key: &'a str,
    /// Value.
    pub value: &'a str,
}

/// `foxglove.SceneEntity` with line primitives only.
#[derive(Debug, Clone, Serialize)]
pub struct SceneEntity<'a> {
    /// Time of the entity.
    pub timestamp: Time,
    /// Frame the entity is drawn in.
    pub frame_id: &'a str,
    /// Identifier; a later entity with the same id replaces it.
    pub id: &'a str,
    /// How long it stays; zero means until replaced.
    pub lifetime: Time,
    /// Whether it moves with its frame.
    pub frame_locked: bool,
    /// Key-value metadata.
    pub metadata: &'a [KeyValuePair<'a>],
    /// Unused primitive lists, always `[]`.
    pub arrows: [(); 0],
    /// Always `[]`.
    pub cubes: [(); 0],
    /// Always `[]`.
    pub spheres: [(); 0],
    /// Always `[]`.
    pub cylinders: [(); 0],
    /// The lines.
    pub lines: &'a [LinePrimitive<'a>],
    /// Always `[]`.
    pub triangles: [(); 0],
    /// Always `[]`.
    pub texts: [(); 0],
    /// Always `[]`.
    pub models: [(); 0],
}

/// `foxglove.SceneUpdate` without deletions.
#[derive(Debug, Clone, Serialize)]
pub struct SceneUpdate<'a> {
    /// Always `[]`.
    pub deletions: [(); 0],
    /// Entities to add or replace.
    pub entities: &'a [SceneEntity<'a>],
}

/// `foxglove.LogLevel`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    /// Unknown.
    Unknown = 0,
    /// Debug.
    Debug = 1,
    /// Info.
    Info = 2,
    /// Warning.
    Warning = 3,
    /// Error.
    Error = 4,
    /// Fatal.
    Fatal = 5,
}

impl Serialize for LogLevel {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(*self as u8)
    }
}

/// `foxglove.Log`: a text message.
#[derive(Debug, Clone, Serialize)]
pub struct Log<'a> {
    /// Time of the message.
    pub timestamp: Time,
    /// Severity.
    pub level: LogLevel,
    /// The text.
    pub message: &'a str,
    /// Component that logged it, e.g. `supervisor`.
    pub name: &'a str,
    /// Source file (bayesteer writes `""`).
    pub file: &'a str,
    /// Source line (bayesteer writes 0).
    pub line: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_splits_nanoseconds() {
        assert_eq!(Time::from_nanos(3_000_000_002), Time { sec: 3, nsec: 2 });
        assert_eq!(Time::from_nanos(u64::MAX).sec, u32::MAX);
    }

    #[test]
    fn unused_primitives_serialise_as_empty_arrays() {
        let e = SceneUpdate {
            deletions: [],
            entities: &[],
        };
        assert_eq!(
            serde_json::to_string(&e).unwrap(),
            r#"{"deletions":[],"entities":[]}"#
        );
        let l = serde_json::to_string(&LineType::LineList).unwrap();
        assert_eq!(l, "2");
    }

    #[test]
    fn yaw_quaternion_is_unit() {
        let q = Quaternion::from_yaw(1.0);
        let n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
        assert!((n - 1.0).abs() < 1e-12);
        assert!((2.0 * q.z.atan2(q.w) - 1.0).abs() < 1e-12);
    }
}
