//! Property checks of the torus (see `common`), rays through the tube from every
//! direction and from far away, and near-tangent rays that must never leave a hit
//! unpaired.

use crate::common;

use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Hit, Shape, Solid, Torus};
use rt_math::{DVec3, Ray};

/// Signed distance to the tube, `sqrt((rho - R)^2 + z^2) - S`.
fn tube_distance(torus: &Torus, p: DVec3) -> f64 {
    let rho = (p.x * p.x + p.y * p.y).sqrt();
    (rho - torus.major).hypot(p.z) - torus.minor
}

/// A torus with `R` in `[1, 4]` and `S` in `[0.1, 0.9 R]`.
fn torus() -> impl Strategy<Value = Torus> {
    (1.0f64..4.0, 0.0f64..1.0)
        .prop_map(|(major, k)| Torus::new(major, 0.1 + k * (0.9 * major - 0.1)))
}

/// Every crossing of the whole ray (`t > 0`), after checking that there are 0, 2 or 4,
/// that they are sorted and alternate starting with entering (the ray starts outside),
/// and that each is on the surface with the gradient's unit normal.
fn paired_hits(torus: &Torus, ray: &Ray) -> Result<Vec<Hit>, TestCaseError> {
    let mut hits = Vec::new();
    torus.append_hits(ray, 0.0, f64::INFINITY, 0, &mut hits);
    prop_assert!(
        matches!(hits.len(), 0 | 2 | 4),
        "{} hits: {hits:?}",
        hits.len()
    );
    let size = torus.major + torus.minor;
    for (i, hit) in hits.iter().enumerate() {
        prop_assert_eq!(
            hit.entering,
            i % 2 == 0,
            "senses do not alternate: {:?}",
            hits
        );
        prop_assert!(i == 0 || hits[i - 1].t <= hit.t, "not sorted: {hits:?}");
        let residual = tube_distance(torus, hit.point);
        let far = ray.origin.length().max(size);
        prop_assert!(
            residual.abs() <= 1e-14 * far,
            "residual {residual} at {hit:?}"
        );
        prop_assert!((hit.normal.length() - 1.0).abs() < 1e-12);
    }
    Ok(hits)
}

/// A point on the surface at angles `u` (around z) and `v` (around the tube), and the
/// outward normal there.
fn surface_point(torus: &Torus, u: f64, v: f64) -> (DVec3, DVec3) {
    let around = DVec3::new(u.cos(), u.sin(), 0.0);
    let normal = v.cos() * around + v.sin() * DVec3::Z;
    (torus.major * around + torus.minor * normal, normal)
}

/// A torus and a ray for it from `common::local_ray`.
fn torus_and_ray() -> impl Strategy<Value = (Torus, Ray)> {
    torus().prop_flat_map(|torus| (Just(torus), local_ray(torus.major + torus.minor)))
}

// Checks over random tori, rays, transforms, surface points and directions.
proptest! {
    #![proptest_config(ProptestConfig::with_cases(100_000))]

    #[test]
    fn torus_properties((torus, ray) in torus_and_ray(), t in transform()) {
        let size = torus.major + torus.minor;
        let implicit = move |p: DVec3| tube_distance(&torus, p);
        let spec = Spec { solid: Solid::leaf(Shape::Torus(torus), 0), implicit: &implicit, size, thin: false };
        check_solid(&spec, &t, &ray)?;
    }

    /// Rays from a big sphere (and from very far) through a point of the tube's centre
    /// circle: they cross the tube there, so there are 2 or 4 hits, paired.
    #[test]
    fn rays_through_the_centre_circle_cross_the_tube(
        torus in torus(),
        from in prop::array::uniform3(-1.0f64..1.0),
        angle in 0.0f64..std::f64::consts::TAU,
        distance in prop::sample::select(vec![3.0, 20.0, 1e3, 1e5]),
    ) {
        let from = DVec3::from_array(from);
        prop_assume!(from.length_squared() > 1e-3);
        let size = torus.major + torus.minor;
        let target = torus.major * DVec3::new(angle.cos(), angle.sin(), 0.0);
        let origin = target + from.normalize() * distance * size;
        let hits = paired_hits(&torus, &Ray::new(origin, target - origin))?;
        prop_assert!(hits.len() >= 2, "{hits:?}");
        // The target lies between an entering hit and the next leaving one.
        prop_assert!(hits.chunks(2).any(|pair| pair[0].t < 1.0 && 1.0 < pair[1].t), "{hits:?}");
    }

    /// Rays tangent to the surface at a random point, in a random tangent direction,
    /// moved off the surface along the normal by a relative 1e-17 to 1e-3 either
    /// way: grazing, nearly grazing and inflectional contacts. However the roots
    /// merge, hits stay paired.
    #[test]
    fn near_tangent_rays_give_paired_hits(
        torus in torus(),
        u in 0.0f64..std::f64::consts::TAU,
        v in 0.0f64..std::f64::consts::TAU,
        w in prop::array::uniform3(-1.0f64..1.0),
        exponent in -17.0f64..-3.0,
        outward in any::<bool>(),
    ) {
        let (p, n) = surface_point(&torus, u, v);
        let w = DVec3::from_array(w);
        let tangent = (w - w.dot(n) * n).try_normalize();
        prop_assume!(tangent.is_some());
        let tangent = tangent.unwrap();
        let size = torus.major + torus.minor;
        let offset = 10f64.powf(exponent) * size * if outward { 1.0 } else { -1.0 };
        let origin = p + offset * n - 3.0 * size * tangent;
        paired_hits(&torus, &Ray::new(origin, tangent))?;
    }

    /// Rays along an asymptotic direction (zero normal curvature) at a point of the
    /// torus's inner, saddle-shaped half: the line has third-order contact there, so
    /// it crosses the surface where the quartic has a triple root, and nearby rays
    /// meet three roots within a hair. Such a crossing must not be lost as a tangent.
    #[test]
    fn inflectional_rays_give_paired_hits(
        torus in torus(),
        u in 0.0f64..std::f64::consts::TAU,
        v in 0.55f64..1.45,
        side in any::<bool>(),
        exponent in -19.0f64..-3.0,
        outward in any::<bool>(),
    ) {
        let v = v * std::f64::consts::PI; // cos v < 0
        let (p, n) = surface_point(&torus, u, v);
        let along_circle = DVec3::new(-u.sin(), u.cos(), 0.0);
        let around_tube = n.cross(along_circle);
        // Euler: k(theta) = cos^2 theta / S + sin^2 theta cos v / (R + S cos v) = 0.
        let (k_tube, k_circle) = (1.0 / torus.minor, v.cos() / (torus.major + torus.minor * v.cos()));
        let theta = (-k_tube / k_circle).sqrt().atan();
        let sign = if side { 1.0 } else { -1.0 };
        let dir = theta.cos() * around_tube + sign * theta.sin() * along_circle;
        let size = torus.major + torus.minor;
        let offset = 10f64.powf(exponent) * size * if outward { 1.0 } else { -1.0 };
        let origin = p + offset * n - 3.0 * size * dir;
        paired_hits(&torus, &Ray::new(origin, dir))?;
    }
}

// The solver's window starts at `t_min` (roots behind it are never looked for): the
// crossings past it must be the whole line's.
proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// A query from `t_min` anywhere along the line (before the torus, inside the
    /// tube, between crossings, past it, or a hair after a crossing, as a ray spawned
    /// from the surface is) gives the whole line's crossings past `t_min`: the same
    /// senses, and parameters to rounding.
    #[test]
    fn crossings_past_t_min_are_those_of_the_whole_line(
        (torus, ray) in torus_and_ray(),
        at in 0.0f64..1.0,
        after_crossing in prop::option::of((0usize..4, -12.0f64..-6.0)),
    ) {
        let mut line = Vec::new();
        torus.append_hits(&ray, f64::NEG_INFINITY, f64::INFINITY, 0, &mut line);
        let size = torus.major + torus.minor;
        let scale = (ray.origin.length() + size) / ray.dir.length();
        let t_min = match after_crossing {
            Some((k, exponent)) if !line.is_empty() => {
                line[k % line.len()].t + 10f64.powf(exponent) * scale
            }
            _ => (at * 4.0 - 2.0) * scale,
        };
        let expected: Vec<&Hit> = line.iter().filter(|h| h.t > t_min).collect();
        let mut past = Vec::new();
        torus.append_hits(&ray, t_min, f64::INFINITY, 0, &mut past);
        prop_assert_eq!(past.len(), expected.len(), "from {}: {:?} against {:?}", t_min, past, line);
        for (got, want) in past.iter().zip(&expected) {
            prop_assert_eq!(got.entering, want.entering, "from {}: {:?} against {:?}", t_min, past, line);
            prop_assert!((got.t - want.t).abs() <= 1e-12 * scale, "from {}: {:?} against {:?}", t_min, past, line);
        }
        let first = torus.closest_hit(&ray, t_min, f64::INFINITY, 0);
        prop_assert_eq!(first.map(|h| h.entering), expected.first().map(|h| h.entering));
    }
}

/// Lines in the torus's plane a hair inside and outside its outer equator (the
/// bounding sphere's equator), from near and very far: the quick bounding-sphere
/// rejection never drops the two crossings of one just inside, and one just outside
/// has none.
#[test]
fn lines_grazing_the_bounding_sphere() {
    let torus = Torus::new(3.0, 1.0);
    let bound = torus.major + torus.minor;
    for k in 0..24 {
        let angle = f64::from(k) * 0.2618;
        let (radial, along) = (
            DVec3::new(angle.cos(), angle.sin(), 0.0),
            DVec3::new(-angle.sin(), angle.cos(), 0.0),
        );
        for epsilon in [1e-3, 1e-5, 1e-7, 1e-9] {
            for distance in [3.0, 1e2, 1e4, 1e6] {
                for (side, expected) in [(-1.0, 2), (1.0, 0)] {
                    let passing = bound * (1.0 + side * epsilon) * radial;
                    let origin = passing - distance * bound * along;
                    let mut hits = Vec::new();
                    torus.append_hits(&Ray::new(origin, along), 0.0, f64::INFINITY, 0, &mut hits);
                    assert_eq!(
                        hits.len(),
                        expected,
                        "angle {angle}, epsilon {epsilon}, distance {distance}, side {side}: {hits:?}"
                    );
                }
            }
        }
    }
}

/// The original program's torus(3, 1), seen along the axis and across it.
#[test]
fn original_torus_along_and_across_the_axis() {
    let torus = Torus::new(3.0, 1.0);
    let summary = |ray: Ray| {
        let mut hits = Vec::new();
        torus.append_hits(&ray, 1e-4, f64::INFINITY, 0, &mut hits);
        hits.iter()
            .map(|h| (h.t, h.point, h.normal, h.entering))
            .collect::<Vec<_>>()
    };
    let close = |a: &[(f64, DVec3, DVec3, bool)], b: &[(f64, DVec3, DVec3, bool)]| {
        a.len() == b.len()
            && a.iter().zip(b).all(|(x, y)| {
                (x.0 - y.0).abs() < 1e-12
                    && (x.1 - y.1).length() < 1e-12
                    && (x.2 - y.2).length() < 1e-12
                    && x.3 == y.3
            })
    };
    // Along -z from (0, 0, 10): through the hole.
    assert!(summary(Ray::new(DVec3::new(0.0, 0.0, 10.0), DVec3::NEG_Z)).is_empty());
    // Along -z through the tube at x = 3: top and bottom of the tube.
    let z_hits = summary(Ray::new(DVec3::new(3.0, 0.0, 10.0), DVec3::NEG_Z));
    let expected = [
        (9.0, DVec3::new(3.0, 0.0, 1.0), DVec3::Z, true),
        (11.0, DVec3::new(3.0, 0.0, -1.0), DVec3::NEG_Z, false),
    ];
    assert!(close(&z_hits, &expected), "{z_hits:?}");
    // From (0, 0, 10) aimed at the tube's centre circle: two hits on the tube.
    let slanted = summary(Ray::new(
        DVec3::new(0.0, 0.0, 10.0),
        DVec3::new(0.0, 3.0, -10.0),
    ));
    assert_eq!(slanted.len(), 2);
    assert!(slanted[0].3 && !slanted[1].3 && slanted[0].0 < 1.0 && slanted[1].0 > 1.0);
    // Along +x from (-10, 0, 0): x = -4, -2, 2, 4.
    let x_hits = summary(Ray::new(DVec3::new(-10.0, 0.0, 0.0), DVec3::X));
    let expected: Vec<_> = [
        (-4.0, -1.0, true),
        (-2.0, 1.0, false),
        (2.0, -1.0, true),
        (4.0, 1.0, false),
    ]
    .map(|(x, n, entering)| {
        (
            x + 10.0,
            DVec3::new(x, 0.0, 0.0),
            DVec3::new(n, 0.0, 0.0),
            entering,
        )
    })
    .to_vec();
    assert!(close(&x_hits, &expected), "{x_hits:?}");
    // The closest hit from inside the tube is the leaving one.
    let inside = torus.closest_hit(
        &Ray::new(DVec3::new(-3.0, 0.0, 0.0), DVec3::X),
        1e-4,
        f64::INFINITY,
        9,
    );
    let inside = inside.unwrap();
    assert!((inside.t - 1.0).abs() < 1e-12 && !inside.entering && inside.tag == 9);
}

/// Rays grazing the top circle (z = S), the outer equator and the inner equator:
/// exact hit counts away from tangency, paired hits at it.
#[test]
fn grazing_the_top_the_outer_and_the_inner_equator() {
    let torus = Torus::new(3.0, 1.0);
    let count = |origin: DVec3, dir: DVec3| {
        let ray = Ray::new(origin, dir);
        let hits = paired_hits(&torus, &ray).unwrap();
        hits.len()
    };
    for k in 1..=17 {
        let delta = 10f64.powi(-k);
        let (below, above) = if k <= 6 { (4, 0) } else { (usize::MAX, 0) };
        for (c, expected) in [(1.0 - delta, below), (1.0 + delta, above)] {
            // Across the top circle, along x at z = c.
            let n = count(DVec3::new(-10.0, 0.0, c), DVec3::X);
            assert!(
                n == expected || expected == usize::MAX,
                "top, z = {c}: {n} hits"
            );
            // Along x beside the outer equator, at y = 4 c.
            let n = count(DVec3::new(-10.0, 4.0 * c, 0.0), DVec3::X);
            assert!(
                n == expected.min(2) || expected == usize::MAX,
                "outer, y = {}: {n} hits",
                4.0 * c
            );
        }
        // Along y at x = 2 (1 -/+ delta): at x = 2 the ray touches the inner equator
        // from inside; just off it, the ray leaves and re-enters (4) or stays in (2).
        let (into_hole, inside) = if k <= 6 { (4, 2) } else { (usize::MAX, 2) };
        let n = count(DVec3::new(2.0 * (1.0 - delta), -10.0, 0.0), DVec3::Y);
        assert!(
            n == into_hole || into_hole == usize::MAX,
            "inner, x = {}: {n} hits",
            2.0 * (1.0 - delta)
        );
        let n = count(DVec3::new(2.0 * (1.0 + delta), -10.0, 0.0), DVec3::Y);
        assert_eq!(n, inside, "inner, x = {}", 2.0 * (1.0 + delta));
    }
    // Exactly tangent: the tangent point is dropped, the crossings stay.
    assert_eq!(count(DVec3::new(-10.0, 0.0, 1.0), DVec3::X), 0);
    assert_eq!(count(DVec3::new(-10.0, 4.0, 0.0), DVec3::X), 0);
    assert_eq!(count(DVec3::new(2.0, -10.0, 0.0), DVec3::Y), 2);
}

/// At the inner equator the line in the asymptotic direction `(0, a, b)` with
/// `b / a = sqrt(S / (R - S))` meets the torus in a single point of fourth-order
/// contact: the whole quartic collapses there.
#[test]
fn fourth_order_contact_at_the_inner_equator() {
    for (major, minor) in [(3.0, 1.0), (1.0, 0.1), (4.0, 3.6)] {
        let torus = Torus::new(major, minor);
        let dir = DVec3::new(0.0, 1.0, (minor / (major - minor)).sqrt()).normalize();
        for offset in [0.0, 1e-12, -1e-12, 1e-6, -1e-6] {
            let p = DVec3::new(major - minor + offset, 0.0, 0.0);
            paired_hits(&torus, &Ray::new(p - 10.0 * dir, dir)).unwrap();
        }
    }
}

#[test]
fn contains_and_bounds() {
    let torus = Torus::new(3.0, 1.0);
    assert!(torus.contains(DVec3::new(3.0, 0.0, 0.0)));
    assert!(torus.contains(DVec3::new(0.0, -3.5, 0.5)));
    assert!(torus.contains(DVec3::new(4.0, 0.0, 0.0)));
    assert!(torus.contains(DVec3::new(0.0, 3.0, 1.0)));
    assert!(!torus.contains(DVec3::ZERO));
    assert!(!torus.contains(DVec3::new(4.0 + 1e-9, 0.0, 0.0)));
    assert!(!torus.contains(DVec3::new(0.0, 3.0, 1.0 + 1e-9)));
    let b = Solid::leaf(Shape::Torus(torus), 0).bounds();
    assert_eq!(
        (b.min, b.max),
        (DVec3::new(-4.0, -4.0, -1.0), DVec3::new(4.0, 4.0, 1.0))
    );
}
