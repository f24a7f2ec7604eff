//! The one-line summary printed after a render: wall time, samples per second, peak
//! memory.

use rt_optics::Renderer;
use std::time::Duration;

/// `wrote OUT: WxH, aa N, S samples in T s (R Msamples/s), K threads, peak memory M MiB`,
/// with `aa N adaptive C (P% of full)` under adaptive supersampling, where `samples`
/// (those traced) falls short of the image's [`Renderer::sample_count`].
pub(crate) fn summary(
    output: &str,
    renderer: &Renderer<'_>,
    samples: u64,
    threads: usize,
    elapsed: Duration,
) -> String {
    let image = renderer.image();
    let adaptive = image.adaptive.map_or_else(String::new, |c| {
        let full = renderer.sample_count().max(1) as f64;
        format!(
            " adaptive {c} ({:.0}% of full)",
            100.0 * samples as f64 / full
        )
    });
    let secs = elapsed.as_secs_f64();
    let rate = if secs > 0.0 {
        samples as f64 / secs / 1e6
    } else {
        f64::INFINITY
    };
    let memory = peak_memory_bytes().map_or_else(
        || "peak memory unknown".to_owned(),
        |b| format!("peak memory {:.1} MiB", b as f64 / (1024.0 * 1024.0)),
    );
    format!(
        "wrote {}: {}x{}, aa {}{adaptive}, {samples} samples in {secs:.3} s ({rate:.2} Msamples/s), {threads} thread{}, {memory}",
        output,
        image.width,
        image.height,
        image.aa,
        if threads == 1 { "" } else { "s" },
    )
}

/// The process's peak resident set size, from `/proc/self/status` (`VmHWM`), where
/// the system has it.
pub(crate) fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}
