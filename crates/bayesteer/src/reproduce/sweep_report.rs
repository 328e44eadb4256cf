//! The CoV sweep's folder: README.md (tables and the answer, generated),
//! settings.csv (one row per setting), sweep.csv (one row per drive),
//! sweep.json (settings, their summaries and drive reports) and figures/.
//!
//! Per setting ([`SettingSummary`]): the validation loss (the objective and
//! its data term alone, which compares across KL weights), the
//! [`super::sweep_stats`] figures of its `cov:3` drives on the training
//! track and pooled over the test tracks, autonomy shares under `cov:3`
//! and `cov:300`, and the paper's claims on the test tracks
//! ([`super::claims`]): Wheel 2 and Spring judged on the drive under each
//! trigger, E-Track 4 on the BNN alone (the claim is about the network
//! without intervention, the same drive for both readings).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::track::hairpin::hairpins;
use serde::Serialize;

use super::claims::{Claim, claim_for, drive_matches};
use super::sweep::{ALONE, SWEEP_TRIGGERS, SweepConfig, SweepDrive, SweepResult};
use super::sweep_figures::cov_scatter;
use super::sweep_stats::{COV_LIMIT, DriveStats, PartStats, pool};
use crate::figures::drive_timeseries;
use crate::outputs::write_atomic;

/// Claims matched of those judged, and of them those about the network
/// alone (E-Track 4's: the trigger does not decide them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ClaimCount {
    /// Matched.
    pub matched: usize,
    /// Judged.
    pub judged: usize,
    /// Matched among the claims about the network alone.
    pub alone_matched: usize,
    /// Judged among the claims about the network alone.
    pub alone_judged: usize,
}

impl ClaimCount {
    /// Whether every judged claim matched (and one was judged).
    pub fn all(self) -> bool {
        self.judged > 0 && self.matched == self.judged
    }

    /// The claims the trigger decides (Wheel 2's and Spring's handovers):
    /// matched and judged.
    pub fn by_trigger(self) -> (usize, usize) {
        (
            self.matched - self.alone_matched,
            self.judged - self.alone_judged,
        )
    }
}

/// What the sweep found for one setting.
#[derive(Debug, Clone, Serialize)]
pub struct SettingSummary {
    /// Lowest validation objective over the epochs (its KL weight included).
    pub val_loss: f64,
    /// Its data term alone: expected negative log-likelihood per validation
    /// row at the best epoch (nats), comparable across KL weights.
    pub val_nll: f64,
    /// The `cov:3` drive of the training track.
    pub train: DriveStats,
    /// The `cov:3` drives of the test tracks, pooled tick by tick.
    pub tests: DriveStats,
    /// Autonomy share (distance) on the training track under `cov:3`.
    pub autonomy_train_cov3: Option<f64>,
    /// ... under `cov:300`.
    pub autonomy_train_cov300: Option<f64>,
    /// Mean autonomy share over the test tracks under `cov:3`.
    pub autonomy_tests_cov3: Option<f64>,
    /// ... under `cov:300`.
    pub autonomy_tests_cov300: Option<f64>,
    /// The paper's claims on the test tracks with `cov:3` supervising.
    pub claims_cov3: ClaimCount,
    /// ... with `cov:300`.
    pub claims_cov300: ClaimCount,
}

fn find<'a>(r: &'a SweepResult, track: &str, trigger: &str) -> Option<&'a SweepDrive> {
    r.drives
        .iter()
        .find(|d| d.track == track && d.trigger == trigger)
}

/// The paper's claims on the test tracks of a setting with `trigger`
/// supervising (E-Track 4's judged on the BNN alone).
pub fn claims_matched(config: &SweepConfig, r: &SweepResult, trigger: &str) -> Result<ClaimCount> {
    let mut c = ClaimCount {
        matched: 0,
        judged: 0,
        alone_matched: 0,
        alone_judged: 0,
    };
    for track in &config.test_tracks {
        let claim = claim_for(track, None);
        let by = match claim {
            Claim::None => continue,
            Claim::CleanLapAlone => ALONE,
            Claim::OneHandoverAtHairpin | Claim::HandoversAtHairpins => trigger,
        };
        let Some(d) = find(r, track, by) else {
            continue;
        };
        let t = load_track(track)?;
        let alone = by == ALONE;
        c.judged += 1;
        c.alone_judged += usize::from(alone);
        if drive_matches(claim, &d.report, &t, &hairpins(&t)) == Some(true) {
            c.matched += 1;
            c.alone_matched += usize::from(alone);
        }
    }
    Ok(c)
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The summary of one setting.
pub fn summarise(config: &SweepConfig, r: &SweepResult) -> Result<SettingSummary> {
    let (t3, t300) = (SWEEP_TRIGGERS[0], SWEEP_TRIGGERS[1]);
    let best = r.history.epochs.get(r.history.best_epoch);
    let kl_row = best.map_or(0.0, |e| e.kl / r.history.n_train.max(1) as f64);
    let tests_under = |trigger: &str| -> Vec<&SweepDrive> {
        config
            .test_tracks
            .iter()
            .filter_map(|t| find(r, t, trigger))
            .collect()
    };
    let autonomy = |trigger: &str| {
        mean(
            &tests_under(trigger)
                .iter()
                .map(|d| d.report.autonomy_share_distance)
                .collect::<Vec<_>>(),
        )
    };
    let on_train = |trigger: &str| {
        find(r, &config.train_track, trigger).map(|d| d.report.autonomy_share_distance)
    };
    Ok(SettingSummary {
        val_loss: r.history.best_val_loss,
        val_nll: r.history.best_val_loss - r.setting.kl_weight * kl_row,
        train: find(r, &config.train_track, t3)
            .map(|d| d.stats.clone())
            .unwrap_or_default(),
        tests: pool(tests_under(t3).iter().map(|d| &d.stats)),
        autonomy_train_cov3: on_train(t3),
        autonomy_train_cov300: on_train(t300),
        autonomy_tests_cov3: autonomy(t3),
        autonomy_tests_cov300: autonomy(t300),
        claims_cov3: claims_matched(config, r, t3)?,
        claims_cov300: claims_matched(config, r, t300)?,
    })
}

/// The index of the best setting for the paper's trigger: most claims
/// under `cov:3`, then under `cov:300`, then the larger autonomy share on
/// the test tracks under `cov:3`; the earlier setting on a tie.
pub fn best(summaries: &[SettingSummary]) -> usize {
    let key = |s: &SettingSummary| {
        (
            s.claims_cov3.matched,
            s.claims_cov300.matched,
            s.autonomy_tests_cov3.unwrap_or(0.0),
        )
    };
    (0..summaries.len())
        .max_by(|&a, &b| {
            let (ka, kb) = (key(&summaries[a]), key(&summaries[b]));
            ka.0.cmp(&kb.0)
                .then(ka.1.cmp(&kb.1))
                .then(ka.2.total_cmp(&kb.2))
                .then(b.cmp(&a))
        })
        .unwrap_or(0)
}

/// `v` with `digits` decimals, empty when unknown (CSV).
fn c(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |x| format!("{x:.digits$}"))
}

fn part_csv(p: &PartStats) -> String {
    format!(
        "{},{},{},{},{}",
        p.ticks,
        c(p.cov_over_3, 4),
        c(p.cov_over_300, 4),
        c(p.std, 6),
        c(p.median_abs_mean, 6)
    )
}

const PART_HEADER: [&str; 5] = [
    "ticks",
    "cov_over_3",
    "cov_over_300",
    "std",
    "median_abs_mean",
];

fn part_header(prefix: &str) -> String {
    PART_HEADER
        .iter()
        .map(|h| format!("{prefix}_{h}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// One setting in sweep.json: the setting, its summary and its drives.
#[derive(Serialize)]
struct JsonSetting<'a> {
    #[serde(flatten)]
    result: &'a SweepResult,
    summary: &'a SettingSummary,
}

/// Writes README.md, settings.csv, sweep.csv, sweep.json and figures/
/// into `out`.
pub fn write_sweep(
    out: &Path,
    config: &SweepConfig,
    config_path: &Path,
    results: &[SweepResult],
) -> Result<()> {
    std::fs::create_dir_all(out.join("figures"))?;
    let summaries: Vec<SettingSummary> = results
        .iter()
        .map(|r| summarise(config, r))
        .collect::<Result<_>>()?;

    let mut csv = format!(
        "setting,kl_weight,prior_std,posterior_std_init,every,epochs,rows,val_loss,val_nll,\
         cov3_claims_matched,cov3_claims_judged,cov300_claims_matched,cov300_claims_judged,\
         autonomy_train_cov3,autonomy_train_cov300,autonomy_tests_cov3,autonomy_tests_cov300,\
         {},{},{},{}\n",
        part_header("train_straight"),
        part_header("train_hairpin"),
        part_header("tests_straight"),
        part_header("tests_hairpin"),
    );
    for (r, s) in results.iter().zip(&summaries) {
        let g = &r.setting;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{:.6},{:.6},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.name,
            g.kl_weight,
            g.prior_std,
            g.posterior_std_init,
            g.every,
            g.epochs,
            r.rows,
            s.val_loss,
            s.val_nll,
            s.claims_cov3.matched,
            s.claims_cov3.judged,
            s.claims_cov300.matched,
            s.claims_cov300.judged,
            c(s.autonomy_train_cov3, 4),
            c(s.autonomy_train_cov300, 4),
            c(s.autonomy_tests_cov3, 4),
            c(s.autonomy_tests_cov300, 4),
            part_csv(&s.train.straight),
            part_csv(&s.train.hairpin),
            part_csv(&s.tests.straight),
            part_csv(&s.tests.hairpin),
        );
    }
    write_atomic(&out.join("settings.csv"), csv.as_bytes())?;

    let mut csv = format!(
        "setting,track,trigger,completed,crashed,off_track_time,handovers,autonomy_share,{},{}\n",
        part_header("straight"),
        part_header("hairpin")
    );
    for r in results {
        for d in &r.drives {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{:.3},{},{:.4},{},{}",
                r.name,
                d.track,
                d.trigger,
                d.report.completed,
                d.report.crashed,
                d.report.off_track_time_s,
                d.report.handover_count,
                d.report.autonomy_share_distance,
                part_csv(&d.stats.straight),
                part_csv(&d.stats.hairpin),
            );
        }
    }
    write_atomic(&out.join("sweep.csv"), csv.as_bytes())?;
    let json: Vec<JsonSetting> = results
        .iter()
        .zip(&summaries)
        .map(|(result, summary)| JsonSetting { result, summary })
        .collect();
    write_atomic(
        &out.join("sweep.json"),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;

    let mut md = super::sweep_readme::readme(config, config_path, results, &summaries);
    let _ = writeln!(md, "## Figures\n");
    for r in results {
        let f = format!("figures/cov_vs_mean_{}.png", r.name);
        cov_scatter(r)?.save_png(&out.join(&f))?;
        let _ = writeln!(md, "![|CoV| against |mean steer|, {}]({f})\n", r.name);
    }
    if !results.is_empty() {
        let b = best(&summaries);
        // Today's choices; of several epoch counts the longest (reproduce trains 150 epochs).
        let today = (0..results.len())
            .filter(|&i| results[i].setting.is_today())
            .max_by_key(|&i| results[i].setting.epochs);
        let track = config
            .test_tracks
            .iter()
            .find(|t| claim_for(t, None) == Claim::OneHandoverAtHairpin)
            .or(config.test_tracks.first())
            .unwrap_or(&config.train_track);
        let t3 = SWEEP_TRIGGERS[0];
        let mut shown = vec![("best", b)];
        if let Some(t) = today {
            shown.push(("today", t));
        }
        for (label, i) in shown {
            if let Some(d) = find(&results[i], track, t3) {
                let f = format!("figures/timeseries_{label}.png");
                drive_timeseries(
                    &d.ticks,
                    &format!("{track}, {t3}: {} ({label})", results[i].name),
                    Some(COV_LIMIT),
                )
                .save_png(&out.join(&f))?;
                let what = if label == "best" {
                    "The best setting for the paper's trigger"
                } else {
                    "Today's setting (that of `bayesteer reproduce`)"
                };
                let _ = writeln!(
                    md,
                    "![{label} setting, {track}]({f})\n\n{what}, `{}`, on {track} under `{t3}`.\n",
                    results[i].name
                );
            }
        }
    }
    write_atomic(&out.join("README.md"), md.as_bytes())
}
