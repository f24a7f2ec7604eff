//! Rays against a triangle mesh with rt-geom alone, the mesh read by rt-scene's
//! importer: no materials, no renderer. A grid of parallel rays is shot through the
//! teapot of `scenes/models/teapot.obj`, and the closest hit of each (distance,
//! triangle number, normal) is what a collision or visibility tool would use.
//!
//! Run it with `cargo run --release -p rt-scene --example mesh_rays [MESH.obj|.ply]`;
//! `cargo test -p rt-scene --example mesh_rays` checks its answers.

use rt_geom::Mesh;
use rt_math::{DVec3, Ray};
use rt_scene::{ImportOptions, load_mesh};
use std::path::{Path, PathBuf};

/// What a grid of `n` x `n` rays along `-z` through the mesh's box finds: the
/// number of hits and the nearest hit's distance and triangle.
fn shoot(mesh: &Mesh, n: u32) -> (usize, Option<(f64, u32)>) {
    let b = mesh.bounds();
    let mut hits = 0;
    let mut nearest: Option<(f64, u32)> = None;
    for j in 0..n {
        for i in 0..n {
            let fx = (f64::from(i) + 0.5) / f64::from(n);
            let fy = (f64::from(j) + 0.5) / f64::from(n);
            let origin = DVec3::new(
                b.min.x + fx * (b.max.x - b.min.x),
                b.min.y + fy * (b.max.y - b.min.y),
                b.max.z + 1.0,
            );
            let ray = Ray::new(origin, DVec3::NEG_Z);
            if let Some(hit) = mesh.closest_hit(&ray, 0.0, f64::INFINITY) {
                hits += 1;
                if nearest.is_none_or(|(t, _)| hit.t < t) {
                    nearest = Some((hit.t, hit.prim));
                }
            }
        }
    }
    (hits, nearest)
}

fn teapot() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/models/teapot.obj")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).map_or_else(teapot, PathBuf::from);
    let imported = load_mesh(&path, &ImportOptions::default())?;
    let mesh = &imported.mesh;
    println!("{}: {} triangles", path.display(), mesh.triangle_count());
    let (hits, nearest) = shoot(mesh, 64);
    println!("{hits} of {} rays hit it", 64 * 64);
    if let Some((t, triangle)) = nearest {
        println!("the nearest hit is triangle {triangle} at distance {t:.4}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_through_the_teapot() {
        let imported = load_mesh(&teapot(), &ImportOptions::default()).unwrap();
        let mesh = &imported.mesh;
        let (hits, nearest) = shoot(mesh, 32);
        // The teapot fills much of its box seen from the front, but not all of it.
        assert!(hits > 32 * 32 / 3 && hits < 32 * 32, "{hits}");
        let (t, triangle) = nearest.unwrap();
        // Rays start 1 in front of the box: the nearest hit is at least that far, and
        // no farther than the box's depth beyond.
        let depth = mesh.bounds().max.z - mesh.bounds().min.z;
        assert!(t >= 1.0 && t <= 1.0 + depth, "{t}");
        assert!((triangle as usize) < mesh.triangle_count());
        // A ray beside the box misses.
        let b = mesh.bounds();
        let aside = Ray::new(
            DVec3::new(b.max.x + 1.0, b.max.y, b.max.z + 1.0),
            DVec3::NEG_Z,
        );
        assert!(mesh.closest_hit(&aside, 0.0, f64::INFINITY).is_none());
    }
}
