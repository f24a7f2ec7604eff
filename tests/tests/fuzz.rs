//! The fuzzing harness (`tests/src/fuzz.rs`) in every test run: a bounded campaign
//! per target, and the kept corpus replayed. `cargo xtask fuzz` runs it for longer:
//! `RT_FUZZ_SECONDS` (a time per target) and `RT_FUZZ_SEED` steer the campaign here.

use std::time::{Duration, Instant};
use tests::fuzz::{self, Target};

/// Cases per target in a plain test run: the targets side by side take about 20 s on
/// this project's two cores (scenes the longest).
const CASES: usize = 200_000;

/// Cases of the image target, each a file written and read (slower, and the image
/// decoders are not ours).
const IMAGE_CASES: usize = 5_000;

fn seconds() -> Option<u64> {
    std::env::var("RT_FUZZ_SECONDS").ok()?.parse().ok()
}

#[test]
fn every_target_keeps_its_promises_on_generated_input() {
    let seed: u64 = std::env::var("RT_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(17);
    let only = std::env::var("RT_FUZZ_TARGET").ok();
    // The targets side by side, one thread each (each campaign is deterministic).
    let results: Vec<(Target, fuzz::Stats, f64)> = std::thread::scope(|s| {
        let runs: Vec<_> = Target::ALL
            .into_iter()
            .filter(|t| only.as_deref().is_none_or(|o| o == t.name()))
            .map(|target| {
                s.spawn(move || {
                    let cases = if target == Target::Image {
                        IMAGE_CASES
                    } else {
                        CASES
                    };
                    let (cases, deadline) = match seconds() {
                        Some(s) => (usize::MAX, Some(Instant::now() + Duration::from_secs(s))),
                        None => (cases, None),
                    };
                    let start = Instant::now();
                    let stats = fuzz::campaign(target, seed, cases, deadline);
                    (target, stats, start.elapsed().as_secs_f64())
                })
            })
            .collect();
        runs.into_iter()
            .map(|r| r.join().expect("a campaign thread"))
            .collect()
    });
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for (target, stats, seconds) in results {
        report.push(format!(
            "fuzz {}: {} cases ({} refused, {} accepted) in {seconds:.1} s, {} failures",
            target.name(),
            stats.cases,
            stats.refused,
            stats.accepted,
            stats.failures.len()
        ));
        // Both outcomes occur: the generator is neither always fatal nor harmless.
        assert!(
            stats.refused > 0 && stats.accepted > 0,
            "{}: {stats:?}",
            target.name()
        );
        failures.extend(stats.failures);
    }
    eprintln!("{}", report.join("\n"));
    assert!(
        failures.is_empty(),
        "inputs that broke a promise (keep them in tests/fuzz-corpus/TARGET/ once fixed): {failures:?}"
    );
}

#[test]
fn the_kept_corpus_still_passes() {
    for target in Target::ALL {
        for path in fuzz::corpus(target) {
            let input = std::fs::read(&path).expect("reads a corpus file");
            let outcome = std::panic::catch_unwind(|| fuzz::run_one(target, &input));
            assert!(outcome.is_ok(), "{} broke a promise again", path.display());
        }
    }
    fuzz::clean_up();
}
