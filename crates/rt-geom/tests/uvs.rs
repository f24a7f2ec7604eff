//! Mesh texture coordinates: the builder's checks, storage through the BVH order and
//! the compact layout, interpolation, and [`Aggregate::surface_uv`] on placed meshes,
//! also inside groups.

use crate::common;

use common::Rng;
use rt_geom::mesh::polyhedra;
use rt_geom::{Aggregate, Mesh, MeshBuilder, MeshError, Shape, Solid, Sphere, Transform};
use rt_math::{DVec2, DVec3, Ray};
use std::sync::Arc;

/// A grid of `n x n` quads over the unit square of the xy plane, each corner's
/// texture coordinates an affine function of its position, `uv = (2x + 0.5, 3y -
/// x)`, so interpolation over any triangle must give the same function anywhere.
fn grid(n: usize, compact: bool) -> Mesh {
    let mut b = MeshBuilder::new();
    if compact {
        b = b.compact();
    }
    let at = |i: usize, j: usize| DVec3::new(i as f64 / n as f64, j as f64 / n as f64, 0.0);
    for j in 0..=n {
        for i in 0..=n {
            b.add_point(j * (n + 1) + i, at(i, j)).unwrap();
        }
    }
    for j in 0..n {
        for i in 0..n {
            let k = j * (n + 1) + i;
            let corners = [k, k + 1, k + n + 2, k + n + 1];
            let uvs = corners.map(|c| affine_uv(at(c % (n + 1), c / (n + 1))));
            b.add_face_with_uvs(&corners, &uvs, None).unwrap();
        }
    }
    b.build().unwrap()
}

fn affine_uv(p: DVec3) -> DVec2 {
    DVec2::new(2.0 * p.x + 0.5, 3.0 * p.y - p.x)
}

#[test]
fn interpolation_reproduces_an_affine_map_in_both_layouts() {
    for compact in [false, true] {
        let mesh = grid(8, compact);
        assert!(mesh.has_uvs());
        assert_eq!(mesh.convex_planes(), None);
        let mut rng = Rng(7);
        for _ in 0..2000 {
            let origin = DVec3::new(rng.range(0.05, 0.95), rng.range(0.05, 0.95), 2.0);
            let ray = Ray::new(origin, DVec3::new(0.01, -0.02, -1.0));
            let hit = mesh
                .closest_hit(&ray, 0.0, f64::INFINITY)
                .expect("the grid");
            let uv = mesh.uv_at(hit.prim as usize, hit.local).unwrap();
            let expected = affine_uv(hit.local);
            assert!((uv - expected).length() < 1e-12, "{uv} vs {expected}");
        }
    }
}

#[test]
fn corners_keep_their_own_coordinates_after_reordering() {
    let mesh = grid(5, false);
    for i in 0..mesh.triangle_count() {
        let uvs = mesh.triangle_uvs(i).unwrap();
        for (k, p) in mesh.triangle(i).into_iter().enumerate() {
            let at_corner = mesh.uv_at(i, mesh.points()[p]).unwrap();
            assert!((uvs[k] - affine_uv(mesh.points()[p])).length() < 1e-15);
            assert!((at_corner - uvs[k]).length() < 1e-12);
        }
    }
}

#[test]
fn a_seam_gives_one_point_two_coordinates() {
    // Two triangles share the edge 1-2, whose corners have different coordinates
    // in each: the map is per corner, the points are not split.
    let mut b = MeshBuilder::new();
    for (i, p) in [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)]
        .into_iter()
        .enumerate()
    {
        b.add_point(i, p).unwrap();
    }
    let left = [DVec2::ZERO, DVec2::X, DVec2::Y];
    let right = [DVec2::new(0.5, 0.5), DVec2::new(0.9, 0.9), DVec2::ONE];
    b.add_face_with_uvs(&[0, 1, 2], &left, None).unwrap();
    b.add_face_with_uvs(&[1, 3, 2], &right, None).unwrap();
    let mesh = b.build().unwrap();
    assert_eq!(mesh.points().len(), 4);
    let face = |f: usize| (0..2).find(|&i| mesh.triangle_face(i) == f).unwrap();
    let edge_mid = DVec3::new(0.5, 0.5, 0.0);
    let from_left = mesh.uv_at(face(0), edge_mid).unwrap();
    let from_right = mesh.uv_at(face(1), edge_mid).unwrap();
    assert!((from_left - DVec2::new(0.5, 0.5)).length() < 1e-12);
    assert!((from_right - DVec2::new(0.75, 0.75)).length() < 1e-12);
}

#[test]
fn the_builder_checks_texture_coordinates() {
    let start = || {
        let mut b = MeshBuilder::new();
        for (i, p) in [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z]
            .into_iter()
            .enumerate()
        {
            b.add_point(i, p).unwrap();
        }
        b
    };
    let mut b = start();
    assert_eq!(
        b.add_face_with_uvs(&[0, 1, 2], &[DVec2::ZERO; 2], None),
        Err(MeshError::UvCount {
            face: 0,
            points: 3,
            uvs: 2
        })
    );
    assert_eq!(
        b.add_face_with_uvs(&[0, 1, 2], &[DVec2::ZERO, DVec2::NAN, DVec2::ONE], None),
        Err(MeshError::NonFiniteUv { face: 0 })
    );
    // Rejected faces left nothing behind: this one is face 0.
    assert_eq!(
        b.add_face_with_uvs(&[0, 1, 2], &[DVec2::ZERO; 3], None),
        Ok(0)
    );
    b.add_face(&[0, 3, 1], None).unwrap();
    assert_eq!(b.build().unwrap_err(), MeshError::MissingUvs { face: 1 });
    // The other way round: the first face has none.
    let mut b = start();
    b.add_face(&[0, 3, 1], None).unwrap();
    b.add_face_with_uvs(&[0, 1, 2], &[DVec2::ZERO; 3], None)
        .unwrap();
    assert_eq!(b.build().unwrap_err(), MeshError::MissingUvs { face: 0 });
    // A mesh without any has none, and no lookups.
    let mut b = start();
    b.add_face(&[0, 1, 2], None).unwrap();
    let mesh = b.build().unwrap();
    assert!(!mesh.has_uvs());
    assert_eq!(mesh.uv_at(0, DVec3::ZERO), None);
    assert_eq!(mesh.triangle_uvs(0), None);
}

#[test]
fn a_polygon_fans_its_coordinates_with_its_points() {
    let mut b = MeshBuilder::new();
    let square = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
    for (i, p) in square.into_iter().enumerate() {
        b.add_point(i, p).unwrap();
    }
    let uvs = square.map(affine_uv);
    b.add_face_with_uvs(&[0, 1, 2, 3], &uvs, None).unwrap();
    let mesh = b.build().unwrap();
    assert_eq!(mesh.triangle_count(), 2);
    for i in 0..2 {
        let p = DVec3::new(0.3, 0.6, 0.0);
        // Both fan triangles span the plane's affine map, inside or out.
        assert!((mesh.uv_at(i, p).unwrap() - affine_uv(p)).length() < 1e-12);
    }
}

#[test]
fn closed_meshes_with_coordinates_keep_their_bvh() {
    // Face planes cannot tell the triangles of one face apart, which interpolation
    // needs.
    let cube = polyhedra::cube(DVec3::ZERO, 1.0).unwrap().build().unwrap();
    assert!(cube.convex_planes().is_some());
    let mut b = MeshBuilder::new();
    for (i, &p) in cube.points().iter().enumerate() {
        b.add_point(i, p).unwrap();
    }
    for t in 0..cube.triangle_count() {
        let corners = cube.triangle(t);
        let uvs = corners.map(|p| DVec2::new(cube.points()[p].x, cube.points()[p].y));
        b.add_face_with_uvs(&corners, &uvs, None).unwrap();
    }
    let textured = b.build().unwrap();
    assert!(textured.is_closed());
    assert_eq!(textured.convex_planes(), None);
}

#[test]
fn aggregates_find_coordinates_on_meshes_anywhere() {
    let mesh = Arc::new(grid(4, false));
    let turn = Transform::rotate_about(DVec3::new(0.5, 0.5, 0.0), DVec3::new(1.0, 2.0, 0.5), 35.0)
        .unwrap()
        .then(&Transform::translate(DVec3::new(0.0, 0.0, -5.0)));
    let ball = Solid::leaf(
        Shape::Sphere(Sphere::new(DVec3::new(3.0, 0.0, -5.0), 1.0)),
        0,
    );
    // A mesh without coordinates first, far out of view, so the grid is mesh 1.
    let bare = {
        let mut b = MeshBuilder::new();
        for (i, p) in [DVec3::ZERO, DVec3::X, DVec3::Y].into_iter().enumerate() {
            b.add_point(i, p).unwrap();
        }
        b.add_triangle([0, 1, 2]).unwrap();
        Solid::Mesh(Arc::new(b.build().unwrap()))
            .transformed(Transform::translate(DVec3::new(0.0, 100.0, 0.0)))
    };
    let group = Solid::group(vec![bare, Solid::Mesh(Arc::clone(&mesh))])
        .transformed(Transform::translate(DVec3::new(-3.0, 0.0, -5.0)));
    let scene = Aggregate::new(vec![
        Solid::Mesh(Arc::clone(&mesh)).transformed(turn),
        ball,
        group,
    ]);
    let mut scratch = Vec::new();
    let mut hits = [0; 3];
    let mut rng = Rng(11);
    for _ in 0..3000 {
        let target = DVec3::new(rng.range(-4.0, 4.0), rng.range(-1.5, 1.5), -5.0);
        let ray = Ray::new(
            DVec3::new(0.0, 0.0, 1.0),
            target - DVec3::new(0.0, 0.0, 1.0),
        );
        let Some(hit) = scene.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch) else {
            continue;
        };
        hits[hit.solid as usize] += 1;
        let uv = scene.surface_uv(&hit);
        match hit.solid {
            0 => {
                // The turned grid: its own map at the hit's own-space point, which
                // the world point carries back to.
                let local = turn.point_to_object(hit.point);
                assert!((local - hit.local).length() < 1e-9);
                assert!((uv.unwrap() - affine_uv(hit.local)).length() < 1e-12);
            }
            // Not a mesh: none.
            1 => assert_eq!(uv, None),
            // The second mesh of a group: its own coordinates.
            _ => {
                assert_eq!(hit.mesh, 1);
                let local = hit.point - DVec3::new(-3.0, 0.0, -5.0);
                assert!((local - hit.local).length() < 1e-9);
                assert!((uv.unwrap() - affine_uv(hit.local)).length() < 1e-12);
            }
        }
    }
    assert!(hits.iter().all(|&n| n > 50), "{hits:?}");
}

/// Meshes are numbered depth first through set operations, groups, transforms and
/// complements, members and operands without meshes taking no numbers, and
/// [`Solid::mesh`] finds each by its number.
#[test]
fn meshes_are_numbered_depth_first() {
    let tri = |x: f64| {
        let mut b = MeshBuilder::new();
        for (i, p) in [DVec3::ZERO, DVec3::X, DVec3::Z].into_iter().enumerate() {
            b.add_point(i, p + DVec3::new(x, 0.0, 0.0)).unwrap();
        }
        b.add_triangle([0, 1, 2]).unwrap();
        Arc::new(b.build().unwrap())
    };
    let meshes: Vec<Arc<Mesh>> = (0..3).map(|i| tri(f64::from(i))).collect();
    let ball = || Solid::leaf(Shape::Sphere(Sphere::new(DVec3::ZERO, 1.0)), 0);
    let closed = Arc::new(polyhedra::cube(DVec3::ZERO, 1.0).unwrap().build().unwrap());
    let tree = Solid::group(vec![
        ball(),
        Solid::csg(
            rt_geom::SetOp::Union,
            Solid::Mesh(Arc::clone(&closed)).transformed(Transform::translate(DVec3::X)),
            Solid::Mesh(Arc::clone(&closed)).complement(),
        ),
        Solid::group(vec![
            ball(),
            Solid::Mesh(Arc::clone(&meshes[0])),
            ball(),
            Solid::group(vec![Solid::Mesh(Arc::clone(&meshes[1]))]),
        ])
        .transformed(Transform::translate(DVec3::Y)),
        ball(),
        Solid::Mesh(Arc::clone(&meshes[2])),
    ]);
    assert_eq!(tree.mesh_count(), 5);
    let expected: Vec<&Mesh> = vec![&closed, &closed, &meshes[0], &meshes[1], &meshes[2]];
    let mut seen = Vec::new();
    tree.for_each_mesh(&mut |m| seen.push(Arc::as_ptr(m)));
    for (i, want) in expected.iter().enumerate() {
        let found = tree.mesh(i as u32).expect("a mesh");
        assert!(std::ptr::eq(found, *want), "mesh {i}");
        assert!(std::ptr::eq(seen[i], *want), "visit {i}");
    }
    assert!(tree.mesh(5).is_none());
    assert!(ball().mesh(0).is_none());
}
