//! `bayesteer dagger`: imitation on the states the network visits. Each
//! iteration the network drives (with the expert mixed in), the expert
//! labels what it saw, and the network is trained again on all the data.

use std::path::PathBuf;

use bayesteer::collect::{CollectJob, PerturbParams};
use bayesteer::dagger::{DaggerJob, DaggerStart, dagger};
use bayesteer::expert::ExpertKind;
use bayesteer_bnn::{Kind, PAPER_HIDDEN};
use clap::Args;

use super::{Context, read_toml};

/// Arguments of `bayesteer dagger`.
#[derive(Debug, Args)]
pub struct DaggerArgs {
    /// Training track(s), comma separated: never a test track.
    #[arg(long, default_value = "torcs:forza")]
    track: String,
    /// Iterations in all (iteration 0 is plain imitation of the expert).
    #[arg(long, default_value_t = 5)]
    iterations: u32,
    /// The expert's share of the ticks at iteration i is DECAY^i.
    #[arg(long, default_value_t = 0.5)]
    beta_decay: f64,
    /// The expert's share per iteration after the first, comma separated,
    /// instead of the decay.
    #[arg(long, value_delimiter = ',')]
    beta: Option<Vec<f64>>,
    /// Which network: bnn, dnn, dropout or ensemble (as `bayesteer train`).
    #[arg(long, default_value = "bnn")]
    kind: Kind,
    /// Iteration i > 0 starts training from iteration i-1's weights
    /// instead of a fresh init.
    #[arg(long)]
    warm_start: bool,
    /// Hidden layer sizes, comma separated (the paper's by default).
    #[arg(long, value_delimiter = ',')]
    hidden: Option<Vec<usize>>,
    /// Cruise speeds of the laps, mph, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "40,50,60,70")]
    speeds: Vec<f64>,
    /// Factors on each track's width, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1")]
    width_scale: Vec<f64>,
    /// Also drive the mirror image of every track.
    #[arg(long)]
    mirror: bool,
    /// Record every k-th 2 ms tick.
    #[arg(long, default_value_t = 5)]
    every: u32,
    /// The expert: pid (the paper's) or mpc.
    #[arg(long, default_value = "pid")]
    driver: ExpertKind,
    /// Nudge the car off the line in every iteration's laps (as `collect
    /// --perturb`: the expert's recovery recorded, the nudges not; the
    /// mixed policy's laps are nudged too).
    #[arg(long)]
    perturb: bool,
    /// Maximum training epochs per iteration.
    #[arg(long)]
    epochs: Option<usize>,
    /// Seed of the laps, the mixing and the training.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Iteration 0 made before: the expert's dataset (with --start-model),
    /// instead of collecting and training it again.
    #[arg(long, requires = "start_model", value_name = "MCAP")]
    start_data: Option<PathBuf>,
    /// The network trained on --start-data alone (its kind and hidden
    /// sizes those of the job).
    #[arg(long, requires = "start_data", value_name = "MODEL")]
    start_model: Option<PathBuf>,
    /// A TOML file with a whole DaggerJob; flags are not applied on top.
    #[arg(long, conflicts_with_all = ["track", "iterations", "beta_decay", "beta", "kind", "warm_start", "hidden", "speeds", "width_scale", "mirror", "every", "driver", "perturb", "epochs", "seed", "start_data", "start_model"])]
    config: Option<PathBuf>,
    /// The output folder.
    #[arg(long)]
    out: PathBuf,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
}

impl DaggerArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let mut job = match &self.config {
            Some(path) => read_toml::<DaggerJob>(path)?,
            None => {
                let defaults = DaggerJob::default();
                let mut job = DaggerJob {
                    collect: CollectJob {
                        track: self.track.clone(),
                        speeds_mph: self.speeds.clone(),
                        width_scales: self.width_scale.clone(),
                        mirror: self.mirror,
                        every: self.every,
                        driver: self.driver,
                        perturb: self.perturb.then(PerturbParams::default),
                        seed: self.seed,
                        ..defaults.collect.clone()
                    },
                    iterations: self.iterations,
                    beta_decay: self.beta_decay,
                    beta: self.beta.clone(),
                    kind: self.kind,
                    warm_start: self.warm_start,
                    hidden: self.hidden.clone().unwrap_or_else(|| PAPER_HIDDEN.to_vec()),
                    start: match (&self.start_data, &self.start_model) {
                        (Some(data), Some(model)) => Some(DaggerStart {
                            data: data.clone(),
                            model: model.clone(),
                        }),
                        _ => None,
                    },
                    ..defaults
                };
                job.train.seed = self.seed;
                if let Some(e) = self.epochs {
                    job.train.epochs = e;
                }
                job
            }
        };
        job.out = self.out.clone();
        job.force = self.force;
        let quiet = ctx.quiet;
        let outcome = dagger(&job, &mut |line| {
            if !quiet {
                eprintln!("{line}");
            }
        })?;
        print!("{}", bayesteer::dagger::table_csv(&outcome.rows));
        println!("wrote {}", outcome.csv.display());
        Ok(())
    }
}
