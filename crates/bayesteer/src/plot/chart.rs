//! Line charts with axes, ticks, labels, a legend, threshold lines and
//! shaded x bands (who was driving), stacked into figures.

use super::canvas::{Anchor, Canvas, Rgb, TextSize};
use super::ticks::{label, nice_ticks, padded_range};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A line through the points.
    Line,
    /// A dot at each point.
    Dots,
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// x values.
    pub xs: Vec<f64>,
    /// y values (non-finite values break the line).
    pub ys: Vec<f64>,
    /// Colour.
    pub color: Rgb,
    /// Line width or dot radius, px.
    pub width: f32,
    /// Line or dots.
    pub style: Style,
}

impl Series {
    /// A line series.
    pub fn line(label: impl Into<String>, xs: Vec<f64>, ys: Vec<f64>, color: Rgb) -> Series {
        Series {
            label: label.into(),
            xs,
            ys,
            color,
            width: 1.5,
            style: Style::Line,
        }
    }
}

/// A horizontal reference line (a threshold).
#[derive(Debug, Clone)]
pub struct HLine {
    /// Its y value.
    pub y: f64,
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: Rgb,
}

/// A shaded range of x.
#[derive(Debug, Clone)]
pub struct Band {
    /// Start x.
    pub x0: f64,
    /// End x.
    pub x1: f64,
    /// Colour (drawn translucent).
    pub color: Rgb,
}

/// One panel.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title above the panel.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Threshold lines.
    pub hlines: Vec<HLine>,
    /// Shaded x ranges.
    pub bands: Vec<Band>,
    /// Fixed x range; the data's when absent.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; the data's when absent.
    pub y_range: Option<(f64, f64)>,
}

/// Margins around the plotting area, px: left, right, top, bottom.
const MARGIN: (f32, f32, f32, f32) = (62.0, 16.0, 24.0, 34.0);

impl Chart {
    /// Draws the panel into the rectangle `(x, y, w, h)` of `canvas`.
    pub fn draw(&self, canvas: &mut Canvas, x: f32, y: f32, w: f32, h: f32) {
        let (l, r, t, b) = MARGIN;
        let (px, py, pw, ph) = (x + l, y + t, (w - l - r).max(10.0), (h - t - b).max(10.0));
        let (x0, x1) = self
            .x_range
            .unwrap_or_else(|| padded_range(self.series.iter().flat_map(|s| s.xs.iter())));
        let (y0, y1) = self.y_range.unwrap_or_else(|| {
            let hl: Vec<f64> = self.hlines.iter().map(|h| h.y).collect();
            padded_range(
                self.series
                    .iter()
                    .flat_map(|s| s.ys.iter())
                    .chain(hl.iter()),
            )
        });
        let sx = |v: f64| px + ((v - x0) / (x1 - x0)) as f32 * pw;
        let sy = |v: f64| py + ph - ((v - y0) / (y1 - y0)) as f32 * ph;
        let clamp_y = |v: f32| v.clamp(py, py + ph);
        for band in &self.bands {
            let (a, b) = (sx(band.x0).max(px), sx(band.x1).min(px + pw));
            if b > a {
                canvas.rect(a, py, b - a, ph, band.color, 50);
            }
        }
        for tx in nice_ticks(x0, x1, 6) {
            let xx = sx(tx);
            canvas.line((xx, py), (xx, py + ph), Rgb::LIGHT, 1.0);
            canvas.text(
                xx,
                py + ph + 10.0,
                &label(tx),
                TextSize::Small,
                Anchor::Centre,
                Rgb::BLACK,
            );
        }
        for ty in nice_ticks(y0, y1, 5) {
            let yy = sy(ty);
            canvas.line((px, yy), (px + pw, yy), Rgb::LIGHT, 1.0);
            canvas.text(
                px - 4.0,
                yy,
                &label(ty),
                TextSize::Small,
                Anchor::Right,
                Rgb::BLACK,
            );
        }
        for hl in &self.hlines {
            if hl.y >= y0 && hl.y <= y1 {
                let yy = sy(hl.y);
                dashed(canvas, (px, yy), (px + pw, yy), hl.color);
            }
        }
        for s in &self.series {
            match s.style {
                Style::Line => {
                    let pts: Vec<(f32, f32)> =
                        s.xs.iter()
                            .zip(&s.ys)
                            .map(|(&a, &b)| {
                                if b.is_finite() {
                                    (sx(a), clamp_y(sy(b)))
                                } else {
                                    (f32::NAN, f32::NAN)
                                }
                            })
                            .collect();
                    canvas.polyline(&pts, s.color, s.width);
                }
                Style::Dots => {
                    for (&a, &b) in s.xs.iter().zip(&s.ys) {
                        if b.is_finite() && b >= y0 && b <= y1 {
                            canvas.dot(sx(a), sy(b), s.width, s.color);
                        }
                    }
                }
            }
        }
        // Frame, labels, title.
        let frame = [
            (px, py),
            (px + pw, py),
            (px + pw, py + ph),
            (px, py + ph),
            (px, py),
        ];
        canvas.polyline(&frame, Rgb::BLACK, 1.0);
        canvas.text(
            px + pw / 2.0,
            py + ph + 24.0,
            &self.x_label,
            TextSize::Small,
            Anchor::Centre,
            Rgb::BLACK,
        );
        canvas.text(
            x + 4.0,
            py - 10.0,
            &self.y_label,
            TextSize::Small,
            Anchor::Left,
            Rgb::BLACK,
        );
        canvas.text(
            px + pw / 2.0,
            y + 9.0,
            &self.title,
            TextSize::Large,
            Anchor::Centre,
            Rgb::BLACK,
        );
        self.legend(canvas, px + pw - 6.0, py + 8.0);
    }

    fn legend(&self, canvas: &mut Canvas, right: f32, top: f32) {
        let entries: Vec<(&str, Rgb)> = self
            .series
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| (s.label.as_str(), s.color))
            .chain(
                self.hlines
                    .iter()
                    .filter(|h| !h.label.is_empty())
                    .map(|h| (h.label.as_str(), h.color)),
            )
            .collect();
        if entries.is_empty() {
            return;
        }
        let chars = entries.iter().map(|e| e.0.len()).max().unwrap_or(0) as f32;
        let w = chars * TextSize::Small.char_width() + 30.0;
        let h = entries.len() as f32 * 13.0 + 6.0;
        let x = right - w;
        canvas.rect(x, top, w, h, Rgb::WHITE, 220);
        for (i, (text, color)) in entries.iter().enumerate() {
            let yy = top + 9.0 + i as f32 * 13.0;
            canvas.line((x + 4.0, yy), (x + 20.0, yy), *color, 2.0);
            canvas.text(
                x + 24.0,
                yy,
                text,
                TextSize::Small,
                Anchor::Left,
                Rgb::BLACK,
            );
        }
    }
}

fn dashed(canvas: &mut Canvas, a: (f32, f32), b: (f32, f32), color: Rgb) {
    let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    let n = (len / 8.0).floor() as usize;
    for i in (0..n).step_by(2) {
        let t0 = i as f32 / n as f32;
        let t1 = (i + 1) as f32 / n as f32;
        canvas.line(
            (a.0 + (b.0 - a.0) * t0, a.1 + (b.1 - a.1) * t0),
            (a.0 + (b.0 - a.0) * t1, a.1 + (b.1 - a.1) * t1),
            color,
            1.2,
        );
    }
}

/// Stacks `charts` in one column of panels `panel_height` px high each.
pub fn column(width: u32, panel_height: u32, charts: &[Chart]) -> Canvas {
    let mut canvas = Canvas::new(width, panel_height * charts.len().max(1) as u32);
    for (i, c) in charts.iter().enumerate() {
        let y = (i as u32 * panel_height) as f32;
        c.draw(&mut canvas, 0.0, y, width as f32, panel_height as f32);
    }
    canvas
}
