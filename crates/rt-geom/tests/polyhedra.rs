//! The regular polyhedra: shape (counts, equal edges, outward faces, closed, Euler),
//! containment against the analytic half-space test, grazing crossing counts, and the
//! solid property checks (see `common`) under random transforms, alone and in CSG.

use crate::common;

use common::{Rng, Spec, check_solid, local_ray, rebuilt, transform};
use proptest::prelude::*;
use rt_geom::mesh::{Crossings, polyhedra};
use rt_geom::{Mesh, MeshBuilder, MeshError, SetOp, Shape, Solid, Sphere};
use rt_math::DVec3;
use std::collections::{BTreeSet, HashMap};
use std::sync::Arc;

const PHI: f64 = 1.618_033_988_749_895;

type Make = fn(DVec3, f64) -> Result<MeshBuilder, MeshError>;

/// A polyhedron: its builder, counts, and edge length for scale `s`.
struct Kind {
    name: &'static str,
    make: Make,
    points: usize,
    edges: usize,
    faces: usize,
    edge: fn(f64) -> f64,
}

fn kinds() -> [Kind; 5] {
    let kind = |name, make, points, edges, faces, edge| Kind {
        name,
        make,
        points,
        edges,
        faces,
        edge,
    };
    [
        kind("tetrahedron", polyhedra::tetrahedron, 4, 6, 4, |s| {
            2.0 * 2f64.sqrt() * s
        }),
        kind("cube", polyhedra::cube, 8, 12, 6, |s| 2.0 * s),
        kind("octahedron", polyhedra::octahedron, 6, 12, 8, |s| {
            2f64.sqrt() * s
        }),
        kind("icosahedron", polyhedra::icosahedron, 12, 30, 20, |s| {
            2.0 * s
        }),
        kind("dodecahedron", polyhedra::dodecahedron, 20, 30, 12, |s| {
            2.0 * s / PHI
        }),
    ]
}

/// The faces of a built mesh as point-index polygons' edge sets and planes: for each
/// face, its outward unit normal and a point on it.
struct Faces {
    /// Undirected polygon edges (triangle edges between two different faces).
    edges: BTreeSet<(usize, usize)>,
    /// Per face: the sum of its triangles' normals, and its points.
    planes: Vec<(DVec3, Vec<usize>)>,
}

fn faces(mesh: &Mesh) -> Faces {
    let mut face_of_edge = HashMap::new();
    for i in 0..mesh.triangle_count() {
        let t = mesh.triangle(i);
        for k in 0..3 {
            face_of_edge.insert((t[k], t[(k + 1) % 3]), mesh.triangle_face(i));
        }
    }
    let mut edges = BTreeSet::new();
    for (&(a, b), &f) in &face_of_edge {
        let g = face_of_edge[&(b, a)];
        if f != g {
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let mut planes = vec![(DVec3::ZERO, Vec::new()); mesh.face_count()];
    for i in 0..mesh.triangle_count() {
        let [a, b, c] = mesh.triangle(i).map(|p| mesh.points()[p]);
        let plane = &mut planes[mesh.triangle_face(i)];
        plane.0 += (b - a).cross(c - a);
        for p in mesh.triangle(i) {
            if !plane.1.contains(&p) {
                plane.1.push(p);
            }
        }
    }
    for plane in &mut planes {
        plane.0 = plane.0.normalize();
    }
    Faces { edges, planes }
}

/// The largest signed distance of `p` beyond a face plane: the analytic test of a
/// convex polyhedron (negative inside, zero on the surface).
fn plane_distance(mesh: &Mesh, faces: &Faces, p: DVec3) -> f64 {
    faces
        .planes
        .iter()
        .map(|(n, points)| n.dot(p - mesh.points()[points[0]]))
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn counts_equal_edges_outward_faces_closed_euler() {
    for center in [DVec3::ZERO, DVec3::new(2.0, 0.0, -50.0)] {
        for s in [1.0, 0.37, 12.5] {
            for Kind {
                name,
                make,
                points: v,
                edges: e,
                faces: f,
                edge,
            } in kinds()
            {
                let mesh = make(center, s).unwrap().build().unwrap();
                let faces = faces(&mesh);
                assert_eq!(mesh.points().len(), v, "{name}");
                assert_eq!(faces.edges.len(), e, "{name}");
                assert_eq!(mesh.face_count(), f, "{name}");
                assert_eq!(v as i64 - e as i64 + f as i64, 2, "{name}: Euler");
                assert!(mesh.is_closed(), "{name}");
                let expected = edge(s);
                for &(a, b) in &faces.edges {
                    let l = (mesh.points()[a] - mesh.points()[b]).length();
                    assert!((l - expected).abs() <= 1e-12 * expected, "{name}: edge {l}");
                }
                for (n, points) in &faces.planes {
                    let centroid = points.iter().map(|&p| mesh.points()[p]).sum::<DVec3>()
                        / points.len() as f64;
                    assert!(n.dot(centroid - center) > 0.0, "{name}: inward face");
                    for &p in points {
                        let off = n.dot(mesh.points()[p] - centroid);
                        assert!(off.abs() <= 1e-12 * s, "{name}: face not planar");
                    }
                }
                for i in 0..mesh.triangle_count() {
                    let [a, b, c] = mesh.triangle(i).map(|p| mesh.points()[p]);
                    let n = (b - a).cross(c - a);
                    assert!(
                        n.dot((a + b + c) / 3.0 - center) > 0.0,
                        "{name}: triangle {i}"
                    );
                }
            }
        }
    }
    assert_eq!(
        polyhedra::cube(DVec3::ZERO, -1.0).unwrap_err(),
        MeshError::InvalidScale { scale: -1.0 }
    );
    assert!(polyhedra::icosahedron(DVec3::ZERO, f64::NAN).is_err());
    assert!(polyhedra::dodecahedron(DVec3::new(f64::INFINITY, 0.0, 0.0), 1.0).is_err());
}

/// Points inside, outside, on and near faces, edges and vertices, and on the planes
/// of faces beyond the polyhedron, against the half-space test.
#[test]
fn contains_matches_the_face_planes() {
    let mut seed = 0x1234_5678_u64;
    let mut unit = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let center = DVec3::new(0.5, -0.25, 3.0);
    for Kind { name, make, .. } in kinds() {
        let mesh = make(center, 1.0).unwrap().build().unwrap();
        let faces = faces(&mesh);
        let mut checked = 0;
        for k in 0..20_000 {
            let p = match k % 4 {
                // Anywhere around.
                0 => center + 4.0 * DVec3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5),
                // On a face's plane, inside or beyond the face.
                1 | 2 => {
                    let (n, points) = &faces.planes[k % faces.planes.len()];
                    let a = mesh.points()[points[0]];
                    let u = n.any_orthonormal_vector();
                    let v = n.cross(u);
                    let r = if k % 4 == 1 { 0.5 } else { 3.0 };
                    a + r * (unit() - 0.5) * u + r * (unit() - 0.5) * v
                }
                // On the line of an edge, within it or beyond its ends.
                _ => {
                    let (a, b) = *faces.edges.iter().nth(k % faces.edges.len()).unwrap();
                    let (a, b) = (mesh.points()[a], mesh.points()[b]);
                    a + (3.0 * unit() - 1.0) * (b - a)
                }
            };
            let d = plane_distance(&mesh, &faces, p);
            let inside = mesh.contains(p);
            // On the surface up to rounding: inside. Within the mesh's tolerance
            // (1e-12 of its size): either.
            if d.abs() <= 1e-14 {
                assert!(inside, "{name}: {p} on the surface (d = {d})");
            } else if d.abs() > 1e-10 {
                assert_eq!(inside, d < 0.0, "{name}: {p} at signed distance {d}");
                checked += 1;
            }
        }
        assert!(checked > 10_000, "{name}: {checked}");
    }
}

/// Crossing counts along rays that pass exactly through vertices, along edges and
/// within face planes still give the winding number.
#[test]
fn grazing_crossing_counts() {
    // Integer coordinates make every aim exact.
    for Kind { name, make, .. } in kinds().into_iter().take(3) {
        let mesh = make(DVec3::ZERO, 1.0).unwrap().build().unwrap();
        let faces = faces(&mesh);
        let points = mesh.points().to_vec();
        let mut origins = vec![DVec3::ZERO, DVec3::new(0.25, 0.125, -0.0625)];
        for p in &points {
            origins.push(3.0 * *p);
            origins.push(0.5 * *p);
            origins.push(*p + DVec3::new(1.0, 0.0, 0.0));
        }
        for &(a, b) in &faces.edges {
            origins.push(2.0 * points[b] - points[a]); // on the edge's line, beyond
        }
        for &origin in &origins {
            let d = plane_distance(&mesh, &faces, origin);
            let mut targets: Vec<DVec3> = points.clone();
            for &(a, b) in &faces.edges {
                targets.push(0.5 * (points[a] + points[b]));
            }
            for target in targets {
                let dir = target - origin;
                if dir == DVec3::ZERO {
                    continue;
                }
                let count = mesh.crossing_number(origin, dir);
                if d == 0.0 {
                    assert_eq!(count, Crossings::OnSurface, "{name}: {origin}");
                } else {
                    let expected = Crossings::Count(i32::from(d < 0.0));
                    assert_eq!(count, expected, "{name}: {origin} towards {target}");
                }
            }
        }
    }
}

/// A polyhedron as a solid, with its face planes as (outward normal, point) pairs.
fn with_planes(mesh: Mesh) -> (Solid, Vec<(DVec3, DVec3)>) {
    let faces = faces(&mesh);
    let planes = faces
        .planes
        .iter()
        .map(|(n, points)| (*n, mesh.points()[points[0]]))
        .collect();
    (Solid::Mesh(Arc::new(mesh)), planes)
}

/// The largest signed distance beyond the planes, at least `floor`.
fn beyond(planes: &[(DVec3, DVec3)], p: DVec3, floor: f64) -> f64 {
    planes
        .iter()
        .map(|(n, a)| n.dot(p - *a))
        .fold(floor, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn icosahedron_properties(t in transform(), ray in local_ray(1.9)) {
        let mesh = polyhedra::icosahedron(DVec3::ZERO, 1.0).unwrap().with_tag(4).build().unwrap();
        let (solid, planes) = with_planes(mesh);
        let implicit = |p: DVec3| beyond(&planes, p, f64::NEG_INFINITY);
        let spec = Spec { solid, implicit: &implicit, size: (1.0 + PHI * PHI).sqrt(), thin: false };
        check_solid(&spec, &t, &ray)?;
    }

    /// The original's "overlap" object: a dodecahedron intersected with a sphere.
    #[test]
    fn dodecahedron_sphere_intersection_properties(t in transform(), ray in local_ray(1.8)) {
        let mesh = polyhedra::dodecahedron(DVec3::ZERO, 1.0).unwrap().build().unwrap();
        let (dodecahedron, planes) = with_planes(mesh);
        let implicit = |p: DVec3| beyond(&planes, p, p.length() - 1.8);
        let ball = Solid::leaf(Shape::Sphere(Sphere::new(DVec3::ZERO, 1.8)), 1);
        let solid = Solid::csg(SetOp::Intersection, dodecahedron, ball);
        let spec = Spec { solid, implicit: &implicit, size: 3f64.sqrt(), thin: false };
        check_solid(&spec, &t, &ray)?;
    }
}

/// Small convex meshes are traced by their face planes; the answers are those of the
/// BVH with the watertight triangle test: the same `t` (to 1e-12 relative), sense, and
/// face plane (or, at an edge, a plane through the same point), the same shadow-ray and
/// containment answers, the same crossings for set operators. Checked on the five
/// polyhedra and an affinely squashed dodecahedron, over random rays from outside and
/// inside; non-convex and many-faced meshes keep their BVH.
#[test]
fn face_planes_answer_as_the_bvh_does() {
    let mut rng = Rng(0xface);
    let squash = |p: DVec3| DVec3::new(1.7 * p.x + 0.3 * p.y, 0.6 * p.y, 1.1 * p.z - 0.2 * p.x);
    let mut meshes: Vec<(String, Mesh)> = kinds()
        .iter()
        .map(|k| {
            (
                k.name.to_string(),
                (k.make)(DVec3::new(0.5, -0.25, 2.0), 1.3)
                    .unwrap()
                    .build()
                    .unwrap(),
            )
        })
        .collect();
    let dodeca = polyhedra::dodecahedron(DVec3::ZERO, 1.0)
        .unwrap()
        .build()
        .unwrap();
    meshes.push((
        "squashed dodecahedron".into(),
        rebuilt(&dodeca, squash, true),
    ));
    let expected_planes = [4, 6, 8, 20, 12, 12];
    let mut hits_a = Vec::new();
    let mut hits_b = Vec::new();
    for ((name, planes), want) in meshes.iter().zip(expected_planes) {
        assert_eq!(planes.convex_planes(), Some(want), "{name}");
        let bvh = rebuilt(planes, |p| p, false);
        assert_eq!(bvh.convex_planes(), None);
        let b = planes.bounds();
        let (centre, size) = (b.center(), (b.max - b.min).max_element());
        let mut edge_ties = 0;
        for k in 0..20_000 {
            let origin = if k % 3 == 0 {
                centre + 0.2 * size * rng.direction() * rng.range(0.0, 1.0)
            } else {
                centre + 2.0 * size * rng.direction()
            };
            let aim = centre + 0.6 * size * rng.direction() * rng.range(0.0, 1.0);
            let ray = rt_math::Ray::new(origin, aim - origin);
            let t_max = if k % 5 == 0 {
                rng.range(0.0, 2.0)
            } else {
                f64::INFINITY
            };
            let (a, e) = (
                planes.closest_hit(&ray, 0.0, t_max),
                bvh.closest_hit(&ray, 0.0, t_max),
            );
            match (a, e) {
                (None, None) => {}
                (Some(a), Some(e)) => {
                    assert!(
                        (a.t - e.t).abs() <= 1e-12 * e.t.abs().max(1.0),
                        "{name} {ray:?}: {a:?} {e:?}"
                    );
                    assert_eq!(a.entering, e.entering, "{name} {ray:?}");
                    assert_eq!(a.tag, e.tag);
                    if (a.normal - e.normal).length() > 1e-12 {
                        // Two faces meet here: the point lies on the BVH face's plane.
                        let off = e.normal.dot(a.point - e.point).abs();
                        assert!(off <= 1e-12 * size, "{name} {ray:?}: {a:?} {e:?}");
                        edge_ties += 1;
                    }
                }
                _ => panic!("{name} {ray:?}: planes {a:?}, BVH {e:?}"),
            }
            assert_eq!(
                planes.any_hit(&ray, 0.0, t_max),
                bvh.any_hit(&ray, 0.0, t_max),
                "{name} {ray:?}"
            );
            hits_a.clear();
            hits_b.clear();
            planes.append_hits(&ray, 0.0, t_max, &mut hits_a);
            bvh.append_hits(&ray, 0.0, t_max, &mut hits_b);
            let senses = |h: &[rt_geom::Hit]| h.iter().map(|h| h.entering).collect::<Vec<_>>();
            assert_eq!(senses(&hits_a), senses(&hits_b), "{name} {ray:?}");
            for (a, e) in hits_a.iter().zip(&hits_b) {
                assert!(
                    (a.t - e.t).abs() <= 1e-12 * e.t.abs().max(1.0),
                    "{name} {ray:?}"
                );
            }
            let p = centre + 0.7 * size * rng.direction() * rng.range(0.0, 1.0);
            assert_eq!(planes.contains(p), bvh.contains(p), "{name} {p}");
        }
        assert!(edge_ties < 20, "{name}: {edge_ties} hits on edges");
    }
    // A corner pushed in to the centre makes a closed mesh non-convex; many faces
    // make the planes slower.
    let dented = rebuilt(
        &(kinds()[1].make)(DVec3::ZERO, 1.0)
            .unwrap()
            .build()
            .unwrap(),
        |p| {
            if p == DVec3::ONE { DVec3::ZERO } else { p }
        },
        true,
    );
    assert!(dented.is_closed());
    assert_eq!(dented.convex_planes(), None);
    let ball = polyhedra::icosphere(DVec3::ZERO, 1.0, 1)
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(ball.convex_planes(), None, "80 faces");
}
