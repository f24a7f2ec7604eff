//! Random damage to the example scene files never panics: every damaged file is
//! either rejected with an error or loads, and a scene that loads renders (at 3 x 2
//! pixels) without a panic. The damage is byte-level (flips, deletions, insertions,
//! swaps) and token-level (numbers replaced by extreme or odd ones, keys and values
//! duplicated), from a fixed seed.
//!
//! 3,000 cases by default (over every scene but the dragon's, which loads a fetched
//! model); `RT_FUZZ_CASES=N` for a longer search.

use rt_optics::{ImageSettings, Renderer};
use std::path::{Path, PathBuf};

/// The repository root (the `tests` package lives one folder below it).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests package is inside the repository")
        .to_path_buf()
}

/// Marsaglia's xorshift64* (Vigna, "An experimental exploration of Marsaglia's
/// xorshift generators, scrambled", ACM TOMS 42(4), 2016): a fixed, dependency-free
/// stream. The state must not be zero.
struct XorShift(u64);

impl XorShift {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) % n.max(1) as u64) as usize
    }
}

/// Numbers that stress ranges, parsing and arithmetic.
const ODD_NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "inf",
    "-inf",
    "1e400",
    "0.0",
    "4294967296",
    "-4294967297",
    "9223372036854775808",
    "3.5",
    "1e9",
    "65536",
    "100000",
];

/// One random change to `text`.
fn damage(text: &str, rng: &mut XorShift) -> String {
    let bytes = text.as_bytes();
    let mut out = bytes.to_vec();
    match rng.below(7) {
        0 => {
            // Flip a byte to a random printable one (or a newline, or a quote).
            let at = rng.below(out.len());
            let choices = b"[]{}=,.\"'#\n -0123456789abcxyz";
            out[at] = choices[rng.below(choices.len())];
        }
        1 => {
            let at = rng.below(out.len());
            let len = 1 + rng.below(12);
            out.drain(at..(at + len).min(out.len()));
        }
        2 => {
            // Duplicate a line somewhere else.
            let lines: Vec<&str> = text.lines().collect();
            let line = lines[rng.below(lines.len())];
            let mut v: Vec<&str> = lines.clone();
            v.insert(rng.below(v.len() + 1), line);
            return v.join("\n");
        }
        3 | 4 => {
            // Replace a number with an odd one.
            let starts: Vec<usize> = (0..bytes.len())
                .filter(|&i| {
                    bytes[i].is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_alphanumeric())
                })
                .collect();
            if let Some(&at) = starts.get(rng.below(starts.len())) {
                let end = (at..bytes.len())
                    .find(|&i| !(bytes[i].is_ascii_digit() || bytes[i] == b'.'))
                    .unwrap_or(bytes.len());
                let odd = ODD_NUMBERS[rng.below(ODD_NUMBERS.len())];
                out.splice(at..end, odd.bytes());
            }
        }
        5 => {
            // Swap two lines.
            let mut lines: Vec<&str> = text.lines().collect();
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            lines.swap(a, b);
            return lines.join("\n");
        }
        _ => {
            // Delete a whole line.
            let mut lines: Vec<&str> = text.lines().collect();
            lines.remove(rng.below(lines.len()));
            return lines.join("\n");
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[test]
fn damaged_scene_files_are_rejected_or_render_without_a_panic() {
    let dir = repo_root().join("scenes");
    let mut bases: Vec<(PathBuf, String)> = std::fs::read_dir(&dir)
        .expect("scenes/ is listable")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        // The dragon's scene imports a fetched model of 871k triangles, which takes
        // a second a case when it is there (and fails at once when it is not).
        .filter(|p| !p.ends_with("dragon.toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("readable scene");
            (p, text)
        })
        .collect();
    bases.sort();
    assert!(bases.len() >= 16, "the gallery's scenes are there");
    let cases: usize = std::env::var("RT_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3_000);
    let mut rng = XorShift(0x5eed_5ce7e);
    let (mut rejected, mut rendered) = (0, 0);
    for case in 0..cases {
        let (path, base) = &bases[case % bases.len()];
        let mut text = base.clone();
        for _ in 0..1 + rng.below(3) {
            text = damage(&text, &mut rng);
        }
        let name = path.display().to_string();
        let outcome = std::panic::catch_unwind(|| match rt_scene::parse(&text, &name) {
            Err(err) => {
                // Every error can be shown.
                assert!(!err.one_line().is_empty());
                false
            }
            Ok(loaded) => {
                let film = Renderer::new(&loaded.scene, ImageSettings::new(3, 2, 1)).render();
                assert_eq!(film.width(), 3);
                true
            }
        });
        match outcome {
            Ok(true) => rendered += 1,
            Ok(false) => rejected += 1,
            Err(_) => panic!("case {case} ({name}) panicked; the damaged file:\n{text}"),
        }
    }
    // Both outcomes occur: the damage is neither always fatal nor always harmless.
    assert!(rejected > cases / 10, "{rejected} rejected of {cases}");
    assert!(rendered > cases / 10, "{rendered} rendered of {cases}");
}
