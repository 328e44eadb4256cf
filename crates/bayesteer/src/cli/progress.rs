//! Progress bars for long commands (hidden with `-q` or when stderr is not
//! a terminal).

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
