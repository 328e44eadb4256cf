//! Progress for long commands: a bar on a terminal's stderr; when stderr
//! is not a terminal (a log file, a pipe, CI) one line per stage instead;
//! nothing with `-q`.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::Context;

/// A bar of `len` steps with `template` (indicatif syntax).
pub fn bar(ctx: &Context, len: u64, template: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    if ctx.quiet {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    if let Ok(style) = ProgressStyle::with_template(template) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb
}

/// Says on stderr that a stage starts (or ended), as one line, where no
/// bar shows it: stderr is not a terminal and `-q` was not given.
pub fn stage(ctx: &Context, text: &str) {
    if !ctx.quiet && !std::io::stderr().is_terminal() {
        eprintln!("{text}");
    }
}

/// The stages of a long command that reports itself line by line
/// (reproduce, study): on a terminal the lines scroll above a spinner that
/// shows the current stage and the time spent, which becomes a counted bar
/// with the time left once a line begins with a count `[K/N] ` (a finished
/// drive or cell); elsewhere each line is printed with the time; with `-q`
/// nothing.
pub struct Stages {
    pb: Option<ProgressBar>,
    quiet: bool,
    start: std::time::Instant,
}

impl Stages {
    /// Stages of command `name`.
    pub fn new(ctx: &Context, name: &str) -> Stages {
        let pb = (!ctx.quiet && std::io::stderr().is_terminal()).then(|| {
            let pb = ProgressBar::new_spinner();
            if let Ok(style) = ProgressStyle::with_template("{spinner} {prefix} [{elapsed}] {msg}")
            {
                pb.set_style(style);
            }
            pb.set_prefix(name.to_string());
            pb.enable_steady_tick(std::time::Duration::from_millis(200));
            pb
        });
        Stages {
            pb,
            quiet: ctx.quiet,
            start: std::time::Instant::now(),
        }
    }

    /// Reports one stage.
    pub fn line(&self, text: &str) {
        if self.quiet {
            return;
        }
        let line = format!("[{:>7.1} s] {text}", self.start.elapsed().as_secs_f64());
        match &self.pb {
            Some(pb) => {
                pb.println(&line);
                match count(text) {
                    Some((k, n, rest)) => {
                        if pb.length() != Some(n) {
                            pb.set_length(n);
                            if let Ok(style) = ProgressStyle::with_template(
                                "{prefix} [{elapsed}] [{bar:30}] {pos}/{len} (left {eta}) {msg}",
                            ) {
                                pb.set_style(style.progress_chars("=> "));
                            }
                        }
                        pb.set_position(k);
                        pb.set_message(rest.to_string());
                    }
                    None => pb.set_message(text.to_string()),
                }
            }
            None => eprintln!("{line}"),
        }
    }

    /// Seconds since the command started.
    pub fn elapsed_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

/// `[K/N] rest` as (K, N, rest), K <= N.
fn count(text: &str) -> Option<(u64, u64, &str)> {
    let inner = text.strip_prefix('[')?;
    let (counts, rest) = inner.split_once("] ")?;
    let (k, n) = counts.split_once('/')?;
    let (k, n) = (k.parse().ok()?, n.parse().ok()?);
    (k <= n).then_some((k, n, rest))
}

impl Drop for Stages {
    fn drop(&mut self) {
        if let Some(pb) = &self.pb {
            pb.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::count;

    #[test]
    fn a_count_prefix_is_read_and_anything_else_is_not() {
        assert_eq!(
            count("[3/40] a/b/c: crashed"),
            Some((3, 40, "a/b/c: crashed"))
        );
        assert_eq!(count("[40/40] x"), Some((40, 40, "x")));
        assert_eq!(count("[41/40] x"), None);
        assert_eq!(count("[   12.0 s] x"), None);
        assert_eq!(count("cells: 40 in the grid"), None);
        assert_eq!(count("[a/b] x"), None);
    }
}
