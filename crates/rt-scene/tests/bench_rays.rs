//! The mesh benchmarks' ray sets (`examples/common/rays.rs`, the sets `cargo xtask
//! bench-embree` traces) on the repository's bunny: every 256th ray of each set, the
//! BVH's closest hit (through the instruction-set copy this CPU gets) against an
//! `f64` brute force over every triangle, to the bit. The benchmark checks the full
//! sets against Embree; this is the sample CI runs.

#[path = "../examples/common/rays.rs"]
mod rays;
#[path = "../examples/common/reference.rs"]
mod reference;

use rt_geom::Mesh;
use rt_scene::{ImportOptions, load_mesh};
use std::path::Path;

fn bunny() -> Mesh {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/models/bunny.obj");
    let options = ImportOptions::default().with_skip_degenerate_faces(true);
    load_mesh(&path, &options)
        .unwrap_or_else(|e| panic!("{}", e.one_line()))
        .mesh
}

#[test]
fn the_benchmark_rays_hit_what_a_brute_force_hits() {
    let mesh = bunny();
    for (name, rays) in rays::sets_for(&mesh) {
        let mut hits = 0;
        for ray in rays.iter().step_by(256) {
            let bvh = mesh.closest_triangle(ray, 0.0, f64::INFINITY);
            let truth = reference::brute_force(&mesh, ray);
            assert_eq!(bvh.map(|h| h.t), truth, "{name} {ray:?}");
            hits += usize::from(truth.is_some());
        }
        assert!(hits > 200, "{name}: {hits} hits of 4096");
    }
}
