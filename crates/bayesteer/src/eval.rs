//! The `eval` pipeline: one model driven over many tracks, in parallel (a
//! worker per core, each drive deterministic on its own), summarised in one
//! table with a row per track (Markdown and CSV).

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};

use crate::drive::{DriveJob, DriveReport, drive_model};
use crate::outputs::{check_free, write_atomic};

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

/// Runs the drives and writes the table; reports come back in track order.
pub fn eval(job: &EvalJob) -> Result<Vec<DriveReport>> {
    if job.tracks.is_empty() {
        bail!("no tracks given");
    }
    let (model, meta) = crate::train::load_model(&job.base.model)?;
    if let Some(out) = &job.out {
        check_free(&[out.join("eval.md"), out.join("eval.csv")], job.base.force)?;
    }
    let workers = if job.jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        job.jobs
    }
    .min(job.tracks.len());
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<DriveReport>>>> =
        Mutex::new((0..job.tracks.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(track) = job.tracks.get(i) else {
                        break;
                    };
                    let mut dj = job.base.clone();
                    dj.track = track.clone();
                    dj.out = job.out.as_ref().map(|o| o.join(track_folder(track)));
                    let r = drive_model(&dj, &model, &meta, &mut |_| {})
                        .map(|o| o.report)
                        .with_context(|| format!("driving {track}"));
                    if let Ok(mut v) = results.lock() {
                        v[i] = Some(r);
                    }
                }
            });
        }
    });
    let results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a drive worker panicked"))?;
    let mut reports = Vec::new();
    for r in results {
        match r {
            Some(r) => reports.push(r?),
            None => bail!("a drive did not run"),
        }
    }
    if let Some(out) = &job.out {
        write_tables(out, &reports)?;
    }
    Ok(reports)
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
        r.lap_time.map_or(String::new(), |t| format!("{t:.2}"))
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
    ("off_track_s", |r| format!("{:.2}", r.off_track_time)),
];

/// The table as CSV.
pub fn table_csv(reports: &[DriveReport]) -> String {
    let mut s = COLUMNS.map(|c| c.0).join(",");
    s.push('\n');
    for r in reports {
        s.push_str(&COLUMNS.map(|c| c.1(r)).join(","));
        s.push('\n');
    }
    s
}

/// The table as Markdown.
pub fn table_markdown(reports: &[DriveReport]) -> String {
    let mut s = format!("| {} |\n", COLUMNS.map(|c| c.0).join(" | "));
    s.push_str(&format!("|{}\n", "---|".repeat(COLUMNS.len())));
    for r in reports {
        s.push_str(&format!("| {} |\n", COLUMNS.map(|c| c.1(r)).join(" | ")));
    }
    s
}

fn write_tables(out: &Path, reports: &[DriveReport]) -> Result<()> {
    write_atomic(&out.join("eval.md"), table_markdown(reports).as_bytes())?;
    write_atomic(&out.join("eval.csv"), table_csv(reports).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::track_folder;

    #[test]
    fn folders_are_plain_names() {
        assert_eq!(track_folder("torcs:e-track-4"), "e-track-4");
        assert_eq!(track_folder("torcs:road/forza"), "forza");
        assert_eq!(track_folder("tracks/my track.toml"), "my_track");
    }
}
