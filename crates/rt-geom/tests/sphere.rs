//! Property checks of the sphere (see `common`).

use crate::common;

use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Shape, Solid, Sphere};
use rt_math::DVec3;

fn spec() -> Spec<'static> {
    Spec {
        solid: Solid::leaf(Shape::Sphere(Sphere::new(DVec3::ZERO, 1.5)), 0),
        implicit: &|p: DVec3| p.length() - 1.5,
        size: 1.5,
        thin: false,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    #[test]
    fn sphere_properties(t in transform(), ray in local_ray(1.5)) {
        check_solid(&spec(), &t, &ray)?;
    }
}
