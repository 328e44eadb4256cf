//! `bayesteer animate`: a drive log to an animated GIF or an H.264 MP4 of
//! the drive.

use std::path::PathBuf;

use anyhow::Context as _;
use bayesteer::animate::{AnimateParams, AnimateProgress, animate};
use clap::Args;

use super::{Context, progress};

/// Arguments of `bayesteer animate`.
#[derive(Debug, Args)]
pub struct AnimateArgs {
    /// The drive log (drive.mcap from `bayesteer drive`, or the
    /// drive.mcap.partial a killed drive left: what it holds is drawn).
    log: PathBuf,
    /// The file to write: .gif, or .mp4 (H.264).
    #[arg(long)]
    out: PathBuf,
    /// Drive time of the first frame, s (default: the start of the log).
    #[arg(long)]
    from: Option<f64>,
    /// Drive time of the last frame, s (default: the end of the log).
    #[arg(long)]
    to: Option<f64>,
    /// Frames per second of the animation (at most 50).
    #[arg(long, default_value_t = 10.0)]
    fps: f64,
    /// Seconds of drive per second of animation (4: four times as fast).
    #[arg(long, default_value_t = 1.0)]
    speedup: f64,
    /// Width of the frames, px (640 to 4096); the map takes the left half.
    #[arg(long, default_value_t = 960)]
    width: u32,
    /// Seconds of drive the scrolling statistics show.
    #[arg(long, default_value_t = 10.0)]
    history: f64,
    /// Threads drawing frames (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Replace an existing file.
    #[arg(long)]
    force: bool,
}

impl AnimateArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let params = AnimateParams {
            from_s: self.from,
            to_s: self.to,
            fps: self.fps,
            speedup: self.speedup,
            width_px: self.width,
            history_s: self.history,
            jobs: self.jobs,
            force: self.force,
        };
        progress::stage(ctx, &format!("animate: reading {}", self.log.display()));
        let pb = progress::bar(
            ctx,
            0,
            "animate [{bar:30}] {pos}/{len} frames ({elapsed}, {eta} left)",
        );
        let start = std::time::Instant::now();
        let summary = animate(&self.log, &self.out, &params, &mut |p| match p {
            AnimateProgress::Read { frames } => {
                pb.set_length(frames as u64);
                progress::stage(ctx, &format!("animate: drawing {frames} frames"));
            }
            AnimateProgress::Frames { done } => pb.set_position(done as u64),
        })
        .with_context(|| format!("animating {}", self.log.display()))?;
        pb.finish_and_clear();
        if let Some(t) = &summary.truncation {
            eprintln!(
                "warning: {} is {}; drew the {} complete ticks before the cut",
                self.log.display(),
                t.describe(),
                t.samples
            );
        }
        println!(
            "wrote {} ({} frames of {} x {} px, {:.1} s to {:.1} s of the drive, {:.2} MB) in {:.1} s",
            summary.out.display(),
            summary.frames,
            summary.width,
            summary.height,
            summary.window_s.0,
            summary.window_s.1,
            summary.bytes as f64 / 1e6,
            start.elapsed().as_secs_f64()
        );
        Ok(())
    }
}
