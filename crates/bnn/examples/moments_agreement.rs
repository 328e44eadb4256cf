//! Prints how well the BNN's moment propagation agrees with Monte Carlo on
//! a model file's own training scans:
//!
//!     cargo run --release -p bayesteer-bnn --example moments_agreement -- MODEL [SCANS] [SAMPLES]
//!
//! (defaults: 500 scans, 20,000 samples each).

use std::path::PathBuf;
use std::process::ExitCode;

use bayesteer_bnn::{Kind, Model, moments_agreement};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first().map(PathBuf::from) else {
        eprintln!("usage: moments_agreement MODEL [SCANS] [SAMPLES]");
        return ExitCode::from(2);
    };
    let number = |i: usize, default: usize| -> Result<usize, String> {
        args.get(i).map_or(Ok(default), |s| {
            s.parse().map_err(|_| format!("not a count: {s}"))
        })
    };
    let run = || -> Result<(), String> {
        let (scans, samples) = (number(1, 500)?, number(2, 20_000)?);
        let (model, _) = Model::load_kind(&path, Kind::Bnn).map_err(|e| e.to_string())?;
        let a = moments_agreement(&model, scans, samples, 0).map_err(|e| e.to_string())?;
        println!("model: {}", path.display());
        println!("{} training scans, {} MC samples each", a.scans, a.samples);
        let [m50, m90, mmax] = a.mean_error_in_std;
        println!(
            "|mean_moments - mean_mc| / std_mc: median {m50:.3}, 90th percentile {m90:.3}, max {mmax:.3}"
        );
        let [r10, r50, r90] = a.std_ratio;
        println!(
            "std_moments / std_mc: 10th percentile {r10:.3}, median {r50:.3}, 90th percentile {r90:.3}"
        );
        println!(
            "correlation of the two stds across the scans: {:.3}",
            a.std_correlation
        );
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
