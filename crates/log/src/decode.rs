//! Reading back the messages bayesteer writes, in either encoding: the
//! payloads its own readers need (a scan's ranges, the car's pose, a
//! record), from a message's bytes and its channel's message encoding.
//! Errors are strings for the caller to place (topic, log time, file).

use foxglove::messages as fg;
use serde::Deserialize;
use serde::de::DeserializeOwned;

use crate::encoding::LogEncoding;

/// The encoding of a channel whose MCAP message encoding is `name`, or an
/// error naming it.
pub fn encoding_of(name: &str) -> Result<LogEncoding, String> {
    LogEncoding::from_message_encoding(name).ok_or_else(|| {
        format!("message encoding `{name}` is not one bayesteer writes (protobuf or json)")
    })
}

#[derive(Deserialize)]
struct ScanIn {
    ranges: Vec<f32>,
}

#[derive(Deserialize)]
struct Vec3 {
    x: f64,
    y: f64,
}

#[derive(Deserialize)]
struct Quat {
    z: f64,
    w: f64,
}

#[derive(Deserialize)]
struct TfIn {
    translation: Vec3,
    rotation: Quat,
}

/// The ranges of a `/scan` message (`foxglove.LaserScan`), as the sensor
/// gave them (f32: the protobuf doubles are the f32 values widened).
pub fn scan_ranges(encoding: LogEncoding, data: &[u8]) -> Result<Vec<f32>, String> {
    match encoding {
        LogEncoding::Json => json::<ScanIn>(data).map(|s| s.ranges),
        LogEncoding::Protobuf => prost_message::<fg::LaserScan>(data)
            .map(|s| s.ranges.iter().map(|&r| r as f32).collect()),
    }
}

/// `(x, y, yaw)` of a `/tf` message (`foxglove.FrameTransform`, a rotation
/// about +z).
pub fn car_pose(encoding: LogEncoding, data: &[u8]) -> Result<(f64, f64, f64), String> {
    let (x, y, z, w) = match encoding {
        LogEncoding::Json => {
            let m = json::<TfIn>(data)?;
            (m.translation.x, m.translation.y, m.rotation.z, m.rotation.w)
        }
        LogEncoding::Protobuf => {
            let m = prost_message::<fg::FrameTransform>(data)?;
            let t = m.translation.unwrap_or_default();
            let Some(r) = m.rotation else {
                return Err("the transform has no rotation".into());
            };
            (t.x, t.y, r.z, r.w)
        }
    };
    // A rotation about +z: (z, w) = (sin(yaw/2), cos(yaw/2)).
    Ok((x, y, 2.0 * z.atan2(w)))
}

/// A JSON message as `T`.
pub fn json<T: DeserializeOwned>(data: &[u8]) -> Result<T, String> {
    serde_json::from_slice(data).map_err(|e| e.to_string())
}

/// A protobuf message as `T`.
pub fn prost_message<T: prost::Message + Default>(data: &[u8]) -> Result<T, String> {
    T::decode(data).map_err(|e| format!("not a valid protobuf message: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encoding::LogMessage;
    use crate::foxglove::{FrameTransform, Quaternion, Time, Vector3};

    #[test]
    fn a_pose_reads_the_same_from_both_encodings() {
        let tf = FrameTransform {
            timestamp: Time::default(),
            parent_frame_id: "track",
            child_frame_id: "car",
            translation: Vector3 {
                x: 1.5,
                y: -2.0,
                z: 0.0,
            },
            rotation: Quaternion::from_yaw(2.5),
        };
        let json_bytes = serde_json::to_vec(&tf).unwrap();
        let mut proto_bytes = Vec::new();
        tf.encode_protobuf(&mut proto_bytes).unwrap();
        let a = car_pose(LogEncoding::Json, &json_bytes).unwrap();
        let b = car_pose(LogEncoding::Protobuf, &proto_bytes).unwrap();
        assert_eq!(a, b);
        assert!((a.2 - 2.5).abs() < 1e-12 && a.0 == 1.5 && a.1 == -2.0);
    }

    #[test]
    fn bad_bytes_and_encodings_are_named() {
        assert!(encoding_of("cbor").unwrap_err().contains("`cbor`"));
        let e = scan_ranges(LogEncoding::Protobuf, &[0xff, 0xff]).unwrap_err();
        assert!(e.contains("protobuf"), "{e}");
        assert!(scan_ranges(LogEncoding::Json, b"{}").is_err());
    }
}
