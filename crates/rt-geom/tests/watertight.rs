//! Watertightness: rays from inside closed meshes never escape, even when aimed exactly
//! at vertices and along edges, and cross the surface exactly once on the way out.
//!
//! One million rays in all (the default; about a second in the test profile), spread
//! over a 20,480-triangle icosphere and the five regular polyhedra, each polyhedron
//! traced both by its face planes (the default for small convex meshes) and through
//! its BVH with the watertight triangle test. Set `RT_SLOW_TESTS=1` to trace ten
//! times as many.

use crate::common;
use rt_geom::mesh::polyhedra;

use common::{Rng, rebuilt};
use rt_geom::Mesh;
use rt_math::{DVec3, Ray};

/// The total number of rays of this file.
fn total_rays() -> usize {
    if std::env::var_os("RT_SLOW_TESTS").is_some() {
        10_000_000
    } else {
        1_000_000
    }
}

/// A closed convex mesh with a ball around `center` of `inner` radius inside it.
struct Case {
    name: String,
    mesh: Mesh,
    center: DVec3,
    inner: f64,
}

fn cases() -> Vec<Case> {
    let c = DVec3::new(0.3, -1.7, 2.5);
    let s = 1.3;
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let build = |b: Result<rt_geom::MeshBuilder, rt_geom::MeshError>| b.unwrap().build().unwrap();
    let cases = vec![
        Case {
            name: "icosphere".into(),
            mesh: build(polyhedra::icosphere(c, 2.0, 5)),
            center: c,
            inner: 1.99,
        },
        Case {
            name: "tetrahedron".into(),
            mesh: build(polyhedra::tetrahedron(c, s)),
            center: c,
            inner: 0.99 * s / 3f64.sqrt(),
        },
        Case {
            // Integer coordinates: rays from dyadic points meet edges and vertices
            // exactly.
            name: "cube".into(),
            mesh: build(polyhedra::cube(DVec3::ZERO, 1.0)),
            center: DVec3::ZERO,
            inner: 0.99,
        },
        Case {
            name: "octahedron".into(),
            mesh: build(polyhedra::octahedron(c, s)),
            center: c,
            inner: 0.99 * s / 3f64.sqrt(),
        },
        Case {
            name: "icosahedron".into(),
            mesh: build(polyhedra::icosahedron(c, s)),
            center: c,
            inner: 0.99 * s * phi * phi / 3f64.sqrt(),
        },
        Case {
            name: "dodecahedron".into(),
            mesh: build(polyhedra::dodecahedron(c, s)),
            center: c,
            inner: 0.99 * s * phi / (3.0 - phi).sqrt(),
        },
    ];
    // Each polyhedron again, through its BVH and triangles.
    let mut all = Vec::new();
    for case in cases {
        if case.mesh.convex_planes().is_some() {
            let mesh = rebuilt(&case.mesh, |p| p, false);
            assert!(mesh.convex_planes().is_none());
            all.push(Case {
                name: format!("{} (BVH)", case.name),
                mesh,
                center: case.center,
                inner: case.inner,
            });
        }
        all.push(case);
    }
    all
}

/// The aim of a ray: a random direction, a vertex, a point on an edge.
#[derive(Clone, Copy, Debug)]
enum Aim {
    Random,
    Vertex,
    Edge,
}

/// Traces `n` rays of each aim from random points inside `case`; returns how many
/// escaped (no hit, or a first hit that enters), with a few examples.
fn shoot(case: &Case, n: usize, rng: &mut Rng, hits: &mut Vec<rt_geom::Hit>) -> Vec<String> {
    let mesh = &case.mesh;
    let mut failures = Vec::new();
    for k in 0..n {
        let aim = [Aim::Random, Aim::Vertex, Aim::Edge][k % 3];
        let origin = if k % 7 == 0 && case.name.starts_with("cube") {
            // Dyadic origins: exact ray directions to the cube's integer vertices.
            DVec3::new(
                (rng.range(-0.9, 0.9) * 64.0).round() / 64.0,
                (rng.range(-0.9, 0.9) * 64.0).round() / 64.0,
                (rng.range(-0.9, 0.9) * 64.0).round() / 64.0,
            )
        } else {
            rng.in_ball(case.center, case.inner)
        };
        let (dir, expect_t) = match aim {
            Aim::Random => (rng.direction(), None),
            Aim::Vertex => {
                let p = mesh.points()[(rng.next_u64() % mesh.points().len() as u64) as usize];
                (p - origin, Some(1.0))
            }
            Aim::Edge => {
                let t = mesh.triangle((rng.next_u64() % mesh.triangle_count() as u64) as usize);
                let (a, b) = (mesh.points()[t[0]], mesh.points()[t[1]]);
                let u = if k % 2 == 0 { 0.5 } else { rng.unit() };
                (a + u * (b - a) - origin, Some(1.0))
            }
        };
        let ray = Ray::new(origin, dir);
        let hit = mesh.closest_hit(&ray, 0.0, f64::INFINITY);
        let ok = match hit {
            None => false,
            Some(h) => {
                !h.entering
                    // A convex mesh: the first hit is the aimed-at point (a point
                    // on a polygon's diagonal is on the surface too).
                    && expect_t.is_none_or(|t| (h.t - t).abs() < 1e-9)
            }
        };
        let shadowed = mesh.any_hit(&ray, 0.0, f64::INFINITY);
        // Every fourth ray also counts all crossings: exactly one, leaving.
        let once = k % 4 != 0 || {
            hits.clear();
            mesh.append_hits(&ray, 0.0, f64::INFINITY, hits);
            hits.len() == 1 && !hits[0].entering
        };
        if !(ok && shadowed && once) && failures.len() < 5 {
            failures.push(format!(
                "{}: {aim:?} ray {ray:?}: closest {hit:?}, any {shadowed}, all {hits:?}",
                case.name
            ));
        }
    }
    failures
}

#[test]
fn no_ray_escapes_a_closed_mesh() {
    let cases = cases();
    let total = total_rays();
    // Half the rays for the icosphere, the rest shared by the polyhedra.
    let mut rng = Rng(0x5eed_0001);
    let mut hits = Vec::new();
    let mut failures = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        assert!(case.mesh.is_closed(), "{}", case.name);
        let n = if i == 0 {
            total / 2
        } else {
            total / 2 / (cases.len() - 1)
        };
        failures.extend(shoot(case, n, &mut rng, &mut hits));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn rays_along_edges_and_through_vertices_of_the_unit_cube() {
    // Exact cases, all in integers: from the centre through every vertex and every
    // edge midpoint; from outside, along edge lines and face planes (grazing).
    // By the face planes and through the BVH alike.
    for planes in [true, false] {
        let cube = polyhedra::cube(DVec3::ZERO, 1.0)
            .unwrap()
            .with_convex_planes(planes)
            .build()
            .unwrap();
        assert_eq!(cube.convex_planes(), planes.then_some(6));
        let mut hits = Vec::new();
        for x in [-1.0, 0.0, 1.0] {
            for y in [-1.0, 0.0, 1.0] {
                for z in [-1.0, 0.0, 1.0] {
                    let dir = DVec3::new(x, y, z);
                    if dir == DVec3::ZERO {
                        continue;
                    }
                    let ray = Ray::new(DVec3::ZERO, dir);
                    let hit = cube.closest_hit(&ray, 0.0, f64::INFINITY).unwrap();
                    assert!(!hit.entering && hit.t == 1.0, "{dir}: {hit:?}");
                    hits.clear();
                    cube.append_hits(&ray, 0.0, f64::INFINITY, &mut hits);
                    assert_eq!(hits.len(), 1, "{dir}: {hits:?}");
                    // From outside through the same point and on: in and out once each.
                    let ray = Ray::new(-3.0 * dir, dir);
                    hits.clear();
                    cube.append_hits(&ray, 0.0, f64::INFINITY, &mut hits);
                    let senses: Vec<bool> = hits.iter().map(|h| h.entering).collect();
                    assert_eq!(senses, [true, false], "{dir}: {hits:?}");
                }
            }
        }
        // Along an edge line and within a face plane: the ray touches the surface along a
        // segment, which counts as no crossing (or as an entry and an exit).
        for (origin, dir) in [
            (DVec3::new(-3.0, 1.0, 1.0), DVec3::X),
            (DVec3::new(-3.0, 1.0, 0.25), DVec3::X),
            (DVec3::new(-3.0, -1.0, -3.0), DVec3::new(1.0, 0.0, 1.0)),
            (DVec3::new(1.0, 1.0, -5.0), DVec3::Z),
        ] {
            hits.clear();
            cube.append_hits(&Ray::new(origin, dir), 0.0, f64::INFINITY, &mut hits);
            let net: i32 = hits.iter().map(|h| if h.entering { 1 } else { -1 }).sum();
            assert_eq!(net, 0, "{origin} {dir}: {hits:?}");
        }
    }
}
