//! Drawing one frame of an animated drive: on the left the map from above
//! (the track, its hairpins, the line driven so far coloured by who drove
//! with the handovers marked, the car and its LIDAR rays), on the right
//! the paper's statistics over the last seconds of the drive, scrolling
//! (steering applied and the network's mean, the MC std, the CoV with its
//! threshold, the odd counts), the safety driver's stretches shaded and
//! the handover moments drawn as vertical lines.
//!
//! A [`FrameRenderer`] draws what does not change once (the map, the
//! legend) and each frame onto a copy of it; frames are independent, so
//! they can be drawn in any order and on any thread.

use anyhow::{Result, bail};

use super::trace::DriveTrace;
use crate::figures::{MapFrame, MapProjection, handover_marker, manual_bands};
use crate::plot::{Anchor, Band, Canvas, Chart, HLine, Rgb, Series, TextSize, padded_range};

/// The car's fill colour (a colour nothing else in a frame uses).
pub const CAR: Rgb = Rgb(255, 204, 0);
/// The colour of the LIDAR rays.
pub const RAYS: Rgb = Rgb(46, 160, 67);
/// Width of the driven line, px.
const PATH_PX: f32 = 4.0;
/// Size of the car drawn, m (length, width), and its least size, px.
const CAR_M: (f64, f64) = (4.7, 1.9);
const CAR_MIN_PX: (f64, f64) = (14.0, 7.0);
/// CoV is drawn clipped to this magnitude (it is unbounded near a zero mean).
const COV_CLIP: f64 = 50.0;
/// Least and greatest frame width, px.
pub const WIDTH_RANGE: (u32, u32) = (640, 4096);

/// Draws the frames of one drive trace.
pub struct FrameRenderer<'a> {
    trace: &'a DriveTrace,
    base: Canvas,
    proj: MapProjection,
    /// Offset of the map in the frame, px.
    map_dy: f32,
    /// The stats column: x, width, px.
    stats_x: f32,
    stats_w: f32,
    /// Seconds of drive the statistics show.
    history_s: f64,
    /// Logged ticks the driven line goes through (1.5 px apart or more,
    /// and every change of driver).
    path: Vec<usize>,
    /// The y range of each statistics panel over the animated window.
    y_ranges: [(f64, f64); 4],
    /// The safety driver's stretches, drive time, s.
    manual_bands: Vec<Band>,
    /// Text under the time: what the animation shows.
    caption: String,
}

impl<'a> FrameRenderer<'a> {
    /// A renderer of frames `width` px wide for the drive times in
    /// `window` (s) of `trace`, the statistics showing the last
    /// `history_s` seconds; `caption` is written on each frame.
    pub fn new(
        trace: &'a DriveTrace,
        width: u32,
        window: (f64, f64),
        history_s: f64,
        caption: String,
    ) -> Result<Self> {
        if !(WIDTH_RANGE.0..=WIDTH_RANGE.1).contains(&width) {
            bail!(
                "invalid width: must be between {} and {} px, got {width}",
                WIDTH_RANGE.0,
                WIDTH_RANGE.1
            );
        }
        if !(history_s.is_finite() && history_s > 0.0) {
            bail!("invalid history: must be a positive number of seconds, got {history_s}");
        }
        if trace.is_empty() {
            bail!("the drive has no logged tick to draw");
        }
        let mut map = MapFrame::new(&trace.track, width / 2);
        map.finish(&trace.track, "");
        map.driver_legend();
        let (mw, mh) = (map.canvas.width() as u32, map.canvas.height() as u32);
        let height = mh.max((0.6 * f64::from(width)) as u32);
        let mut base = Canvas::new(width, height);
        let map_dy = ((height - mh) / 2) as f32;
        base.paste(&map.canvas, 0, map_dy as i32);
        let path = path_ticks(trace, |x, y| map.proj.px(x, y));
        let lo = trace.index_at(window.0 - history_s);
        let hi = trace.index_at(window.1) + 1;
        let cov: Vec<f64> = trace.cov[lo..hi]
            .iter()
            .map(|c| c.clamp(-COV_CLIP, COV_CLIP))
            .chain(trace.cov_threshold.iter().flat_map(|t| [*t, -*t]))
            .collect();
        let odd: Vec<f64> = trace.odd_count[lo..hi]
            .iter()
            .map(|&c| f64::from(c))
            .chain([0.0])
            .collect();
        let y_ranges = [
            padded_range(trace.steer[lo..hi].iter().chain(&trace.mean[lo..hi])),
            padded_range(trace.std[lo..hi].iter().chain(&[0.0])),
            padded_range(&cov),
            padded_range(&odd),
        ];
        Ok(FrameRenderer {
            trace,
            base,
            proj: map.proj,
            map_dy,
            stats_x: mw as f32,
            stats_w: (width - mw) as f32,
            history_s,
            path,
            y_ranges,
            manual_bands: manual_bands(&trace.time_s, &trace.manual),
            caption,
        })
    }

    /// Width and height of a frame, px.
    pub fn size(&self) -> (u32, u32) {
        (self.base.width() as u32, self.base.height() as u32)
    }

    /// The pixel of track point (`x`, `y`) in a frame.
    pub fn pixel_of(&self, x: f64, y: f64) -> (f32, f32) {
        let (px, py) = self.proj.px(x, y);
        (px, py + self.map_dy)
    }

    /// The frame at drive time `t`, s: the state of the last logged tick
    /// at or before it.
    pub fn render(&self, t: f64) -> Canvas {
        let tr = self.trace;
        let i = tr.index_at(t);
        let mut c = self.base.clone();
        self.draw_rays(&mut c, i);
        self.draw_path(&mut c, i);
        for h in tr.handovers.iter().filter(|h| h.time_s <= tr.time_s[i]) {
            let k = tr.index_at(h.time_s);
            let (x, y) = self.pixel_of(tr.x[k], tr.y[k]);
            handover_marker(&mut c, x, y);
        }
        self.draw_car(&mut c, i);
        let who = if tr.manual[i] {
            ("safety driver", Rgb::SAFETY)
        } else {
            ("network", Rgb::NETWORK)
        };
        let head = format!("t = {:6.2} s", tr.time_s[i]);
        c.text(10.0, 14.0, &head, TextSize::Large, Anchor::Left, Rgb::BLACK);
        let x_who = 10.0 + (head.len() as f32 + 2.0) * TextSize::Large.char_width();
        c.text(x_who, 14.0, who.0, TextSize::Large, Anchor::Left, who.1);
        c.text(
            10.0,
            32.0,
            &self.caption,
            TextSize::Small,
            Anchor::Left,
            Rgb::GREY,
        );
        self.draw_stats(&mut c, tr.time_s[i]);
        c
    }

    fn draw_rays(&self, c: &mut Canvas, i: usize) {
        let tr = self.trace;
        let from = self.pixel_of(tr.x[i], tr.y[i]);
        for (a, &r) in tr.beam_angles_rad.iter().zip(&tr.ranges[i]) {
            if !(r.is_finite() && r > 0.0) {
                continue;
            }
            let (sn, cs) = (tr.yaw[i] + a).sin_cos();
            let r = f64::from(r);
            let to = self.pixel_of(tr.x[i] + r * cs, tr.y[i] + r * sn);
            c.line(from, to, RAYS, 1.0);
        }
    }

    /// The driven line from the first logged tick to tick `i`, each piece
    /// in the colour of who drove at its start.
    fn draw_path(&self, c: &mut Canvas, i: usize) {
        let tr = self.trace;
        let end = self.path.partition_point(|&k| k <= i);
        let mut idx: Vec<usize> = self.path[..end].to_vec();
        if idx.last() != Some(&i) {
            idx.push(i);
        }
        let mut start = 0;
        while start + 1 < idx.len() {
            let manual = tr.manual[idx[start]];
            let mut stop = start + 1;
            while stop + 1 < idx.len() && tr.manual[idx[stop]] == manual {
                stop += 1;
            }
            let pts: Vec<(f32, f32)> = idx[start..=stop]
                .iter()
                .map(|&k| self.pixel_of(tr.x[k], tr.y[k]))
                .collect();
            let color = if manual { Rgb::SAFETY } else { Rgb::NETWORK };
            c.polyline(&pts, color, PATH_PX);
            start = stop;
        }
    }

    fn draw_car(&self, c: &mut Canvas, i: usize) {
        let tr = self.trace;
        let scale = self.proj.scale();
        let half_l = 0.5 * (CAR_M.0 * scale).max(CAR_MIN_PX.0) / scale;
        let half_w = 0.5 * (CAR_M.1 * scale).max(CAR_MIN_PX.1) / scale;
        let (sn, cs) = tr.yaw[i].sin_cos();
        let corner = |a: f64, b: f64| {
            self.pixel_of(
                tr.x[i] + a * half_l * cs - b * half_w * sn,
                tr.y[i] + a * half_l * sn + b * half_w * cs,
            )
        };
        let shape = [
            corner(1.0, 0.0),
            corner(0.6, 1.0),
            corner(-1.0, 1.0),
            corner(-1.0, -1.0),
            corner(0.6, -1.0),
        ];
        c.polygon(&shape, CAR, 255);
        let mut outline = shape.to_vec();
        outline.push(shape[0]);
        c.polyline(&outline, Rgb::BLACK, 1.0);
    }

    /// The four statistics panels over the `history_s` seconds up to `t`.
    fn draw_stats(&self, c: &mut Canvas, t: f64) {
        let tr = self.trace;
        let t0 = t - self.history_s;
        let lo = tr.time_s.partition_point(|&ts| ts < t0);
        let hi = tr.index_at(t) + 1;
        let step = ((hi - lo) / self.stats_w.max(1.0) as usize).max(1);
        let idx: Vec<usize> = (lo..hi).step_by(step).collect();
        let xs: Vec<f64> = idx.iter().map(|&k| tr.time_s[k]).collect();
        let col = |v: &[f64]| idx.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        let i = hi - 1;
        let odd: Vec<f64> = idx.iter().map(|&k| f64::from(tr.odd_count[k])).collect();
        let cov: Vec<f64> = idx
            .iter()
            .map(|&k| tr.cov[k].clamp(-COV_CLIP, COV_CLIP))
            .collect();
        let thresholds = tr
            .cov_threshold
            .map(|th| {
                vec![
                    HLine {
                        y: th,
                        label: format!("+-{th} threshold"),
                        color: Rgb::SAFETY,
                    },
                    HLine {
                        y: -th,
                        label: String::new(),
                        color: Rgb::SAFETY,
                    },
                ]
            })
            .unwrap_or_default();
        let series = [
            (
                format!(
                    "steering: applied {:+.3}, network {:+.3}",
                    tr.steer[i], tr.mean[i]
                ),
                vec![
                    Series::line("applied", xs.clone(), col(&tr.steer), Rgb::BLACK),
                    Series::line("network MC mean", xs.clone(), col(&tr.mean), Rgb::NETWORK),
                ],
                Vec::new(),
            ),
            (
                format!("MC std {:.4}", tr.std[i]),
                vec![Series::line(
                    "std",
                    xs.clone(),
                    col(&tr.std),
                    Rgb::PALETTE[2],
                )],
                Vec::new(),
            ),
            (
                format!("CoV {:+.1} % (100 std / mean)", tr.cov[i]),
                vec![Series::line("CoV", xs.clone(), cov, Rgb::PALETTE[4])],
                thresholds,
            ),
            (
                format!("odd counts {} (total {})", tr.odd_count[i], tr.odd_total[i]),
                vec![Series::line(
                    "beyond 2 std",
                    xs.clone(),
                    odd,
                    Rgb::PALETTE[1],
                )],
                Vec::new(),
            ),
        ];
        let h = c.height() / series.len() as f32;
        for (k, (title, mut series, hlines)) in series.into_iter().enumerate() {
            let (y0, y1) = self.y_ranges[k];
            series.push(self.handover_lines(t0, t, (y0, y1), k == 0));
            let chart = Chart {
                title,
                x_label: "drive time, s (shaded: safety driver)".into(),
                y_label: String::new(),
                series,
                hlines,
                bands: self.manual_bands.clone(),
                x_range: Some((t0, t)),
                y_range: Some((y0, y1)),
            };
            chart.draw(c, self.stats_x, k as f32 * h, self.stats_w, h);
        }
    }

    /// Vertical lines at the handovers between `t0` and `t1`, over `y`.
    fn handover_lines(&self, t0: f64, t1: f64, y: (f64, f64), labelled: bool) -> Series {
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        for h in &self.trace.handovers {
            if h.time_s >= t0 && h.time_s <= t1 {
                xs.extend([h.time_s, h.time_s, h.time_s]);
                ys.extend([y.0, y.1, f64::NAN]);
            }
        }
        let mut s = Series::line(if labelled { "handover" } else { "" }, xs, ys, Rgb::SAFETY);
        s.width = 2.0;
        s
    }
}

/// The logged ticks the driven line goes through: the first, then each
/// at least 1.5 px from the last one kept, and both ticks around every
/// change of driver (so the colour changes where the handover was).
fn path_ticks(trace: &DriveTrace, px: impl Fn(f64, f64) -> (f32, f32)) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    let mut last = (f32::NAN, f32::NAN);
    for k in 0..trace.len() {
        let p = px(trace.x[k], trace.y[k]);
        let far = (p.0 - last.0).hypot(p.1 - last.1) >= 1.5 || out.is_empty();
        let change = k > 0 && trace.manual[k] != trace.manual[k - 1];
        if change && out.last() != Some(&(k - 1)) {
            out.push(k - 1);
        }
        if far || change {
            out.push(k);
            last = p;
        }
    }
    out
}
