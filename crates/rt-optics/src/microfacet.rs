//! The GGX (Trowbridge-Reitz) microfacet distribution for rough mirrors and rough
//! refraction: drawing a microfacet normal as a ray sees them, and Smith's masking
//! term. Pure functions in a local frame whose `z` axis is the surface normal on the
//! side the ray comes from; no state, no randomness of their own.

use rt_math::{DVec2, DVec3};

/// A microfacet normal of the isotropic GGX distribution of width `alpha`, drawn
/// from the distribution of normals visible from the unit direction `view` (local
/// frame, `view.z > 0`), by the point `u` of the unit square: Heitz, "Sampling the
/// GGX Distribution of Visible Normals", JCGT 7(4), 2018, listing 1. The result is
/// a unit vector with `z >= 0` and `view . m >= 0` (up to rounding); `u` that are
/// stratified in the square give normals stratified over the visible ones.
pub fn ggx_visible_normal(view: DVec3, alpha: f64, u: DVec2) -> DVec3 {
    // Stretch the view to the hemisphere configuration.
    let vh = DVec3::new(alpha * view.x, alpha * view.y, view.z.max(1e-12)).normalize();
    // An orthonormal basis around it (T1 is horizontal).
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 {
        DVec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
    } else {
        DVec3::X
    };
    let t2 = vh.cross(t1);
    // A point of the projected area: a disc, its far half squashed by the view.
    let r = u.x.sqrt();
    let (sin, cos) = (std::f64::consts::TAU * u.y).sin_cos();
    let p1 = r * cos;
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * (r * sin);
    // Back onto the hemisphere, then unstretched.
    let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
    DVec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(0.0)).normalize()
}

/// Smith's masking term `G1` of the GGX distribution of width `alpha` for a
/// direction at cosine `cos` to the macro-surface normal: `2 / (1 + sqrt(1 + α²
/// tan² θ))` (Walter et al., "Microfacet Models for Refraction through Rough
/// Surfaces", EGSR 2007, eq. 34), the fraction of the surface a direction sees
/// unmasked; 0 at or below the horizon, 1 straight up.
pub fn smith_g1(cos: f64, alpha: f64) -> f64 {
    if !(cos > 0.0) {
        return 0.0;
    }
    let cos2 = (cos * cos).min(1.0);
    let tan2 = (1.0 - cos2) / cos2;
    2.0 / (1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::correlated_multi_jitter;

    #[test]
    fn visible_normals_face_the_viewer_and_narrow_with_alpha() {
        for view in [
            DVec3::Z,
            DVec3::new(0.6, 0.0, 0.8),
            DVec3::new(-0.3, 0.9, 0.1).normalize(),
        ] {
            for alpha in [0.01, 0.2, 0.7, 1.0] {
                let mut mean_cos = 0.0;
                for s in 0..64 {
                    let m = ggx_visible_normal(view, alpha, correlated_multi_jitter(s, 8, 8, 7));
                    assert!((m.length() - 1.0).abs() < 1e-12);
                    assert!(m.z >= 0.0 && view.dot(m) >= -1e-12, "{view} {alpha} {m}");
                    mean_cos += m.z / 64.0;
                }
                if alpha == 0.01 {
                    assert!(
                        mean_cos > 0.99,
                        "a nearly smooth surface: normals near z: {mean_cos}"
                    );
                }
                if alpha == 1.0 {
                    assert!(mean_cos < 0.95, "a rough one spreads them");
                }
            }
        }
    }

    /// The mean visible normal's projection: for the view straight down the normal,
    /// the visible distribution is `D(m) m.z` normalised, whose mean `z` for GGX of
    /// width α is known in closed form only loosely; check instead that the
    /// normals' `z` distribution matches GGX's CDF, `P(tan² θ < x) = x / (α² + x)`
    /// weighted by `cos θ`: for a view along `z` the visible pdf of `cos θm` is
    /// `D(m) cos θm` and its CDF in `t = tan² θm` is `t / (α² + t)`.
    #[test]
    fn straight_on_the_normals_follow_ggx() {
        let alpha: f64 = 0.4;
        let n = 4096;
        for x in [0.01, 0.1, 0.3, 1.0] {
            let below = (0..n)
                .filter(|&s| {
                    let m =
                        ggx_visible_normal(DVec3::Z, alpha, correlated_multi_jitter(s, 64, 64, 3));
                    let tan2 = (1.0 - m.z * m.z) / (m.z * m.z);
                    tan2 < x
                })
                .count();
            let expected = x / (alpha * alpha + x);
            let got = below as f64 / f64::from(n);
            assert!((got - expected).abs() < 0.01, "x {x}: {got} vs {expected}");
        }
    }

    #[test]
    fn masking_is_a_fraction() {
        assert_eq!(smith_g1(1.0, 0.5), 1.0);
        assert_eq!(smith_g1(0.0, 0.5), 0.0);
        assert_eq!(smith_g1(-0.3, 0.5), 0.0);
        let mut last = 0.0;
        for k in 1..=10 {
            let g = smith_g1(f64::from(k) / 10.0, 0.5);
            assert!(g > last && g <= 1.0);
            last = g;
        }
        assert!(smith_g1(0.3, 0.05) > smith_g1(0.3, 0.8));
    }
}
