//! The track as a Foxglove scene: one `foxglove.SceneEntity` per polyline
//! (edges, walls, centreline), each a `LinePrimitive` line strip or loop in
//! frame `track`.

use crate::channels::TRACK_FRAME;
use crate::error::{LogError, Result};
use crate::foxglove::{
    Color, KeyValuePair, LinePrimitive, LineType, Point3, Pose, SceneEntity, SceneUpdate, Time,
};

/// One polyline of the track to draw, e.g. the left edge or the right wall.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackLine {
    /// Entity id in the scene, e.g. `edge_left`; unique per track.
    pub name: String,
    /// Points in the track frame, m.
    pub points: Vec<[f64; 2]>,
    /// Colour `[r, g, b, a]`, each in 0 ..= 1.
    pub color: [f64; 4],
    /// Line width, m.
    pub thickness: f64,
    /// Whether the last point joins the first (a closed circuit).
    pub closed: bool,
}

/// Builds the `/track` scene for `lines` (checked) and hands it to `emit`.
pub(crate) fn with_track_scene(
    lines: &[TrackLine],
    emit: impl FnOnce(&SceneUpdate<'_>) -> Result<()>,
) -> Result<()> {
    for (i, line) in lines.iter().enumerate() {
        let what = format!("TrackLine[{i}] `{}`", line.name);
        if line.points.len() < 2 {
            return Err(LogError::param(what, "needs at least two points"));
        }
        if line.points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(LogError::param(what, "has a point that is not finite"));
        }
        if !line.color.iter().all(|c| (0.0..=1.0).contains(c)) {
            return Err(LogError::param(what, "colour channels must be in [0, 1]"));
        }
        if !(line.thickness.is_finite() && line.thickness > 0.0) {
            return Err(LogError::param(what, "thickness must be positive"));
        }
        if lines[..i].iter().any(|l| l.name == line.name) {
            return Err(LogError::param(what, "name used twice"));
        }
    }
    let points: Vec<Vec<Point3>> = lines
        .iter()
        .map(|l| {
            l.points
                .iter()
                .map(|&[x, y]| Point3 { x, y, z: 0.0 })
                .collect()
        })
        .collect();
    let prims: Vec<[LinePrimitive<'_>; 1]> = lines
        .iter()
        .zip(&points)
        .map(|(l, pts)| {
            let [r, g, b, a] = l.color;
            [LinePrimitive {
                kind: if l.closed {
                    LineType::LineLoop
                } else {
                    LineType::LineStrip
                },
                pose: Pose::IDENTITY,
                thickness: l.thickness,
                scale_invariant: false,
                points: pts,
                color: Color { r, g, b, a },
                colors: &[],
                indices: &[],
            }]
        })
        .collect();
    let meta: Vec<[KeyValuePair<'_>; 1]> = lines
        .iter()
        .map(|l| {
            [KeyValuePair {
                key: "line",
                value: &l.name,
            }]
        })
        .collect();
    let entities: Vec<SceneEntity<'_>> = lines
        .iter()
        .zip(prims.iter().zip(&meta))
        .map(|(l, (prim, meta))| SceneEntity {
            timestamp: Time::default(),
            frame_id: TRACK_FRAME,
            id: &l.name,
            lifetime: Time::default(),
            frame_locked: false,
            metadata: meta,
            arrows: [],
            cubes: [],
            spheres: [],
            cylinders: [],
            lines: prim,
            triangles: [],
            texts: [],
            models: [],
        })
        .collect();
    emit(&SceneUpdate {
        deletions: [],
        entities: &entities,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(name: &str) -> TrackLine {
        TrackLine {
            name: name.into(),
            points: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            color: [1.0, 1.0, 1.0, 1.0],
            thickness: 0.2,
            closed: true,
        }
    }

    fn json(lines: &[TrackLine]) -> Result<serde_json::Value> {
        let mut v = serde_json::Value::Null;
        with_track_scene(lines, |scene| {
            v = serde_json::to_value(scene).unwrap();
            Ok(())
        })?;
        Ok(v)
    }

    #[test]
    fn one_entity_per_line() {
        let v = json(&[line("a"), line("b")]).unwrap();
        assert_eq!(v["entities"].as_array().unwrap().len(), 2);
        assert_eq!(v["entities"][1]["id"], "b");
        assert_eq!(v["entities"][0]["lines"][0]["type"], 1);
        assert_eq!(v["entities"][0]["lines"][0]["points"][2]["y"], 1.0);
    }

    #[test]
    fn bad_lines_are_named() {
        let mut short = line("short");
        short.points.truncate(1);
        let e = json(&[short]).unwrap_err();
        assert!(e.to_string().contains("`short`"), "{e}");
        let e = json(&[line("x"), line("x")]).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
    }
}
