//! A raster canvas for figures: anti-aliased lines and fills from tiny-skia,
//! text in embedded-graphics' monospace bitmap fonts, PNG output.

use std::path::Path;

use embedded_graphics::Drawable;
use embedded_graphics::mono_font::ascii::{FONT_6X10, FONT_9X15_BOLD};
use embedded_graphics::mono_font::{MonoFont, MonoTextStyle};
use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, Pixel, Point, RgbColor, Size};
use embedded_graphics::text::{Alignment, Baseline, Text, TextStyleBuilder};
use tiny_skia::{
    FillRule, Paint, PathBuilder, Pixmap, PremultipliedColorU8, Rect, Stroke, Transform,
};

/// An opaque colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// White.
    pub const WHITE: Rgb = Rgb(255, 255, 255);
    /// Mid grey for grids and secondary lines.
    pub const GREY: Rgb = Rgb(150, 150, 150);
    /// Light grey for grid lines.
    pub const LIGHT: Rgb = Rgb(225, 225, 225);
    /// The colour of the network driving (blue).
    pub const NETWORK: Rgb = Rgb(31, 119, 180);
    /// The colour of the safety driver (orange-red).
    pub const SAFETY: Rgb = Rgb(214, 39, 40);
    /// A categorical palette (matplotlib's tab10, first six).
    pub const PALETTE: [Rgb; 6] = [
        Rgb(31, 119, 180),
        Rgb(255, 127, 14),
        Rgb(44, 160, 44),
        Rgb(214, 39, 40),
        Rgb(148, 103, 189),
        Rgb(140, 86, 75),
    ];
}

/// Text size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TextSize {
    /// 6x10 pixel glyphs, for tick labels and legends.
    Small,
    /// 9x15 bold glyphs, for titles.
    Large,
}

impl TextSize {
    fn font(self) -> &'static MonoFont<'static> {
        match self {
            TextSize::Small => &FONT_6X10,
            TextSize::Large => &FONT_9X15_BOLD,
        }
    }

    /// Width of one glyph, px.
    pub fn char_width(self) -> f32 {
        match self {
            TextSize::Small => 6.0,
            TextSize::Large => 9.0,
        }
    }
}

/// Horizontal anchoring of a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The text starts at x.
    Left,
    /// The text is centred on x.
    Centre,
    /// The text ends at x.
    Right,
}

/// How a line is stroked (joins are always round).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineStyle {
    /// Round ends (`true`) or ends cut square at the end points.
    pub round_ends: bool,
    /// Dashes `[on, off, offset]`, px; `None` for a solid line.
    pub dash: Option<[f32; 3]>,
}

impl Default for LineStyle {
    fn default() -> Self {
        LineStyle {
            round_ends: true,
            dash: None,
        }
    }
}

/// A white canvas of a fixed size in pixels.
#[derive(Clone)]
pub struct Canvas {
    pixmap: Pixmap,
}

impl Canvas {
    /// A white canvas of `width` x `height` pixels (at least 1 x 1).
    pub fn new(width: u32, height: u32) -> Canvas {
        let mut pixmap = Pixmap::new(width.max(1), height.max(1))
            .unwrap_or_else(|| Pixmap::new(1, 1).expect("a 1x1 pixmap always fits"));
        pixmap.fill(tiny_skia::Color::WHITE);
        Canvas { pixmap }
    }

    /// Width, px.
    pub fn width(&self) -> f32 {
        self.pixmap.width() as f32
    }

    /// Height, px.
    pub fn height(&self) -> f32 {
        self.pixmap.height() as f32
    }

    /// How many pixels are exactly `color` (opaque).
    pub fn count_pixels(&self, color: Rgb) -> usize {
        self.pixmap
            .pixels()
            .iter()
            .filter(|p| {
                p.alpha() == 255 && (p.red(), p.green(), p.blue()) == (color.0, color.1, color.2)
            })
            .count()
    }

    /// The colour of pixel (`x`, `y`) (the canvas is opaque: every drawing
    /// blends onto its white or filled background); `None` outside it.
    pub fn pixel(&self, x: u32, y: u32) -> Option<Rgb> {
        let p = self.pixmap.pixel(x, y)?;
        Some(Rgb(p.red(), p.green(), p.blue()))
    }

    /// Every pixel's colour, row by row from the top left.
    pub fn pixels(&self) -> impl Iterator<Item = Rgb> + '_ {
        self.pixmap
            .pixels()
            .iter()
            .map(|p| Rgb(p.red(), p.green(), p.blue()))
    }

    /// Copies `other` onto this canvas with its top left corner at
    /// (`x`, `y`), px; what falls outside is cut off.
    pub fn paste(&mut self, other: &Canvas, x: i32, y: i32) {
        self.pixmap.draw_pixmap(
            x,
            y,
            other.pixmap.as_ref(),
            &tiny_skia::PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }

    fn paint(color: Rgb, alpha: u8) -> Paint<'static> {
        let mut p = Paint::default();
        p.set_color_rgba8(color.0, color.1, color.2, alpha);
        p.anti_alias = true;
        p
    }

    /// Fills the whole canvas with `color`.
    pub fn fill(&mut self, color: Rgb) {
        self.pixmap
            .fill(tiny_skia::Color::from_rgba8(color.0, color.1, color.2, 255));
    }

    /// Strokes a polyline through `points` (px) with round ends;
    /// non-finite points break it.
    pub fn polyline(&mut self, points: &[(f32, f32)], color: Rgb, width: f32) {
        self.stroke(points, color, width, &LineStyle::default());
    }

    /// Strokes a polyline through `points` (px) in `style`; non-finite
    /// points break it.
    pub fn stroke(&mut self, points: &[(f32, f32)], color: Rgb, width: f32, style: &LineStyle) {
        let mut pb = PathBuilder::new();
        let mut pen_down = false;
        for &(x, y) in points {
            if !(x.is_finite() && y.is_finite()) {
                pen_down = false;
                continue;
            }
            if pen_down {
                pb.line_to(x, y);
            } else {
                pb.move_to(x, y);
                pen_down = true;
            }
        }
        if let Some(path) = pb.finish() {
            let dash = style
                .dash
                .and_then(|[on, off, offset]| tiny_skia::StrokeDash::new(vec![on, off], offset));
            let stroke = Stroke {
                width,
                line_join: tiny_skia::LineJoin::Round,
                line_cap: if style.round_ends {
                    tiny_skia::LineCap::Round
                } else {
                    tiny_skia::LineCap::Butt
                },
                dash,
                ..Stroke::default()
            };
            self.pixmap.stroke_path(
                &path,
                &Self::paint(color, 255),
                &stroke,
                Transform::identity(),
                None,
            );
        }
    }

    /// A straight line segment.
    pub fn line(&mut self, a: (f32, f32), b: (f32, f32), color: Rgb, width: f32) {
        self.polyline(&[a, b], color, width);
    }

    /// Fills an axis-aligned rectangle, optionally translucent.
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, color: Rgb, alpha: u8) {
        if let Some(r) = Rect::from_xywh(x, y, w.max(0.0), h.max(0.0)) {
            self.pixmap
                .fill_rect(r, &Self::paint(color, alpha), Transform::identity(), None);
        }
    }

    /// Fills a closed polygon.
    pub fn polygon(&mut self, points: &[(f32, f32)], color: Rgb, alpha: u8) {
        let mut pb = PathBuilder::new();
        for (i, &(x, y)) in points.iter().enumerate() {
            if i == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
        pb.close();
        if let Some(path) = pb.finish() {
            self.pixmap.fill_path(
                &path,
                &Self::paint(color, alpha),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }

    /// A filled circle (a marker).
    pub fn dot(&mut self, x: f32, y: f32, radius: f32, color: Rgb) {
        if let Some(path) = PathBuilder::from_circle(x, y, radius.max(0.1)) {
            self.pixmap.fill_path(
                &path,
                &Self::paint(color, 255),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }

    /// Draws `text` with its vertical middle at `y`.
    pub fn text(&mut self, x: f32, y: f32, text: &str, size: TextSize, anchor: Anchor, color: Rgb) {
        let style = MonoTextStyle::new(size.font(), Rgb888::new(color.0, color.1, color.2));
        let align = match anchor {
            Anchor::Left => Alignment::Left,
            Anchor::Centre => Alignment::Center,
            Anchor::Right => Alignment::Right,
        };
        let ts = TextStyleBuilder::new()
            .alignment(align)
            .baseline(Baseline::Middle)
            .build();
        let mut target = PixmapTarget(&mut self.pixmap);
        // Drawing into a pixmap cannot fail (PixmapTarget's error is Infallible).
        let _ = Text::with_text_style(
            text,
            Point::new(x.round() as i32, y.round() as i32),
            style,
            ts,
        )
        .draw(&mut target);
    }

    /// Writes the canvas as a PNG file.
    pub fn save_png(&self, path: &Path) -> std::io::Result<()> {
        let bytes = self
            .pixmap
            .encode_png()
            .map_err(|e| std::io::Error::other(format!("PNG encoding failed: {e}")))?;
        std::fs::write(path, bytes)
    }

    /// The PNG bytes of the canvas.
    pub fn png_bytes(&self) -> std::io::Result<Vec<u8>> {
        self.pixmap
            .encode_png()
            .map_err(|e| std::io::Error::other(format!("PNG encoding failed: {e}")))
    }
}

/// embedded-graphics draws text pixel by pixel into the tiny-skia pixmap.
struct PixmapTarget<'a>(&'a mut Pixmap);

impl OriginDimensions for PixmapTarget<'_> {
    fn size(&self) -> Size {
        Size::new(self.0.width(), self.0.height())
    }
}

impl DrawTarget for PixmapTarget<'_> {
    type Color = Rgb888;
    type Error = std::convert::Infallible;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Self::Color>>,
    {
        let (w, h) = (self.0.width() as i32, self.0.height() as i32);
        let data = self.0.pixels_mut();
        for Pixel(p, c) in pixels {
            if p.x >= 0
                && p.y >= 0
                && p.x < w
                && p.y < h
                && let Some(px) = PremultipliedColorU8::from_rgba(c.r(), c.g(), c.b(), 255)
            {
                data[(p.y * w + p.x) as usize] = px;
            }
        }
        Ok(())
    }
}
