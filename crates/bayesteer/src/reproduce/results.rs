//! The results folder's tables: results.csv and results.json (one row per
//! drive, every number from its report.json), claims.json (the paper's
//! claims judged, [`super::claims`]), reports.json (every drive's report,
//! small enough to keep where `runs/` is not kept) and the generated
//! README.md that sets them beside what the paper reports.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::track::hairpin::hairpins;
use serde::Serialize;

use super::claims::{Claim, Verdict, claim_for, drive_matches, judge, summary};
use super::models::ModelSummary;
use super::odd::{gaussian_odd_fraction, odd_fraction};
use super::{Datasets, DriveResult, Plan};
use crate::outputs::write_atomic;
use crate::tables::{Column, csv, markdown};

/// One row of the results table.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ResultRow {
    /// Test track.
    pub track: String,
    /// Controller name.
    pub controller: String,
    /// Trigger used (a calibrated one resolved to its threshold).
    pub trigger: String,
    /// The controller's trigger as planned (`calibrated:0.01` before it
    /// was resolved).
    pub trigger_planned: String,
    /// The model file driven, relative to the results folder.
    pub model_file: String,
    /// The tracks of that model's training data.
    pub train_tracks: Vec<String>,
    /// Lap completed.
    pub completed: bool,
    /// Crash position, m (none: no crash).
    pub crashed_at_s: Option<f64>,
    /// Handovers.
    pub handovers: usize,
    /// Time off the main track (|trackPos| > 1), s.
    pub off_track_time_s: f64,
    /// Share of the distance the network drove.
    pub autonomy_share: f64,
    /// Mean |trackPos|.
    pub mean_abs_track_pos: f64,
    /// Mean MC std.
    pub mean_std: f64,
    /// Total odd counts.
    pub odd_total: u64,
    /// Odd counts per tick over the samples per tick (none: no MC samples).
    pub odd_fraction: Option<f64>,
    /// The same fraction for Gaussian samples of the drive's N (none: no
    /// MC samples).
    pub odd_fraction_gaussian: Option<f64>,
    /// Lap time, s.
    pub lap_time_s: Option<f64>,
    /// The paper's claim this drive is judged by (empty: none).
    pub paper: String,
    /// Whether this drive matches it (none: not judged).
    pub matched: Option<bool>,
    /// The drive's folder.
    pub folder: String,
}

/// The paper's claim for `track` in `plan`.
fn plan_claim(plan: &Plan, track: &str) -> Claim {
    let role = if plan.track_set == super::TrackSet::Project {
        plan.test_tracks.iter().position(|t| t == track)
    } else {
        None
    };
    claim_for(track, role)
}

fn rows(plan: &Plan, results: &[DriveResult], models: &[ModelSummary]) -> Result<Vec<ResultRow>> {
    let mut out = Vec::new();
    for r in results {
        let claim = plan_claim(plan, &r.track);
        let judged = claim.judges(&r.controller.name);
        let matched = if judged {
            let t = load_track(&r.track)?;
            drive_matches(claim, &r.report, &t, &hairpins(&t))
        } else {
            None
        };
        let rep = &r.report;
        let odd = odd_fraction(rep.odd_total, rep.ticks, rep.samples);
        out.push(ResultRow {
            track: rep.track.clone(),
            controller: r.controller.name.clone(),
            trigger: r.trigger.clone(),
            trigger_planned: r.controller.trigger.clone(),
            model_file: r.model_file.clone(),
            train_tracks: models
                .iter()
                .find(|m| m.file == r.model_file)
                .map(|m| m.train_tracks.clone())
                .unwrap_or_default(),
            completed: rep.completed,
            crashed_at_s: rep.crash.map(|c| c.s),
            handovers: rep.handover_count,
            off_track_time_s: rep.off_track_time_s,
            autonomy_share: rep.autonomy_share_distance,
            mean_abs_track_pos: rep.mean_abs_track_pos,
            mean_std: rep.mean_std,
            odd_total: rep.odd_total,
            odd_fraction: odd,
            odd_fraction_gaussian: odd.map(|_| gaussian_odd_fraction(rep.samples)),
            lap_time_s: rep.lap_time_s,
            paper: if judged {
                claim.text().to_string()
            } else {
                String::new()
            },
            matched,
            folder: r.folder.clone(),
        });
    }
    Ok(out)
}

/// The paper's claims judged over `results`: one verdict per judged
/// (track, controller), over all its drives, in the order of first
/// appearance.
pub fn verdicts(plan: &Plan, results: &[DriveResult]) -> Result<Vec<Verdict>> {
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in results {
        let k = (r.track.as_str(), r.controller.name.as_str());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut out = Vec::new();
    for (track, controller) in keys {
        let claim = plan_claim(plan, track);
        if !claim.judges(controller) {
            continue;
        }
        let reports: Vec<&crate::drive::DriveReport> = results
            .iter()
            .filter(|r| r.track == track && r.controller.name == controller)
            .map(|r| &r.report)
            .collect();
        let t = load_track(track)?;
        out.extend(judge(claim, controller, &reports, &t));
    }
    Ok(out)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

fn opt_pct(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{:.2} %", 100.0 * x))
}

/// The CSV of the rows.
pub fn results_csv(rows: &[ResultRow]) -> String {
    let mut s = String::new();
    csv(&mut s, &CSV_COLUMNS, rows);
    s
}

/// A blank for none, else `x` to five decimals.
fn csv5(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:.5}"))
}

const CSV_COLUMNS: [Column<ResultRow>; 17] = [
    ("track", |r| r.track.clone()),
    ("controller", |r| r.controller.clone()),
    ("trigger", |r| r.trigger.clone()),
    ("completed", |r| r.completed.to_string()),
    ("crashed_at_s", |r| {
        r.crashed_at_s.map_or(String::new(), |x| format!("{x:.1}"))
    }),
    ("handovers", |r| r.handovers.to_string()),
    ("off_track_time_s", |r| format!("{:.3}", r.off_track_time_s)),
    ("autonomy_share", |r| format!("{:.4}", r.autonomy_share)),
    ("mean_abs_track_pos", |r| {
        format!("{:.4}", r.mean_abs_track_pos)
    }),
    ("mean_std", |r| format!("{:.5}", r.mean_std)),
    ("odd_total", |r| r.odd_total.to_string()),
    ("odd_fraction", |r| csv5(r.odd_fraction)),
    ("odd_fraction_gaussian", |r| csv5(r.odd_fraction_gaussian)),
    ("lap_time_s", |r| {
        r.lap_time_s.map_or(String::new(), |x| format!("{x:.2}"))
    }),
    ("paper", |r| format!("\"{}\"", r.paper)),
    ("matched", |r| {
        r.matched.map_or(String::new(), |m| m.to_string())
    }),
    ("folder", |r| r.folder.clone()),
];

/// The markdown table of the claims judged.
pub fn claims_table(verdicts: &[Verdict]) -> String {
    let mut md = String::new();
    markdown(&mut md, &CLAIM_COLUMNS, verdicts);
    md
}

const CLAIM_COLUMNS: [Column<Verdict>; 5] = [
    ("track", |v| v.track.clone()),
    ("the paper claims", |v| v.claim.text().to_string()),
    ("drives judged", |v| {
        format!("{} ({})", v.controller, v.drives)
    }),
    ("drives matching", |v| v.matched.to_string()),
    ("holds", |v| v.text().to_string()),
];

const RESULT_COLUMNS: [Column<ResultRow>; 14] = [
    ("track", |r| r.track.clone()),
    ("controller", |r| r.controller.clone()),
    ("lap completed", |r| {
        if r.completed { "yes" } else { "no" }.to_string()
    }),
    ("crashed at s (m)", |r| opt(r.crashed_at_s, 1)),
    ("handovers", |r| r.handovers.to_string()),
    ("off track (s)", |r| format!("{:.2}", r.off_track_time_s)),
    ("autonomy share", |r| format!("{:.3}", r.autonomy_share)),
    ("mean abs trackPos", |r| {
        format!("{:.3}", r.mean_abs_track_pos)
    }),
    ("mean std", |r| format!("{:.4}", r.mean_std)),
    ("odd counts", |r| r.odd_total.to_string()),
    ("odd fraction (Gaussian)", |r| match r.odd_fraction {
        Some(_) => format!(
            "{} ({})",
            opt_pct(r.odd_fraction),
            opt_pct(r.odd_fraction_gaussian)
        ),
        None => "-".into(),
    }),
    ("lap time (s)", |r| opt(r.lap_time_s, 2)),
    ("paper claims", |r| {
        if r.paper.is_empty() { "-" } else { &r.paper }.to_string()
    }),
    ("matched", |r| {
        match r.matched {
            Some(true) => "yes",
            Some(false) => "**no**",
            None => "-",
        }
        .to_string()
    }),
];

const MODEL_COLUMNS: [Column<ModelSummary>; 6] = [
    ("model", |m| m.name.clone()),
    ("kind", |m| m.kind.clone()),
    ("file", |m| format!("`{}`", m.file)),
    ("training tracks", |m| m.train_tracks.join(", ")),
    ("training", |m| m.training.clone()),
    ("epochs, best validation loss", |m| {
        format!("{}, {:.5}", m.epochs_run, m.best_val_loss)
    }),
];

/// Writes README.md, results.csv, results.json, claims.json and
/// reports.json into `out`; `datasets` says what became of the training
/// data.
pub fn write_results(
    out: &Path,
    plan: &Plan,
    results: &[DriveResult],
    models: &[ModelSummary],
    threshold: f64,
    samples: u64,
    datasets: &Datasets,
) -> Result<()> {
    let rows = rows(plan, results, models)?;
    let verdicts = verdicts(plan, results)?;
    write_atomic(&out.join("results.csv"), results_csv(&rows).as_bytes())?;
    write_atomic(
        &out.join("results.json"),
        serde_json::to_string_pretty(&rows)?.as_bytes(),
    )?;
    write_atomic(
        &out.join("claims.json"),
        serde_json::to_string_pretty(&verdicts)?.as_bytes(),
    )?;
    // Model paths relative to the results folder, so that the file does not
    // depend on where the folder was written.
    let relative: Vec<DriveResult> = results
        .iter()
        .cloned()
        .map(|mut r| {
            if let Ok(p) = Path::new(&r.report.model).strip_prefix(out) {
                r.report.model = p.display().to_string();
            }
            r
        })
        .collect();
    write_atomic(
        &out.join("reports.json"),
        serde_json::to_string_pretty(&relative)?.as_bytes(),
    )?;
    let mut md = String::new();
    let _ = writeln!(md, "# bayesteer: the paper's experiment, reproduced\n");
    let command = format!(
        "bayesteer reproduce --tracks {}{} --seed {}",
        match plan.track_set {
            super::TrackSet::Project => "project",
            _ => "torcs",
        },
        if plan.quick { " --quick" } else { "" },
        plan.seed
    );
    let _ = writeln!(
        md,
        "Generated by `{command}` (bayesteer {}). Every number here comes from this run: every \
         drive's report is in `reports.json` (the rows of the tables in `results.json` and \
         `results.csv`, the claims judged in `claims.json`), the resolved configuration in \
         `plan.json`. The drives' logs (MCAP, ticks, `report.json` each) are in `runs/` of the \
         folder the command writes; a copy of this folder without them is regenerated by \
         `{command} --out DIR`.\n",
        crate::VERSION,
    );
    if let Some(note) = &plan.note {
        let _ = writeln!(md, "**{note}**\n");
    }
    if plan.quick {
        let _ = writeln!(
            md,
            "**This is the quick variant**: little data, {} epochs, drives cut at {} s of simulated \
             time. Its numbers check the pipeline, not the method.\n",
            plan.train.epochs,
            plan.time_limit_s.unwrap_or(0.0)
        );
    }
    let _ = writeln!(
        md,
        "## Setup\n\n- training data: the PID expert on `{}` at {:?} mph, every {}th 2 ms tick: {} samples\n\
         - networks: {} inputs (SCR range finders), hidden {:?}, ReLU, one linear output; BNN by the ELBO, DNN by MSE\n\
         - drives: {} mph cruise (capped in curves by the shared speed controller), {} MC samples per tick, \
         hysteresis {} ticks on and off, MPC safety driver\n\
         - our calibrated trigger (`calibrated:{}`): std above {:.5}, the {:.0} % quantile of the BNN's std \
         (the population std of its MC samples, as the supervisor compares it) on the validation split of its \
         training data, stored in its model file by training\n",
        plan.train_track,
        plan.speeds_mph,
        plan.every,
        samples,
        19,
        plan.hidden,
        plan.cruise_mph,
        plan.samples,
        plan.hysteresis,
        plan.calibration_alpha,
        threshold,
        100.0 * (1.0 - plan.calibration_alpha)
    );
    let _ = match datasets {
        Datasets::Kept(files) => writeln!(md, "- datasets: kept, `{}`\n", files.join("`, `")),
        Datasets::Removed { files, bytes } => writeln!(
            md,
            "- datasets: {} file(s), {:.0} MB (`{}`), removed once every drive had run; \
             `{command} --keep-datasets` keeps them (the same bytes)\n",
            files.len(),
            *bytes as f64 / 1e6,
            files.join("`, `")
        ),
    };
    let _ = writeln!(
        md,
        "## Models\n\nThe tracks each model saw are read from its model file (the tracks of its \
         training data); none of them is a test track.\n"
    );
    markdown(&mut md, &MODEL_COLUMNS, models);
    let _ = writeln!(md, "\n## Results\n");
    markdown(&mut md, &RESULT_COLUMNS, &rows);
    let _ = writeln!(
        md,
        "\nControllers: `bnn-cov` is the paper's supervisor (|CoV| = |100 std / mean| > 3 for 50 \
         ticks); `bnn-std` is ours (std above the calibrated threshold, sound where the mean steer \
         is near zero, where CoV explodes); `recommended` is the project's recommended controller \
         (crates/bayesteer/src/recommended.rs: its estimator, trigger, hand-back rule and least \
         manual time); `bnn-alone` and `dnn-alone` drive without a supervisor; `dagger-alone` \
         and `dagger-recommended` are the DAgger BNN alone and under the recommended \
         controller (calibrated on its own validation split). Off track: simulated time with \
         |trackPos| > 1.\n"
    );
    let _ = writeln!(md, "## The paper's claims\n");
    md.push_str(&claims_table(&verdicts));
    let _ = writeln!(
        md,
        "\n**{}.** Each claim is judged on the drives it is about: on E-Track 4 (and its project \
         stand-in) the networks alone, since the paper drove both \"without any manual \
         interventions ... without any crash or off-the-track navigation\" (the supervised rows \
         there are shown, not judged); on Wheel 2 and Spring (and Spring's stand-in) the paper's \
         supervised BNN. A handover is at a hairpin when it starts inside one or at most {:.0} m \
         before it; a hairpin is a bend turning at least {:.0} degrees within {:.1} m (a {:.0} \
         degree arc of radius {:.0} m), marked on the maps. With several drives per track and \
         controller a claim holds when more than half of them match.\n",
        summary(&verdicts),
        super::claims::HAIRPIN_LEAD_M,
        bayesteer_sim::track::hairpin::HAIRPIN_TURN_DEG,
        bayesteer_sim::track::hairpin::HAIRPIN_WINDOW_M,
        bayesteer_sim::track::hairpin::HAIRPIN_TURN_DEG,
        bayesteer_sim::track::hairpin::HAIRPIN_RADIUS_M,
    );
    let _ = writeln!(md, "Hairpins of the test tracks:\n");
    for t in &plan.test_tracks {
        let track = load_track(t)?;
        let pins = hairpins(&track);
        let at: Vec<String> = pins
            .iter()
            .map(|p| format!("{:.0}-{:.0} m ({:+.0} deg)", p.start_s, p.end_s, p.turn_deg))
            .collect();
        let _ = writeln!(
            md,
            "- {}: {} ({})",
            track.name(),
            pins.len(),
            if at.is_empty() {
                "none".to_string()
            } else {
                at.join(", ")
            }
        );
    }
    let _ = writeln!(
        md,
        "\n## Odd counts\n\n\
         The paper counts, per tick, the MC samples farther than 2 std from their mean, and sums \
         them over a drive. For N Gaussian samples a fixed fraction of them is that far whatever \
         the network does: {} for the N = {} used here (computed, see \
         `reproduce::odd`; 4.55 % for large N). So the total mostly counts ticks: it grows with \
         the lap time and N, not with how unsure the network is. The table sets the odd fraction \
         per tick beside that expectation. A fraction near it says the samples' tails look \
         Gaussian; above it, heavier tails (a few samples far out), below it lighter ones. \
         Neither says whether the network is right, nor how wide its spread is: the statistic \
         is scale-free, so a BNN a hundred times surer gives the same odd counts.\n",
        opt_pct(Some(gaussian_odd_fraction(plan.samples))),
        plan.samples
    );
    rates(&mut md, plan, results);
    let _ = writeln!(md, "## Figures\n\n![loss curves](figures/loss.png)\n");
    for t in &plan.test_tracks {
        let f = crate::eval::track_folder(t);
        let _ = writeln!(
            md,
            "### {t}\n\n![map](figures/map_{f}_bnn-cov.png) ![std](figures/std_{f}.png)\n\n\
             ![time series](figures/timeseries_{f}_bnn-cov.png)\n\n\
             ![map, calibrated std trigger](figures/map_{f}_bnn-std.png)\n"
        );
    }
    write_atomic(&out.join("README.md"), md.as_bytes())
}

/// With more than one repeat: per track and controller, the crash and
/// completion rates over the repeats with 95 % Wilson intervals.
fn rates(md: &mut String, plan: &Plan, results: &[DriveResult]) {
    use crate::study::metrics::{Rate, wilson};
    let repeats = results.iter().map(|r| r.repeat + 1).max().unwrap_or(1);
    if repeats < 2 {
        return;
    }
    let show = |r: Option<Rate>| {
        r.map_or("-".into(), |r| {
            format!("{:.2} [{:.2}, {:.2}] ({}/{})", r.rate, r.lo, r.hi, r.k, r.n)
        })
    };
    let _ = writeln!(
        md,
        "## Rates over {repeats} repeats\n\nEach (track, controller) driven {repeats} times with \
         different seeds (MC draws); rates with 95 % Wilson intervals. The table above holds \
         every drive.\n\n| track | controller | crashed | completed | mean handovers | mean autonomy share |\n|---|---|---|---|---|---|"
    );
    for t in &plan.test_tracks {
        for c in &plan.controllers {
            let mine: Vec<_> = results
                .iter()
                .filter(|r| &r.track == t && r.controller.name == c.name)
                .collect();
            let n = mine.len() as u64;
            let crashed = mine.iter().filter(|r| r.report.crashed).count() as u64;
            let done = mine.iter().filter(|r| r.report.completed).count() as u64;
            let nf = n.max(1) as f64;
            let _ = writeln!(
                md,
                "| {t} | {} | {} | {} | {:.2} | {:.3} |",
                c.name,
                show(wilson(crashed, n)),
                show(wilson(done, n)),
                mine.iter()
                    .map(|r| r.report.handover_count as f64)
                    .sum::<f64>()
                    / nf,
                mine.iter()
                    .map(|r| r.report.autonomy_share_distance)
                    .sum::<f64>()
                    / nf
            );
        }
    }
    let _ = writeln!(md);
}
