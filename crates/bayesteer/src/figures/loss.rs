//! Loss curves: training and validation loss by epoch, one panel per model.

use bayesteer_bnn::History;

use crate::plot::{Canvas, Chart, HLine, Rgb, Series, column};

/// One panel per model: training and validation loss by epoch, the best
/// epoch marked.
pub fn loss_curves(models: &[(&str, &History)]) -> Canvas {
    let charts: Vec<Chart> = models
        .iter()
        .map(|(name, h)| {
            let xs: Vec<f64> = h.epochs.iter().map(|e| e.epoch as f64).collect();
            let train: Vec<f64> = h.epochs.iter().map(|e| e.train_loss).collect();
            let val: Vec<f64> = h.epochs.iter().map(|e| e.val_loss).collect();
            let what = if *name == "dnn" {
                "MSE"
            } else {
                "negative ELBO per row"
            };
            let mut best = Series::line(
                format!("best epoch {}", h.best_epoch),
                vec![h.best_epoch as f64],
                vec![h.best_val_loss],
                Rgb::BLACK,
            );
            best.style = crate::plot::Style::Dots;
            best.width = 4.0;
            Chart {
                title: format!("{} training: {what}", name.to_uppercase()),
                x_label: "epoch".into(),
                y_label: "loss".into(),
                series: vec![
                    Series::line("train", xs.clone(), train, Rgb::PALETTE[0]),
                    Series::line("validation", xs, val, Rgb::PALETTE[1]),
                    best,
                ],
                hlines: Vec::<HLine>::new(),
                ..Chart::default()
            }
        })
        .collect();
    column(760, 300, &charts)
}
