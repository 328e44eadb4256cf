//! The protobuf form of [`crate::foxglove`]'s messages: each converts to
//! the `foxglove` crate's official type of the same name (whose descriptor
//! the channel carries) and is encoded by it. The JSON form and this one
//! carry the same values; the Python tests decode both and compare.

use foxglove::messages as fg;

use crate::encoding::{LogMessage, encode_prost};
use crate::error::Result;
use crate::foxglove::{
    Color, FrameTransform, KeyValuePair, LinePrimitive, Log, Point3, Pose, Quaternion, SceneEntity,
    SceneUpdate, Time, Vector3,
};

fn time(t: Time) -> Option<fg::Timestamp> {
    Some(fg::Timestamp::new(t.sec, t.nsec))
}

fn vector(v: Vector3) -> fg::Vector3 {
    fg::Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(q: Quaternion) -> fg::Quaternion {
    fg::Quaternion {
        x: q.x,
        y: q.y,
        z: q.z,
        w: q.w,
    }
}

fn pose(p: Pose) -> Option<fg::Pose> {
    Some(fg::Pose {
        position: Some(vector(p.position)),
        orientation: Some(quaternion(p.orientation)),
    })
}

fn color(c: Color) -> fg::Color {
    fg::Color {
        r: c.r,
        g: c.g,
        b: c.b,
        a: c.a,
    }
}

fn point(p: &Point3) -> fg::Point3 {
    fg::Point3 {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

fn line(l: &LinePrimitive<'_>) -> fg::LinePrimitive {
    fg::LinePrimitive {
        r#type: l.kind as i32,
        pose: pose(l.pose),
        thickness: l.thickness,
        scale_invariant: l.scale_invariant,
        points: l.points.iter().map(point).collect(),
        color: Some(color(l.color)),
        colors: l.colors.iter().copied().map(color).collect(),
        indices: l.indices.to_vec(),
    }
}

fn key_value(kv: &KeyValuePair<'_>) -> fg::KeyValuePair {
    fg::KeyValuePair {
        key: kv.key.to_string(),
        value: kv.value.to_string(),
    }
}

fn entity(e: &SceneEntity<'_>) -> fg::SceneEntity {
    fg::SceneEntity {
        timestamp: time(e.timestamp),
        frame_id: e.frame_id.to_string(),
        id: e.id.to_string(),
        lifetime: Some(fg::Duration::new(
            i32::try_from(e.lifetime.sec).unwrap_or(i32::MAX),
            e.lifetime.nsec,
        )),
        frame_locked: e.frame_locked,
        metadata: e.metadata.iter().map(key_value).collect(),
        lines: e.lines.iter().map(line).collect(),
        ..Default::default()
    }
}

impl LogMessage for crate::foxglove::LaserScan<'_> {
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> Result<()> {
        let m = fg::LaserScan {
            timestamp: time(self.timestamp),
            frame_id: self.frame_id.to_string(),
            pose: pose(self.pose),
            start_angle: self.start_angle,
            end_angle: self.end_angle,
            ranges: self.ranges.iter().map(|&r| f64::from(r)).collect(),
            intensities: self.intensities.iter().map(|&r| f64::from(r)).collect(),
        };
        encode_prost(&m, buf)
    }
}

impl LogMessage for FrameTransform<'_> {
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> Result<()> {
        let m = fg::FrameTransform {
            timestamp: time(self.timestamp),
            parent_frame_id: self.parent_frame_id.to_string(),
            child_frame_id: self.child_frame_id.to_string(),
            translation: Some(vector(self.translation)),
            rotation: Some(quaternion(self.rotation)),
        };
        encode_prost(&m, buf)
    }
}

impl LogMessage for SceneUpdate<'_> {
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> Result<()> {
        let m = fg::SceneUpdate {
            deletions: Vec::new(),
            entities: self.entities.iter().map(entity).collect(),
        };
        encode_prost(&m, buf)
    }
}

impl LogMessage for Log<'_> {
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> Result<()> {
        let m = fg::Log {
            timestamp: time(self.timestamp),
            level: self.level as i32,
            message: self.message.to_string(),
            name: self.name.to_string(),
            file: self.file.to_string(),
            line: self.line,
        };
        encode_prost(&m, buf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::foxglove::{LaserScan, LineType};
    use prost::Message as _;

    #[test]
    fn a_scan_keeps_every_range_exactly() {
        let ranges = [1.5f32, 0.1, 200.0, -1.0];
        let scan = LaserScan {
            timestamp: Time { sec: 3, nsec: 7 },
            frame_id: "car",
            pose: Pose::IDENTITY,
            start_angle: -1.0,
            end_angle: 1.0,
            ranges: &ranges,
            intensities: &[],
        };
        let mut buf = Vec::new();
        scan.encode_protobuf(&mut buf).unwrap();
        let back = fg::LaserScan::decode(&buf[..]).unwrap();
        let got: Vec<f32> = back.ranges.iter().map(|&r| r as f32).collect();
        assert_eq!(got, ranges);
        assert_eq!(back.frame_id, "car");
        assert_eq!(back.timestamp, Some(fg::Timestamp::new(3, 7)));
        assert_eq!(back.pose.unwrap().orientation.unwrap().w, 1.0);
    }

    #[test]
    fn a_scene_keeps_its_lines_and_their_kind() {
        let points = [Point3 {
            x: 1.0,
            y: 2.0,
            z: 0.0,
        }];
        let lines = [LinePrimitive {
            kind: LineType::LineLoop,
            pose: Pose::IDENTITY,
            thickness: 0.2,
            scale_invariant: false,
            points: &points,
            color: Color {
                r: 1.0,
                g: 0.5,
                b: 0.0,
                a: 1.0,
            },
            colors: &[],
            indices: &[],
        }];
        let meta = [KeyValuePair {
            key: "line",
            value: "edge_left",
        }];
        let entities = [SceneEntity {
            timestamp: Time::default(),
            frame_id: "track",
            id: "edge_left",
            lifetime: Time::default(),
            frame_locked: false,
            metadata: &meta,
            arrows: [],
            cubes: [],
            spheres: [],
            cylinders: [],
            lines: &lines,
            triangles: [],
            texts: [],
            models: [],
        }];
        let mut buf = Vec::new();
        SceneUpdate {
            deletions: [],
            entities: &entities,
        }
        .encode_protobuf(&mut buf)
        .unwrap();
        let back = fg::SceneUpdate::decode(&buf[..]).unwrap();
        let e = &back.entities[0];
        assert_eq!((e.id.as_str(), e.frame_id.as_str()), ("edge_left", "track"));
        assert_eq!(e.metadata[0].value, "edge_left");
        assert_eq!(e.lines[0].r#type, fg::line_primitive::Type::LineLoop as i32);
        assert_eq!(e.lines[0].points[0].y, 2.0);
        assert_eq!(e.lines[0].color.unwrap().g, 0.5);
    }
}
