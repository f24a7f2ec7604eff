//! Directed rounding from `f64` to `f32`, which the frame (`bvh.rs`) and the
//! builder's quantisation (`sah.rs`) both need to stay conservative.

/// The largest `f32` at or below `x` (directed rounding; `next_down` needs Rust 1.86).
pub(crate) fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x {
        f32_step(f, false)
    } else {
        f
    }
}

/// The smallest `f32` at or above `x`.
#[inline(always)]
pub(crate) fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x {
        f32_step(f, true)
    } else {
        f
    }
}

/// The neighbouring `f32` of a finite `f` towards `+∞` (`up`) or `-∞`.
pub(crate) fn f32_step(f: f32, up: bool) -> f32 {
    if f == 0.0 {
        let tiny = f32::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let bits = f.to_bits();
    let away_from_zero = (f > 0.0) == up;
    f32::from_bits(if away_from_zero { bits + 1 } else { bits - 1 })
}
