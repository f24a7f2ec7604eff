//! The property checks every solid must pass, over random rays and random transforms.
//! Each shape's test file builds its solid and calls [`check_solid`].
#![allow(dead_code, unreachable_pub, missing_docs)]

pub mod axial;

use proptest::prelude::*;
use rt_geom::{Hit, Solid, Transform, offset_ray_origin};
use rt_math::{DVec3, Ray};

/// What a shape's test tells the checks.
pub struct Spec<'a> {
    /// The solid in its own space (untransformed).
    pub solid: Solid,
    /// The shape's implicit function in its own space: zero on the surface. Scaled so
    /// that `|f(p)|` is comparable to a distance (e.g. `|p| - r` for a sphere), so
    /// the test can ask `|f(p)| <= 1e-9 * size`.
    pub implicit: &'a dyn Fn(DVec3) -> f64,
    /// A typical size of the shape (e.g. its largest half-extent), for tolerances and
    /// for placing ray origins.
    pub size: f64,
    /// Zero-thickness shapes (rings, discs) have no inside: skip the containment and
    /// alternation checks.
    pub thin: bool,
}

/// A random rigid-plus-scale transform: non-uniform scale in `[0.5, 2]`, rotation
/// about a random axis, translation within `[-10, 10]`.
pub fn transform() -> impl Strategy<Value = Transform> {
    (
        prop::array::uniform3(0.5f64..2.0),
        prop::array::uniform3(-1.0f64..1.0),
        -180.0f64..180.0,
        prop::array::uniform3(-10.0f64..10.0),
    )
        .prop_map(|(scale, axis, angle, offset)| {
            let axis = DVec3::from_array(axis);
            let axis = if axis.length_squared() < 1e-6 {
                DVec3::Z
            } else {
                axis
            };
            Transform::scale_about(DVec3::ZERO, DVec3::from_array(scale))
                .unwrap()
                .then(&Transform::rotate_about(DVec3::ZERO, axis, angle).unwrap())
                .then(&Transform::translate(DVec3::from_array(offset)))
        })
}

/// A random ray in the shape's own space: origin in a cube of side `4 size` around
/// the origin, aimed at a random point in a cube of side `2 size` (so most rays hit).
pub fn local_ray(size: f64) -> impl Strategy<Value = Ray> {
    (
        prop::array::uniform3(-2.0f64..2.0),
        prop::array::uniform3(-1.0f64..1.0),
    )
        .prop_filter_map("degenerate direction", move |(o, t)| {
            let origin = DVec3::from_array(o) * size;
            let dir = DVec3::from_array(t) * size - origin;
            (dir.length_squared() > 1e-6 * size * size).then(|| Ray::new(origin, dir))
        })
}

/// Runs every check on `spec.solid` placed by `transform`, for a ray given in the
/// solid's own space (mapped to world space by the same transform, so rays keep
/// aiming at the shape).
pub fn check_solid(
    spec: &Spec<'_>,
    transform: &Transform,
    local: &Ray,
) -> Result<(), TestCaseError> {
    let world = spec.solid.clone().transformed(*transform);
    let to_world = |p: DVec3| transform.point_to_world(p);
    let ray = Ray::new(
        to_world(local.origin),
        to_world(local.origin + local.dir) - to_world(local.origin),
    );
    let world_size = spec.size * 2.0; // the scale is at most 2
    let mut hits = Vec::new();
    world.append_hits(&ray, 0.0, f64::INFINITY, &mut hits);
    let mut scratch = Vec::new();

    // Sorted, unit outward normals, on the surface.
    for pair in hits.windows(2) {
        prop_assert!(pair[0].t <= pair[1].t, "hits not sorted: {hits:?}");
    }
    for hit in &hits {
        prop_assert!(
            (hit.normal.length() - 1.0).abs() < 1e-9,
            "normal not unit: {hit:?}"
        );
        prop_assert!(
            (ray.at(hit.t) - hit.point).length() <= 1e-9 * world_size,
            "point is not ray.at(t)"
        );
        let p_obj = transform.point_to_object(hit.point);
        let f = (spec.implicit)(p_obj);
        prop_assert!(
            f.abs() <= 1e-9 * spec.size,
            "implicit residual {f} at {p_obj} (hit {hit:?})"
        );
        // The sense agrees with the normal: entering means moving against it.
        let d = hit.normal.dot(ray.dir);
        if d.abs() > 1e-6 * ray.dir.length() {
            prop_assert_eq!(
                hit.entering,
                d < 0.0,
                "sense disagrees with normal: {:?}",
                hit
            );
        }
    }
    // The first hit is the closest hit.
    let closest = world.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch);
    match (hits.first(), closest) {
        (None, None) => {}
        (Some(a), Some(b)) => {
            prop_assert!(
                (a.t - b.t).abs() <= 1e-12 * a.t.abs().max(1.0),
                "closest {b:?} vs first {a:?}"
            );
            prop_assert_eq!(a.entering, b.entering);
            prop_assert!((a.normal - b.normal).length() < 1e-9);
        }
        (a, b) => prop_assert!(false, "all-hits {a:?} vs closest {b:?}"),
    }
    // A shadow ray's query agrees with the closest hit over the whole line and over
    // ranges that end before, at and after the first crossing.
    let mut ends = vec![f64::INFINITY];
    if let Some(first) = closest {
        ends.extend([0.5 * first.t, first.t, first.t * (1.0 + 1e-9) + 1e-12]);
    }
    for t_max in ends {
        prop_assert_eq!(
            world.any_hit(&ray, 0.0, t_max, &mut scratch),
            world.closest_hit(&ray, 0.0, t_max, &mut scratch).is_some(),
            "any hit before {} disagrees with the closest hit",
            t_max
        );
    }
    check_local_record(spec, local, closest, &mut scratch)?;
    if !spec.thin {
        check_inside_outside(&world, &ray, &hits, world_size)?;
    }
    for hit in &hits {
        check_no_self_hit(&world, &ray, hit, world_size, &mut scratch)?;
    }
    Ok(())
}

/// The leaf-space record (`Hit::local`, `Hit::local_normal`) does not move with the
/// solid: the world hit `closest` carries what the same ray finds on the solid in its
/// own space. And where no transform lies between the solid and its leaves, the local
/// record is the hit itself.
fn check_local_record(
    spec: &Spec<'_>,
    local: &Ray,
    closest: Option<Hit>,
    scratch: &mut Vec<Hit>,
) -> Result<(), TestCaseError> {
    let own = spec.solid.closest_hit(local, 0.0, f64::INFINITY, scratch);
    let (Some(world), Some(own)) = (closest, own) else {
        return Ok(()); // one side missed by rounding at a silhouette
    };
    prop_assert!(
        (world.local_normal.length() - 1.0).abs() < 1e-9,
        "local normal not unit: {world:?}"
    );
    if (world.t - own.t).abs() > 1e-9 * own.t.abs().max(1.0) || world.tag != own.tag {
        return Ok(()); // a different surface won by rounding
    }
    // The two records may lie apart along the ray by as much as their distances do
    // (accepted above): at a grazing crossing far out, rounding the ray into the
    // solid's space moves the crossing along the surface by far more than the
    // relative rounding of the point.
    let along = (world.t - own.t).abs() * local.dir.length();
    prop_assert!(
        (world.local - own.local).length()
            <= 1e-9 * (spec.size + own.local.abs().max_element()) + 2.0 * along,
        "local point moved: {world:?} vs {own:?}"
    );
    prop_assert!(
        (world.local_normal - own.local_normal).length() <= 1e-9,
        "local normal moved: {world:?} vs {own:?}"
    );
    if untransformed(&spec.solid) {
        prop_assert_eq!(own.local, own.point);
        prop_assert_eq!(own.local_normal, own.normal);
    }
    Ok(())
}

/// True if no [`Solid::Transformed`] lies anywhere in the tree.
fn untransformed(solid: &Solid) -> bool {
    match solid {
        Solid::Leaf { .. } | Solid::Mesh(_) => true,
        Solid::Transformed(_) => false,
        Solid::Csg(csg) => {
            let (a, b) = csg.operands();
            untransformed(a) && untransformed(b)
        }
        Solid::Complement(inner) => untransformed(inner),
        Solid::Group(group) => group.members().iter().all(untransformed),
    }
}

/// Entering and leaving alternate, the stretch between them is inside, and a point
/// just past a leaving hit is outside.
fn check_inside_outside(
    world: &Solid,
    ray: &Ray,
    hits: &[Hit],
    size: f64,
) -> Result<(), TestCaseError> {
    let len = ray.dir.length();
    let mut inside = hits.first().is_some_and(|h| !h.entering);
    for (i, hit) in hits.iter().enumerate() {
        prop_assert_eq!(hit.entering, !inside, "senses do not alternate: {:?}", hits);
        inside = hit.entering;
        let next_t = hits.get(i + 1).map_or(hit.t + size / len, |n| n.t);
        // Skip stretches too short to probe in floating point.
        if (next_t - hit.t) * len > 1e-6 * size {
            let mid = ray.at(0.5 * (hit.t + next_t));
            prop_assert_eq!(
                world.contains(mid),
                inside,
                "midpoint after {:?} (next t {})",
                hit,
                next_t
            );
        }
    }
    Ok(())
}

/// A ray spawned from a hit point in the reflected or the transmitted direction does
/// not hit the same surface again at `t ~ 0` (pbrt-v4's re-intersection test).
fn check_no_self_hit(
    world: &Solid,
    ray: &Ray,
    hit: &Hit,
    size: f64,
    scratch: &mut Vec<Hit>,
) -> Result<(), TestCaseError> {
    let d = ray.dir.normalize();
    let n = hit.normal;
    let cos = d.dot(n);
    if cos.abs() < 1e-3 {
        return Ok(()); // grazing: neither side is well defined
    }
    let reflected = d - 2.0 * cos * n;
    for dir in [reflected, d] {
        let origin = offset_ray_origin(hit.point, n, dir);
        let spawned = Ray::new(origin, dir);
        if let Some(again) = world.closest_hit(&spawned, 0.0, f64::INFINITY, scratch) {
            // At an edge the spawned ray may meet the neighbouring face at once: that is
            // a different surface (its normal differs), not a re-hit of this one.
            let other_face = again.normal.dot(n) < 0.999;
            prop_assert!(
                again.t > 1e-7 * size || other_face,
                "spawned ray re-hit at t = {} from {hit:?} along {dir}",
                again.t
            );
        }
    }
    Ok(())
}

/// A small deterministic generator (SplitMix64, Steele, Lea, Flood, OOPSLA 2014).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// Uniform on the unit sphere.
    pub fn direction(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = v.length_squared();
            if l > 1e-6 && l <= 1.0 {
                return v / l.sqrt();
            }
        }
    }
    /// Uniform in the ball of `radius` around `center`.
    pub fn in_ball(&mut self, center: DVec3, radius: f64) -> DVec3 {
        center + self.direction() * radius * self.unit().cbrt()
    }
}

/// A copy of `mesh` (same points and triangles, faces as triangles) with every point
/// moved by `map`, traced by its face planes or not.
pub fn rebuilt(mesh: &rt_geom::Mesh, map: impl Fn(DVec3) -> DVec3, planes: bool) -> rt_geom::Mesh {
    let mut b = rt_geom::MeshBuilder::new().with_convex_planes(planes);
    for (i, &p) in mesh.points().iter().enumerate() {
        b.add_point(i, map(p)).unwrap();
    }
    for t in 0..mesh.triangle_count() {
        b.add_triangle(mesh.triangle(t)).unwrap();
    }
    b.build().unwrap()
}
