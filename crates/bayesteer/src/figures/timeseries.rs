//! The paper's driving figure: steering, std, CoV with its threshold, odd
//! counts and who drove, over the distance along the track, with the
//! safety driver's stretches shaded.

use crate::drive::TickLog;
use crate::plot::{Band, Canvas, Chart, HLine, Rgb, Series, column};

/// CoV is drawn clipped to this magnitude (it is unbounded near a zero mean).
const COV_CLIP: f64 = 50.0;

/// The stretches where `manual` holds, as bands of the x values `x` (one
/// per point), shaded in the safety driver's colour.
pub(crate) fn manual_bands(x: &[f64], manual: &[bool]) -> Vec<Band> {
    let mut bands = Vec::new();
    let mut start: Option<f64> = None;
    for (&xk, &m) in x.iter().zip(manual) {
        match (m, start) {
            (true, None) => start = Some(xk),
            (false, Some(s0)) => {
                bands.push(Band {
                    x0: s0,
                    x1: xk,
                    color: Rgb::SAFETY,
                });
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s0), Some(&last)) = (start, x.last()) {
        bands.push(Band {
            x0: s0,
            x1: last,
            color: Rgb::SAFETY,
        });
    }
    bands
}

/// Five stacked panels against s; `cov_threshold` draws +-threshold lines
/// when the trigger is the paper's.
pub fn drive_timeseries(ticks: &TickLog, title: &str, cov_threshold: Option<f64>) -> Canvas {
    let step = (ticks.len() / 3000).max(1);
    let idx: Vec<usize> = (0..ticks.len()).step_by(step).collect();
    let col = |v: &[f64]| idx.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    // Distance driven: s, continued across the start line on later laps.
    let mut x = Vec::with_capacity(idx.len());
    let mut acc = 0.0;
    for (k, &i) in idx.iter().enumerate() {
        if k > 0 {
            let d = ticks.s[i] - ticks.s[idx[k - 1]];
            // A jump back by more than 100 m is the start line: count nothing.
            acc += if d < -100.0 { 0.0 } else { d };
        } else {
            acc = ticks.s[i];
        }
        x.push(acc);
    }
    let manual: Vec<bool> = idx.iter().map(|&i| ticks.manual[i]).collect();
    let bands = manual_bands(&x, &manual);
    let panel = |title: &str, y_label: &str, series: Vec<Series>, hlines: Vec<HLine>| Chart {
        title: title.into(),
        x_label: "distance along the track, m (shaded: safety driver)".into(),
        y_label: y_label.into(),
        series,
        hlines,
        bands: bands.clone(),
        ..Chart::default()
    };
    let cov: Vec<f64> = idx
        .iter()
        .map(|&i| ticks.cov[i].clamp(-COV_CLIP, COV_CLIP))
        .collect();
    let odd: Vec<f64> = idx.iter().map(|&i| ticks.odd_count[i] as f64).collect();
    let total: Vec<f64> = idx.iter().map(|&i| ticks.odd_total[i] as f64).collect();
    let mode: Vec<f64> = idx
        .iter()
        .map(|&i| f64::from(u8::from(ticks.manual[i])))
        .collect();
    let thresholds = cov_threshold
        .map(|t| {
            vec![
                HLine {
                    y: t,
                    label: format!("+-{t} threshold"),
                    color: Rgb::SAFETY,
                },
                HLine {
                    y: -t,
                    label: String::new(),
                    color: Rgb::SAFETY,
                },
            ]
        })
        .unwrap_or_default();
    let charts = vec![
        panel(
            &format!("{title}: steering"),
            "steer",
            vec![
                Series::line("applied", x.clone(), col(&ticks.steer), Rgb::BLACK),
                Series::line("network MC mean", x.clone(), col(&ticks.mean), Rgb::NETWORK),
            ],
            vec![],
        ),
        panel(
            "MC standard deviation",
            "std",
            vec![Series::line(
                "std",
                x.clone(),
                col(&ticks.std),
                Rgb::PALETTE[2],
            )],
            vec![],
        ),
        panel(
            &format!("coefficient of variation, 100 std / mean (clipped to +-{COV_CLIP})"),
            "CoV %",
            vec![Series::line("CoV", x.clone(), cov, Rgb::PALETTE[4])],
            thresholds,
        ),
        panel(
            "odd counts (samples beyond 2 std) per tick and total / 100",
            "count",
            vec![
                Series::line("per tick", x.clone(), odd, Rgb::PALETTE[1]),
                Series::line(
                    "total / 100",
                    x.clone(),
                    total.iter().map(|t| t / 100.0).collect(),
                    Rgb::PALETTE[5],
                ),
            ],
            vec![],
        ),
        Chart {
            y_range: Some((-0.1, 1.1)),
            ..panel(
                "mode: 0 network, 1 safety driver",
                "mode",
                vec![Series::line("mode", x, mode, Rgb::SAFETY)],
                vec![],
            )
        },
    ];
    column(1000, 220, &charts)
}
