//! The progress bar on stderr, fed by the render driver's row counts.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar over `rows` rows on stderr, hidden unless `visible`: elapsed time,
/// the bar, the share done, a message (the frame, over many) and the time left.
pub(crate) fn bar(rows: u64, visible: bool) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::stderr());
    // The template is a constant known to be valid; fall back to the default style.
    let style = ProgressStyle::with_template(
        "{spinner} {elapsed_precise} [{wide_bar}] {percent:>3}%{msg}, ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// A bar as the render driver's [`rt_render::Progress`]: it counts rows.
pub(crate) struct Rows<'a>(pub(crate) &'a ProgressBar);

impl rt_render::Progress for Rows<'_> {
    fn rows_done(&self, rows: u64) {
        self.0.inc(rows);
    }
}
