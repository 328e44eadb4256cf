//! `bayesteer tracks`: list the tracks there are, print one track's
//! figures, draw a map of one.

use std::path::PathBuf;

use anyhow::{Context as _, bail};
use bayesteer::figures::track_render as render;
use bayesteer_sim::track::{catalog, info::TrackInfo, torcs};
use clap::{Args, Subcommand};
use serde::Serialize;

use super::Context;

const TRACK_HELP: &str = "A project track (e.g. oakfield), a TORCS track (torcs:forza or \
    torcs:road/forza, from BAYESTEER_TORCS_DIR or /usr/share/games/torcs), or the path of a \
    .toml (bayesteer) or .xml (TORCS) track file";

/// Arguments of `bayesteer tracks`.
#[derive(Debug, Args)]
pub struct TracksArgs {
    #[command(subcommand)]
    command: TracksCommand,
}

#[derive(Debug, Subcommand)]
enum TracksCommand {
    /// List the project's tracks and the TORCS tracks found, with their
    /// length and width.
    List {
        /// Print a JSON array instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Print a track's name, length_m, width_m, subsegments, min_radius_m,
    /// closure_gap_m, closure_heading_deg and self_crossing.
    Info {
        #[arg(help = TRACK_HELP)]
        track: String,
        /// Print a JSON object with exactly those keys.
        #[arg(long)]
        json: bool,
    },
    /// Draw a track from above to a PNG file: asphalt and edges, walls and
    /// run-off, the start line, an arrow in the driving direction and a
    /// scale bar.
    Render {
        #[arg(help = TRACK_HELP)]
        track: String,
        /// The PNG file to write.
        #[arg(short, long)]
        out: PathBuf,
        /// Overwrite the output file if it exists.
        #[arg(long)]
        force: bool,
        /// Longer side of the image, pixels.
        #[arg(long, default_value_t = render::RenderParams::default().max_size_px)]
        size: u32,
    },
}

impl TracksArgs {
    /// Runs the chosen `tracks` subcommand.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        match self.command {
            TracksCommand::List { json } => list(json, ctx),
            TracksCommand::Info { track, json } => info(&track, json),
            TracksCommand::Render {
                track,
                out,
                force,
                size,
            } => render_map(&track, out, force, size, ctx),
        }
    }
}

fn load(name: &str) -> anyhow::Result<bayesteer_sim::Track> {
    tracing::info!("loading track {name}");
    let track = catalog::load_track(name).with_context(|| format!("cannot load track '{name}'"))?;
    for w in track.warnings() {
        tracing::warn!("{w}");
    }
    Ok(track)
}

/// One row of `tracks list`.
#[derive(Debug, Serialize)]
struct Row {
    name: String,
    kind: catalog::TrackKind,
    length_m: Option<f64>,
    width_m: Option<f64>,
    path: Option<PathBuf>,
    error: Option<String>,
}

fn list(json: bool, ctx: &Context) -> anyhow::Result<()> {
    let rows: Vec<Row> = catalog::list()
        .into_iter()
        .map(|e| {
            let loaded = match &e.path {
                Some(p) => catalog::load_track(&p.to_string_lossy()),
                None => catalog::load_track(&e.name),
            };
            let (length_m, width_m, error) = match loaded {
                Ok(t) => (Some(t.length()), Some(t.width()), None),
                Err(err) => {
                    tracing::warn!("{}: {err}", e.name);
                    (None, None, Some(err.to_string()))
                }
            };
            Row {
                name: e.name,
                kind: e.kind,
                length_m,
                width_m,
                path: e.path,
                error,
            }
        })
        .collect();
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    let wide = rows.iter().map(|r| r.name.len()).max().unwrap_or(4).max(4);
    println!(
        "{:<wide$}  {:<7}  {:>9}  {:>7}",
        "NAME", "SOURCE", "LENGTH_M", "WIDTH_M"
    );
    for r in &rows {
        let kind = match r.kind {
            catalog::TrackKind::Project => "project",
            catalog::TrackKind::Torcs => "torcs",
        };
        match (r.length_m, r.width_m) {
            (Some(l), Some(w)) => println!("{:<wide$}  {kind:<7}  {l:>9.2}  {w:>7.2}", r.name),
            _ => println!(
                "{:<wide$}  {kind:<7}  {:>9}  {:>7}  (cannot load: {})",
                r.name,
                "-",
                "-",
                r.error.as_deref().unwrap_or("")
            ),
        }
    }
    if !ctx.quiet {
        let n = rows
            .iter()
            .filter(|r| r.kind == catalog::TrackKind::Torcs)
            .count();
        match torcs::data_dir() {
            Some(dir) if dir.join("tracks").is_dir() => {
                println!("\nTORCS data: {} ({n} tracks)", dir.display())
            }
            Some(dir) => println!(
                "\nNo TORCS tracks: {} (from {}) has no tracks/ folder.",
                dir.display(),
                torcs::TORCS_DIR_ENV
            ),
            None => println!(
                "\nNo TORCS data found: set {} or install Debian's torcs-data (looked in {}).",
                torcs::TORCS_DIR_ENV,
                torcs::DEFAULT_TORCS_DIRS.join(", ")
            ),
        }
    }
    Ok(())
}

fn info(name: &str, json: bool) -> anyhow::Result<()> {
    let track = load(name)?;
    let info = TrackInfo::of(&track);
    if json {
        println!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    let radius = info
        .min_radius_m
        .map_or("none (straights only)".to_string(), |r| format!("{r:.2}"));
    println!("name                 {}", info.name);
    println!("length_m             {:.2}", info.length_m);
    println!("width_m              {:.2}", info.width_m);
    println!("subsegments          {}", info.subsegments);
    println!("min_radius_m         {radius}");
    println!("closure_gap_m        {:.4}", info.closure_gap_m);
    println!("closure_heading_deg  {:.4}", info.closure_heading_deg);
    println!("self_crossing        {}", info.self_crossing);
    Ok(())
}

fn render_map(
    name: &str,
    out: PathBuf,
    force: bool,
    size: u32,
    ctx: &Context,
) -> anyhow::Result<()> {
    if out.exists() && !force {
        bail!(
            "{} already exists; pass --force to overwrite it",
            out.display()
        );
    }
    let track = load(name)?;
    let params = render::RenderParams {
        max_size_px: size,
        ..render::RenderParams::default()
    };
    render::render_png(&track, &out, &params)
        .with_context(|| format!("cannot draw track '{name}' to {}", out.display()))?;
    if !ctx.quiet {
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}
