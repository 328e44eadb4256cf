//! The CoV sweep's figures: |CoV| against |mean steer| per setting (log
//! axes, ticks coloured by where they are: straights, hairpins, other
//! bends), and the time series of two settings' drives.

use anyhow::Result;

use super::sweep::{SWEEP_TRIGGERS, SweepResult};
use super::sweep_stats::{COV_LIMIT, COV_LIMIT_NO_100, Places, Where};
use crate::plot::{Canvas, Chart, HLine, Rgb, Series, Style, column};

/// log10 |CoV| against log10 |mean steer| over a setting's `cov:3` drives
/// of every track (at most about 1500 ticks a drive).
pub fn cov_scatter(r: &SweepResult) -> Result<Canvas> {
    let parts = [
        (Where::Straight, "straights", Rgb::NETWORK),
        (Where::Bend, "other bends", Rgb::GREY),
        (Where::Hairpin, "hairpins", Rgb::SAFETY),
    ];
    let mut series: Vec<Series> = parts
        .iter()
        .map(|&(_, label, color)| Series {
            label: label.into(),
            xs: Vec::new(),
            ys: Vec::new(),
            color,
            width: 1.2,
            style: Style::Dots,
        })
        .collect();
    for d in r.drives.iter().filter(|d| d.trigger == SWEEP_TRIGGERS[0]) {
        let places = Places::of(&d.track)?;
        let t = &d.ticks;
        let step = (t.len() / 1500).max(1);
        for i in (0..t.len()).step_by(step) {
            if t.cov[i] == 0.0 || t.mean[i] == 0.0 {
                continue;
            }
            let w = places.at(t.s[i]);
            let k = parts.iter().position(|p| p.0 == w).unwrap_or(0);
            series[k].xs.push(t.mean[i].abs().log10());
            series[k].ys.push(t.cov[i].abs().log10());
        }
    }
    // Hairpins last, drawn on top.
    let chart = Chart {
        title: format!(
            "{}: |CoV| against |mean steer| (every track, cov:3)",
            r.name
        ),
        x_label: "log10 |mean steer|".into(),
        y_label: "log10 |CoV| (%)".into(),
        series,
        hlines: vec![
            HLine {
                y: COV_LIMIT.log10(),
                label: "|CoV| = 3 (paper)".into(),
                color: Rgb::BLACK,
            },
            HLine {
                y: COV_LIMIT_NO_100.log10(),
                label: "|CoV| = 300 (|std/mean| = 3)".into(),
                color: Rgb::GREY,
            },
        ],
        ..Chart::default()
    };
    Ok(column(900, 420, &[chart]))
}
