//! Property checks of the thin ring and disc (see `common`; `thin`: no inside).

use crate::common;

use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Ring, Shape, Solid};
use rt_math::{DVec3, Ray};

/// Distance to the annulus `inner <= r <= outer` in the plane z = 0.
fn annulus_distance(ring: Ring, p: DVec3) -> f64 {
    let r = p.x.hypot(p.y);
    let radial = (r - ring.outer).max(ring.inner - r).max(0.0);
    radial.hypot(p.z)
}

/// A ring with `inner` in `[0, 1]`, `outer` in `[inner + 0.1, 3]` (a disc one time in
/// eight), and a ray for it from `common::local_ray`.
fn ring_and_ray() -> impl Strategy<Value = (Ring, Ray)> {
    (0.0f64..1.0, 0.0f64..1.0, 0u8..8)
        .prop_map(|(inner, k, disc)| {
            let inner = if disc == 0 { 0.0 } else { inner };
            Ring::new(inner, inner + 0.1 + k * (2.9 - inner))
        })
        .prop_flat_map(|ring| (Just(ring), local_ray(ring.outer)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn ring_properties((ring, ray) in ring_and_ray(), t in transform()) {
        let implicit = move |p: DVec3| annulus_distance(ring, p);
        let spec = Spec { solid: Solid::leaf(Shape::Ring(ring), 0), implicit: &implicit, size: ring.outer, thin: true };
        check_solid(&spec, &t, &ray)?;
        // Every hit faces the ray and enters; nothing is inside.
        let mut hits = Vec::new();
        ring.append_hits(&ray, 0.0, f64::INFINITY, 0, &mut hits);
        prop_assert!(hits.len() <= 1);
        for hit in &hits {
            prop_assert!(hit.entering && hit.normal.dot(ray.dir) < 0.0, "{hit:?}");
            prop_assert!(!ring.contains(hit.point));
        }
    }
}
