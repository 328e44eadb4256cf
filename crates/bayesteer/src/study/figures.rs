//! The study's figures: per scenario, crash rate against autonomy share,
//! one point per controller as driven (the expert and the network alone
//! among them, marked by name) and one curve per trigger family swept
//! offline over its threshold on each network-alone controller's drives.

use super::controller::Controller;
use super::table::StudyTable;
use crate::plot::{Canvas, Chart, Rgb, Series, Style, column};

/// The trade-off figure of `scenario`.
pub fn tradeoff(scenario: &str, controllers: &[Controller], table: &StudyTable) -> Canvas {
    let mut series = Vec::new();
    let mut colour = 0;
    let mut next = || {
        let c = Rgb::PALETTE[colour % Rgb::PALETTE.len()];
        colour += 1;
        c
    };
    for k in controllers.iter().filter(|k| k.is_alone()) {
        for family in ["cov", "std"] {
            let mut pts: Vec<(f64, f64)> = table
                .sweeps
                .iter()
                .filter(|p| p.scenario == scenario && p.controller == k.name && p.family == family)
                .map(|p| (p.autonomy_share, p.crash_rate))
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            series.push(Series::line(
                format!("{family}:T swept on {} (offline)", k.name),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
                next(),
            ));
        }
    }
    for r in table.rows.iter().filter(|r| r.scenario == scenario) {
        let Some(crash) = r.crash else { continue };
        let k = controllers.iter().find(|k| k.name == r.controller);
        let role = match k {
            Some(k) if k.is_expert() => " (expert: ceiling)",
            Some(k) if k.is_alone() => " (network alone)",
            _ => "",
        };
        let colour = match k {
            Some(k) if k.is_expert() => Rgb::SAFETY,
            Some(k) if k.is_alone() => Rgb::BLACK,
            _ => next(),
        };
        series.push(Series {
            label: format!("{}{role}", r.controller),
            xs: vec![r.autonomy_share],
            ys: vec![crash.rate],
            color: colour,
            width: 5.0,
            style: Style::Dots,
        });
    }
    let chart = Chart {
        title: format!("{scenario}: crash rate against autonomy share"),
        x_label: "autonomy share (distance)".into(),
        y_label: "crash rate".into(),
        series,
        x_range: Some((-0.02, 1.02)),
        y_range: Some((-0.02, 1.02)),
        ..Chart::default()
    };
    column(760, 520, &[chart])
}
