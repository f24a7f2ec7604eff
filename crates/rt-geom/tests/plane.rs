//! Property checks of the half-space bounded by a plane (see `common`).

use crate::common;

use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Plane, Shape, Solid};
use rt_math::DVec3;

/// A half-space with a random normal and an offset in `[-1, 1]`.
fn plane() -> impl Strategy<Value = Plane> {
    (prop::array::uniform3(-1.0f64..1.0), -1.0f64..1.0).prop_filter_map("zero normal", |(n, d)| {
        let n = DVec3::from_array(n);
        (n.length_squared() > 1e-4).then(|| Plane::new(n, d))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn plane_properties(plane in plane(), t in transform(), ray in local_ray(1.0)) {
        let implicit = move |p: DVec3| plane.normal.dot(p) - plane.offset;
        let spec = Spec { solid: Solid::leaf(Shape::Plane(plane), 0), implicit: &implicit, size: 1.0, thin: false };
        check_solid(&spec, &t, &ray)?;
        prop_assert!((plane.normal.length() - 1.0).abs() < 1e-15);
    }
}
