//! The project's own TOML track format (documented in tracks/README.md).
//!
//! A file names the track, gives its main width and the default strips on
//! each side, and lists `[[segment]]`s in the TORCS vocabulary: `straight`
//! (`length`), `left` / `right` (`radius`, optional `end_radius` for a
//! spiral, `arc` in degrees), optional `steps` and per-segment side
//! overrides. Lengths are in metres unless `unit` says otherwise; angles
//! are always degrees. Every mistake is reported with the file and, where
//! there is one, the segment (its 1-based index and name).

use std::path::Path;

use serde::Deserialize;

use super::segment::{Segment, Shape, SideStrips, Turn};
use super::{Track, TrackSpec};
use crate::error::{Result, SimError};

/// Sub-step length, m, used to cut a spiral when its segment gives no
/// `steps`: `steps = floor(length / DEFAULT_SPIRAL_STEP_LENGTH) + 1`, at
/// least 2 (TORCS's rule with `profil steps length` = 2 m).
pub const DEFAULT_SPIRAL_STEP_LENGTH: f64 = 2.0;

/// Largest `steps` a segment may ask for.
pub const MAX_STEPS: i64 = 10_000;

/// Length units a file may declare with `unit` (factor to metres); TORCS's
/// foot is 0.304801 m.
pub const UNITS: [(&str, f64); 6] = [
    ("m", 1.0),
    ("km", 1000.0),
    ("cm", 0.01),
    ("mm", 0.001),
    ("ft", 0.304801),
    ("in", 0.0254),
];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackFile {
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    unit: Option<String>,
    width: Option<f64>,
    closed: Option<bool>,
    friction: Option<f64>,
    left: Option<SideDefaults>,
    right: Option<SideDefaults>,
    #[serde(default)]
    segment: Vec<SegmentFile>,
}

#[derive(Debug, Default, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct SideDefaults {
    border: Option<f64>,
    side: Option<f64>,
}

#[derive(Debug, Default, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct SideOverride {
    border: Option<f64>,
    side: Option<f64>,
    side_end: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentFile {
    name: Option<String>,
    #[serde(rename = "type")]
    kind: Option<String>,
    length: Option<f64>,
    radius: Option<f64>,
    end_radius: Option<f64>,
    arc: Option<f64>,
    steps: Option<i64>,
    left: Option<SideOverride>,
    right: Option<SideOverride>,
}

/// Reads a TOML track file and builds it, checking that a closed track
/// closes ([`Track::check_closure`]).
pub fn load(path: &Path) -> Result<Track> {
    let text = read(path)?;
    parse(&text, &path.display().to_string())
}

/// Reads a TOML track file into a spec (no geometry built, closure not
/// checked).
pub fn load_spec(path: &Path) -> Result<TrackSpec> {
    let text = read(path)?;
    parse_spec(&text, &path.display().to_string())
}

/// Parses TOML track text and builds the track, checking closure; `origin`
/// (a path or a name) is used in error messages.
pub fn parse(text: &str, origin: &str) -> Result<Track> {
    let track = Track::new(parse_spec(text, origin)?)?;
    track.check_closure()?;
    Ok(track)
}

/// Parses TOML track text into a [`TrackSpec`], validating every field.
pub fn parse_spec(text: &str, origin: &str) -> Result<TrackSpec> {
    let file: TrackFile = toml::from_str(text).map_err(|e| toml_error(text, origin, &e))?;
    let err = |m: String| SimError::track(origin, m);
    let name = match file.name {
        Some(n) if !n.trim().is_empty() => n,
        Some(_) => return Err(err("`name` is empty".into())),
        None => return Err(err("missing `name` (the track's name)".into())),
    };
    let unit_name = file.unit.as_deref().unwrap_or("m");
    let unit = UNITS
        .iter()
        .find(|(u, _)| *u == unit_name)
        .map(|&(_, f)| f)
        .ok_or_else(|| {
            let known: Vec<&str> = UNITS.iter().map(|(u, _)| *u).collect();
            err(format!(
                "unknown unit '{unit_name}' (lengths may be in {}; angles are always degrees)",
                known.join(", ")
            ))
        })?;
    let width = match file.width {
        None => return Err(err("missing `width` (the main track width)".into())),
        Some(w) => positive(w, "width").map_err(err)? * unit,
    };
    let friction = match file.friction {
        None => 1.0,
        Some(f) => positive(f, "friction").map_err(err)?,
    };
    let left = defaults(file.left, "left").map_err(err)?;
    let right = defaults(file.right, "right").map_err(err)?;
    if file.segment.is_empty() {
        return Err(err(
            "the track has no segments (add [[segment]] tables)".into()
        ));
    }
    let mut segments = Vec::with_capacity(file.segment.len());
    for (i, sf) in file.segment.iter().enumerate() {
        let label = match &sf.name {
            Some(n) => format!("segment {} '{n}'", i + 1),
            None => format!("segment {}", i + 1),
        };
        let seg = segment(sf, i, unit, left, right)
            .map_err(|m| SimError::track(origin, format!("{label}: {m}")))?;
        segments.push(seg);
    }
    Ok(TrackSpec {
        name,
        origin: origin.to_string(),
        width,
        closed: file.closed.unwrap_or(true),
        friction,
        segments,
    })
}

fn read(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|source| SimError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    String::from_utf8(bytes).map_err(|_| {
        SimError::track(
            path.display().to_string(),
            "not a TOML track file: the file is not UTF-8 text",
        )
    })
}

/// A one-line message with the line, column and segment of a TOML error.
fn toml_error(text: &str, origin: &str, e: &toml::de::Error) -> SimError {
    let msg = e.message().trim().replace('\n', " ");
    let Some(span) = e.span() else {
        return SimError::track(origin, format!("malformed TOML: {msg}"));
    };
    let at = span.start.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |p| p + 1) + 1;
    let segments_before = before
        .lines()
        .filter(|l| l.trim_start().starts_with("[[segment]]"))
        .count();
    let inside = if segments_before > 0 {
        format!(" (in segment {segments_before})")
    } else {
        String::new()
    };
    SimError::track(
        origin,
        format!("line {line}, column {column}{inside}: {msg}"),
    )
}

fn positive(v: f64, what: &str) -> std::result::Result<f64, String> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "`{what}` must be a positive finite number, got {v}"
        ))
    }
}

fn non_negative(v: f64, what: &str) -> std::result::Result<f64, String> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "`{what}` must be zero or a positive finite number, got {v}"
        ))
    }
}

fn defaults(d: Option<SideDefaults>, side: &str) -> std::result::Result<SideDefaults, String> {
    let d = d.unwrap_or_default();
    if let Some(b) = d.border {
        non_negative(b, &format!("{side}.border"))?;
    }
    if let Some(s) = d.side {
        non_negative(s, &format!("{side}.side"))?;
    }
    Ok(d)
}

fn strips(
    over: Option<SideOverride>,
    def: SideDefaults,
    side: &str,
    unit: f64,
) -> std::result::Result<SideStrips, String> {
    let o = over.unwrap_or_default();
    let border = match o.border {
        Some(b) => non_negative(b, &format!("{side}.border"))?,
        None => def.border.unwrap_or(0.0),
    };
    let start = match o.side {
        Some(s) => non_negative(s, &format!("{side}.side"))?,
        None => def.side.unwrap_or(0.0),
    };
    let end = match o.side_end {
        Some(s) => non_negative(s, &format!("{side}.side_end"))?,
        None => start,
    };
    Ok(SideStrips {
        border: border * unit,
        side_start: start * unit,
        side_end: end * unit,
    })
}

fn segment(
    sf: &SegmentFile,
    index: usize,
    unit: f64,
    left: SideDefaults,
    right: SideDefaults,
) -> std::result::Result<Segment, String> {
    let kind = sf
        .kind
        .as_deref()
        .ok_or("missing `type` (straight, left or right)")?;
    let shape = match kind {
        "straight" => {
            for (key, v) in [
                ("radius", sf.radius),
                ("end_radius", sf.end_radius),
                ("arc", sf.arc),
            ] {
                if v.is_some() {
                    return Err(format!("a straight has no `{key}` (give only `length`)"));
                }
            }
            let length = sf.length.ok_or("a straight needs a `length`")?;
            Shape::Straight {
                length: positive(length, "length")? * unit,
            }
        }
        "left" | "right" => {
            if sf.length.is_some() {
                return Err(format!(
                    "a {kind} curve has no `length` (give `radius` and `arc`)"
                ));
            }
            let radius = positive(sf.radius.ok_or("a curve needs a `radius`")?, "radius")?;
            let end_radius = match sf.end_radius {
                Some(r) => positive(r, "end_radius")?,
                None => radius,
            };
            let arc = positive(sf.arc.ok_or("a curve needs an `arc` (degrees)")?, "arc")?;
            if arc > 360.0 {
                return Err(format!("`arc` is {arc} degrees, more than a full turn"));
            }
            Shape::Arc {
                turn: if kind == "left" {
                    Turn::Left
                } else {
                    Turn::Right
                },
                radius: radius * unit,
                end_radius: end_radius * unit,
                angle: arc.to_radians(),
            }
        }
        other => {
            return Err(format!(
                "unknown segment type '{other}' (expected straight, left or right)"
            ));
        }
    };
    let spiral = matches!(shape, Shape::Arc { radius, end_radius, .. } if radius != end_radius);
    let steps = match sf.steps {
        Some(n) if !(1..=MAX_STEPS).contains(&n) => {
            return Err(format!(
                "`steps` must be between 1 and {MAX_STEPS}, got {n}"
            ));
        }
        Some(1) if spiral => {
            return Err(
                "a spiral (end_radius != radius) needs `steps` of at least 2 \
                 (or none, for one step per 2 m)"
                    .into(),
            );
        }
        Some(n) => n as u32,
        None if spiral => {
            let n = (shape.nominal_length() / DEFAULT_SPIRAL_STEP_LENGTH).floor() + 1.0;
            n.clamp(2.0, MAX_STEPS as f64) as u32
        }
        None => 1,
    };
    Ok(Segment {
        name: sf.name.clone().unwrap_or_else(|| format!("#{}", index + 1)),
        shape,
        steps,
        left: strips(sf.left, left, "left", unit)?,
        right: strips(sf.right, right, "right", unit)?,
    })
}
