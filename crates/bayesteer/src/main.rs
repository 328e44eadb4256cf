//! The `bayesteer` command line: a thin clap front end over the pipelines
//! of the `bayesteer` library and the track tools of `bayesteer-sim`. See
//! [`cli`] for the commands and `bayesteer --help` for their use.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
