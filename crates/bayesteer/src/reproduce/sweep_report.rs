//! What the CoV sweep measures on each drive, and the folder it writes:
//! README.md (the answer, generated), sweep.csv / sweep.json, and
//! figures/ (|CoV| against |mean steer| per setting; the time series of the
//! best setting and of today's).
//!
//! Per drive: the fraction of ticks with |CoV| > 3 and the mean MC std, on
//! straights (zero curvature) and at hairpins
//! ([`bayesteer_sim::track::hairpin`]), the median |mean steer| on
//! straights, and the report's autonomy share. Per setting: the paper's
//! hairpin claims ([`super::claims`]) judged on its `cov:3` and `cov:300`
//! drives of the test tracks (E-Track 4's claim is about the networks
//! alone, so it does not judge a trigger).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::track::hairpin::hairpins;
use serde::Serialize;

use super::claims::{Claim, claim_for, drive_matches};
use super::sweep::{SWEEP_TRIGGERS, SweepConfig, SweepDrive, SweepResult};
use crate::drive::TickLog;
use crate::figures::drive_timeseries;
use crate::outputs::write_atomic;
use crate::plot::{Chart, HLine, Rgb, Series, Style, column};

/// The paper's threshold on |CoV|, %.
const COV_LIMIT: f64 = 3.0;

/// What the sweep measures on one drive.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DriveStats {
    /// Ticks on straights.
    pub ticks_straight: usize,
    /// Ticks at hairpins.
    pub ticks_hairpin: usize,
    /// Fraction of the straights' ticks with |CoV| > 3 (none: no tick there).
    pub cov_over_3_straight: Option<f64>,
    /// Fraction of the hairpins' ticks with |CoV| > 3.
    pub cov_over_3_hairpin: Option<f64>,
    /// Mean MC std on straights.
    pub std_straight: Option<f64>,
    /// Mean MC std at hairpins.
    pub std_hairpin: Option<f64>,
    /// Median |mean steer| on straights.
    pub median_abs_mean_straight: Option<f64>,
}

/// [`DriveStats`] of the ticks of a drive on `track`.
pub fn drive_stats(track: &str, ticks: &TickLog) -> Result<DriveStats> {
    let t = load_track(track)?;
    let pins = hairpins(&t);
    let (mut straight, mut hairpin) = (Vec::new(), Vec::new());
    for i in 0..ticks.len() {
        let s = ticks.s[i];
        if pins.iter().any(|p| p.contains(&t, s)) {
            hairpin.push(i);
        } else if t.curvature_at(s) == 0.0 {
            straight.push(i);
        }
    }
    let frac = |idx: &[usize]| {
        (!idx.is_empty()).then(|| {
            idx.iter().filter(|&&i| ticks.cov[i].abs() > COV_LIMIT).count() as f64
                / idx.len() as f64
        })
    };
    let mean = |idx: &[usize]| {
        (!idx.is_empty()).then(|| idx.iter().map(|&i| ticks.std[i]).sum::<f64>() / idx.len() as f64)
    };
    let mut abs_mean: Vec<f64> = straight.iter().map(|&i| ticks.mean[i].abs()).collect();
    abs_mean.sort_by(f64::total_cmp);
    Ok(DriveStats {
        ticks_straight: straight.len(),
        ticks_hairpin: hairpin.len(),
        cov_over_3_straight: frac(&straight),
        cov_over_3_hairpin: frac(&hairpin),
        std_straight: mean(&straight),
        std_hairpin: mean(&hairpin),
        median_abs_mean_straight: abs_mean.get(abs_mean.len() / 2).copied(),
    })
}

/// The hairpin claims of a setting under `trigger`: (matched, judged).
pub fn claims_matched(config: &SweepConfig, r: &SweepResult, trigger: &str) -> Result<(usize, usize)> {
    let (mut matched, mut judged) = (0, 0);
    for track in &config.test_tracks {
        let claim = claim_for(track, None);
        if !claim.judges("bnn-cov") {
            continue;
        }
        let Some(d) = find(r, track, trigger) else {
            continue;
        };
        let t = load_track(track)?;
        judged += 1;
        if drive_matches(claim, &d.report, &t, &hairpins(&t)) == Some(true) {
            matched += 1;
        }
    }
    Ok((matched, judged))
}

fn find<'a>(r: &'a SweepResult, track: &str, trigger: &str) -> Option<&'a SweepDrive> {
    r.drives.iter().find(|d| d.track == track && d.trigger == trigger)
}

/// The mean of `f` over the `cov:3` drives of a setting where it is known.
fn pooled(r: &SweepResult, f: impl Fn(&SweepDrive) -> Option<f64>) -> Option<f64> {
    let v: Vec<f64> = r
        .drives
        .iter()
        .filter(|d| d.trigger == SWEEP_TRIGGERS[0])
        .filter_map(f)
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Mean autonomy share of a setting's drives on the test tracks under
/// `trigger`.
fn autonomy(config: &SweepConfig, r: &SweepResult, trigger: &str) -> f64 {
    let v: Vec<f64> = config
        .test_tracks
        .iter()
        .filter_map(|t| find(r, t, trigger))
        .map(|d| d.report.autonomy_share_distance)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn o(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

/// The index of the best setting: most hairpin claims matched under the
/// paper's trigger, then the largest autonomy share under it.
fn best(config: &SweepConfig, results: &[SweepResult]) -> Result<usize> {
    let mut key = Vec::new();
    for r in results {
        key.push((claims_matched(config, r, SWEEP_TRIGGERS[0])?.0, autonomy(config, r, SWEEP_TRIGGERS[0])));
    }
    Ok((0..results.len())
        .max_by(|&a, &b| key[a].0.cmp(&key[b].0).then(key[a].1.total_cmp(&key[b].1)).then(b.cmp(&a)))
        .unwrap_or(0))
}

/// Writes README.md, sweep.csv, sweep.json and figures/ into `out`.
pub fn write_sweep(
    out: &Path,
    config: &SweepConfig,
    config_path: &Path,
    results: &[SweepResult],
) -> Result<()> {
    std::fs::create_dir_all(out.join("figures"))?;
    let mut csv = String::from(
        "setting,kl_weight,prior_std,posterior_std_init,every,epochs,rows,best_val_loss,track,trigger,completed,handovers,autonomy_share,cov_over_3_straight,cov_over_3_hairpin,std_straight,std_hairpin,median_abs_mean_straight\n",
    );
    let c = |v: Option<f64>, digits: usize| v.map_or(String::new(), |x| format!("{x:.digits$}"));
    for r in results {
        let s = &r.setting;
        for d in &r.drives {
            let st = &d.stats;
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{:.6},{},{},{},{},{:.4},{},{},{},{},{}",
                r.name,
                s.kl_weight,
                s.prior_std,
                s.posterior_std_init,
                s.every,
                s.epochs,
                r.rows,
                r.history.best_val_loss,
                d.track,
                d.trigger,
                d.report.completed,
                d.report.handover_count,
                d.report.autonomy_share_distance,
                c(st.cov_over_3_straight, 4),
                c(st.cov_over_3_hairpin, 4),
                c(st.std_straight, 5),
                c(st.std_hairpin, 5),
                c(st.median_abs_mean_straight, 5),
            );
        }
    }
    write_atomic(&out.join("sweep.csv"), csv.as_bytes())?;
    write_atomic(&out.join("sweep.json"), serde_json::to_string_pretty(results)?.as_bytes())?;

    let (t3, t300) = (SWEEP_TRIGGERS[0], SWEEP_TRIGGERS[1]);
    let mut md = String::new();
    let _ = writeln!(md, "# The paper's CoV trigger, explained by experiment\n");
    let _ = writeln!(
        md,
        "Generated by `bayesteer reproduce --sweep {}` (bayesteer {}, seed {}); every \
         number here comes from that run (`sweep.csv`, `sweep.json`).\n",
        config_path.display(),
        crate::VERSION,
        config.seed
    );
    let _ = writeln!(
        md,
        "The paper hands over when |CoV| = |100 std / mean| of the MC steering samples exceeds 3 \
         for 50 ticks. Near a zero mean steer, on every straight, CoV explodes unless the std is \
         tiny. This sweep trains the BNN on `{}` (the PID expert at {:?} mph) over a grid of the \
         choices the paper does not state, and drives `{}` and {} under `{t3}` (the paper's \
         trigger) and `{t300}` (its threshold read without the factor 100, |std / mean| > 3); \
         {} MC samples per tick, hysteresis {} ticks, {} mph cruise{}.\n",
        config.train_track,
        config.speeds_mph,
        config.train_track,
        config.test_tracks.iter().map(|t| format!("`{t}`")).collect::<Vec<_>>().join(", "),
        config.samples,
        config.hysteresis,
        config.cruise_mph,
        config
            .time_limit_s
            .map_or(String::new(), |t| format!(", drives cut at {t} s of simulated time")),
    );
    let _ = writeln!(md, "## Per setting\n");
    let _ = writeln!(
        md,
        "| setting | training rows | validation loss | |CoV| > 3 on straights | |CoV| > 3 at hairpins | std on straights | std at hairpins | autonomy share `{t3}` | autonomy share `{t300}` | hairpin claims matched `{t3}` | matched `{t300}` |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    let mut matched3 = Vec::new();
    for r in results {
        let (m3, n3) = claims_matched(config, r, t3)?;
        let (m300, n300) = claims_matched(config, r, t300)?;
        matched3.push((m3, n3));
        let _ = writeln!(
            md,
            "| {} | {} | {:.4} | {} | {} | {} | {} | {:.3} | {:.3} | {m3} of {n3} | {m300} of {n300} |",
            r.name,
            r.rows,
            r.history.best_val_loss,
            o(pooled(r, |d| d.stats.cov_over_3_straight), 3),
            o(pooled(r, |d| d.stats.cov_over_3_hairpin), 3),
            o(pooled(r, |d| d.stats.std_straight), 5),
            o(pooled(r, |d| d.stats.std_hairpin), 5),
            autonomy(config, r, t3),
            autonomy(config, r, t300),
        );
    }
    let _ = writeln!(
        md,
        "\nFractions and stds are means over the setting's `{t3}` drives of every track (a track \
         without hairpins adds nothing to the hairpin columns); autonomy shares are means over \
         the test tracks. The validation loss is the setting's own objective (its KL weight \
         included), lowest over its epochs. Hairpin claims: Wheel 2 (one handover, at a hairpin) \
         and Spring (handovers at two or more hairpins, all at hairpins), judged as in the \
         reproduction; E-Track 4's claim is about the networks alone and judges no trigger.\n"
    );
    let _ = writeln!(md, "## Per drive\n");
    let _ = writeln!(
        md,
        "| setting | track | trigger | completed | handovers | autonomy share | |CoV| > 3 straights | |CoV| > 3 hairpins | std straights | std hairpins | median abs mean steer on straights |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    for r in results {
        for d in &r.drives {
            let st = &d.stats;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {:.3} | {} | {} | {} | {} | {} |",
                r.name,
                d.track,
                d.trigger,
                if d.report.completed { "yes" } else { "no" },
                d.report.handover_count,
                d.report.autonomy_share_distance,
                o(st.cov_over_3_straight, 3),
                o(st.cov_over_3_hairpin, 3),
                o(st.std_straight, 5),
                o(st.std_hairpin, 5),
                o(st.median_abs_mean_straight, 5),
            );
        }
    }

    let _ = writeln!(md, "\n## The answer\n");
    let full: Vec<&str> = results
        .iter()
        .zip(&matched3)
        .filter(|(_, (m, n))| *n > 0 && m == n)
        .map(|(r, _)| r.name.as_str())
        .collect();
    let need = results
        .iter()
        .filter_map(|r| pooled(r, |d| d.stats.median_abs_mean_straight))
        .fold(None, |acc: Option<f64>, v| Some(acc.map_or(v, |a| a.min(v))));
    let lowest = results
        .iter()
        .filter_map(|r| pooled(r, |d| d.stats.std_straight).map(|v| (v, r.name.as_str())))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if full.is_empty() {
        let _ = writeln!(
            md,
            "In this grid no setting makes the paper's trigger reproduce its hairpin claims: \
             under `{t3}` at most {} of {} were matched.",
            matched3.iter().map(|m| m.0).max().unwrap_or(0),
            matched3.first().map_or(0, |m| m.1)
        );
    } else {
        let _ = writeln!(
            md,
            "The paper's trigger reproduces its hairpin claims under: {}.",
            full.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        );
    }
    if let Some(m) = need {
        let _ = writeln!(
            md,
            "A tick stays below |CoV| = 3 only when std < 0.03 |mean|. On the straights the \
             median |mean steer| was {m:.5} or more, so the std there must be below {:.6} for \
             the trigger to stay quiet{}.",
            0.03 * m,
            lowest.map_or(String::new(), |(v, n)| format!(
                "; the lowest mean std on straights in this grid was {v:.5} (`{n}`)"
            ))
        );
    }
    let _ = writeln!(
        md,
        "\nFor a user who wants the paper's supervisor: {}\n",
        if full.is_empty() {
            "with the BNNs of this grid the CoV trigger hands over on the straights, where the \
             network is sure, and so does not tell hairpins from straights; a trigger on the std \
             itself (`bnn-std` in the reproduction) is the one that hands over where the network \
             is unsure."
        } else {
            "the CoV trigger works only with a BNN trained as in the settings above (its std on \
             straights tiny against its mean steer); with any other BNN check its std on \
             straights against 0.03 |mean| before trusting it, or use a std trigger."
        }
    );

    let _ = writeln!(md, "## Figures\n");
    for r in results {
        let f = format!("figures/cov_vs_mean_{}.png", r.name);
        scatter(r, &r.name).save_png(&out.join(&f))?;
        let _ = writeln!(md, "![|CoV| against |mean steer|, {}]({f})\n", r.name);
    }
    if !results.is_empty() {
        let b = best(config, results)?;
        let reference = results
            .iter()
            .position(|r| r.setting.is_today())
            .unwrap_or(0);
        let track = config
            .test_tracks
            .iter()
            .find(|t| claim_for(t, None) == Claim::OneHandoverAtHairpin)
            .or(config.test_tracks.first())
            .unwrap_or(&config.train_track);
        for (label, i) in [("best", b), ("today", reference)] {
            if let Some(d) = find(&results[i], track, t3) {
                let f = format!("figures/timeseries_{label}.png");
                drive_timeseries(
                    &d.ticks,
                    &format!("{track}, {t3}: {} ({label})", results[i].name),
                    Some(COV_LIMIT),
                )
                .save_png(&out.join(&f))?;
                let _ = writeln!(
                    md,
                    "![{label} setting, {track}]({f})\n\nThe {label} setting (`{}`) on {track} under `{t3}`.\n",
                    results[i].name
                );
            }
        }
    }
    write_atomic(&out.join("README.md"), md.as_bytes())
}

/// log10 |CoV| against |mean steer| over a setting's `cov:3` drives.
fn scatter(r: &SweepResult, name: &str) -> crate::plot::Canvas {
    let mut series = Vec::new();
    for (k, d) in r.drives.iter().filter(|d| d.trigger == SWEEP_TRIGGERS[0]).enumerate() {
        let t = &d.ticks;
        let step = (t.len() / 1500).max(1);
        let idx: Vec<usize> = (0..t.len()).step_by(step).filter(|&i| t.cov[i] != 0.0).collect();
        series.push(Series {
            label: d.track.clone(),
            xs: idx.iter().map(|&i| t.mean[i].abs()).collect(),
            ys: idx.iter().map(|&i| t.cov[i].abs().log10()).collect(),
            color: Rgb::PALETTE[k % Rgb::PALETTE.len()],
            width: 1.2,
            style: Style::Dots,
        });
    }
    let chart = Chart {
        title: format!("{name}: |CoV| against |mean steer|"),
        x_label: "|mean steer|".into(),
        y_label: "log10 |CoV| (%)".into(),
        series,
        hlines: vec![HLine {
            y: COV_LIMIT.log10(),
            label: "|CoV| = 3".into(),
            color: Rgb::BLACK,
        }],
        ..Chart::default()
    };
    column(900, 420, &[chart])
}
