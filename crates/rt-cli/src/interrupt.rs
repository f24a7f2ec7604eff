//! Interrupts: on SIGINT or SIGTERM the temporary file being written (if any) is
//! removed ([`rt_render::atomic::remove_unfinished`]) and `rt` exits with 128 plus the
//! signal's number (130, 143), as a shell reports a process the signal ended.

/// Starts the thread that waits for SIGINT and SIGTERM. Without it (if the signals
/// cannot be watched) they end the process as by default.
pub(crate) fn install() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            rt_render::atomic::remove_unfinished();
            std::process::exit(128 + signal);
        }
    });
}
