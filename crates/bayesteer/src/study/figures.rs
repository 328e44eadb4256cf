//! The study's figures: per grid and scenario, crash rate against autonomy share,
//! one point per controller as driven (the expert and the network alone
//! among them, marked by name) and one curve per trigger family swept
//! offline over its threshold on each network-alone controller's drives;
//! and per grid, the failure prediction of every estimator's signals side
//! by side (AUROC and the alarm's lead time against the horizon).

use super::controller::Controller;
use super::grid::Grid;
use super::table::{ALARM_PRECISION, PredictionRow, StudyTable};
use crate::plot::{Canvas, Chart, Rgb, Series, Style, column};

/// The trade-off figure of `scenario` on the tracks of `grid`.
pub fn tradeoff(
    grid: Grid,
    scenario: &str,
    controllers: &[Controller],
    table: &StudyTable,
) -> Canvas {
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
                .filter(|p| {
                    p.grid == grid
                        && p.scenario == scenario
                        && p.controller == k.name
                        && p.family == family
                })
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
    for r in table
        .rows
        .iter()
        .filter(|r| r.grid == grid && r.scenario == scenario)
    {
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
        title: format!("{grid} grid, {scenario}: crash rate against autonomy share"),
        x_label: "autonomy share (distance)".into(),
        y_label: "crash rate".into(),
        series,
        x_range: Some((-0.02, 1.02)),
        y_range: Some((-0.02, 1.02)),
        ..Chart::default()
    };
    column(760, 520, &[chart])
}

/// The failure-prediction figure of `grid`: per scenario, the AUROC of
/// "fails within H s" against H, and the median lead time of the alarm at
/// the table's precision, one line per (network-alone controller, signal);
/// none when the grid has no scored signal.
pub fn failure_prediction(grid: Grid, scenarios: &[String], table: &StudyTable) -> Option<Canvas> {
    let rows: Vec<&PredictionRow> = table.prediction.iter().filter(|p| p.grid == grid).collect();
    if !rows.iter().any(|p| p.auroc.is_some()) {
        return None;
    }
    // (controller, signal) in the table's order: the same colour in every panel
    let mut lines: Vec<(&str, &str)> = Vec::new();
    for p in &rows {
        if !lines.contains(&(p.controller.as_str(), p.signal.as_str())) {
            lines.push((&p.controller, &p.signal));
        }
    }
    let mut charts = Vec::new();
    for sc in scenarios {
        let series = |value: &dyn Fn(&PredictionRow) -> Option<f64>| -> Vec<Series> {
            lines
                .iter()
                .enumerate()
                .filter_map(|(i, &(ctl, sig))| {
                    let mut pts: Vec<(f64, f64)> = rows
                        .iter()
                        .filter(|p| p.scenario == *sc && p.controller == ctl && p.signal == sig)
                        .filter_map(|p| value(p).map(|v| (p.horizon_s, v)))
                        .collect();
                    if pts.is_empty() {
                        return None;
                    }
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    Some(Series {
                        width: 2.0,
                        ..Series::line(
                            format!("{ctl}: {sig}"),
                            pts.iter().map(|p| p.0).collect(),
                            pts.iter().map(|p| p.1).collect(),
                            Rgb::PALETTE[i % Rgb::PALETTE.len()],
                        )
                    })
                })
                .collect()
        };
        let auroc = series(&|p| p.auroc);
        if auroc.is_empty() {
            continue;
        }
        charts.push(Chart {
            title: format!("{grid} grid, {sc}: AUROC of \"fails within H s\""),
            x_label: "horizon H, s".into(),
            y_label: "AUROC".into(),
            series: auroc,
            y_range: Some((0.0, 1.02)),
            ..Chart::default()
        });
        charts.push(Chart {
            title: format!(
                "{grid} grid, {sc}: median lead of the alarm at {:.0} % precision",
                100.0 * ALARM_PRECISION
            ),
            x_label: "horizon H, s".into(),
            y_label: "lead, s".into(),
            series: series(&|p| p.lead_median_s),
            ..Chart::default()
        });
    }
    Some(column(760, 420, &charts))
}
