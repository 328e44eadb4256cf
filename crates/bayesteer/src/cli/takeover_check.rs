//! `bayesteer takeover-check`: can the safety driver take the wheel
//! wherever the network may hand it over? The network drives alone; its
//! states along the way, and states around them within the envelope, are
//! handed to the safety drivers; each must stay on the track.

use std::path::PathBuf;

use bayesteer::expert::ExpertKind;
use bayesteer::takeover_check::{TakeoverCheckJob, takeover_check};
use clap::Args;

use super::Context;

/// Arguments of `bayesteer takeover-check`.
#[derive(Debug, Args)]
pub struct TakeoverCheckArgs {
    /// The track.
    #[arg(long)]
    track: String,
    /// The network's model file.
    #[arg(long)]
    model: PathBuf,
    /// The output folder (summary.json, states.csv, figures/).
    #[arg(long)]
    out: PathBuf,
    /// Cruise speed, mph.
    #[arg(long, default_value_t = 60.0)]
    speed: f64,
    /// The safety drivers, comma separated; the first is the summary's.
    #[arg(long, value_delimiter = ',', default_value = "mpc,pid")]
    drivers: Vec<ExpertKind>,
    /// A takeover state every this many metres of the network's drive.
    #[arg(long, default_value_t = 10.0)]
    every: f64,
    /// States drawn around each within the envelope.
    #[arg(long, default_value_t = 2)]
    perturbed: usize,
    /// Seconds the safety driver must keep the car on the track.
    #[arg(long, default_value_t = 10.0)]
    horizon: f64,
    /// MC samples per tick of the network's drive.
    #[arg(long, default_value_t = 30)]
    samples: usize,
    /// Tyre friction times this (e.g. 0.7: a wet track).
    #[arg(long, default_value_t = 1.0)]
    friction_scale: f64,
    /// Seed of the network's drive and of the perturbations.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
    /// For every failed state, search a simple manoeuvre that recovers it
    /// (a fixed steer and brake, then the PID): the driver's failure or the
    /// state's. Slow.
    #[arg(long)]
    search: bool,
}

impl TakeoverCheckArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let job = TakeoverCheckJob {
            model: self.model,
            track: self.track,
            out: self.out,
            cruise_mph: self.speed,
            drivers: self.drivers,
            every_m: self.every,
            perturbed: self.perturbed,
            horizon_s: self.horizon,
            samples: self.samples,
            friction_scale: self.friction_scale,
            seed: self.seed,
            jobs: self.jobs,
            force: self.force,
            search: self.search,
        };
        let quiet = ctx.quiet;
        let out = takeover_check(&job, &mut |line| {
            if !quiet {
                eprintln!("{line}");
            }
        })?;
        for d in &out.summary.drivers {
            // Only a driver with a first response makes any; none is said
            // for one that made none.
            let responses = if d.first_responses > 0 {
                format!("; a first response at {} of them", d.first_responses)
            } else {
                String::new()
            };
            println!(
                "{}: recovered {} of {} states ({:.1} %), {} of the network's own {}{responses}{}",
                d.driver,
                d.recovered,
                d.states,
                100.0 * d.recovered_fraction,
                d.recovered_network_states,
                d.network_states,
                d.failed_recoverable.map_or(String::new(), |n| format!(
                    "; a manoeuvre recovers {n} of its {} failures",
                    d.states - d.recovered
                ))
            );
        }
        println!("wrote {}", job.out.join("summary.json").display());
        Ok(())
    }
}
