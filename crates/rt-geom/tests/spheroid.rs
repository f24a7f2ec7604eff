//! Property checks of the spheroid (see `common`), a check of its normals against the
//! gradient of its implicit function, and exact cases.

use crate::common;

use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Hit, Shape, Solid, Spheroid, Transform};
use rt_math::{DVec3, Ray};

/// A distance-like implicit function: `k0 (k0 - 1) / k1` with `k0 = |p / s|`,
/// `k1 = |p / s²|` (`s` the semi-axes), which is zero on the surface and whose
/// gradient there has unit length (Quílez, "Ellipsoid SDF", 2008).
fn implicit(s: DVec3, p: DVec3) -> f64 {
    let k0 = (p / s).length();
    let k1 = (p / (s * s)).length();
    k0 * (k0 - 1.0) / k1
}

/// Every hit's normal points along the numerical gradient of the implicit function.
fn check_normals(shape: &Spheroid, ray: &Ray) -> Result<(), TestCaseError> {
    let s = shape.semi_axes;
    let f = |p: DVec3| implicit(s, p);
    let h = 1e-6 * s.max_element();
    for hit in all_hits(shape, ray) {
        let p = hit.point;
        let grad = DVec3::new(
            f(p + h * DVec3::X) - f(p - h * DVec3::X),
            f(p + h * DVec3::Y) - f(p - h * DVec3::Y),
            f(p + h * DVec3::Z) - f(p - h * DVec3::Z),
        );
        prop_assert!(
            (grad.normalize() - hit.normal).length() < 1e-5,
            "normal {} but gradient {} at {p}",
            hit.normal,
            grad.normalize()
        );
    }
    Ok(())
}

fn all_hits(shape: &Spheroid, ray: &Ray) -> Vec<Hit> {
    let mut hits = Vec::new();
    Shape::Spheroid(*shape).append_hits(ray, 0.0, f64::INFINITY, 0, &mut hits);
    hits
}

/// A spheroid (the original program's demo one, or random semi-axes in `[0.3, 3]`),
/// a transform, and a ray in its own space.
fn case() -> impl Strategy<Value = (Spheroid, (Transform, Ray))> {
    prop_oneof![
        1 => Just([4.0, 2.0, 1.0]),
        4 => prop::array::uniform3(0.3f64..3.0),
    ]
    .prop_flat_map(|[a, b, c]| {
        let shape = Spheroid::new(a, b, c);
        let size = shape.semi_axes.max_element();
        (Just(shape), (transform(), local_ray(size)))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    #[test]
    fn spheroid_properties((shape, (t, ray)) in case()) {
        let s = shape.semi_axes;
        let spec = Spec {
            solid: Solid::leaf(Shape::Spheroid(shape), 0),
            implicit: &|p| implicit(s, p),
            size: s.max_element(),
            thin: false,
        };
        check_solid(&spec, &t, &ray)?;
        check_normals(&shape, &ray)?;
    }
}

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12
}

const DEMO: Spheroid = Spheroid::new(4.0, 2.0, 1.0);

#[test]
fn rays_through_the_centre_along_each_axis() {
    for (axis, semi) in [(DVec3::X, 4.0), (DVec3::Y, 2.0), (DVec3::Z, 1.0)] {
        let ray = Ray::new(-10.0 * axis, axis);
        let hits = all_hits(&DEMO, &ray);
        assert_eq!(hits.len(), 2, "{hits:?}");
        assert!((hits[0].t - (10.0 - semi)).abs() < 1e-12, "{hits:?}");
        assert!((hits[1].t - (10.0 + semi)).abs() < 1e-12, "{hits:?}");
        assert!(hits[0].entering && !hits[1].entering);
        assert!(
            close(hits[0].normal, -axis) && close(hits[1].normal, axis),
            "{hits:?}"
        );
        let first = DEMO.closest_hit(&ray, 1e-6, f64::INFINITY, 5).unwrap();
        assert_eq!((first.t, first.entering, first.tag), (hits[0].t, true, 5));
    }
}

#[test]
fn normal_off_the_axes_is_the_gradient() {
    // (2, sqrt(3), 0) lies on the demo spheroid: 4/16 + 3/4 = 1.
    let p = DVec3::new(2.0, 3f64.sqrt(), 0.0);
    let expected = DVec3::new(2.0 / 16.0, 3f64.sqrt() / 4.0, 0.0).normalize();
    let ray = Ray::new(p + 5.0 * expected, -expected);
    let hit = DEMO.closest_hit(&ray, 0.0, f64::INFINITY, 0).unwrap();
    assert!((hit.t - 5.0).abs() < 1e-12 && hit.entering, "{hit:?}");
    assert!(close(hit.normal, expected), "{hit:?}");
}

#[test]
fn ray_from_inside_only_leaves_and_t_limits_apply() {
    let ray = Ray::new(DVec3::ZERO, DVec3::new(0.0, 0.5, 0.0));
    let hit = DEMO.closest_hit(&ray, 1e-6, f64::INFINITY, 0).unwrap();
    assert_eq!(hit.t, 4.0);
    assert!(!hit.entering);
    assert!(DEMO.closest_hit(&ray, 1e-6, 4.0, 0).is_none());
}

#[test]
fn tangent_ray_touches_in_a_pair_and_a_near_miss_misses() {
    let tangent = Ray::new(DVec3::new(-10.0, 2.0, 0.0), DVec3::X);
    let hits = all_hits(&DEMO, &tangent);
    assert_eq!(hits.len(), 2, "{hits:?}");
    assert_eq!(hits[0].t, hits[1].t);
    assert!(hits[0].entering && !hits[1].entering);
    let miss = Ray::new(DVec3::new(-10.0, 2.0 + 1e-9, 0.0), DVec3::X);
    assert!(all_hits(&DEMO, &miss).is_empty());
    assert!(DEMO.closest_hit(&miss, 0.0, f64::INFINITY, 0).is_none());
}

#[test]
fn contains_inside_on_and_outside() {
    for p in [
        DVec3::ZERO,
        DVec3::new(3.9, 0.0, 0.0),
        DVec3::new(1.0, 1.0, 0.5),
    ] {
        assert!(DEMO.contains(p), "{p}");
    }
    for p in [
        DVec3::new(4.0, 0.0, 0.0),
        DVec3::new(0.0, -2.0, 0.0),
        DVec3::new(0.0, 0.0, 1.0),
    ] {
        assert!(DEMO.contains(p), "on the surface: {p}");
    }
    // 9/16 + 2.25/4 = 1.125 > 1.
    for p in [
        DVec3::new(3.0, 1.5, 0.0),
        DVec3::new(0.0, 0.0, 1.01),
        DVec3::new(0.0, 2.01, 0.0),
    ] {
        assert!(!DEMO.contains(p), "{p}");
    }
}

#[test]
fn bounds_are_the_semi_axes() {
    let b = DEMO.bounds();
    assert_eq!(b.min, DVec3::new(-4.0, -2.0, -1.0));
    assert_eq!(b.max, DVec3::new(4.0, 2.0, 1.0));
}
