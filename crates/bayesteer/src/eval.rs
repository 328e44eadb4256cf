//! The `eval` pipeline: one model driven over many tracks, in parallel (a
//! worker per core, each drive deterministic on its own), summarised in one
//! table with a row per track (Markdown and CSV).
//!
//! Every track is loaded before the first drive ([`check_tracks`]); one
//! that does not load stops the evaluation there, naming each such track. A
//! drive that fails on the way is a row with status `failed` and its error;
//! the other rows are kept and the table is written all the same.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use bayesteer_sim::track::catalog::load_track;

use crate::drive::{DriveJob, DriveReport, drive_model};
use crate::outputs::{check_free, write_atomic};
use crate::parallel::parallel_map;

/// What to evaluate: one drive job per track, the rest shared.
#[derive(Debug, Clone)]
pub struct EvalJob {
    /// The drive settings shared by all tracks (its `track` and `out` are
    /// replaced per track).
    pub base: DriveJob,
    /// Tracks to drive.
    pub tracks: Vec<String>,
    /// Output folder: one sub-folder per track plus eval.md and eval.csv;
    /// none writes nothing.
    pub out: Option<PathBuf>,
    /// Worker threads (0: one per core).
    pub jobs: usize,
}

/// A folder name for a track name (`torcs:e-track-4` -> `e-track-4`).
pub fn track_folder(track: &str) -> String {
    let base = track.rsplit(['/', ':']).next().unwrap_or(track);
    let base = base
        .strip_suffix(".toml")
        .or_else(|| base.strip_suffix(".xml"))
        .unwrap_or(base);
    base.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Loads every track of `tracks` and fails, naming each one that does not
/// load and why, if any does not; otherwise returns what the loaders passed
/// over (one line per warning, each naming its file). The study checks its
/// grid's tracks with this before its first cell.
pub fn check_tracks(tracks: &[String]) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    let mut failures = Vec::new();
    for t in tracks {
        match load_track(t) {
            Ok(track) => warnings.extend(track.warnings().iter().cloned()),
            Err(e) => failures.push(format!("{t}: {e}")),
        }
    }
    if !failures.is_empty() {
        bail!(
            "{} of {} tracks do not load, nothing was driven:\n  {}",
            failures.len(),
            tracks.len(),
            failures.join("\n  ")
        );
    }
    Ok(warnings)
}

/// One track's row: its report, or the error its drive ended with.
#[derive(Debug)]
pub struct EvalRow {
    /// The track name as given.
    pub track: String,
    /// The drive's report, or its error (with its causes, `: `-joined).
    pub outcome: std::result::Result<DriveReport, String>,
}

/// What [`eval`] did: one row per track, in the order given.
#[derive(Debug)]
pub struct EvalOutcome {
    /// The rows.
    pub rows: Vec<EvalRow>,
    /// What the track loaders passed over ([`check_tracks`]).
    pub warnings: Vec<String>,
}

impl EvalOutcome {
    /// The rows whose drive failed.
    pub fn failed(&self) -> impl Iterator<Item = &EvalRow> {
        self.rows.iter().filter(|r| r.outcome.is_err())
    }

    /// The reports, or an error naming every failed drive and its error.
    pub fn into_reports(self) -> Result<Vec<DriveReport>> {
        if let Some(e) = self.failure() {
            return Err(e);
        }
        Ok(self
            .rows
            .into_iter()
            .filter_map(|r| r.outcome.ok())
            .collect())
    }

    /// An error naming every failed drive, `None` when all completed.
    pub fn failure(&self) -> Option<anyhow::Error> {
        let failed: Vec<String> = self
            .failed()
            .map(|r| {
                format!(
                    "{}: {}",
                    r.track,
                    r.outcome.as_ref().err().map_or("", |e| e)
                )
            })
            .collect();
        (!failed.is_empty()).then(|| {
            anyhow!(
                "{} of {} drives failed:\n  {}",
                failed.len(),
                self.rows.len(),
                failed.join("\n  ")
            )
        })
    }
}

/// Checks the tracks, runs the drives and writes the table (a row per
/// track, failed drives included); rows come back in track order.
pub fn eval(job: &EvalJob) -> Result<EvalOutcome> {
    eval_with_progress(job, &|_| {})
}

/// [`eval`], calling `on_drive(track)` (from the worker thread) as each
/// track's drive ends.
pub fn eval_with_progress(job: &EvalJob, on_drive: &(dyn Fn(&str) + Sync)) -> Result<EvalOutcome> {
    if job.tracks.is_empty() {
        bail!("no tracks given");
    }
    let (model, meta) = crate::train::load_model(&job.base.model)?;
    if let Some(out) = &job.out {
        check_free(&[out.join("eval.md"), out.join("eval.csv")], job.base.force)?;
    }
    // A `calibrated` trigger the model cannot answer fails here, once, not
    // on every row (each drive resolves it again, the same way).
    crate::calibrate::resolve_trigger(
        &job.base.supervisor.trigger,
        &model,
        &meta,
        &job.base.model.display().to_string(),
        job.base.estimator,
        job.base.samples,
    )
    .with_context(|| format!("trigger `{}`", job.base.supervisor.trigger))?;
    let beams = crate::drive::model_lidar(&meta, &job.base.model)?.beams();
    for f in &job.base.faults {
        f.check_beams(beams)?;
    }
    let warnings = check_tracks(&job.tracks)?;
    let results = parallel_map(&job.tracks, job.jobs, |_, track| {
        let mut dj = job.base.clone();
        dj.track = track.clone();
        dj.out = job.out.as_ref().map(|o| o.join(track_folder(track)));
        // A panic is a bug, but it fails this row, not the others.
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            drive_model(&dj, &model, &meta, &mut |_| {}).map(|o| o.report)
        }))
        .unwrap_or_else(|p| Err(anyhow!("the drive panicked: {}", panic_text(&p))));
        on_drive(track);
        r
    });
    let rows = job
        .tracks
        .iter()
        .zip(results)
        .map(|(track, r)| EvalRow {
            track: track.clone(),
            outcome: r.map_err(|e| format!("{e:#}")),
        })
        .collect();
    let outcome = EvalOutcome { rows, warnings };
    if let Some(out) = &job.out {
        write_tables(out, &outcome.rows)?;
    }
    Ok(outcome)
}

/// The message of a caught panic.
fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

/// The columns of the evaluation table: (header, cell).
type Column = (&'static str, fn(&DriveReport) -> String);

const COLUMNS: [Column; 12] = [
    ("track", |r| r.track.clone()),
    ("completed", |r| r.completed.to_string()),
    ("crashed_at_s", |r| {
        r.crash.map_or(String::new(), |c| format!("{:.1}", c.s))
    }),
    ("lap_time_s", |r| {
        r.lap_time_s.map_or(String::new(), |t| format!("{t:.2}"))
    }),
    ("handovers", |r| r.handover_count.to_string()),
    ("autonomy_distance", |r| {
        format!("{:.4}", r.autonomy_share_distance)
    }),
    ("autonomy_time", |r| format!("{:.4}", r.autonomy_share_time)),
    ("mean_abs_track_pos", |r| {
        format!("{:.4}", r.mean_abs_track_pos)
    }),
    ("max_abs_track_pos", |r| {
        format!("{:.4}", r.max_abs_track_pos)
    }),
    ("mean_std", |r| format!("{:.5}", r.mean_std)),
    ("odd_total", |r| r.odd_total.to_string()),
    ("off_track_s", |r| format!("{:.2}", r.off_track_time_s)),
];

/// A row's cells: the track, its status (`ok` or `failed`), the report's
/// columns (blank for a failed drive) and the error (blank for a drive that
/// ran).
fn cells(row: &EvalRow) -> Vec<String> {
    let mut v = vec![row.track.clone()];
    match &row.outcome {
        Ok(r) => {
            v.push("ok".into());
            v.extend(COLUMNS[1..].iter().map(|c| c.1(r)));
            v.push(String::new());
        }
        Err(e) => {
            v.push("failed".into());
            v.extend(COLUMNS[1..].iter().map(|_| String::new()));
            v.push(e.clone());
        }
    }
    v
}

/// The table's header cells, in [`cells`]'s order.
fn header() -> Vec<&'static str> {
    let mut h = vec![COLUMNS[0].0, "status"];
    h.extend(COLUMNS[1..].iter().map(|c| c.0));
    h.push("error");
    h
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The table as CSV.
pub fn table_csv(rows: &[EvalRow]) -> String {
    let mut s = header().join(",");
    s.push('\n');
    for r in rows {
        let line: Vec<String> = cells(r).iter().map(|c| csv_field(c)).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// The table as Markdown.
pub fn table_markdown(rows: &[EvalRow]) -> String {
    let h = header();
    let mut s = format!("| {} |\n", h.join(" | "));
    s.push_str(&format!("|{}\n", "---|".repeat(h.len())));
    for r in rows {
        let line: Vec<String> = cells(r)
            .iter()
            .map(|c| c.replace('|', "\\|").replace(['\n', '\r'], " "))
            .collect();
        s.push_str(&format!("| {} |\n", line.join(" | ")));
    }
    s
}

fn write_tables(out: &Path, rows: &[EvalRow]) -> Result<()> {
    write_atomic(&out.join("eval.md"), table_markdown(rows).as_bytes())?;
    write_atomic(&out.join("eval.csv"), table_csv(rows).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_drive_is_a_row_with_its_error() {
        let rows = [EvalRow {
            track: "torcs:spring".into(),
            outcome: Err("driving: the world said \"no\", twice\nand | more".into()),
        }];
        let csv = table_csv(&rows);
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(head[1], "status");
        assert_eq!(*head.last().unwrap(), "error");
        assert!(
            csv.contains("torcs:spring,failed,")
                && csv.contains("\"driving: the world said \"\"no\"\", twice"),
            "{csv}"
        );
        let md = table_markdown(&rows);
        assert_eq!(md.lines().count(), 3, "{md}");
        assert!(md.contains("and \\| more"), "{md}");
    }

    #[test]
    fn tracks_that_do_not_load_are_all_named_up_front() {
        let e = check_tracks(&[
            "oakfield".into(),
            "no-such-a".into(),
            "no-such-b.toml".into(),
        ])
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("2 of 3") && e.contains("no-such-a") && e.contains("no-such-b.toml"),
            "{e}"
        );
        assert!(!e.contains("oakfield:"), "{e}");
        assert!(check_tracks(&["oakfield".into()]).unwrap().is_empty());
    }

    #[test]
    fn folders_are_plain_names() {
        assert_eq!(track_folder("torcs:e-track-4"), "e-track-4");
        assert_eq!(track_folder("torcs:road/forza"), "forza");
        assert_eq!(track_folder("tracks/my track.toml"), "my_track");
    }
}
