//! Rays spawned on a surface skip the solid they leave when it can never meet them
//! again (`Solid::escape`, `Departure`), and that changes no answer: for rays leaving
//! every hit of random rays on a scene of every kind of solid, in the mirror direction,
//! straight on, and in random directions to either side, the closest hit (the same `t`
//! to the bit, the same solid) and the any-hit answer are those of a query that tests
//! every solid.

use crate::common;

use common::Rng;
use rt_geom::csg::SetOp;
use rt_geom::mesh::polyhedra;
use rt_geom::{
    Aggregate, Cone, Cuboid, Cylinder, Departure, Escape, Hit, Plane, Ring, Shape, Solid, Sphere,
    Spheroid, Torus, Transform, offset_ray_origin,
};
use rt_math::{DVec3, Ray};
use std::sync::Arc;

fn leaf(shape: Shape) -> Solid {
    Solid::leaf(shape, 0)
}

/// Every kind of solid, with its expected escape, each turned and moved to its own
/// place on a circle (so rays leaving one meet others).
fn solids() -> Vec<(Solid, Escape)> {
    let ball = |x: f64, r: f64| leaf(Shape::Sphere(Sphere::new(DVec3::new(x, 0.0, 0.0), r)));
    let ico = polyhedra::icosahedron(DVec3::ZERO, 0.6)
        .unwrap()
        .build()
        .unwrap();
    let open = {
        let mut b = rt_geom::MeshBuilder::new();
        for (i, p) in [DVec3::ZERO, DVec3::X, DVec3::Y].into_iter().enumerate() {
            b.add_point(i, p).unwrap();
        }
        b.add_triangle([0, 1, 2]).unwrap();
        b.build().unwrap()
    };
    let kinds = vec![
        (ball(0.0, 1.0), Escape::Outward),
        (
            leaf(Shape::Spheroid(Spheroid::new(1.2, 0.7, 0.5))),
            Escape::Outward,
        ),
        (
            leaf(Shape::Cuboid(Cuboid::from_half_sizes(0.8, 0.5, 0.3))),
            Escape::Outward,
        ),
        (
            leaf(Shape::Cylinder(Cylinder::new(0.6, 1.5))),
            Escape::Outward,
        ),
        (leaf(Shape::Cone(Cone::new(0.8, 0.2, 1.2))), Escape::Outward),
        (Solid::Mesh(Arc::new(ico)), Escape::Outward),
        (
            Solid::csg(SetOp::Intersection, ball(-0.4, 1.0), ball(0.4, 1.0)),
            Escape::Outward,
        ),
        (leaf(Shape::Ring(Ring::new(0.5, 1.0))), Escape::Either),
        (leaf(Shape::Torus(Torus::new(0.8, 0.3))), Escape::Unknown),
        (
            Solid::csg(SetOp::Difference, ball(0.0, 1.0), ball(0.8, 0.5)),
            Escape::Unknown,
        ),
        (Solid::Mesh(Arc::new(open)), Escape::Unknown),
    ];
    let n = kinds.len() as f64;
    kinds
        .into_iter()
        .enumerate()
        .map(|(i, (solid, escape))| {
            let angle = i as f64 / n * std::f64::consts::TAU;
            let turn =
                Transform::rotate_about(DVec3::ZERO, DVec3::new(0.3, 1.0, 0.5), 40.0 * i as f64)
                    .unwrap();
            let at = Transform::translate(DVec3::new(
                6.0 * angle.cos(),
                6.0 * angle.sin(),
                0.2 * i as f64,
            ));
            (solid.transformed(turn).transformed(at), escape)
        })
        .collect()
}

#[test]
fn solids_know_which_rays_escape_them() {
    for (solid, escape) in solids() {
        assert_eq!(solid.escape(), escape, "{solid:?}");
    }
    let floor = leaf(Shape::Plane(Plane::new(DVec3::Z, -2.0)));
    assert_eq!(floor.escape(), Escape::Either);
    assert_eq!(floor.clone().complement().escape(), Escape::Either);
    let ball = leaf(Shape::Sphere(Sphere::new(DVec3::ZERO, 1.0)));
    assert_eq!(ball.complement().escape(), Escape::Unknown);
}

/// A ray from a sphere of radius 16 towards a random point of the box around the
/// solids' circle, up to `top` in z.
fn towards_the_solids(rng: &mut Rng, top: f64) -> Ray {
    let origin = 16.0 * rng.direction();
    let aim = DVec3::new(
        rng.range(-7.0, 7.0),
        rng.range(-7.0, 7.0),
        rng.range(-1.0, top),
    );
    Ray::new(origin, aim - origin)
}

/// The rays leaving `hit` (found along `ray`): mirror, straight on, and random ones
/// to either side, each from the hit point stepped to its side.
fn spawned(ray: &Ray, hit: &Hit, rng: &mut Rng) -> Vec<Ray> {
    let d = ray.dir.normalize();
    let n = hit.normal;
    let mut dirs = vec![d - 2.0 * d.dot(n) * n, d];
    for _ in 0..4 {
        dirs.push(rng.direction());
    }
    dirs.into_iter()
        .map(|dir| Ray::new(offset_ray_origin(hit.point, n, dir), dir))
        .collect()
}

#[test]
fn skipping_the_solid_left_changes_no_answer() {
    let (solids, _): (Vec<Solid>, Vec<Escape>) = solids().into_iter().unzip();
    // With a floor beside them (unbounded), and with a tree and without: copies of
    // the set, far apart, push the count past the tree's threshold.
    let floor = leaf(Shape::Plane(Plane::new(DVec3::Z, -2.0)));
    let small = Aggregate::new(solids.iter().cloned().chain([floor.clone()]).collect());
    let mut many = solids.clone();
    for k in 1..3 {
        let far = Transform::translate(DVec3::new(0.0, 0.0, 8.0 * f64::from(k)));
        many.extend(solids.iter().map(|s| s.clone().transformed(far)));
    }
    many.push(floor);
    let large = Aggregate::new(many);
    let mut rng = Rng(0xde9a);
    let mut scratch = Vec::new();
    for (name, scene) in [("small", &small), ("large", &large)] {
        let (mut spawned_rays, mut skipped, mut only) = (0, 0, 0);
        for _ in 0..20_000 {
            let ray = towards_the_solids(&mut rng, 8.0);
            let Some(hit) = scene.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch) else {
                continue;
            };
            assert_ne!(hit.solid, rt_geom::NO_SOLID);
            let escape = scene.solids().nth(hit.solid as usize).unwrap().escape();
            for next in spawned(&ray, &hit, &mut rng) {
                let from = Departure::from_hit(&hit, next.dir);
                spawned_rays += 1;
                let leaves = next.dir.dot(hit.normal) > 0.0;
                if escape == Escape::Either || (escape == Escape::Outward && leaves) {
                    skipped += 1;
                } else if escape == Escape::Outward && scene.is_isolated(hit.solid as usize) {
                    only += 1;
                }
                let all = scene.closest_hit(&next, 0.0, f64::INFINITY, &mut scratch);
                let some = scene.closest_hit_from(&next, from, 0.0, f64::INFINITY, &mut scratch);
                assert_eq!(
                    all.map(|h| (h.t.to_bits(), h.solid)),
                    some.map(|h| (h.t.to_bits(), h.solid)),
                    "{name}: {next:?} leaving {hit:?}"
                );
                let t_max = rng.range(0.0, 3.0);
                assert_eq!(
                    scene.any_hit(&next, 0.0, t_max, &mut scratch),
                    scene.any_hit_from(&next, from, 0.0, t_max, &mut scratch),
                    "{name}: {next:?} leaving {hit:?}"
                );
            }
        }
        // The check is not empty: many spawned rays skipped a solid, and thousands
        // tested only the one they entered (most hits are on the floor).
        assert!(
            skipped * 3 > spawned_rays,
            "{name}: {skipped} of {spawned_rays}"
        );
        assert!(only > 1000, "{name}: {only} of {spawned_rays}");
    }
}

/// A convex solid is isolated when no other surface comes within its bounding ball:
/// a ball inside a larger hollow one is, the larger one is not, nor are two touching
/// boxes, nor a ball cut by a floor; a ball above the floor is.
#[test]
fn isolation_is_decided_by_the_surfaces_nearby() {
    let ball = |x: f64, z: f64, r: f64| leaf(Shape::Sphere(Sphere::new(DVec3::new(x, 0.0, z), r)));
    let block = |x: f64| {
        leaf(Shape::Cuboid(Cuboid::from_half_sizes(0.5, 0.5, 0.5)))
            .transformed(Transform::rotate_about(DVec3::ZERO, DVec3::Z, 30.0).unwrap())
            .transformed(Transform::translate(DVec3::new(x, 5.0, 0.0)))
    };
    let floor = leaf(Shape::Plane(Plane::new(DVec3::Z, -5.0)));
    let scene = Aggregate::new(vec![
        ball(0.0, 0.0, 3.0),
        ball(0.5, 0.0, 1.0),
        block(10.0),
        block(11.0),
        ball(20.0, -5.0, 0.5),
        ball(30.0, 2.0, 0.5),
        floor,
    ]);
    let isolated: Vec<(String, bool)> = scene
        .solids()
        .enumerate()
        .map(|(i, s)| (format!("{:?}", s.bounds().center()), scene.is_isolated(i)))
        .collect();
    let want = |centre: DVec3| {
        isolated
            .iter()
            .find(|(c, _)| *c == format!("{centre:?}"))
            .unwrap()
            .1
    };
    assert!(!want(DVec3::ZERO), "the large ball holds the small one");
    assert!(want(DVec3::new(0.5, 0.0, 0.0)), "the small ball");
    assert!(
        !want(DVec3::new(10.0, 5.0, 0.0)) && !want(DVec3::new(11.0, 5.0, 0.0)),
        "touching blocks"
    );
    assert!(
        !want(DVec3::new(20.0, 0.0, -5.0)),
        "the ball the floor cuts"
    );
    assert!(want(DVec3::new(30.0, 0.0, 2.0)), "the ball above the floor");
}

/// `Solid::count_hits` is the length of `Solid::append_hits`' list, for every kind of
/// solid (and their complements), over whole rays and over narrow windows around
/// each crossing, as the original's tie test asks (`Aggregate::is_tie`).
#[test]
fn counted_crossings_are_the_listed_ones() {
    let mut rng = Rng(0xc0c0);
    let mut scratch = Vec::new();
    let mut listed = Vec::new();
    let (mut windows, mut pairs) = (0, 0);
    for (solid, _) in solids() {
        for solid in [solid.clone(), solid.complement()] {
            for _ in 0..2_000 {
                let ray = towards_the_solids(&mut rng, 2.0);
                listed.clear();
                solid.append_hits(&ray, 0.0, f64::INFINITY, &mut listed);
                assert_eq!(
                    solid.count_hits(&ray, 0.0, f64::INFINITY, &mut scratch),
                    listed.len()
                );
                assert!(scratch.is_empty(), "scratch left as it was");
                for hit in listed.clone() {
                    // A window around the crossing, and one that reaches its neighbour.
                    for (lo, hi) in [
                        (hit.t * (1.0 - 1e-9), hit.t * (1.0 + 1e-9)),
                        (hit.t * 0.5, hit.t * 1.5),
                    ] {
                        let mut within = Vec::new();
                        solid.append_hits(&ray, lo, hi, &mut within);
                        let n = solid.count_hits(&ray, lo, hi, &mut scratch);
                        assert_eq!(n, within.len(), "{solid:?} {ray:?} ({lo}, {hi})");
                        windows += 1;
                        pairs += usize::from(n >= 2);
                    }
                }
            }
        }
    }
    assert!(
        windows > 3_000 && pairs > 500,
        "{windows} windows, {pairs} with two or more"
    );
}

/// Shadow rays culled by light (`Aggregate::prepare_shadows`, `any_hit_to_light`)
/// get the answers of rays that test every solid: from every hit of random rays on a
/// scene of every kind of solid, towards point lights and balls of light around it,
/// inside it and far away.
#[test]
fn culled_shadow_rays_give_the_same_answers() {
    let (solids, _): (Vec<Solid>, Vec<Escape>) = solids().into_iter().unzip();
    let lights = [
        Some((DVec3::new(0.0, 0.0, 30.0), 0.0)),
        Some((DVec3::new(9.0, -4.0, 3.0), 2.0)),
        Some((DVec3::new(0.5, 0.5, 0.5), 0.0)),
        Some((DVec3::new(-1e4, 3e3, 1e4), 50.0)),
        None,
    ];
    let mut rng = Rng(0x5ad0);
    let mut scratch = Vec::new();
    let floor = leaf(Shape::Plane(Plane::new(DVec3::Z, -2.0)));
    for with_floor in [false, true] {
        let mut all = solids.clone();
        if with_floor {
            all.push(floor.clone());
        }
        let mut scene = Aggregate::new(all);
        scene.prepare_shadows(&lights);
        let (mut rays, mut blocked, mut culled_some, mut culled_most) = (0, 0, 0, 0);
        for _ in 0..20_000 {
            let ray = towards_the_solids(&mut rng, 2.0);
            let Some(hit) = scene.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch) else {
                continue;
            };
            for (k, light) in lights.iter().enumerate() {
                let (centre, radius) = light.unwrap_or((DVec3::new(3.0, 2.0, 40.0), 0.0));
                let target = centre + radius * rng.direction();
                let dir = target - hit.point;
                let shadow = Ray::new(offset_ray_origin(hit.point, hit.normal, dir), dir);
                let shadow = Ray::new(shadow.origin, target - shadow.origin);
                let from = Departure::from_hit(&hit, shadow.dir);
                let all = scene.any_hit_from(&shadow, from, 0.0, 1.0, &mut scratch);
                let culled = scene.any_hit_to_light(&shadow, from, k, 0.0, 1.0, &mut scratch);
                assert_eq!(culled, all, "light {k}: {shadow:?} from {hit:?}");
                rays += 1;
                blocked += usize::from(all);
                let mask = scene.shadow_occluders(k, hit.solid as usize, shadow.origin);
                culled_some += usize::from(mask.is_some_and(|m| m.count_ones() < 12));
                culled_most += usize::from(mask.is_some_and(|m| m.count_ones() < 4));
            }
        }
        assert!(
            rays > 10_000 && blocked > 1_000 && blocked < rays - 1_000,
            "{rays} rays, {blocked} blocked"
        );
        // Most rays skip some of the 12 bounded solids, and some skip nearly all.
        assert!(
            culled_some > rays / 2,
            "{culled_some} of {rays} rays culled"
        );
        assert!(
            culled_most > rays / 20,
            "{culled_most} of {rays} rays culled to 3"
        );
    }
}

/// The tie test gives the same answer from a hit's own pair (`Hit::pair_gap`) as from
/// counting the solid's crossings again, with windows from the original's `1e-6` to
/// ones wide enough to hold the other crossing; and hits on convex leaves know their
/// pair.
#[test]
fn ties_from_the_pair_are_ties_from_the_count() {
    let (solids, _): (Vec<Solid>, Vec<Escape>) = solids().into_iter().unzip();
    let scene = Aggregate::new(solids);
    let mut rng = Rng(0x7e5);
    let mut scratch = Vec::new();
    let (mut with_pair, mut ties) = (0, 0);
    for _ in 0..20_000 {
        let ray = towards_the_solids(&mut rng, 2.0);
        let Some(hit) = scene.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch) else {
            continue;
        };
        with_pair += usize::from(hit.pair_gap != rt_geom::hit::NO_PAIR);
        let unknown = Hit {
            pair_gap: rt_geom::hit::NO_PAIR,
            ..hit
        };
        for tolerance in [1e-6, 1e-2, 1.0, 30.0, 300.0] {
            let from_pair = scene.is_tie(&ray, Departure::ANYWHERE, &hit, tolerance, &mut scratch);
            let counted =
                scene.is_tie(&ray, Departure::ANYWHERE, &unknown, tolerance, &mut scratch);
            assert_eq!(from_pair, counted, "{ray:?} {hit:?} {tolerance}");
            ties += usize::from(counted);
        }
    }
    assert!(
        with_pair > 1_000 && ties > 1_000,
        "{with_pair} hits with a pair, {ties} ties"
    );
}

/// Closest hits along shadow rays among the solids that may block the light
/// (`Aggregate::shadow_mask`, `closest_hit_among`, as the transparent shadow rule
/// walks them) are those among all solids, hit after hit along the ray, in an
/// aggregate without a tree (with one there is no mask).
#[test]
fn shadow_walks_among_the_possible_blockers_find_every_blocker() {
    let (solids, _): (Vec<Solid>, Vec<Escape>) = solids().into_iter().unzip();
    let floor = leaf(Shape::Plane(Plane::new(DVec3::Z, -2.0)));
    let lights = [
        Some((DVec3::new(0.0, 0.0, 30.0), 0.0)),
        Some((DVec3::new(9.0, -4.0, 3.0), 2.0)),
    ];
    let mut rng = Rng(0x5ad1);
    let mut scratch = Vec::new();
    // Two scans of five solids and the floor.
    for part in [&solids[..5], &solids[5..10]] {
        let mut scene = Aggregate::new(part.iter().cloned().chain([floor.clone()]).collect());
        scene.prepare_shadows(&lights);
        let (mut walks, mut masked, mut hits) = (0, 0, 0);
        for _ in 0..20_000 {
            let ray = towards_the_solids(&mut rng, 2.0);
            let Some(hit) = scene.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch) else {
                continue;
            };
            for (k, light) in lights.iter().enumerate() {
                let (centre, radius) = light.unwrap();
                let target = centre + radius * rng.direction();
                let dir = target - hit.point;
                let origin = offset_ray_origin(hit.point, hit.normal, dir);
                let shadow = Ray::new(origin, target - origin);
                let first = Departure::from_hit(&hit, shadow.dir);
                let Some(mask) = scene.shadow_mask(&shadow, first, k) else {
                    continue;
                };
                masked += usize::from(mask.count_ones() < 5);
                let (mut from, mut t_min) = (first, 0.0);
                loop {
                    let all = scene.closest_hit_from(&shadow, from, t_min, 1.0, &mut scratch);
                    let among =
                        scene.closest_hit_among(&shadow, from, t_min, 1.0, mask, &mut scratch);
                    assert_eq!(among, all, "light {k}: {shadow:?}");
                    let Some(next) = all else { break };
                    hits += 1;
                    t_min = next.t;
                    from = Departure::ANYWHERE;
                }
                walks += 1;
            }
        }
        assert!(
            walks > 5_000 && masked > walks / 4 && hits > 1_000,
            "{walks} walks, {masked} masked, {hits} hits"
        );
    }
}
