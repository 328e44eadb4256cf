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

use anyhow::{Context as _, Result, bail};
use bayesteer_sim::Track;
use bayesteer_sim::track::{Boundary, Station};
use serde::{Deserialize, Serialize};

use crate::plot::{Anchor, Canvas, LineStyle, Rgb, TextSize};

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
    render(track, params)?
        .save_png(path)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Renders `track` to the bytes of a PNG file.
pub fn render_png_bytes(track: &Track, params: &RenderParams) -> Result<Vec<u8>> {
    Ok(render(track, params)?.png_bytes()?)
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

const BUTT: LineStyle = LineStyle {
    round_ends: false,
    dash: None,
};
const BLACK: Rgb = Rgb::BLACK;
const WHITE: Rgb = Rgb::WHITE;

fn render(track: &Track, params: &RenderParams) -> Result<Canvas> {
    if !(64..=16384).contains(&params.max_size_px) {
        bail!(
            "invalid RenderParams.max_size_px: must be between 64 and 16384, got {}",
            params.max_size_px
        );
    }
    let size = f64::from(params.max_size_px);
    let margin = f64::from(params.margin_px);
    if !(margin.is_finite() && margin >= 0.0 && 2.0 * margin < 0.5 * size) {
        bail!(
            "invalid RenderParams.margin_px: must be at least 0 and under a quarter of the image, \
             got {margin}"
        );
    }
    if !(params.line_px.is_finite() && params.line_px > 0.0) {
        bail!(
            "invalid RenderParams.line_px: must be positive, got {}",
            params.line_px
        );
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
    let mut c = Canvas::new(w, h);
    c.fill(Rgb(218, 230, 206));
    let st = track.stations();
    let line = params.line_px;
    if params.walls {
        draw_runoff(&mut c, track, &view);
    }
    let asphalt = (track.width() * scale).max(2.0) as f32;
    let ends = LineStyle {
        round_ends: track.is_closed(),
        dash: None,
    };
    let centre: Vec<(f32, f32)> = st.iter().map(|s| view.px(s.x, s.y)).collect();
    c.stroke(&centre, Rgb(80, 84, 88), asphalt, &ends);
    for b in [Boundary::LeftEdge, Boundary::RightEdge] {
        c.stroke(&boundary_px(st, b, &view), WHITE, line, &ends);
    }
    if params.walls {
        for b in [Boundary::LeftWall, Boundary::RightWall] {
            c.stroke(&boundary_px(st, b, &view), Rgb(140, 30, 30), line, &ends);
        }
    }
    draw_start(&mut c, track, &view);
    draw_arrow(&mut c, track, &view);
    draw_scale_bar(&mut c, &view, w, h);
    Ok(c)
}

fn boundary_px(st: &[Station], b: Boundary, view: &View) -> Vec<(f32, f32)> {
    st.iter()
        .map(|s| {
            let (x, y) = s.offset_point(b.offset(s));
            view.px(x, y)
        })
        .collect()
}

/// The strip between the walls, one quadrilateral per station interval so
/// that tight curves fill correctly.
fn draw_runoff(c: &mut Canvas, track: &Track, view: &View) {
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
        c.polygon(&poly, Rgb(242, 238, 226), 255);
        i = j;
    }
}

/// A chequered line across the track at s = 0, from wall to wall: two rows
/// of black and white squares.
fn draw_start(c: &mut Canvas, track: &Track, view: &View) {
    let s0 = &track.stations()[0];
    let sq = ((0.1 * track.width() * view.scale) as f32).clamp(3.0, 8.0);
    let (sn, cs) = s0.heading.sin_cos();
    let along = f64::from(sq) / view.scale;
    for row in 0..2 {
        let d = (f64::from(row) - 0.5) * along;
        let end = |off: f64| view.px(s0.x + d * cs - off * sn, s0.y + d * sn + off * cs);
        let (a, b) = (end(-s0.right_wall), end(s0.left_wall));
        c.stroke(&[a, b], WHITE, sq, &BUTT);
        let dash = LineStyle {
            round_ends: false,
            dash: Some([sq, sq, if row == 0 { 0.0 } else { sq }]),
        };
        c.stroke(&[a, b], BLACK, sq, &dash);
    }
}

/// A yellow arrow on the centreline just after the start, pointing in the
/// driving direction; at least 24 px long whatever the scale.
fn draw_arrow(c: &mut Canvas, track: &Track, view: &View) {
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
    c.polygon(&shape, Rgb(250, 200, 20), 255);
    let mut outline = shape.to_vec();
    outline.push(shape[0]);
    c.polyline(&outline, Rgb(40, 30, 0), 1.5);
}

/// A bar of a round length (1, 2 or 5 times a power of ten) about a fifth
/// of the image wide, bottom left, labelled in metres.
fn draw_scale_bar(c: &mut Canvas, view: &View, w: u32, h: u32) {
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
    c.stroke(&[(x0, y), (x1, y)], BLACK, 3.0, &BUTT);
    for x in [x0, x1] {
        c.stroke(&[(x, y - 6.0), (x, y + 6.0)], BLACK, 2.0, &BUTT);
    }
    let label = format!("{} m", metres.round() as u64);
    c.text(x0, y + 17.0, &label, TextSize::Large, Anchor::Left, BLACK);
}
