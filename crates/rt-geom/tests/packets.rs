//! Packets of rays ([`Mesh::closest_triangles`]) give every ray exactly the answer it
//! gets alone ([`Mesh::closest_triangle`]): the same triangle, the same bits of `t`,
//! the same sense. Over coherent bundles (a pinhole camera's rows, many rays through
//! grid vertices and edges), incoherent rays, rays that miss or start inside, ranges
//! that cut hits off, packets of every length from 1 to 8, both memory layouts, a
//! convex polyhedron traced by its planes, and meshes of coincident triangles, whose
//! ties need the lowest-index rule and whose trees overflow the traversal's stack.

use crate::common;

use common::Rng;
use rt_geom::mesh::polyhedra;
use rt_geom::mesh::{PACKET, TriangleHit};
use rt_geom::{Mesh, MeshBuilder};
use rt_math::{DVec3, Ray};

/// A bumpy sheet of `n` x `n` quads in `[-0.5, 0.5]²` around `z = 0`.
fn sheet(n: usize, compact: bool) -> Mesh {
    let mut b = MeshBuilder::new().with_compact(compact);
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f64 / n as f64 - 0.5, j as f64 / n as f64 - 0.5);
            let z = 0.1 * (7.0 * x).sin() * (5.0 * y).cos();
            b.add_point(j * (n + 1) + i, DVec3::new(x, y, z)).unwrap();
        }
    }
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            b.add_quad([a, a + 1, a + n + 2, a + n + 1]).unwrap();
        }
    }
    b.build().unwrap()
}

/// A pinhole camera's rays, row by row, from `eye` towards the sheet: consecutive
/// rays are neighbours, as in a tile. Every third row passes through grid lines.
fn camera(eye: DVec3, w: usize, h: usize) -> Vec<Ray> {
    let mut rays = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let (u, v) = (x as f64 / w as f64 - 0.5, y as f64 / h as f64 - 0.5);
            let target = if y % 3 == 0 {
                DVec3::new((u * 40.0).round() / 40.0, (v * 40.0).round() / 40.0, 0.0)
            } else {
                DVec3::new(1.1 * u, 1.1 * v, 0.0)
            };
            rays.push(Ray::new(eye, target - eye));
        }
    }
    rays
}

/// Rays from all around towards random points of the sheet's box, some from inside.
fn scattered(rng: &mut Rng, n: usize) -> Vec<Ray> {
    (0..n)
        .map(|k| {
            let origin = if k % 5 == 0 {
                DVec3::new(
                    rng.range(-0.5, 0.5),
                    rng.range(-0.5, 0.5),
                    rng.range(-0.1, 0.1),
                )
            } else {
                3.0 * rng.direction()
            };
            let target = DVec3::new(
                rng.range(-0.6, 0.6),
                rng.range(-0.6, 0.6),
                rng.range(-0.1, 0.1),
            );
            Ray::new(origin, target - origin)
        })
        .collect()
}

fn key(hit: Option<TriangleHit>) -> Option<(usize, u64, bool)> {
    hit.map(|h| (h.triangle, h.t.to_bits(), h.entering))
}

/// Traces `rays` in packets of `len` (the last shorter) and one by one, and compares;
/// returns how many rays hit.
fn same_answers(mesh: &Mesh, rays: &[Ray], len: usize, t_min: f64, t_max: f64) -> usize {
    let mut hits = 0;
    for chunk in rays.chunks(len) {
        let mut out = vec![None; chunk.len()];
        mesh.closest_triangles(chunk, t_min, t_max, &mut out);
        for (ray, packet) in chunk.iter().zip(&out) {
            let alone = mesh.closest_triangle(ray, t_min, t_max);
            assert_eq!(
                key(*packet),
                key(alone),
                "{ray:?} in a packet of {}",
                chunk.len()
            );
            hits += usize::from(alone.is_some());
        }
    }
    hits
}

#[test]
fn packets_answer_as_single_rays_on_a_sheet() {
    for compact in [false, true] {
        let mesh = sheet(40, compact);
        assert_eq!(mesh.is_compact(), compact);
        let cam = camera(DVec3::new(0.2, -0.3, 2.0), 96, 64);
        let hits = same_answers(&mesh, &cam, PACKET, 0.0, f64::INFINITY);
        assert!(hits > cam.len() * 3 / 4, "{hits} of {}", cam.len());
        // From below, so that the sheet's folds hide one another, and with ranges
        // that end before, between and after the hits.
        let below = camera(DVec3::new(-0.1, 0.2, -1.5), 64, 48);
        for (t_min, t_max) in [(0.0, 1.4), (0.0, 1.55), (1.45, 1.6), (0.0, f64::INFINITY)] {
            same_answers(&mesh, &below, PACKET, t_min, t_max);
        }
        let mut rng = Rng(0x9ac4_e0f1_d2b3_a596);
        let loose = scattered(&mut rng, 6000);
        for len in 1..=PACKET {
            same_answers(&mesh, &loose, len, 0.0, f64::INFINITY);
        }
    }
}

#[test]
fn rays_that_miss_the_box_or_start_far_away_keep_their_answers() {
    let mesh = sheet(16, true);
    let mut rays = camera(DVec3::new(0.0, 0.0, 3.0), 16, 8);
    // Missing the box, pointing away, and from so far that the packet's frame cannot
    // take the ray (it is then traced alone, by brute force).
    rays[3] = Ray::new(DVec3::new(5.0, 5.0, 5.0), DVec3::X);
    rays[4] = Ray::new(DVec3::new(0.0, 0.0, 3.0), DVec3::Z);
    rays[9] = Ray::new(DVec3::new(0.1, 0.05, 1e17), -DVec3::Z);
    rays[10] = Ray::new(DVec3::new(0.1, 0.05, -1e17), DVec3::Z);
    same_answers(&mesh, &rays, PACKET, 0.0, f64::INFINITY);
    let hit = |k: usize| {
        mesh.closest_triangle(&rays[k], 0.0, f64::INFINITY)
            .is_some()
    };
    assert!(!hit(3) && !hit(4) && hit(9) && hit(10));
    let t_max = vec![f64::INFINITY; rays.len()];
    same_blocking(&mesh, &rays, PACKET, &t_max);
}

#[test]
fn a_convex_polyhedron_answers_as_single_rays() {
    let mesh = polyhedra::dodecahedron(DVec3::new(0.5, -0.2, 0.1), 1.0)
        .unwrap()
        .build()
        .unwrap();
    assert!(mesh.convex_planes().is_some());
    let mut rng = Rng(0x51ed_2701_c0ff_ee00);
    let rays: Vec<Ray> = (0..2000)
        .map(|_| Ray::new(4.0 * rng.direction(), rng.in_ball(DVec3::ZERO, 1.0)))
        .map(|r| Ray::new(r.origin, r.dir - r.origin))
        .collect();
    assert!(same_answers(&mesh, &rays, PACKET, 0.0, f64::INFINITY) > 500);
}

/// `copies` coincident copies of each of two triangles (one behind the other), so
/// that many triangles are hit at exactly the same distance, and the tree, all of
/// whose boxes are equal, is deeper than the traversal's stack.
fn coincident(copies: usize) -> Mesh {
    let mut b = MeshBuilder::new().with_compact(false);
    let points = [
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(-1.0, -1.0, -0.5),
        DVec3::new(1.0, -1.0, -0.5),
        DVec3::new(0.0, 1.0, -0.5),
    ];
    for (i, p) in points.into_iter().enumerate() {
        b.add_point(i, p).unwrap();
    }
    for _ in 0..copies {
        b.add_triangle([0, 1, 2]).unwrap();
        b.add_triangle([3, 4, 5]).unwrap();
    }
    b.build().unwrap()
}

#[test]
fn of_coincident_triangles_the_lowest_numbered_wins_alone_and_in_packets() {
    for copies in [2, 50, 3000] {
        let mesh = coincident(copies);
        let rays = camera(DVec3::new(0.05, 0.1, 2.0), 12, 10);
        let hits = same_answers(&mesh, &rays, PACKET, 0.0, f64::INFINITY);
        assert!(hits > 30, "{hits}");
        for ray in &rays {
            let Some(hit) = mesh.closest_triangle(ray, 0.0, f64::INFINITY) else {
                continue;
            };
            // Of every triangle at the hit's distance, the lowest-numbered: brute
            // force over the mesh's own numbering.
            let lowest = (0..mesh.triangle_count())
                .filter(|&i| {
                    let [a, b, c] = mesh.triangle(i).map(|p| mesh.points()[p]);
                    let test = rt_geom::mesh::triangle::WatertightRay::new(ray);
                    test.intersect(a, b, c, 0.0, f64::INFINITY)
                        .is_some_and(|x| x.t == hit.t)
                })
                .min();
            assert_eq!(lowest, Some(hit.triangle), "{copies} copies, {ray:?}");
        }
    }
}

/// Traces `rays` for any hit in packets of `len` (the last shorter), each ray with its
/// own far end, and one by one, and compares; returns how many are blocked.
fn same_blocking(mesh: &Mesh, rays: &[Ray], len: usize, t_max: &[f64]) -> usize {
    let mut blocked = 0;
    for (chunk, far) in rays.chunks(len).zip(t_max.chunks(len)) {
        let mut out = vec![false; chunk.len()];
        mesh.any_hits(chunk, 0.0, far, &mut out);
        for ((ray, &t), &packet) in chunk.iter().zip(far).zip(&out) {
            let alone = mesh.any_hit(ray, 0.0, t);
            assert_eq!(
                packet,
                alone,
                "{ray:?} to {t} in a packet of {}",
                chunk.len()
            );
            blocked += usize::from(alone);
        }
    }
    blocked
}

/// Far ends around each ray's first hit: before it, just past it, far beyond.
fn far_ends(mesh: &Mesh, rays: &[Ray]) -> Vec<f64> {
    rays.iter()
        .enumerate()
        .map(|(k, ray)| {
            let first = mesh
                .closest_triangle(ray, 0.0, f64::INFINITY)
                .map_or(1.0, |h| h.t);
            match k % 3 {
                0 => 0.999 * first,
                1 => 1.001 * first,
                _ => f64::INFINITY,
            }
        })
        .collect()
}

#[test]
fn shadow_packets_answer_as_single_rays() {
    for compact in [false, true] {
        let mesh = sheet(40, compact);
        let below = camera(DVec3::new(-0.1, 0.2, -1.5), 64, 48);
        let t_max = far_ends(&mesh, &below);
        let blocked = same_blocking(&mesh, &below, PACKET, &t_max);
        assert!(blocked > below.len() / 3, "{blocked} of {}", below.len());
        assert!(blocked < below.len(), "{blocked}");
        let mut rng = Rng(0x7b3a_91c4_e5d2_0f68);
        let loose = scattered(&mut rng, 3000);
        let t_max = far_ends(&mesh, &loose);
        for len in 1..=PACKET {
            same_blocking(&mesh, &loose, len, &t_max);
        }
    }
    // A polyhedron traced by its planes, and coincident triangles whose tree is
    // deeper than the stack.
    let dodeca = polyhedra::dodecahedron(DVec3::ZERO, 1.0)
        .unwrap()
        .build()
        .unwrap();
    let rays = camera(DVec3::new(0.1, 0.2, 4.0), 20, 20);
    same_blocking(&dodeca, &rays, PACKET, &far_ends(&dodeca, &rays));
    let stacked = coincident(3000);
    let rays = camera(DVec3::new(0.05, 0.1, 2.0), 12, 10);
    assert!(same_blocking(&stacked, &rays, PACKET, &far_ends(&stacked, &rays)) > 20);
}
