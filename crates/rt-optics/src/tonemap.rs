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
                let v = if srgb { srgb_encode(v) } else { v };
                // In 0..=255 after the clamp, so the cast cannot truncate.
                (v * 255.0).round() as u8
            }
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

/// The sRGB transfer function (IEC 61966-2-1) from linear `0..=1`.
pub fn srgb_encode(linear: f64) -> f64 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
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
}
