//! `animate`: a drive log to an animated GIF (or, built with the `mp4`
//! feature, an H.264 MP4) of the drive, the map from above beside the
//! paper's statistics ([`frame`] draws one frame).
//!
//! The log is read into a [`DriveTrace`] ([`trace`]); the frames are the
//! drive times `from, from + speedup / fps, ...` up to `to`, each showing
//! the last logged tick at or before its time; they are drawn and
//! compressed in parallel ([`crate::parallel::parallel_map`]) in batches
//! and written in order ([`encode`]; [`mp4`] converts the colours in
//! parallel and encodes in order), so the file is the same bytes for any
//! thread count. It is written to `<out>.partial` and renamed when
//! complete; an existing `out` is kept unless forced.

pub mod encode;
pub mod frame;
#[cfg(feature = "mp4")]
pub mod mp4;
pub mod trace;

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};

pub use frame::{CAR, FrameRenderer, RAYS};
pub use trace::{DriveTrace, Handover, read_trace};

use crate::parallel::{parallel_map, workers};
use crate::plot::Rgb;
use encode::{GifFrames, Palette};

/// GIF frame delays are whole hundredths of a second and viewers slow
/// down delays under 0.02 s, so frame rates stop here.
pub const MAX_FPS: f64 = 50.0;

/// How to animate a drive.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimateParams {
    /// Drive time of the first frame, s (default: the log's start).
    pub from_s: Option<f64>,
    /// Drive time of the last frame, s (default: the log's end).
    pub to_s: Option<f64>,
    /// Frames per second of the GIF, in (0, [`MAX_FPS`]].
    pub fps: f64,
    /// Seconds of drive per second of GIF, > 0.
    pub speedup: f64,
    /// Width of the frames, px ([`frame::WIDTH_RANGE`]).
    pub width_px: u32,
    /// Seconds of drive the scrolling statistics show.
    pub history_s: f64,
    /// Worker threads for the frames (0: one per core).
    pub jobs: usize,
    /// Replace an existing output.
    pub force: bool,
}

impl Default for AnimateParams {
    fn default() -> Self {
        AnimateParams {
            from_s: None,
            to_s: None,
            fps: 10.0,
            speedup: 1.0,
            width_px: 960,
            history_s: 10.0,
            jobs: 0,
            force: false,
        }
    }
}

impl AnimateParams {
    /// The first invalid setting, named.
    fn check(&self) -> Result<()> {
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= MAX_FPS) {
            bail!(
                "invalid fps: must be a number above 0 and at most {MAX_FPS} (GIF delays are \
                 whole hundredths of a second), got {}",
                self.fps
            );
        }
        if !(self.speedup.is_finite() && self.speedup > 0.0) {
            bail!(
                "invalid speedup: must be a finite number above 0, got {}",
                self.speedup
            );
        }
        for (name, v) in [("from", self.from_s), ("to", self.to_s)] {
            if let Some(v) = v
                && !v.is_finite()
            {
                bail!("invalid {name}: must be a finite number of seconds, got {v}");
            }
        }
        Ok(())
    }

    /// The window of drive time to animate within the log's `span`, s.
    fn window(&self, span: (f64, f64)) -> Result<(f64, f64)> {
        let (start, end) = span;
        let from = self.from_s.unwrap_or(start);
        let to = self.to_s.unwrap_or(end);
        let the_log = format!("the log covers {start:.3} s to {end:.3} s of the drive");
        // Half a millisecond of slack: a log's times are whole ticks.
        let slack = 5e-4;
        if from < start - slack || from > end + slack {
            bail!("--from {from} s is outside the log: {the_log}");
        }
        if to < start - slack || to > end + slack {
            bail!("--to {to} s is outside the log: {the_log}");
        }
        if to < from {
            bail!("--to {to} s is before --from {from} s");
        }
        Ok((from, to))
    }
}

/// Where an animation is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnimateProgress {
    /// The log is read; `frames` frames are to be drawn.
    Read {
        /// Frames in the GIF.
        frames: usize,
    },
    /// `done` of the frames are drawn and written.
    Frames {
        /// Frames written so far.
        done: usize,
    },
}

/// What [`animate`] wrote.
#[derive(Debug, Clone)]
pub struct AnimateSummary {
    /// The GIF.
    pub out: PathBuf,
    /// Frames in it.
    pub frames: usize,
    /// Frame size, px.
    pub width: u32,
    /// Frame size, px.
    pub height: u32,
    /// Size of the file, bytes.
    pub bytes: u64,
    /// The drive time animated, s.
    pub window_s: (f64, f64),
    /// Where the log is cut off, if it is (what is there was drawn).
    pub truncation: Option<bayesteer_log::Truncation>,
}

/// The drive times of the frames for `window` (s).
pub fn frame_times(window: (f64, f64), fps: f64, speedup: f64) -> Vec<f64> {
    let dt = speedup / fps;
    let n = ((window.1 - window.0) / dt + 1e-9).floor() as usize + 1;
    (0..n).map(|k| window.0 + k as f64 * dt).collect()
}

/// Animates the drive log `log` into the GIF `out`, reporting progress.
pub fn animate(
    log: &Path,
    out: &Path,
    params: &AnimateParams,
    progress: &mut dyn FnMut(AnimateProgress),
) -> Result<AnimateSummary> {
    params.check()?;
    let format = check_out(out, params.force)?;
    let trace = read_trace(log)?;
    let window = params.window(trace.span_s())?;
    let times = frame_times(window, params.fps, params.speedup);
    progress(AnimateProgress::Read {
        frames: times.len(),
    });
    let caption = format!(
        "{}  {}x speed  {} fps",
        trace.track_name, params.speedup, params.fps
    );
    let renderer = FrameRenderer::new(&trace, params.width_px, window, params.history_s, caption)?;
    let (w, h) = renderer.size();
    let partial = bayesteer_log::partial_path(out);
    let frames = Frames {
        renderer: &renderer,
        times: &times,
        params,
        partial: &partial,
    };
    match format {
        Format::Gif => frames.gif(progress)?,
        #[cfg(feature = "mp4")]
        Format::Mp4 => frames.mp4(progress)?,
    }
    std::fs::rename(&partial, out)
        .with_context(|| format!("cannot rename {} to {}", partial.display(), out.display()))?;
    let bytes = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
    Ok(AnimateSummary {
        out: out.to_path_buf(),
        frames: times.len(),
        width: w,
        height: h,
        bytes,
        window_s: window,
        truncation: trace.truncation.clone(),
    })
}

/// The file formats `animate` writes, by the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Gif,
    #[cfg(feature = "mp4")]
    Mp4,
}

/// What both encoders draw: the frames at `times`, into `partial`.
struct Frames<'a> {
    renderer: &'a FrameRenderer<'a>,
    times: &'a [f64],
    params: &'a AnimateParams,
    partial: &'a Path,
}

impl Frames<'_> {
    /// The frames as a GIF with one palette for all.
    fn gif(&self, progress: &mut dyn FnMut(AnimateProgress)) -> Result<()> {
        let (w, h) = self.renderer.size();
        let still = self.renderer.render(self.times[0]);
        let palette = Palette::new(&still, &moving_colours());
        let delay_cs = (100.0 / self.params.fps)
            .round()
            .clamp(2.0, f64::from(u16::MAX)) as u16;
        let gif = GifFrames::new(palette, w, h, delay_cs)?;
        let file = File::create(self.partial)
            .with_context(|| format!("cannot create {}", self.partial.display()))?;
        let mut encoder = gif.start(BufWriter::new(file))?;
        self.in_batches(
            progress,
            &|t| gif.compress(&self.renderer.render(t)),
            &mut |f| GifFrames::write(&mut encoder, f),
        )?;
        let writer = encoder.into_inner().context("cannot finish the GIF")?;
        writer
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| f.sync_all())
            .with_context(|| format!("cannot write {}", self.partial.display()))
    }

    /// The frames as an H.264 MP4.
    #[cfg(feature = "mp4")]
    fn mp4(&self, progress: &mut dyn FnMut(AnimateProgress)) -> Result<()> {
        let (w, h) = self.renderer.size();
        let mut video = mp4::Mp4Frames::create(self.partial, w, h, self.params.fps)?;
        let yuv = video.converter();
        self.in_batches(
            progress,
            &|t| yuv.convert(&self.renderer.render(t)),
            &mut |f| video.write(f),
        )?;
        video
            .finish()?
            .sync_all()
            .with_context(|| format!("cannot write {}", self.partial.display()))
    }

    /// Makes the frames in parallel batches with `make` and hands them to
    /// `write` in order, saying how far it got after each batch.
    fn in_batches<F: Send>(
        &self,
        progress: &mut dyn FnMut(AnimateProgress),
        make: &(dyn Fn(f64) -> F + Sync),
        write: &mut dyn FnMut(&F) -> Result<()>,
    ) -> Result<()> {
        let batch = 4 * workers(self.params.jobs);
        for (b, chunk) in self.times.chunks(batch).enumerate() {
            let frames = parallel_map(chunk, self.params.jobs, |_, &t| make(t));
            for f in &frames {
                write(f)?;
            }
            progress(AnimateProgress::Frames {
                done: b * batch + chunk.len(),
            });
        }
        Ok(())
    }
}

/// The colours the moving parts of a frame are drawn in.
fn moving_colours() -> Vec<Rgb> {
    let mut c = vec![
        Rgb::NETWORK,
        Rgb::SAFETY,
        CAR,
        RAYS,
        Rgb::BLACK,
        Rgb::WHITE,
        Rgb::LIGHT,
        Rgb::GREY,
    ];
    c.extend(Rgb::PALETTE);
    c
}

/// The format of `out` by its extension: `.gif`, or `.mp4` in a build
/// with the `mp4` feature; refuses any other name, a folder, a name whose
/// folder does not exist, or one that exists (unless `force`).
fn check_out(out: &Path, force: bool) -> Result<Format> {
    let shown = out.display();
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let format = match ext.as_deref() {
        Some("gif") => Format::Gif,
        #[cfg(feature = "mp4")]
        Some("mp4") => Format::Mp4,
        #[cfg(not(feature = "mp4"))]
        Some("mp4") => bail!(
            "{shown}: this build of bayesteer writes no .mp4 (it was built without the \
             crate's `mp4` feature, as the Python module is; the command line built by \
             `cargo build --release` has it); write a .gif"
        ),
        _ => bail!("{shown}: the output must be a .gif or .mp4 file"),
    };
    if out.is_dir() {
        bail!("{shown} is a folder, not a file name");
    }
    crate::outputs::check_free(&[out], force)?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !parent.is_dir() {
        bail!("{shown}: the folder {} does not exist", parent.display());
    }
    Ok(format)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_step_by_speedup_over_fps_and_include_both_ends() {
        let t = frame_times((2.0, 3.0), 10.0, 1.0);
        assert_eq!(t.len(), 11);
        assert!((t[10] - 3.0).abs() < 1e-9);
        let t = frame_times((0.0, 8.0), 10.0, 4.0);
        assert_eq!(t.len(), 21);
        assert_eq!(frame_times((1.0, 1.0), 10.0, 1.0), vec![1.0]);
    }

    #[test]
    fn bad_settings_are_named() {
        let bad = |p: AnimateParams| p.check().unwrap_err().to_string();
        let d = AnimateParams::default();
        for fps in [0.0, -1.0, f64::NAN, f64::INFINITY, 60.0] {
            assert!(
                bad(AnimateParams { fps, ..d.clone() }).contains("fps"),
                "{fps}"
            );
        }
        for speedup in [0.0, -2.0, f64::NAN] {
            let e = bad(AnimateParams {
                speedup,
                ..d.clone()
            });
            assert!(e.contains("speedup"), "{e}");
        }
        let e = bad(AnimateParams {
            from_s: Some(f64::NAN),
            ..d.clone()
        });
        assert!(e.contains("from"), "{e}");
    }

    #[test]
    fn a_window_outside_the_log_says_what_the_log_covers() {
        let p = |from: Option<f64>, to: Option<f64>| AnimateParams {
            from_s: from,
            to_s: to,
            ..AnimateParams::default()
        };
        let span = (0.0, 12.0);
        assert_eq!(p(None, None).window(span).unwrap(), (0.0, 12.0));
        assert_eq!(p(Some(2.0), Some(5.0)).window(span).unwrap(), (2.0, 5.0));
        for (from, to, name) in [
            (Some(13.0), None, "--from"),
            (None, Some(20.0), "--to"),
            (Some(-1.0), None, "--from"),
            (Some(5.0), Some(4.0), "before"),
        ] {
            let e = p(from, to).window(span).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
            if name != "before" {
                assert!(e.contains("0.000 s to 12.000 s"), "{e}");
            }
        }
    }
}
