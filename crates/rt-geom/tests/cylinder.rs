//! Property checks of the capped cylinder (see `common`), a check of its normals
//! against the gradient of its implicit function, and exact cases: axes, edges,
//! near misses.

use crate::common;

use common::axial::{assert_pair, awkward_ray, check_awkward};
use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Cylinder, Hit, Shape, Solid, Transform};
use rt_math::{DVec3, Ray};

/// The two face terms, each a signed distance to its face's plane or infinite side:
/// `sqrt(x² + y²) - r` and `|z| - h/2`. Their maximum is zero on every face.
fn face_terms(c: &Cylinder, p: DVec3) -> [f64; 2] {
    [p.x.hypot(p.y) - c.radius, p.z.abs() - 0.5 * c.height]
}

fn implicit(c: &Cylinder, p: DVec3) -> f64 {
    let [side, cap] = face_terms(c, p);
    side.max(cap)
}

fn size(c: &Cylinder) -> f64 {
    c.radius.max(0.5 * c.height)
}

/// [`check_normals`](common::axial::check_normals) for this shape.
fn check_normals(shape: &Cylinder, ray: &Ray) -> Result<(), TestCaseError> {
    common::axial::check_normals(
        Shape::Cylinder(*shape),
        &|p| implicit(shape, p),
        &|p| face_terms(shape, p),
        size(shape),
        ray,
    )
}

fn all_hits(shape: &Cylinder, ray: &Ray) -> Vec<Hit> {
    let mut hits = Vec::new();
    Shape::Cylinder(*shape).append_hits(ray, 0.0, f64::INFINITY, 0, &mut hits);
    hits
}

/// A cylinder: the original program's demo one, or random `r`, `h` in `[0.3, 3]`.
fn shapes() -> impl Strategy<Value = Cylinder> {
    prop_oneof![
        1 => Just((2.0, 5.0)),
        4 => (0.3f64..3.0, 0.3f64..3.0),
    ]
    .prop_map(|(r, h)| Cylinder::new(r, h))
}

/// A cylinder, a transform, and a ray in the cylinder's own space.
fn case() -> impl Strategy<Value = (Cylinder, (Transform, Ray))> {
    shapes().prop_flat_map(|shape| (Just(shape), (transform(), local_ray(size(&shape)))))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    #[test]
    fn cylinder_properties((shape, (t, ray)) in case()) {
        let spec = Spec {
            solid: Solid::leaf(Shape::Cylinder(shape), 0),
            implicit: &|p| implicit(&shape, p),
            size: size(&shape),
            thin: false,
        };
        check_solid(&spec, &t, &ray)?;
        check_normals(&shape, &ray)?;
    }

    #[test]
    fn cylinder_degenerate_rays(
        (shape, t, (ray, aimed)) in shapes().prop_flat_map(|shape| {
            let ray = awkward_ray(shape.radius, shape.radius, 0.5 * shape.height, size(&shape));
            (Just(shape), transform(), ray)
        })
    ) {
        check_awkward(Shape::Cylinder(shape), &|p| implicit(&shape, p), size(&shape), &t, &ray, aimed)?;
    }
}

const DEMO: Cylinder = Cylinder::new(2.0, 5.0);

#[test]
fn rays_through_the_centre_along_each_axis() {
    for (axis, half) in [(DVec3::X, 2.0), (DVec3::Y, 2.0), (DVec3::Z, 2.5)] {
        let ray = Ray::new(-10.0 * axis, axis);
        assert_pair(
            &all_hits(&DEMO, &ray),
            [10.0 - half, 10.0 + half],
            [-axis, axis],
        );
        let first = DEMO.closest_hit(&ray, 1e-6, f64::INFINITY, 5).unwrap();
        assert_eq!((first.t, first.entering, first.tag), (10.0 - half, true, 5));
    }
}

#[test]
fn ray_through_two_edges_crosses_once_at_each() {
    // Enters at the top rim (-2, 0, 2.5) and leaves at the bottom rim (2, 0, -2.5):
    // side and caps tie at both ends, and the side wins.
    let ray = Ray::new(DVec3::new(-4.0, 0.0, 5.0), DVec3::new(1.0, 0.0, -1.25));
    assert_pair(&all_hits(&DEMO, &ray), [2.0, 6.0], [DVec3::NEG_X, DVec3::X]);
}

#[test]
fn ray_touching_only_an_edge_gives_a_pair_at_one_point() {
    // Meets the top rim at (-2, 0, 2.5) from outside and goes on above the top.
    let ray = Ray::new(DVec3::new(-3.0, 0.0, 1.5), DVec3::new(1.0, 0.0, 1.0));
    let hits = all_hits(&DEMO, &ray);
    assert_eq!(hits.len(), 2, "{hits:?}");
    assert!(hits[0].entering && !hits[1].entering);
    assert!(hits[0].t == 1.0 && hits[1].t == 1.0, "{hits:?}");
}

#[test]
fn rays_along_a_face_hit_the_other_faces() {
    // In the top plane: the side, at the rim.
    let ray = Ray::new(DVec3::new(-10.0, 0.0, 2.5), DVec3::X);
    assert_pair(
        &all_hits(&DEMO, &ray),
        [8.0, 12.0],
        [DVec3::NEG_X, DVec3::X],
    );
    // On the side, along the axis: the caps, at the rim.
    let ray = Ray::new(DVec3::new(0.0, 2.0, -10.0), DVec3::Z);
    assert_pair(
        &all_hits(&DEMO, &ray),
        [7.5, 12.5],
        [DVec3::NEG_Z, DVec3::Z],
    );
}

#[test]
fn near_misses_miss() {
    for origin in [
        DVec3::new(-10.0, 2.0 + 1e-9, 0.0),
        DVec3::new(-10.0, 0.0, 2.5 + 1e-9),
    ] {
        let ray = Ray::new(origin, DVec3::X);
        assert!(all_hits(&DEMO, &ray).is_empty(), "{origin}");
        assert!(DEMO.closest_hit(&ray, 0.0, f64::INFINITY, 0).is_none());
    }
    let ray = Ray::new(DVec3::new(2.0 + 1e-9, 0.0, -10.0), DVec3::Z);
    assert!(all_hits(&DEMO, &ray).is_empty());
}

#[test]
fn ray_from_inside_only_leaves_and_t_limits_apply() {
    let ray = Ray::new(DVec3::ZERO, DVec3::new(0.0, 0.0, -0.5));
    let hit = DEMO.closest_hit(&ray, 1e-6, f64::INFINITY, 0).unwrap();
    assert_eq!(
        (hit.t, hit.entering, hit.normal),
        (5.0, false, DVec3::NEG_Z)
    );
    assert!(DEMO.closest_hit(&ray, 1e-6, 5.0, 0).is_none());
    assert!(DEMO.closest_hit(&ray, 5.0, f64::INFINITY, 0).is_none());
}

#[test]
fn contains_inside_on_and_outside() {
    for p in [
        DVec3::ZERO,
        DVec3::new(1.0, 1.0, 2.0),
        DVec3::new(0.0, -1.9, -2.4),
    ] {
        assert!(DEMO.contains(p), "{p}");
    }
    for p in [
        DVec3::new(2.0, 0.0, 2.5),
        DVec3::new(0.0, -2.0, 0.0),
        DVec3::new(0.5, 0.5, -2.5),
    ] {
        assert!(DEMO.contains(p), "on the surface: {p}");
    }
    for p in [
        DVec3::new(1.5, 1.5, 0.0),
        DVec3::new(0.0, 0.0, 2.6),
        DVec3::new(0.0, 0.0, -2.51),
    ] {
        assert!(!DEMO.contains(p), "{p}");
    }
}

#[test]
fn bounds_are_tight() {
    let b = DEMO.bounds();
    assert_eq!(b.min, DVec3::new(-2.0, -2.0, -2.5));
    assert_eq!(b.max, DVec3::new(2.0, 2.0, 2.5));
}
