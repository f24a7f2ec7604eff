//! Set operators: the solid properties of `common` on CSG trees, and set identities
//! on random rays.

use crate::common;

use common::{Spec, check_solid, local_ray, transform};
use proptest::prelude::*;
use rt_geom::{Hit, SetOp, Shape, Solid, Sphere};
use rt_math::{DVec3, Ray};

fn ball(c: [f64; 3], r: f64, tag: u32) -> Solid {
    Solid::leaf(Shape::Sphere(Sphere::new(DVec3::from_array(c), r)), tag)
}

fn ball_f(c: [f64; 3], r: f64) -> impl Fn(DVec3) -> f64 {
    move |p| (p - DVec3::from_array(c)).length() - r
}

fn hits(solid: &Solid, ray: &Ray) -> Vec<Hit> {
    let mut out = Vec::new();
    solid.append_hits(ray, 0.0, f64::INFINITY, &mut out);
    out
}

/// Two hit lists describe the same surface crossings.
fn same_hits(a: &[Hit], b: &[Hit]) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.len(), b.len(), "{:?} vs {:?}", a, b);
    for (x, y) in a.iter().zip(b) {
        prop_assert!(
            (x.t - y.t).abs() <= 1e-12 * x.t.abs().max(1.0),
            "{x:?} vs {y:?}"
        );
        prop_assert_eq!(x.entering, y.entering);
        prop_assert!((x.normal - y.normal).length() < 1e-12);
        prop_assert_eq!(x.tag, y.tag);
    }
    Ok(())
}

fn overlapping_pair() -> impl Strategy<Value = (Solid, Solid, [f64; 3], f64, [f64; 3], f64)> {
    (
        prop::array::uniform3(-0.8f64..0.8),
        0.4f64..1.2,
        prop::array::uniform3(-0.8f64..0.8),
        0.4f64..1.2,
    )
        .prop_map(|(ca, ra, cb, rb)| (ball(ca, ra, 1), ball(cb, rb, 2), ca, ra, cb, rb))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn union_intersection_difference_are_solids(
        (a, b, ca, ra, cb, rb) in overlapping_pair(),
        t in transform(),
        ray in local_ray(1.5),
    ) {
        let (fa, fb) = (ball_f(ca, ra), ball_f(cb, rb));
        let cases: [(SetOp, &dyn Fn(DVec3) -> f64); 3] = [
            (SetOp::Union, &|p| fa(p).min(fb(p))),
            (SetOp::Intersection, &|p| fa(p).max(fb(p))),
            (SetOp::Difference, &|p| fa(p).max(-fb(p))),
        ];
        for (op, implicit) in cases {
            let spec = Spec { solid: Solid::csg(op, a.clone(), b.clone()), implicit, size: 2.0, thin: false };
            check_solid(&spec, &t, &ray)?;
        }
    }

    #[test]
    fn set_identities((a, b, ..) in overlapping_pair(), ray in local_ray(1.5)) {
        // A n A = A and A u A = A.
        same_hits(&hits(&Solid::csg(SetOp::Intersection, a.clone(), a.clone()), &ray), &hits(&a, &ray))?;
        same_hits(&hits(&Solid::csg(SetOp::Union, a.clone(), a.clone()), &ray), &hits(&a, &ray))?;
        // A - A is empty.
        prop_assert!(hits(&Solid::csg(SetOp::Difference, a.clone(), a.clone()), &ray).is_empty());
        // A - B = A n complement(B).
        same_hits(
            &hits(&Solid::csg(SetOp::Difference, a.clone(), b.clone()), &ray),
            &hits(&Solid::csg(SetOp::Intersection, a.clone(), b.clone().complement()), &ray),
        )?;
        // A u B contains exactly what A or B contains, at points along the ray.
        let union = Solid::csg(SetOp::Union, a.clone(), b.clone());
        for k in 0..16 {
            let p = ray.at(f64::from(k) / 8.0);
            prop_assert_eq!(union.contains(p), a.contains(p) || b.contains(p));
        }
        // The union's crossings are exactly where the ray passes the union's boundary:
        // just before and after each, containment differs.
        for hit in hits(&union, &ray) {
            let eps = 1e-7;
            let (before, after) = (ray.at(hit.t - eps), ray.at(hit.t + eps));
            prop_assert_eq!(union.contains(after), hit.entering);
            prop_assert_eq!(union.contains(before), !hit.entering);
        }
        // The complement of the complement is the solid.
        same_hits(&hits(&a.clone().complement().complement(), &ray), &hits(&a, &ray))?;
    }

    /// Trees three deep: ((A u B) - C) n (D u complement(E)) against the containment
    /// of its leaves.
    #[test]
    fn nested_trees_three_deep(
        centres in prop::array::uniform5(prop::array::uniform3(-0.8f64..0.8)),
        radii in prop::array::uniform5(0.3f64..1.0),
        t in transform(),
        ray in local_ray(1.5),
    ) {
        let leaf = |i: usize| ball(centres[i], radii[i], i as u32);
        let f = |i: usize| ball_f(centres[i], radii[i]);
        let (f0, f1, f2, f3, f4) = (f(0), f(1), f(2), f(3), f(4));
        let tree = Solid::csg(
            SetOp::Intersection,
            Solid::csg(SetOp::Difference, Solid::csg(SetOp::Union, leaf(0), leaf(1)), leaf(2)),
            Solid::csg(SetOp::Union, leaf(3), leaf(4).complement()),
        );
        let implicit = |p: DVec3| {
            let left = f0(p).min(f1(p)).max(-f2(p));
            let right = f3(p).min(-f4(p));
            left.max(right)
        };
        let spec = Spec { solid: tree.clone(), implicit: &implicit, size: 2.0, thin: false };
        check_solid(&spec, &t, &ray)?;
        for k in 0..16 {
            let p = ray.at(f64::from(k) / 8.0);
            let c = |s: &Solid| s.contains(p);
            let expected = ((c(&leaf(0)) || c(&leaf(1))) && !c(&leaf(2))) && (c(&leaf(3)) || !c(&leaf(4)));
            prop_assert_eq!(tree.contains(p), expected);
        }
    }
}

#[test]
fn union_drops_inner_faces_and_keeps_leaf_tags() {
    // Two overlapping spheres on the x axis: a ray along x crosses the union twice.
    let union = Solid::csg(
        SetOp::Union,
        ball([-0.5, 0.0, 0.0], 1.0, 7),
        ball([0.5, 0.0, 0.0], 1.0, 9),
    );
    let h = hits(&union, &Ray::new(DVec3::new(-5.0, 0.0, 0.0), DVec3::X));
    assert_eq!(h.len(), 2, "{h:?}");
    assert!((h[0].t - 3.5).abs() < 1e-12 && h[0].entering && h[0].tag == 7);
    assert!((h[1].t - 6.5).abs() < 1e-12 && !h[1].entering && h[1].tag == 9);
}

#[test]
fn difference_normals_point_out_of_the_bite() {
    // A unit ball with a bite of radius 1 taken at x = 1: the ray along -x from the
    // right first meets the bite's surface at x = 0, whose outward normal is +x.
    let bite = Solid::csg(
        SetOp::Difference,
        ball([0.0; 3], 1.0, 1),
        ball([1.0, 0.0, 0.0], 1.0, 2),
    );
    let h = hits(&bite, &Ray::new(DVec3::new(5.0, 0.0, 0.0), DVec3::NEG_X));
    assert_eq!(h.len(), 2, "{h:?}");
    assert!((h[0].t - 5.0).abs() < 1e-12 && h[0].entering && h[0].tag == 2);
    assert!((h[0].normal - DVec3::X).length() < 1e-12);
    assert!((h[1].t - 6.0).abs() < 1e-12 && !h[1].entering && h[1].tag == 1);
    assert!((h[1].normal - DVec3::NEG_X).length() < 1e-12);
}

#[test]
fn touching_solids_unite_without_an_inner_wall() {
    // Two balls that touch at the origin; a ray along x passes through the contact.
    let union = Solid::csg(
        SetOp::Union,
        ball([-1.0, 0.0, 0.0], 1.0, 1),
        ball([1.0, 0.0, 0.0], 1.0, 2),
    );
    let h = hits(&union, &Ray::new(DVec3::new(-5.0, 0.0, 0.0), DVec3::X));
    assert_eq!(h.len(), 2, "{h:?}");
}

/// A random tree of set operations over spheres, cuboids and icosahedra (leaves that
/// list light records), placed by transforms and complemented at random, `depth`
/// levels deep, with coincident faces now and then (the same leaf on both sides).
fn light_tree(rng: &mut common::Rng, depth: u32, tag: &mut u32) -> Solid {
    *tag += 1;
    let leaf = |rng: &mut common::Rng, tag: u32| -> Solid {
        let c = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        match (rng.unit() * 3.0) as u32 {
            0 => Solid::leaf(Shape::Sphere(Sphere::new(c, rng.range(0.4, 1.2))), tag),
            1 => Solid::leaf(
                Shape::Cuboid(rt_geom::Cuboid::from_corners(
                    c - DVec3::splat(rng.range(0.3, 1.0)),
                    c + DVec3::new(
                        rng.range(0.3, 1.0),
                        rng.range(0.3, 1.0),
                        rng.range(0.3, 1.0),
                    ),
                )),
                tag,
            ),
            _ => Solid::Mesh(std::sync::Arc::new(
                rt_geom::mesh::polyhedra::icosahedron(c, rng.range(0.5, 1.2))
                    .unwrap()
                    .with_tag(tag)
                    .build()
                    .unwrap(),
            )),
        }
    };
    let mut solid = if depth == 0 {
        leaf(rng, *tag)
    } else {
        let op =
            [SetOp::Union, SetOp::Intersection, SetOp::Difference][(rng.unit() * 3.0) as usize % 3];
        let a = light_tree(rng, depth - 1, tag);
        let b = if rng.unit() < 0.1 {
            a.clone()
        } else {
            light_tree(rng, depth - 1, tag)
        };
        Solid::csg(op, a, b)
    };
    if rng.unit() < 0.3 {
        let turn =
            rt_geom::Transform::rotate_about(DVec3::ZERO, rng.direction(), rng.range(0.0, 360.0))
                .unwrap();
        solid = solid.transformed(turn);
    }
    if rng.unit() < 0.15 {
        solid = solid.complement();
    }
    solid
}

/// The walk over light crossing records gives the walk over full hit records' answer
/// bit for bit: every crossing's record, the first, the count and any-hit, over
/// whole rays and ranges cut at random.
#[test]
fn light_records_give_the_full_records_answers() {
    let mut rng = common::Rng(0x11_6417);
    let mut scratch = Vec::new();
    let (mut trees, mut crossings) = (0, 0);
    for _ in 0..500 {
        let mut tag = 0;
        let depth = 1 + (rng.unit() * 4.0) as u32;
        let solid = light_tree(&mut rng, depth, &mut tag);
        let Some(csg) = (match &solid {
            Solid::Csg(csg) => Some(csg.clone()),
            _ => None,
        }) else {
            continue;
        };
        assert!(solid.light_depth().is_some(), "{solid:?}");
        trees += 1;
        for _ in 0..200 {
            let origin = 5.0 * rng.direction();
            let aim = DVec3::new(
                rng.range(-1.5, 1.5),
                rng.range(-1.5, 1.5),
                rng.range(-1.5, 1.5),
            );
            let ray = Ray::new(origin, aim - origin);
            let (t_min, t_max) = if rng.unit() < 0.5 {
                (0.0, f64::INFINITY)
            } else {
                let a = rng.range(0.0, 1.5);
                (a, a + rng.range(0.0, 1.5))
            };
            let mut full = Vec::new();
            csg.append_full_hits(&ray, t_min, t_max, &mut full);
            let mut light = Vec::new();
            csg.append_hits(&ray, t_min, t_max, &mut light);
            assert_eq!(light, full, "{solid:?} {ray:?}");
            assert_eq!(
                csg.first_hit(&ray, t_min, t_max, &mut scratch),
                full.first().copied()
            );
            assert_eq!(csg.count_hits(&ray, t_min, t_max, &mut scratch), full.len());
            assert_eq!(
                csg.any_hit(&ray, t_min, t_max, &mut scratch),
                !full.is_empty()
            );
            assert!(scratch.is_empty());
            crossings += full.len();
        }
    }
    assert!(
        trees > 250 && crossings > 20_000,
        "{trees} trees, {crossings} crossings"
    );
}

/// Trees with a leaf that has no light records (a torus) walk full records, and say
/// so.
#[test]
fn other_leaves_walk_full_records() {
    let torus = Solid::leaf(Shape::Torus(rt_geom::Torus::new(1.0, 0.3)), 0);
    let bite = Solid::csg(SetOp::Difference, torus, ball([1.0, 0.0, 0.0], 0.5, 1));
    assert_eq!(bite.light_depth(), None);
    let lens = Solid::csg(
        SetOp::Intersection,
        ball([-0.5, 0.0, 0.0], 1.0, 0),
        ball([0.5, 0.0, 0.0], 1.0, 1),
    );
    assert_eq!(lens.light_depth(), Some(1));
}
