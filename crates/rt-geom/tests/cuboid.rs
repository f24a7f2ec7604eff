//! Property checks of the cuboid (see `common`), over random boxes, and rays aimed
//! exactly at its edges and corners.

use crate::common;

use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Cuboid, Hit, Shape, Solid};
use rt_math::{DVec3, Ray};

/// Half-sizes in `[0.2, 3]`, and a ray for that box from `common::local_ray`.
fn box_and_ray() -> impl Strategy<Value = (DVec3, Ray)> {
    prop::array::uniform3(0.2f64..3.0).prop_flat_map(|half| {
        let half = DVec3::from_array(half);
        (Just(half), local_ray(half.max_element()))
    })
}

/// Signed Chebyshev distance to the box surface: zero on every face.
fn box_distance(half: DVec3, p: DVec3) -> f64 {
    (p.abs() - half).max_element()
}

fn all_hits(cuboid: &Cuboid, ray: &Ray) -> Vec<Hit> {
    let mut hits = Vec::new();
    cuboid.append_hits(ray, 0.0, f64::INFINITY, 0, &mut hits);
    hits
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn cuboid_properties((half, ray) in box_and_ray(), t in transform()) {
        let implicit = move |p: DVec3| box_distance(half, p);
        let spec = Spec {
            solid: Solid::leaf(Shape::Cuboid(Cuboid::from_half_sizes(half.x, half.y, half.z)), 0),
            implicit: &implicit,
            size: half.max_element(),
            thin: false,
        };
        check_solid(&spec, &t, &ray)?;
    }

    /// A ray from outside through a point on an edge (two coordinates at a bound) or a
    /// corner (three) that enters the box there: exactly one entering and one leaving
    /// crossing, the entering one at the edge, on the face of the lowest axis at it.
    #[test]
    fn rays_into_an_edge_or_corner_cross_twice(
        half in prop::array::uniform3(1u8..4),
        signs in prop::array::uniform3(any::<bool>()),
        corner in any::<bool>(),
        free in 0usize..3,
        along in -1.0f64..1.0,
        inward in prop::array::uniform3(1u8..5),
    ) {
        // Small integers keep every coordinate and t exact.
        let half = DVec3::from_array(half.map(f64::from));
        let sign = DVec3::from_array(signs.map(|s| if s { 1.0 } else { -1.0 }));
        let mut at = half * sign;
        let mut dir = -sign * DVec3::from_array(inward.map(f64::from));
        if !corner {
            at[free] = (along * 4.0).round() / 4.0 * half[free];
            dir[free] = 0.0;
        }
        let cuboid = Cuboid::from_half_sizes(half.x, half.y, half.z);
        let hits = all_hits(&cuboid, &Ray::new(at - dir, dir));
        prop_assert_eq!(hits.len(), 2, "{:?}", hits);
        prop_assert!(hits[0].entering && !hits[1].entering);
        prop_assert_eq!(hits[0].t, 1.0);
        let lowest = (0..3).find(|&i| corner || i != free).unwrap();
        let mut expected = DVec3::ZERO;
        expected[lowest] = sign[lowest];
        prop_assert_eq!(hits[0].normal, expected);
    }
}
