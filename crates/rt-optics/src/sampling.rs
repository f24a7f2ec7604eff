//! Fixed sample patterns: integer hashes, hashed permutations, correlated
//! multi-jittered points, the square-to-disc map, and the spherical Fibonacci point
//! set. Pure functions of their integer arguments: no state, no clock, no thread
//! identity, so a pixel's samples are the same however the image is split.

use rt_math::{DVec2, DVec3};

/// The PCG hash of one 32-bit word: a permuted congruential step followed by its output
/// permutation (Jarzynski and Olano, "Hash Functions for GPU Rendering", JCGT 9(3),
/// 2020, which found it the best quality for its cost).
#[inline]
pub fn pcg_hash(input: u32) -> u32 {
    let state = input.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// The seed of pixel `(x, y)`'s sample patterns: the PCG hash applied in nesting,
/// `pcg(x + pcg(y))`, as Jarzynski and Olano (2020) do for several dimensions.
#[inline]
pub fn pixel_seed(x: u32, y: u32) -> u32 {
    pcg_hash(x.wrapping_add(pcg_hash(y)))
}

/// The key of camera sample `sample` of pixel `(x, y)`, from which the patterns
/// along its path are drawn (rough surfaces' directions): the three numbers times
/// large odd constants, exclusive-or'd (the spatial hash of Teschner et al.,
/// "Optimized Spatial Hashing for Collision Detection of Deformable Objects", VMV
/// 2003). It is cheap because every camera sample computes it; the patterns hash it
/// again ([`pcg_hash`]) where they are drawn. Two samples with one key would share
/// their patterns, which is harmless.
#[inline]
pub fn sample_seed(x: u32, y: u32, sample: u32) -> u32 {
    x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ sample.wrapping_mul(0xcb1a_b31f)
}

/// Element `i` of the pseudo-random permutation number `p` of `0..len` (`len >= 1`,
/// `i < len`): a hash that is a bijection on the smallest power-of-two range holding
/// `len`, walked in cycles until it lands below `len`. Kensler, "Correlated
/// Multi-Jittered Sampling", Pixar Technical Memo 13-01, 2013, listing 3.
pub fn permute(mut i: u32, len: u32, p: u32) -> u32 {
    let mut w = len.wrapping_sub(1);
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < len {
            break;
        }
    }
    (i.wrapping_add(p)) % len
}

/// A number in `[0, 1)` hashed from `i` and `p`: Kensler's `randfloat` (2013), scaled
/// in `f64` by `2^-32` rather than in `f32`.
pub fn hashed_unit(mut i: u32, p: u32) -> f64 {
    i ^= p;
    i ^= i >> 17;
    i ^= i >> 10;
    i = i.wrapping_mul(0xb365_34e5);
    i ^= i >> 12;
    i ^= i >> 21;
    i = i.wrapping_mul(0x93fc_4795);
    i ^= 0xdf6e_307f;
    i ^= i >> 17;
    i = i.wrapping_mul(1 | p >> 18);
    f64::from(i) * (1.0 / 4_294_967_296.0)
}

/// Sample `s` of pattern `p` of `m * n` correlated multi-jittered points in the unit
/// square (Kensler 2013, the memo's final `cmj`, with shuffled order): one point in each of the
/// `m x n` cells and in each of the `m n` columns and rows of the fine grid (n-rooks),
/// the sample order shuffled by `p`. `s < m n`.
pub fn correlated_multi_jitter(s: u32, m: u32, n: u32, p: u32) -> DVec2 {
    let count = m * n;
    let s = permute(s, count, p.wrapping_mul(0x5163_3e2d));
    let sx = permute(s % m, m, p.wrapping_mul(0x68bc_21eb));
    let sy = permute(s / m, n, p.wrapping_mul(0x02e5_be93));
    let jx = hashed_unit(s, p.wrapping_mul(0x967a_889b));
    let jy = hashed_unit(s, p.wrapping_mul(0x368c_c8b7));
    let (m, n, count) = (f64::from(m), f64::from(n), f64::from(count));
    DVec2::new(
        (f64::from(sx) + (f64::from(sy) + jx) / n) / m,
        (f64::from(s) + jy) / count,
    )
}

/// Shirley and Chiu's concentric map from the unit square to the unit disc ("A Low
/// Distortion Map Between Disk and Square", JGT 2(3), 1997): squares around the centre
/// go to rings, so strata stay compact and the map preserves area fractions.
pub fn concentric_disc(u: DVec2) -> DVec2 {
    let a = 2.0 * u.x - 1.0;
    let b = 2.0 * u.y - 1.0;
    if a == 0.0 && b == 0.0 {
        return DVec2::ZERO;
    }
    let quarter = std::f64::consts::FRAC_PI_4;
    let (r, phi) = if a.abs() > b.abs() {
        (a, quarter * (b / a))
    } else {
        (b, 2.0 * quarter - quarter * (a / b))
    };
    let (sin, cos) = phi.sin_cos();
    DVec2::new(r * cos, r * sin)
}

/// The lens position (in the unit disc) that sub-pixel sample `sample` of pixel
/// `(x, y)` is paired with, for an `aa` x `aa` grid of sub-pixels: correlated
/// multi-jittered points over the `aa` x `aa` strata of the lens square, shuffled per
/// pixel (so which sub-pixel gets which lens stratum changes from pixel to pixel,
/// and the blur is fine noise rather than `aa²` ghost images), mapped to the disc by
/// [`concentric_disc`]. Depends on nothing but its arguments.
pub fn lens_sample(x: u32, y: u32, sample: u32, aa: u32) -> DVec2 {
    let aa = aa.max(1);
    concentric_disc(correlated_multi_jitter(
        sample % (aa * aa),
        aa,
        aa,
        pixel_seed(x, y),
    ))
}

/// The time slice, of `slices` instants of the shutter, that sub-pixel sample
/// `sample` of pixel `(x, y)` is traced at, for an `aa` x `aa` grid of sub-pixels
/// (motion blur: see [`crate::Renderer::with_motion`]).
///
/// The pixel's `n = aa²` samples are given the time strata `0..n` in an order
/// shuffled per pixel ([`permute`], Kensler 2013), stratum `p` standing for the
/// times `[p / n, (p + 1) / n)` of the shutter; the whole pattern is shifted by a
/// per-pixel offset `r / slices` of one stratum (`r` hashed, in `0..slices`), and a
/// time in `[0, 1)` goes to slice `floor(time * slices)`:
/// `slice = floor((p slices + r) / n)`. The points `(p slices + r)` are evenly
/// spaced by `slices`, so each slice (an interval of `n` of them) gets
/// `floor(n / slices)` or `ceil(n / slices)` of a pixel's samples, and with fewer
/// samples than slices the offset spreads neighbouring pixels over all of them. The
/// seed is the pixel's [`pixel_seed`] mixed with constants of its own, so that the
/// time of a sample is independent of its lens position ([`lens_sample`]).
pub fn time_slice(x: u32, y: u32, sample: u32, aa: u32, slices: u32) -> u32 {
    let aa = aa.max(1);
    let n = aa * aa;
    let slices = slices.max(1);
    let seed = pixel_seed(x, y);
    let stratum = permute(sample % n, n, pcg_hash(seed ^ 0x7a3d_91c5));
    // `r` in `0..slices`: the top bits of a hash, scaled (Lemire's multiply-shift).
    let r = (u64::from(pcg_hash(seed ^ 0x2c1b_e6f3)) * u64::from(slices)) >> 32;
    ((u64::from(stratum) * u64::from(slices) + r) / u64::from(n)) as u32
}

/// Point `i` of the spherical Fibonacci set of `n` points on the unit sphere:
/// `z = 1 - (2i + 1) / n`, `phi = 2 pi frac(i / Φ)` with Φ the golden ratio.
/// The points are spread evenly, each standing for an equal area `4 pi / n`
/// (Keinert, Innmann, Sänger, Stamminger, "Spherical Fibonacci Mapping", ACM TOG
/// 34(6), 2015, eq. 2).
pub fn spherical_fibonacci(i: u32, n: u32) -> DVec3 {
    /// `1 / Φ = Φ - 1`.
    const INV_GOLDEN: f64 = 0.618_033_988_749_894_9;
    let z = 1.0 - (2.0 * f64::from(i) + 1.0) / f64::from(n);
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * (f64::from(i) * INV_GOLDEN).fract();
    let (sin, cos) = phi.sin_cos();
    DVec3::new(r * cos, r * sin, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_is_a_permutation() {
        for len in [1, 2, 3, 4, 7, 9, 16, 25, 100] {
            for p in [0, 1, 0xdead_beef, 12345] {
                let mut seen = vec![false; len as usize];
                for i in 0..len {
                    let j = permute(i, len, p) as usize;
                    assert!(!seen[j], "len {len} p {p}");
                    seen[j] = true;
                }
            }
        }
    }

    /// Every coarse cell and every fine row and column holds one point.
    #[test]
    fn multi_jitter_is_stratified() {
        for (m, n) in [(1, 1), (2, 2), (3, 3), (4, 4), (3, 5)] {
            for p in [7, 99, 0x1234_5678] {
                let count = (m * n) as usize;
                let mut cells = vec![0; count];
                let mut cols = vec![0; count];
                let mut rows = vec![0; count];
                for s in 0..m * n {
                    let u = correlated_multi_jitter(s, m, n, p);
                    assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
                    let (cx, cy) = ((u.x * f64::from(m)) as u32, (u.y * f64::from(n)) as u32);
                    cells[(cy * m + cx) as usize] += 1;
                    cols[(u.x * count as f64) as usize] += 1;
                    rows[(u.y * count as f64) as usize] += 1;
                }
                assert!(cells.iter().chain(&cols).chain(&rows).all(|&c| c == 1));
            }
        }
    }

    /// A pixel's samples spread over the slices as evenly as they can: every slice
    /// gets `floor(n / slices)` or `ceil(n / slices)` of them; with fewer samples
    /// than slices, neighbouring pixels reach every slice.
    #[test]
    fn time_slices_are_spread_evenly() {
        for aa in [1, 2, 3, 4, 5, 8] {
            let n = aa * aa;
            for slices in [1, 2, 3, 7, 16, 25, 64, 256] {
                let mut reached = vec![false; slices as usize];
                for (x, y) in [(0, 0), (1, 0), (17, 3), (640, 479), (12345, 999)] {
                    let mut counts = vec![0u32; slices as usize];
                    for k in 0..n {
                        let t = time_slice(x, y, k, aa, slices);
                        assert!(t < slices, "aa {aa} slices {slices}: slice {t}");
                        counts[t as usize] += 1;
                    }
                    let (lo, hi) = (n / slices, n.div_ceil(slices));
                    assert!(
                        counts.iter().all(|&c| c == lo || c == hi),
                        "aa {aa} slices {slices} pixel ({x}, {y}): {counts:?}"
                    );
                }
                for y in 0..64 {
                    for x in 0..64 {
                        for k in 0..n {
                            reached[time_slice(x, y, k, aa, slices) as usize] = true;
                        }
                    }
                }
                assert!(reached.iter().all(|&r| r), "aa {aa} slices {slices}");
            }
        }
    }

    /// Time and lens position are not paired the same way in every pixel.
    #[test]
    fn time_slices_are_shuffled_per_pixel() {
        let order = |x, y| -> Vec<u32> { (0..16).map(|k| time_slice(x, y, k, 4, 16)).collect() };
        let first = order(0, 0);
        assert!((1..20).any(|x| order(x, 0) != first));
        // One sample a pixel, as many slices: the slice changes from pixel to pixel.
        let slices: Vec<u32> = (0..32).map(|x| time_slice(x, 5, 0, 1, 8)).collect();
        assert!(slices.iter().any(|&t| t != slices[0]), "{slices:?}");
    }

    #[test]
    fn concentric_map_stays_in_the_disc() {
        assert_eq!(concentric_disc(DVec2::splat(0.5)), DVec2::ZERO);
        for k in 0..=20 {
            for l in 0..=20 {
                let u = DVec2::new(f64::from(k) / 20.0, f64::from(l) / 20.0);
                let d = concentric_disc(u);
                assert!(d.length() <= 1.0 + 1e-12);
                // The square's boundary goes to the circle.
                if k == 0 || k == 20 || l == 0 || l == 20 {
                    assert!((d.length() - 1.0).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn spherical_fibonacci_points_are_unit_and_balanced() {
        let n = 200;
        let mut sum = DVec3::ZERO;
        for i in 0..n {
            let p = spherical_fibonacci(i, n);
            assert!((p.length() - 1.0).abs() < 1e-12);
            sum += p;
        }
        assert!(sum.length() / f64::from(n) < 0.01);
    }
}
