//! Tone mapping: linear film values to 8-bit display values.

use crate::Film;

/// How linear film values become 8-bit pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ToneMap {
    /// The original program's rule: every component divided by the largest component
    /// of the whole image, scaled to `0..=255`, no gamma.
    Normalize,
    /// Multiply by `2^exposure`, clip to `0..=1`, then apply the sRGB transfer curve
    /// (IEC 61966-2-1).
    Srgb {
        /// Exposure in stops.
        exposure: f64,
    },
    /// Multiply by `2^exposure`, then a filmic curve that rolls bright values off
    /// towards white instead of clipping them, then the sRGB transfer curve: Krzysztof
    /// Narkowicz's fit of the ACES reference rendering transform, "ACES Filmic Tone
    /// Mapping Curve" (2016), `f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)`,
    /// clamped to `0..=1`, per channel ([`filmic`]). Mid grey 0.18 maps to about
    /// 0.27 (linear) and the curve reaches white near 11.
    Filmic {
        /// Exposure in stops.
        exposure: f64,
    },
    /// The original program's `normalize` exactly ([`crate::Compat::Original`], its
    /// `ConvertPixelValue`): each component `v` becomes `int(255 v / max)`,
    /// truncated and clamped to `0..=255`, where `max` is the largest component of
    /// any *sample* ([`Film::sample_peak`]; the largest pixel component for a film
    /// without one). No gamma.
    OriginalNormalize,
}

impl Default for ToneMap {
    fn default() -> Self {
        ToneMap::Srgb { exposure: 0.0 }
    }
}

impl ToneMap {
    /// The image as 8-bit RGB, row-major, 3 bytes a pixel.
    pub fn to_rgb8(&self, film: &Film) -> Vec<u8> {
        let mapping = self.mapping(film);
        film.pixels()
            .iter()
            .flatten()
            .map(|&v| mapping.encode(v))
            .collect()
    }

    /// The mapping for `film` (for [`ToneMap::Normalize`], with the film's largest
    /// component found once), to encode it a row at a time ([`Rgb8Mapping::row`])
    /// without an image-sized buffer.
    pub fn mapping(&self, film: &Film) -> Rgb8Mapping {
        let rule = match *self {
            ToneMap::Normalize => {
                let max = film.max_component();
                Rule::Round {
                    scale: if max > 0.0 { 1.0 / f64::from(max) } else { 0.0 },
                    srgb: false,
                }
            }
            ToneMap::Srgb { exposure } => Rule::Round {
                scale: exposure.exp2(),
                srgb: true,
            },
            ToneMap::Filmic { exposure } => Rule::Filmic {
                scale: exposure.exp2(),
            },
            ToneMap::OriginalNormalize => Rule::Truncate {
                max: f64::from(film.sample_peak().unwrap_or_else(|| film.max_component())),
            },
        };
        Rgb8Mapping { rule }
    }
}

/// A [`ToneMap`] fixed for one film: linear values to 8-bit display values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb8Mapping {
    rule: Rule,
}

/// How an [`Rgb8Mapping`] encodes a component.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rule {
    /// Scale, clip to `0..=1`, the sRGB curve if `srgb`, then round to `0..=255`.
    Round { scale: f64, srgb: bool },
    /// Scale, [`filmic`], the sRGB curve, round to `0..=255`.
    Filmic { scale: f64 },
    /// `int(255 v / max)` clamped to `0..=255`: the original's rule, computed in the
    /// same order, so that a component equal to `max` gives 255 exactly.
    Truncate { max: f64 },
}

impl Rgb8Mapping {
    /// One linear component as an 8-bit value.
    #[inline]
    pub fn encode(&self, v: f32) -> u8 {
        match self.rule {
            Rule::Round { scale, srgb } => {
                let v = (f64::from(v) * scale).clamp(0.0, 1.0);
                if srgb {
                    srgb_byte(v)
                } else {
                    // In 0..=255 after the clamp, so the cast cannot truncate.
                    (v * 255.0).round() as u8
                }
            }
            Rule::Filmic { scale } => srgb_byte(filmic(f64::from(v) * scale)),
            Rule::Truncate { max } => {
                if !(max > 0.0) {
                    return 0;
                }
                // `as` truncates towards zero and saturates (NaN gives 0), then the
                // clamp is the original's.
                (255.0 * f64::from(v) / max).clamp(0.0, 255.0) as u8
            }
        }
    }

    /// Row `y` of `film` as 8-bit RGB into `out`, 3 bytes a pixel; `out` must hold
    /// `3 * width` bytes (a shorter one gets the row's first pixels, a longer one
    /// keeps the rest).
    pub fn row(&self, film: &Film, y: u32, out: &mut [u8]) {
        let w = film.width() as usize;
        let start = y as usize * w;
        let pixels = film.pixels().get(start..start + w).unwrap_or_default();
        for (bytes, pixel) in out.chunks_exact_mut(3).zip(pixels) {
            for (b, &v) in bytes.iter_mut().zip(pixel) {
                *b = self.encode(v);
            }
        }
    }
}

/// The filmic curve of [`ToneMap::Filmic`] (Narkowicz's ACES fit): linear scene
/// values `>= 0` to linear display values in `0..=1` (negative and NaN give 0).
pub fn filmic(x: f64) -> f64 {
    if !(x > 0.0) {
        return 0.0;
    }
    let (a, b, c, d, e) = (2.51, 0.03, 2.43, 0.59, 0.14);
    ((x * (a * x + b)) / (x * (c * x + d) + e)).clamp(0.0, 1.0)
}

/// The sRGB transfer function (IEC 61966-2-1) from linear `0..=1`.
pub fn srgb_encode(linear: f64) -> f64 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// `round(255 srgb_encode(v))` for `v` in `0..=1` (0 for NaN), computed directly: a
/// `powf` a component.
fn srgb_byte_direct(v: f64) -> u8 {
    (srgb_encode(v) * 255.0).round() as u8
}

/// [`srgb_byte_direct`] from the 255 linear values where it steps, found once: the
/// same bytes (tested at and around every step) without a `powf` a component, which
/// matters when an image of millions of components is written.
#[inline]
fn srgb_byte(v: f64) -> u8 {
    let table = srgb_table();
    // The byte at the start of `v`'s bucket, then a step for each threshold between
    // there and `v` (rarely any; the padding at infinity ends the walk, and a NaN
    // lands in bucket 0 and takes no step, as the direct rule gives it 0).
    let mut byte = table.start[(v * BUCKETS as f64) as usize] as usize;
    while table.steps[byte] <= v {
        byte += 1;
    }
    byte as u8
}

/// Buckets of equal width over `0..=1` in [`SrgbTable::start`] (a power of two, so
/// that a bucket's bounds and index are exact).
const BUCKETS: usize = 4096;

/// The tables of [`srgb_byte`].
struct SrgbTable {
    /// Entry `k - 1` is the least `v` in `0..=1` with `srgb_byte_direct(v) >= k`; the
    /// last entry, infinity, ends every walk.
    steps: [f64; 256],
    /// The byte of each bucket's lower bound `j / BUCKETS` (and of 1).
    start: [u8; BUCKETS + 1],
}

/// The tables, found by bisection over the ordered bit patterns of non-negative
/// `f64`s on first use.
fn srgb_table() -> &'static SrgbTable {
    static TABLE: std::sync::OnceLock<SrgbTable> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let steps: [f64; 256] = std::array::from_fn(|i| {
            if i == 255 {
                return f64::INFINITY;
            }
            let k = i as u8 + 1;
            let (mut lo, mut hi) = (0u64, 1.0f64.to_bits());
            // Invariant: `byte(lo) < k <= byte(hi)`.
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if srgb_byte_direct(f64::from_bits(mid)) >= k {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            f64::from_bits(hi)
        });
        let start = std::array::from_fn(|j| {
            let v = j as f64 / BUCKETS as f64;
            steps.iter().take_while(|&&t| t <= v).count() as u8
        });
        SrgbTable { steps, start }
    })
}

#[cfg(test)]
mod tests {
    use super::filmic;

    #[test]
    fn the_filmic_curve_rolls_off_to_white_and_keeps_black() {
        assert_eq!(filmic(0.0), 0.0);
        assert_eq!(filmic(-1.0), 0.0);
        assert_eq!(filmic(f64::NAN), 0.0);
        // Narkowicz's fit at mid grey: 0.18 (2.51 0.18 + 0.03) / (0.18 (2.43 0.18 +
        // 0.59) + 0.14).
        let grey = 0.18 * (2.51 * 0.18 + 0.03) / (0.18 * (2.43 * 0.18 + 0.59) + 0.14);
        assert_eq!(filmic(0.18), grey);
        assert!((grey - 0.2669).abs() < 1e-3, "{grey}");
        // Monotone, below the identity's clip for bright values, white from about 11.
        let mut last = 0.0;
        for i in 1..2000 {
            let x = f64::from(i) * 0.01;
            let y = filmic(x);
            assert!(y >= last, "{x}");
            last = y;
        }
        assert!(filmic(2.0) < 1.0 && filmic(2.0) > 0.9);
        assert_eq!(filmic(12.0), 1.0);
    }

    use super::*;
    use crate::Tile;

    #[test]
    fn normalize_divides_by_the_image_maximum() {
        let mut film = Film::new(2, 1);
        film.put_tile(
            Tile {
                x: 0,
                y: 0,
                width: 2,
                height: 1,
            },
            &[[0.5, 0.25, 0.0], [2.0, 1.0, 0.0]],
        );
        assert_eq!(
            ToneMap::Normalize.to_rgb8(&film),
            vec![64, 32, 0, 255, 128, 0]
        );
        let srgb = ToneMap::Srgb { exposure: -1.0 }.to_rgb8(&film);
        assert_eq!(srgb[3], 255);
        assert_eq!(srgb[0], (srgb_encode(0.25) * 255.0).round() as u8);
    }

    #[test]
    fn rows_are_the_image_a_row_at_a_time() {
        let mut film = Film::new(3, 2);
        let values: Vec<[f32; 3]> = (0..6)
            .map(|i| [i as f32 * 0.3, 1.0 - i as f32 * 0.1, 0.05])
            .collect();
        film.put_tile(
            Tile {
                x: 0,
                y: 0,
                width: 3,
                height: 2,
            },
            &values,
        );
        for tonemap in [ToneMap::Normalize, ToneMap::Srgb { exposure: 0.5 }] {
            let whole = tonemap.to_rgb8(&film);
            let mapping = tonemap.mapping(&film);
            let mut rows = Vec::new();
            for y in 0..2 {
                let mut row = [0u8; 9];
                mapping.row(&film, y, &mut row);
                rows.extend(row);
            }
            assert_eq!(rows, whole, "{tonemap:?}");
        }
    }

    #[test]
    fn srgb_bytes_by_their_steps_are_the_direct_ones() {
        let steps = &srgb_table().steps;
        assert!(steps.windows(2).all(|w| w[0] < w[1]));
        // Around every step, every f64 within 4,096 ulps (the computed curve's error
        // is a few ulps, so any disagreement would lie there).
        for &t in &steps[..255] {
            let bits = t.to_bits();
            for b in bits - 4096..=bits + 4096 {
                let v = f64::from_bits(b);
                if v <= 1.0 {
                    assert_eq!(srgb_byte(v), srgb_byte_direct(v), "{v:e}");
                }
            }
        }
        // And f32 values across the range, as films hold them (exposure 0).
        for b in (0..=1.0f32.to_bits()).step_by(997) {
            let v = f64::from(f32::from_bits(b));
            assert_eq!(srgb_byte(v), srgb_byte_direct(v), "{v:e}");
        }
        assert_eq!(srgb_byte(0.0), 0);
        assert_eq!(srgb_byte(1.0), 255);
        assert_eq!(srgb_byte(f64::NAN), srgb_byte_direct(f64::NAN));
    }
}
