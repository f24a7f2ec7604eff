//! Property checks of the capped cone and truncated cone (see `common`), a check of
//! their normals against the gradient of their implicit function, and exact cases:
//! axes, edges, the apex, near misses.

use crate::common;

use common::axial::{assert_pair, awkward_ray, check_awkward, close};
use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Cone, Hit, Shape, Solid, Transform};
use rt_math::{DVec3, Ray};

/// The two face terms: the signed distance to the infinite side surface,
/// `(sqrt(x² + y²) - r(z)) / sqrt(1 + k²)` with `k = dr/dz`, and `|z| - h/2`. Their
/// maximum is zero on every face.
fn face_terms(c: &Cone, p: DVec3) -> [f64; 2] {
    let s = (p.z + 0.5 * c.height) / c.height;
    let r = (1.0 - s) * c.bottom_radius + s * c.top_radius;
    let k = (c.top_radius - c.bottom_radius) / c.height;
    [
        (p.x.hypot(p.y) - r) / k.hypot(1.0),
        p.z.abs() - 0.5 * c.height,
    ]
}

fn implicit(c: &Cone, p: DVec3) -> f64 {
    let [side, cap] = face_terms(c, p);
    side.max(cap)
}

fn size(c: &Cone) -> f64 {
    c.bottom_radius.max(c.top_radius).max(0.5 * c.height)
}

/// [`check_normals`](common::axial::check_normals) for this shape.
fn check_normals(shape: &Cone, ray: &Ray) -> Result<(), TestCaseError> {
    common::axial::check_normals(
        Shape::Cone(*shape),
        &|p| implicit(shape, p),
        &|p| face_terms(shape, p),
        size(shape),
        ray,
    )
}

fn all_hits(shape: &Cone, ray: &Ray) -> Vec<Hit> {
    let mut hits = Vec::new();
    Shape::Cone(*shape).append_hits(ray, 0.0, f64::INFINITY, 0, &mut hits);
    hits
}

/// A radius in `[0, 2]`, exactly zero (a pointed end) one time in four.
fn radius() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 3 => 0.0f64..2.0]
}

/// A cone: pointed either way up, truncated, or widening; not both radii tiny;
/// height in `[0.3, 3]`.
fn shapes() -> impl Strategy<Value = Cone> {
    (radius(), radius(), 0.3f64..3.0)
        .prop_filter("both radii tiny", |(r0, r1, _)| r0.max(*r1) >= 0.1)
        .prop_map(|(r0, r1, h)| Cone::new(r0, r1, h))
}

/// A cone, a transform, and a ray in the cone's own space.
fn case() -> impl Strategy<Value = (Cone, (Transform, Ray))> {
    shapes().prop_flat_map(|shape| (Just(shape), (transform(), local_ray(size(&shape)))))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]
    #[test]
    fn cone_properties((shape, (t, ray)) in case()) {
        let spec = Spec {
            solid: Solid::leaf(Shape::Cone(shape), 0),
            implicit: &|p| implicit(&shape, p),
            size: size(&shape),
            thin: false,
        };
        check_solid(&spec, &t, &ray)?;
        check_normals(&shape, &ray)?;
    }

    #[test]
    fn cone_degenerate_rays(
        (shape, t, (ray, aimed)) in shapes().prop_flat_map(|shape| {
            let ray = awkward_ray(shape.bottom_radius, shape.top_radius, 0.5 * shape.height, size(&shape));
            (Just(shape), transform(), ray)
        })
    ) {
        check_awkward(Shape::Cone(shape), &|p| implicit(&shape, p), size(&shape), &t, &ray, aimed)?;
    }
}

/// Radius 2 at `z = -2`, apex at `z = 2`: radius 1 at `z = 0`, slope `-1/2`.
const POINTED: Cone = Cone::new(2.0, 0.0, 4.0);
/// Radius 1 at `z = -1` widening to 2 at `z = 1`: radius 1.5 at `z = 0`.
const WIDENING: Cone = Cone::new(1.0, 2.0, 2.0);

#[test]
fn rays_through_the_centre_along_each_axis() {
    // Side normals at radius 1 on the pointed cone: (±1, 0, 1/2) / sqrt(5/4).
    let side = |n: DVec3, k: f64| (n - k * DVec3::Z).normalize();
    for (cone, rho, k) in [(POINTED, 1.0, -0.5), (WIDENING, 1.5, 0.5)] {
        for axis in [DVec3::X, DVec3::Y] {
            let ray = Ray::new(-10.0 * axis, axis);
            let hits = all_hits(&cone, &ray);
            assert_pair(
                &hits,
                [10.0 - rho, 10.0 + rho],
                [side(-axis, k), side(axis, k)],
            );
        }
    }
    // Along the axis the pointed cone is entered at the bottom cap and left at the
    // apex, whose normal is the axis.
    let up = Ray::new(DVec3::new(0.0, 0.0, -10.0), DVec3::Z);
    assert_pair(
        &all_hits(&POINTED, &up),
        [8.0, 12.0],
        [DVec3::NEG_Z, DVec3::Z],
    );
    let down = Ray::new(DVec3::new(0.0, 0.0, 10.0), DVec3::NEG_Z);
    assert_pair(
        &all_hits(&POINTED, &down),
        [8.0, 12.0],
        [DVec3::Z, DVec3::NEG_Z],
    );
    assert_pair(
        &all_hits(&WIDENING, &down),
        [9.0, 11.0],
        [DVec3::Z, DVec3::NEG_Z],
    );
    let first = POINTED.closest_hit(&down, 1e-6, f64::INFINITY, 5).unwrap();
    assert_eq!((first.t, first.entering, first.tag), (8.0, true, 5));
}

#[test]
fn a_cone_pointed_downwards_is_the_mirror_image() {
    let cone = Cone::new(0.0, 2.0, 4.0);
    let up = Ray::new(DVec3::new(0.0, 0.0, -10.0), DVec3::Z);
    assert_pair(&all_hits(&cone, &up), [8.0, 12.0], [DVec3::NEG_Z, DVec3::Z]);
    let across = Ray::new(DVec3::new(-10.0, 0.0, 0.0), DVec3::X);
    let n = DVec3::new(1.0, 0.0, -0.5).normalize();
    assert_pair(
        &all_hits(&cone, &across),
        [9.0, 11.0],
        [n * DVec3::new(-1.0, 1.0, 1.0), n],
    );
}

#[test]
fn ray_through_the_rim_crosses_once_there() {
    // Through the bottom rim (-2, 0, -2), then out through the side at (2/3, 0, 2/3).
    let ray = Ray::new(DVec3::new(-3.0, 0.0, -3.0), DVec3::new(1.0, 0.0, 1.0));
    let hits = all_hits(&POINTED, &ray);
    assert_eq!(hits.len(), 2, "{hits:?}");
    assert!(hits[0].entering && !hits[1].entering);
    assert!((hits[0].t - 1.0).abs() < 1e-12 && (hits[1].t - 11.0 / 3.0).abs() < 1e-12);
    // Side and cap tie at the rim: either normal is right.
    let side = DVec3::new(-1.0, 0.0, 0.5).normalize();
    assert!((hits[0].normal - side).length() < 1e-9 || hits[0].normal == DVec3::NEG_Z);
}

#[test]
fn steep_ray_through_the_apex_crosses_once_there() {
    // Above the apex it is inside the other nappe of the double cone, which does not
    // count. It enters at the apex (t = 3) and leaves by the bottom at (1, 0, -2).
    let ray = Ray::new(DVec3::new(-0.75, 0.0, 5.0), DVec3::new(0.25, 0.0, -1.0));
    assert_pair(
        &all_hits(&POINTED, &ray),
        [3.0, 7.0],
        [DVec3::Z, DVec3::NEG_Z],
    );
    let hit = POINTED.closest_hit(&ray, 0.0, f64::INFINITY, 0).unwrap();
    assert_eq!((hit.t, hit.entering), (3.0, true));
}

#[test]
fn rays_touching_only_the_apex_or_a_generator_come_in_pairs() {
    let across_apex = Ray::new(DVec3::new(-10.0, 0.0, 2.0), DVec3::X);
    let hits = all_hits(&POINTED, &across_apex);
    assert_eq!(hits.len(), 2, "{hits:?}");
    assert!(hits[0].entering && !hits[1].entering && hits[0].t == hits[1].t);
    assert!(close(hits[0].point, DVec3::new(0.0, 0.0, 2.0)));
    // Along the side line from the bottom rim (2, 0, -2) to the apex: every hit the
    // cone reports is on the surface and they pair up.
    let along = Ray::new(DVec3::new(3.0, 0.0, -4.0), DVec3::new(-0.5, 0.0, 1.0));
    let hits = all_hits(&POINTED, &along);
    assert_eq!(hits.len() % 2, 0, "{hits:?}");
    for pair in hits.chunks(2) {
        assert!(pair[0].entering && !pair[1].entering, "{hits:?}");
    }
}

#[test]
fn near_misses_miss() {
    for origin in [
        DVec3::new(-10.0, 1.0 + 1e-9, 0.0),
        DVec3::new(-10.0, 0.0, 2.0 + 1e-9),
    ] {
        let ray = Ray::new(origin, DVec3::X);
        assert!(all_hits(&POINTED, &ray).is_empty(), "{origin}");
        assert!(POINTED.closest_hit(&ray, 0.0, f64::INFINITY, 0).is_none());
    }
    // Just outside the bottom rim, parallel to the axis: passes the side outside.
    let ray = Ray::new(DVec3::new(2.0 + 1e-9, 0.0, -10.0), DVec3::Z);
    assert!(all_hits(&POINTED, &ray).is_empty());
    // Just below the narrow bottom of the widening cone, along x.
    let ray = Ray::new(DVec3::new(-10.0, 0.0, -1.0 - 1e-9), DVec3::X);
    assert!(all_hits(&WIDENING, &ray).is_empty());
}

#[test]
fn contains_inside_on_and_outside() {
    for p in [
        DVec3::ZERO,
        DVec3::new(1.5, 0.0, -1.5),
        DVec3::new(0.0, 0.1, 1.7),
    ] {
        assert!(POINTED.contains(p), "{p}");
    }
    for p in [
        DVec3::new(0.0, 0.0, 2.0),
        DVec3::new(2.0, 0.0, -2.0),
        DVec3::new(0.0, 1.0, 0.0),
    ] {
        assert!(POINTED.contains(p), "on the surface: {p}");
    }
    // Outside the side, above the apex (inside the other nappe), below the bottom.
    for p in [
        DVec3::new(1.8, 0.0, -1.5),
        DVec3::new(0.0, 0.1, 2.5),
        DVec3::new(0.0, 0.0, -2.01),
    ] {
        assert!(!POINTED.contains(p), "{p}");
    }
    assert!(WIDENING.contains(DVec3::new(1.9, 0.0, 0.9)));
    assert!(!WIDENING.contains(DVec3::new(1.1, 0.0, -0.9)));
}

#[test]
fn bounds_are_tight() {
    for cone in [POINTED, Cone::new(0.0, 2.0, 4.0)] {
        let b = cone.bounds();
        assert_eq!(b.min, DVec3::new(-2.0, -2.0, -2.0));
        assert_eq!(b.max, DVec3::new(2.0, 2.0, 2.0));
    }
    assert_eq!(WIDENING.bounds().min, DVec3::new(-2.0, -2.0, -1.0));
}
