//! Drawing a track from above to PNG.
//!
//! The picture shows, from the bottom up: the run-off area between the walls
//! (pale), the asphalt of the main track (dark grey), its edges (white), the
//! walls (dark red), a chequered start line across the track at s = 0, a
//! yellow arrow just after it pointing in the driving direction, and a scale
//! bar with its length written under it. North (+y) is up; the image is
//! sized so that the longer side of the track fits
//! [`RenderParams::max_size_px`].

use std::path::Path;

use serde::{Deserialize, Serialize};
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash,
    Transform,
};

use super::{Boundary, Station, Track};
use crate::error::{Result, SimError};

/// How to draw a track.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderParams {
    /// Length of the longer image side, px (64 to 16384).
    pub max_size_px: u32,
    /// Empty border around the track, px.
    pub margin_px: f32,
    /// Width of the edge and wall lines, px.
    pub line_px: f32,
    /// Whether to draw the walls and the run-off area.
    pub walls: bool,
}

impl Default for RenderParams {
    fn default() -> Self {
        RenderParams {
            max_size_px: 1600,
            margin_px: 40.0,
            line_px: 1.5,
            walls: true,
        }
    }
}

/// Renders `track` and writes it to `path` as PNG (overwriting it; the
/// caller decides whether that is allowed).
pub fn render_png(track: &Track, path: &Path, params: &RenderParams) -> Result<()> {
    let bytes = render_png_bytes(track, params)?;
    std::fs::write(path, bytes).map_err(|source| SimError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Renders `track` to the bytes of a PNG file.
pub fn render_png_bytes(track: &Track, params: &RenderParams) -> Result<Vec<u8>> {
    let pixmap = render(track, params)?;
    pixmap
        .encode_png()
        .map_err(|e| SimError::param("RenderParams", format!("PNG encoding failed: {e}")))
}

/// World-to-pixel mapping: x right, y up in the world; y down in the image.
struct View {
    min_x: f64,
    max_y: f64,
    scale: f64,
    margin: f64,
}

impl View {
    fn px(&self, x: f64, y: f64) -> (f32, f32) {
        (
            (self.margin + (x - self.min_x) * self.scale) as f32,
            (self.margin + (self.max_y - y) * self.scale) as f32,
        )
    }
}

/// Height of the band under the track that holds the scale bar, px.
const LEGEND_PX: f64 = 48.0;

fn render(track: &Track, params: &RenderParams) -> Result<Pixmap> {
    if !(64..=16384).contains(&params.max_size_px) {
        return Err(SimError::param(
            "RenderParams.max_size_px",
            format!("must be between 64 and 16384, got {}", params.max_size_px),
        ));
    }
    let size = f64::from(params.max_size_px);
    let margin = f64::from(params.margin_px);
    if !(margin.is_finite() && margin >= 0.0 && 2.0 * margin < 0.5 * size) {
        return Err(SimError::param(
            "RenderParams.margin_px",
            format!("must be at least 0 and under a quarter of the image, got {margin}"),
        ));
    }
    if !(params.line_px.is_finite() && params.line_px > 0.0) {
        return Err(SimError::param(
            "RenderParams.line_px",
            format!("must be positive, got {}", params.line_px),
        ));
    }
    let mut bb = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for c in track.chunks().iter().filter(|c| c.boundary.is_wall()) {
        bb[0] = bb[0].min(c.aabb[0]);
        bb[1] = bb[1].min(c.aabb[1]);
        bb[2] = bb[2].max(c.aabb[2]);
        bb[3] = bb[3].max(c.aabb[3]);
    }
    let (ex, ey) = ((bb[2] - bb[0]).max(1.0), (bb[3] - bb[1]).max(1.0));
    let scale = (size - 2.0 * margin) / ex.max(ey);
    let view = View {
        min_x: bb[0],
        max_y: bb[3],
        scale,
        margin,
    };
    let w = (ex * scale + 2.0 * margin).ceil() as u32;
    let h = (ey * scale + 2.0 * margin + LEGEND_PX).ceil() as u32;
    let mut pm = Pixmap::new(w.max(1), h.max(1))
        .ok_or_else(|| SimError::param("RenderParams", format!("cannot make a {w} x {h} image")))?;
    pm.fill(Color::from_rgba8(218, 230, 206, 255));
    let st = track.stations();
    let line = params.line_px;
    if params.walls {
        draw_runoff(&mut pm, track, &view);
    }
    let asphalt = (track.width() * scale).max(2.0) as f32;
    let cap = if track.is_closed() {
        LineCap::Round
    } else {
        LineCap::Butt
    };
    let centre: Vec<(f32, f32)> = st.iter().map(|s| view.px(s.x, s.y)).collect();
    stroke_line(&mut pm, &centre, [80, 84, 88], asphalt, cap, None);
    for b in [Boundary::LeftEdge, Boundary::RightEdge] {
        stroke_line(
            &mut pm,
            &boundary_px(st, b, &view),
            [255, 255, 255],
            line,
            cap,
            None,
        );
    }
    if params.walls {
        for b in [Boundary::LeftWall, Boundary::RightWall] {
            stroke_line(
                &mut pm,
                &boundary_px(st, b, &view),
                [140, 30, 30],
                line,
                cap,
                None,
            );
        }
    }
    draw_start(&mut pm, track, &view);
    draw_arrow(&mut pm, track, &view);
    draw_scale_bar(&mut pm, &view, w, h);
    Ok(pm)
}

fn boundary_px(st: &[Station], b: Boundary, view: &View) -> Vec<(f32, f32)> {
    st.iter()
        .map(|s| {
            let (x, y) = s.offset_point(b.offset(s));
            view.px(x, y)
        })
        .collect()
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    p.anti_alias = true;
    p
}

fn stroke_line(
    pm: &mut Pixmap,
    pts: &[(f32, f32)],
    rgb: [u8; 3],
    width: f32,
    cap: LineCap,
    dash: Option<StrokeDash>,
) {
    let mut pb = PathBuilder::new();
    for (i, &(x, y)) in pts.iter().enumerate() {
        if i == 0 {
            pb.move_to(x, y);
        } else {
            pb.line_to(x, y);
        }
    }
    let Some(path) = pb.finish() else { return };
    let stroke = Stroke {
        width,
        line_cap: cap,
        line_join: LineJoin::Round,
        dash,
        ..Stroke::default()
    };
    pm.stroke_path(&path, &paint(rgb), &stroke, Transform::identity(), None);
}

fn fill_polygon(pm: &mut Pixmap, pts: &[(f32, f32)], rgb: [u8; 3]) {
    let mut pb = PathBuilder::new();
    for (i, &(x, y)) in pts.iter().enumerate() {
        if i == 0 {
            pb.move_to(x, y);
        } else {
            pb.line_to(x, y);
        }
    }
    pb.close();
    if let Some(path) = pb.finish() {
        pm.fill_path(
            &path,
            &paint(rgb),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
    }
}

/// The strip between the walls, one quadrilateral per station interval so
/// that tight curves fill correctly.
fn draw_runoff(pm: &mut Pixmap, track: &Track, view: &View) {
    let st = track.stations();
    let left = boundary_px(st, Boundary::LeftWall, view);
    let right = boundary_px(st, Boundary::RightWall, view);
    // Group intervals into runs of ~20 stations for fewer, seam-free paths.
    let n = st.len();
    let mut i = 0;
    while i + 1 < n {
        let j = (i + 20).min(n - 1);
        let mut poly: Vec<(f32, f32)> = left[i..=j].to_vec();
        poly.extend(right[i..=j].iter().rev());
        fill_polygon(pm, &poly, [242, 238, 226]);
        i = j;
    }
}

/// A chequered line across the track at s = 0, from wall to wall: two rows
/// of black and white squares.
fn draw_start(pm: &mut Pixmap, track: &Track, view: &View) {
    let s0 = &track.stations()[0];
    let sq = ((0.1 * track.width() * view.scale) as f32).clamp(3.0, 8.0);
    let (sn, cs) = s0.heading.sin_cos();
    let along = f64::from(sq) / view.scale;
    for row in 0..2 {
        let d = (f64::from(row) - 0.5) * along;
        let end = |off: f64| view.px(s0.x + d * cs - off * sn, s0.y + d * sn + off * cs);
        let (a, b) = (end(-s0.right_wall), end(s0.left_wall));
        stroke_line(pm, &[a, b], [255, 255, 255], sq, LineCap::Butt, None);
        let dash = StrokeDash::new(vec![sq, sq], if row == 0 { 0.0 } else { sq });
        stroke_line(pm, &[a, b], [0, 0, 0], sq, LineCap::Butt, dash);
    }
}

/// A yellow arrow on the centreline just after the start, pointing in the
/// driving direction; at least 24 px long whatever the scale.
fn draw_arrow(pm: &mut Pixmap, track: &Track, view: &View) {
    let len_px = (2.5 * track.width() * view.scale).max(24.0);
    let len = len_px / view.scale;
    let s_mid = (0.6 * len + 2.0).min(0.5 * track.length());
    let p = track.pose_at(s_mid);
    let (sn, cs) = p.heading.sin_cos();
    let at = |along: f64, side: f64| {
        view.px(
            p.x + along * len * cs - side * len * sn,
            p.y + along * len * sn + side * len * cs,
        )
    };
    let shape = [
        at(0.5, 0.0),
        at(0.0, 0.35),
        at(0.0, 0.13),
        at(-0.5, 0.13),
        at(-0.5, -0.13),
        at(0.0, -0.13),
        at(0.0, -0.35),
    ];
    fill_polygon(pm, &shape, [250, 200, 20]);
    let mut outline = shape.to_vec();
    outline.push(shape[0]);
    stroke_line(pm, &outline, [40, 30, 0], 1.5, LineCap::Round, None);
}

/// A bar of a round length (1, 2 or 5 times a power of ten) about a fifth
/// of the image wide, bottom left, labelled in metres.
fn draw_scale_bar(pm: &mut Pixmap, view: &View, w: u32, h: u32) {
    let target = 0.2 * f64::from(w) / view.scale;
    let p10 = 10f64.powf(target.log10().floor());
    let metres = [5.0, 2.0, 1.0]
        .iter()
        .map(|m| m * p10)
        .find(|&m| m <= target)
        .unwrap_or(p10);
    let x0 = view.margin.max(10.0) as f32;
    let y = h as f32 - 32.0;
    let x1 = x0 + (metres * view.scale) as f32;
    stroke_line(pm, &[(x0, y), (x1, y)], [0, 0, 0], 3.0, LineCap::Butt, None);
    for x in [x0, x1] {
        stroke_line(
            pm,
            &[(x, y - 6.0), (x, y + 6.0)],
            [0, 0, 0],
            2.0,
            LineCap::Butt,
            None,
        );
    }
    let label = format!("{} m", metres.round() as u64);
    draw_text(pm, &label, x0, y + 9.0, 3.0);
}

/// A 3x5 (and 5x5 for `m`) pixel font for the scale label: digits, `m`,
/// `k`, space. No crate draws text without a font file, and the label needs
/// only these.
fn glyph(c: char) -> &'static [&'static str; 5] {
    match c {
        '0' => &["###", "#.#", "#.#", "#.#", "###"],
        '1' => &[".#.", "##.", ".#.", ".#.", "###"],
        '2' => &["###", "..#", "###", "#..", "###"],
        '3' => &["###", "..#", "###", "..#", "###"],
        '4' => &["#.#", "#.#", "###", "..#", "..#"],
        '5' => &["###", "#..", "###", "..#", "###"],
        '6' => &["###", "#..", "###", "#.#", "###"],
        '7' => &["###", "..#", "..#", "..#", "..#"],
        '8' => &["###", "#.#", "###", "#.#", "###"],
        '9' => &["###", "#.#", "###", "..#", "###"],
        'm' => &[".....", "####.", "#.#.#", "#.#.#", "#.#.#"],
        'k' => &["#..", "#.#", "##.", "#.#", "#.#"],
        _ => &["..", "..", "..", "..", ".."],
    }
}

fn draw_text(pm: &mut Pixmap, text: &str, x: f32, y: f32, dot: f32) {
    let p = paint([0, 0, 0]);
    let mut cx = x;
    for c in text.chars() {
        let g = glyph(c);
        for (row, bits) in g.iter().enumerate() {
            for (col, b) in bits.bytes().enumerate() {
                if b == b'#' {
                    let r = Rect::from_xywh(cx + col as f32 * dot, y + row as f32 * dot, dot, dot);
                    if let Some(r) = r {
                        pm.fill_rect(r, &p, Transform::identity(), None);
                    }
                }
            }
        }
        cx += (g[0].len() as f32 + 1.0) * dot;
    }
}
