//! Command-line parsing and dispatch: the global flags (`-q`, `-v`), the
//! logging set-up, and one subcommand per file in this folder.
//!
//! Adding a command is one variant in [`Command`] (with its doc comment as
//! the help text) and one file holding its `XxxArgs` and `run`.

mod animate;
mod collect;
mod dagger;
mod drive;
mod progress;
mod replay;
mod reproduce;
mod study;
mod takeover_check;
mod tracks;
mod train;
mod train_risk;

use std::process::ExitCode;

use clap::{ArgAction, Parser, Subcommand};
use tracing_subscriber::EnvFilter;

/// bayesteer: a car steered from LIDAR ranges by a Bayesian neural network
/// that knows when it does not know, and hands the wheel to a safety driver.
#[derive(Debug, Parser)]
#[command(name = "bayesteer", version, propagate_version = true)]
#[command(after_help = "Logging goes to stderr; BAYESTEER_LOG (e.g. `debug` or \
    `bayesteer_sim=trace`) overrides -q / -v. The exit code is 0 on success and \
    non-zero on any failure, with the error and its causes on stderr.")]
struct Cli {
    /// Print less: only errors are logged.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Print more: -v logs progress, -vv debug detail, -vvv everything.
    #[arg(short, long, global = true, action = ArgAction::Count)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
enum Command {
    /// Look at tracks: list the project's and TORCS's tracks, print a
    /// track's figures, draw a map of it.
    Tracks(tracks::TracksArgs),
    /// Drive an expert (PID or MPC) over a track at several speeds and
    /// record its scans and steering to an MCAP dataset.
    Collect(collect::CollectArgs),
    /// Train a BNN (or its DNN twin) on datasets and write a model file.
    Train(train::TrainArgs),
    /// Train a failure predictor for a model on its training tracks (the
    /// learned `risk:H` trigger) and write the model with it to a new file.
    TrainRisk(train_risk::TrainRiskArgs),
    /// Imitation on the states the network visits (DAgger): the network
    /// drives, the expert labels, the network is trained again, N times.
    Dagger(dagger::DaggerArgs),
    /// Drive a model on a track, handing over to the safety driver when its
    /// uncertainty stays high; write drive.mcap and report.json.
    Drive(drive::DriveArgs),
    /// Drive a model over many tracks in parallel and write one table.
    Eval(drive::EvalArgs),
    /// Drive again as a drive's job.json says (the same drive), e.g. to log
    /// every tick of a drive reproduce or a study logged sparsely.
    Replay(replay::ReplayArgs),
    /// Animate a drive log as a GIF or an MP4: the map with the car, its
    /// rays and the line coloured by who drove, beside the network's
    /// statistics.
    Animate(animate::AnimateArgs),
    /// Run the paper's experiment end to end: collect, train the BNN and the
    /// DNN, drive the test tracks with and without the supervisor, and write
    /// the table and figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Run a study: scenarios x tracks x controllers x repeats from one
    /// TOML file; crash rates with intervals, recall and lead time of the
    /// handovers, failure prediction, trade-off figures.
    Study(study::StudyArgs),
    /// Check that the safety driver recovers wherever the network may hand
    /// it the wheel: the network's states along its drive and states around
    /// them, each handed over; summary.json, states.csv, a map.
    TakeoverCheck(takeover_check::TakeoverCheckArgs),
}

/// What every command may want to know about the invocation.
#[derive(Debug, Clone, Copy)]
pub struct Context {
    /// `-q` was given: print nothing but results and errors.
    pub quiet: bool,
}

impl Command {
    fn run(self, ctx: &Context) -> anyhow::Result<()> {
        match self {
            Command::Tracks(args) => args.run(ctx),
            Command::Collect(args) => args.run(ctx),
            Command::Train(args) => args.run(ctx),
            Command::TrainRisk(args) => args.run(ctx),
            Command::Dagger(args) => args.run(ctx),
            Command::Drive(args) => args.run(ctx),
            Command::Eval(args) => args.run(ctx),
            Command::Replay(args) => args.run(ctx),
            Command::Animate(args) => args.run(ctx),
            Command::Reproduce(args) => args.run(ctx),
            Command::Study(args) => args.run(ctx),
            Command::TakeoverCheck(args) => args.run(ctx),
        }
    }
}

/// Parses the command line, runs the command, prints the error chain and
/// returns a failing exit code if it fails.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    init_logging(cli.quiet, cli.verbose);
    let ctx = Context { quiet: cli.quiet };
    match cli.command.run(&ctx) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}

fn init_logging(quiet: bool, verbose: u8) {
    let level = match (quiet, verbose) {
        (true, _) => "error",
        (false, 0) => "warn",
        (false, 1) => "info",
        (false, 2) => "debug",
        _ => "trace",
    };
    let filter = EnvFilter::try_from_env("BAYESTEER_LOG").unwrap_or_else(|_| EnvFilter::new(level));
    // A second initialisation (never in this binary) would only be ignored.
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}

/// Reads a TOML file into a config struct, naming the file in errors.
pub fn read_toml<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> anyhow::Result<T> {
    use anyhow::Context as _;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    toml::from_str(&text)
        .with_context(|| format!("{} is not a valid configuration", path.display()))
}
