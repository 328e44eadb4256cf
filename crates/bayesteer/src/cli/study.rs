//! `bayesteer study`: a grid of scenarios x tracks x controllers x repeats
//! from one TOML file, with rates, intervals, failure prediction and
//! trade-off figures, in one study folder.

use std::path::PathBuf;

use anyhow::{Result, bail};
use bayesteer::study::config::{DEFAULT_TOML, QUICK_TOML};
use bayesteer::study::{StudyConfig, StudyJob, study};
use clap::Args;

use super::{Context, progress};

/// Arguments of `bayesteer study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// The study's TOML file (see configs/study-default.toml, every field
    /// documented); the built-in default study when absent.
    #[arg(long, conflicts_with = "quick")]
    config: Option<PathBuf>,
    /// Run the built-in quick study (configs/study-quick.toml): two project
    /// tracks, short drives, tiny models; checks the pipeline, its numbers
    /// mean little.
    #[arg(long)]
    quick: bool,
    /// The study folder (README.md, results.csv, results.json, figures/,
    /// cells/, models/).
    #[arg(long, default_value = "studies/default")]
    out: PathBuf,
    /// Worker threads (default: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Replace the results of a folder that already holds a study.
    #[arg(long)]
    force: bool,
    /// Finish an interrupted study: keep its finished cells, run the rest.
    #[arg(long, conflicts_with = "force")]
    resume: bool,
}

impl StudyArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> Result<()> {
        let config = match (&self.config, self.quick) {
            (Some(p), _) => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", p.display()))?;
                StudyConfig::from_toml(&text, &p.display().to_string())?
            }
            (None, true) => StudyConfig::from_toml(QUICK_TOML, "the quick study")?,
            (None, false) => StudyConfig::from_toml(DEFAULT_TOML, "the default study")?,
        };
        if self.jobs > 1024 {
            bail!("--jobs {} is more threads than makes sense", self.jobs);
        }
        let job = StudyJob {
            config,
            out: self.out.clone(),
            jobs: self.jobs,
            force: self.force,
            resume: self.resume,
        };
        let stages = progress::Stages::new(ctx, "study");
        let outcome = study(&job, &mut |line| stages.line(line))?;
        let elapsed = stages.elapsed_s();
        drop(stages);
        if !ctx.quiet {
            eprintln!(
                "{} cells ({} run now) in {elapsed:.1} s",
                outcome.cells.len(),
                outcome.ran,
            );
        }
        println!("results in {}", self.out.join("README.md").display());
        Ok(())
    }
}
