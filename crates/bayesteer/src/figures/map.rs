//! Maps of a drive seen from above: the track's edges, and the driven path
//! coloured either by who drove (network or safety driver, handovers
//! marked) or by the network's MC std on a colour scale, and the track's
//! hairpins ([`bayesteer_sim::track::hairpin`]) underlaid in orange.

use bayesteer_sim::Track;
use bayesteer_sim::track::Boundary;
use bayesteer_sim::track::hairpin::{HAIRPIN_TURN_DEG, HAIRPIN_WINDOW_M, hairpins};

use crate::drive::TickLog;
use crate::plot::{Anchor, Canvas, Rgb, TextSize};

/// What colours the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapColouring {
    /// Blue where the network drove, red where the safety driver did.
    Driver,
    /// The network's MC std, on a viridis-like scale.
    Std,
}

/// The colour hairpins are underlaid in.
const HAIRPIN: Rgb = Rgb(255, 170, 60);

/// A point of the viridis colour map at `t` in 0..1.
fn viridis(t: f64) -> Rgb {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A map's frame: the canvas with the track's edges and walls, its
/// hairpins underlaid, the start line, the title and the hairpin legend,
/// and the projection from track to pixel coordinates. Every map of the
/// project draws its data on one.
pub(crate) struct MapFrame {
    /// The canvas.
    pub canvas: Canvas,
    /// Track to pixel coordinates.
    pub proj: MapProjection,
    /// y of the first legend row, px.
    pub legend_y: f32,
}

/// Track to pixel coordinates of a [`MapFrame`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct MapProjection {
    x0: f64,
    y1: f64,
    scale: f64,
    margin: f64,
    top: f64,
}

/// The mark of a handover on a map: a safety-driver dot with a white
/// centre at pixel (`x`, `y`).
pub(crate) fn handover_marker(c: &mut Canvas, x: f32, y: f32) {
    c.dot(x, y, 5.0, Rgb::SAFETY);
    c.dot(x, y, 2.0, Rgb::WHITE);
}

impl MapProjection {
    /// Pixels per metre.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The pixel of track point (x, y).
    pub fn px(&self, x: f64, y: f64) -> (f32, f32) {
        (
            (self.margin + (x - self.x0) * self.scale) as f32,
            (self.top + self.margin + (self.y1 - y) * self.scale) as f32,
        )
    }
}

impl MapFrame {
    /// The frame of `track`, `size` px on its longer side.
    pub fn new(track: &Track, size: u32) -> MapFrame {
        let st = track.stations();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for s in st {
            for b in [Boundary::LeftWall, Boundary::RightWall] {
                let (x, y) = s.offset_point(b.offset(s));
                x0 = x0.min(x);
                y0 = y0.min(y);
                x1 = x1.max(x);
                y1 = y1.max(y);
            }
        }
        let (top, margin, legend) = (30.0, 20.0, 60.0);
        let span = (x1 - x0).max(y1 - y0).max(1.0);
        let scale = (size as f64 - 2.0 * margin) / span;
        let w = ((x1 - x0) * scale + 2.0 * margin).ceil() as u32;
        let h = ((y1 - y0) * scale + 2.0 * margin + top + legend).ceil() as u32;
        let proj = MapProjection {
            x0,
            y1,
            scale,
            margin,
            top,
        };
        let mut f = MapFrame {
            canvas: Canvas::new(w.max(300), h),
            proj,
            legend_y: 0.0,
        };
        for b in Boundary::ALL {
            let pts: Vec<(f32, f32)> = st
                .iter()
                .map(|s| {
                    let (x, y) = s.offset_point(b.offset(s));
                    proj.px(x, y)
                })
                .collect();
            let (color, width) = if b.is_wall() {
                (Rgb(200, 200, 200), 0.8)
            } else {
                (Rgb(90, 90, 90), 1.0)
            };
            f.canvas.polyline(&pts, color, width);
        }
        for pin in hairpins(track) {
            let n = ((pin.end_s - pin.start_s).ceil() as usize).max(1);
            let pts: Vec<(f32, f32)> = (0..=n)
                .map(|k| {
                    let p = track
                        .pose_at(pin.start_s + (pin.end_s - pin.start_s) * k as f64 / n as f64);
                    proj.px(p.x, p.y)
                })
                .collect();
            f.canvas.polyline(&pts, HAIRPIN, 9.0);
        }
        f.legend_y = f.canvas.height() - (0.65 * legend) as f32;
        f
    }

    /// The legend of a map coloured by who drove: the network's and the
    /// safety driver's colours and the handover marker.
    pub fn driver_legend(&mut self) {
        let (c, ly) = (&mut self.canvas, self.legend_y);
        c.line((20.0, ly), (45.0, ly), Rgb::NETWORK, 3.0);
        c.text(
            50.0,
            ly,
            "network",
            TextSize::Small,
            Anchor::Left,
            Rgb::BLACK,
        );
        c.line((120.0, ly), (145.0, ly), Rgb::SAFETY, 3.0);
        c.text(
            150.0,
            ly,
            "safety driver",
            TextSize::Small,
            Anchor::Left,
            Rgb::BLACK,
        );
        handover_marker(c, 255.0, ly);
        c.text(
            265.0,
            ly,
            "handover",
            TextSize::Small,
            Anchor::Left,
            Rgb::BLACK,
        );
    }

    /// A colour scale in the legend: `colour` from 0 to 1, named `label`,
    /// spanning `range`.
    pub fn gradient_legend(&mut self, colour: fn(f64) -> Rgb, label: &str, range: &str) {
        let (c, ly) = (&mut self.canvas, self.legend_y);
        for k in 0..100 {
            let x = 20.0 + k as f32 * 1.6;
            c.rect(x, ly - 5.0, 1.7, 10.0, colour(k as f64 / 99.0), 255);
        }
        c.text(
            20.0,
            ly - 12.0,
            label,
            TextSize::Small,
            Anchor::Left,
            Rgb::BLACK,
        );
        c.text(185.0, ly, range, TextSize::Small, Anchor::Left, Rgb::BLACK);
    }

    /// Draws what goes over the data: the start line, the title, the
    /// hairpin legend and the note on the arrow.
    pub fn finish(&mut self, track: &Track, title: &str) {
        let proj = self.proj;
        // Start line and direction.
        let s0 = track.pose_at(0.0);
        let (a, b) = (
            proj.px(s0.x, s0.y),
            proj.px(
                s0.x + 30.0 * s0.heading.cos(),
                s0.y + 30.0 * s0.heading.sin(),
            ),
        );
        let c = &mut self.canvas;
        c.line(a, b, Rgb::BLACK, 2.0);
        c.dot(a.0, a.1, 3.5, Rgb::BLACK);
        c.text(
            c.width() / 2.0,
            14.0,
            title,
            TextSize::Large,
            Anchor::Centre,
            Rgb::BLACK,
        );
        let ly = self.legend_y;
        let ly2 = ly + 20.0;
        c.line((20.0, ly2), (45.0, ly2), HAIRPIN, 7.0);
        c.text(
            50.0,
            ly2,
            &format!(
                "hairpin: turns {HAIRPIN_TURN_DEG:.0} deg or more within {HAIRPIN_WINDOW_M:.0} m"
            ),
            TextSize::Small,
            Anchor::Left,
            Rgb::BLACK,
        );
        c.text(
            c.width() - 10.0,
            ly2,
            "black arrow: start, driving direction",
            TextSize::Small,
            Anchor::Right,
            Rgb::GREY,
        );
    }
}

/// The map of `ticks` driven on `track`, `size` px on its longer side.
pub fn drive_map(
    track: &Track,
    ticks: &TickLog,
    colouring: MapColouring,
    title: &str,
    size: u32,
) -> Canvas {
    let mut frame = MapFrame::new(track, size);
    let proj = frame.proj;
    let px = |x: f64, y: f64| proj.px(x, y);
    let c = &mut frame.canvas;
    let max_std = ticks.std.iter().cloned().fold(0.0f64, f64::max).max(1e-12);
    let step = (ticks.len() / 4000).max(1);
    let idx: Vec<usize> = (0..ticks.len()).step_by(step).collect();
    for w2 in idx.windows(2) {
        let (i, j) = (w2[0], w2[1]);
        let color = match colouring {
            MapColouring::Driver if ticks.manual[i] => Rgb::SAFETY,
            MapColouring::Driver => Rgb::NETWORK,
            MapColouring::Std => viridis(ticks.std[i] / max_std),
        };
        c.line(
            px(ticks.x[i], ticks.y[i]),
            px(ticks.x[j], ticks.y[j]),
            color,
            2.5,
        );
    }
    if colouring == MapColouring::Driver {
        for i in 1..ticks.len() {
            if ticks.manual[i] && !ticks.manual[i - 1] {
                let (x, y) = px(ticks.x[i], ticks.y[i]);
                handover_marker(c, x, y);
            }
        }
    }
    frame.finish(track, title);
    match colouring {
        MapColouring::Driver => frame.driver_legend(),
        MapColouring::Std => frame.gradient_legend(
            viridis,
            "MC std of the steering",
            &format!("0 .. {max_std:.3}"),
        ),
    }
    frame.canvas
}

#[cfg(test)]
mod tests {
    use super::*;
    use bayesteer_sim::track::catalog::load_track;

    #[test]
    fn hairpins_are_underlaid_where_the_track_has_them() {
        let ticks = TickLog::default();
        let wheel = load_track("torcs:road/wheel-2").unwrap();
        let map = drive_map(&wheel, &ticks, MapColouring::Driver, "wheel 2", 600);
        // Its one hairpin, and the legend's swatch.
        let legend = {
            let e4 = load_track("torcs:road/e-track-4").unwrap();
            drive_map(&e4, &ticks, MapColouring::Driver, "e-track 4", 600).count_pixels(HAIRPIN)
        };
        assert!(legend > 0);
        assert!(
            map.count_pixels(HAIRPIN) > legend + 100,
            "{} vs {legend}",
            map.count_pixels(HAIRPIN)
        );
    }
}
