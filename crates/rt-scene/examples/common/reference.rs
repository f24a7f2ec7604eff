//! The reference the mesh benchmarks' answers are checked against: the nearest
//! crossing by brute force over every triangle, with the same watertight `f64` test.

use rt_geom::Mesh;
use rt_geom::mesh::triangle::WatertightRay;
use rt_math::Ray;

/// The nearest crossing of `ray` with any triangle of `mesh` (`t > 0`).
pub(crate) fn brute_force(mesh: &Mesh, ray: &Ray) -> Option<f64> {
    let test = WatertightRay::new(ray);
    (0..mesh.triangle_count())
        .filter_map(|i| {
            let [a, b, c] = mesh.triangle(i).map(|p| mesh.points()[p]);
            test.intersect(a, b, c, 0.0, f64::INFINITY).map(|h| h.t)
        })
        .min_by(f64::total_cmp)
}
