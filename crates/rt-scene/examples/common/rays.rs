//! The two ray sets of the mesh benchmarks (`../shared/bench-rays.md` in the project's
//! planning files), shared by `mesh_bench` and `embree_rays`: fixed and seeded, so
//! every run and every tracer sees the same rays.
//!
//! - camera: 1024 x 1024 pinhole, one ray per pixel centre, row-major from the top,
//!   vertical field of view 40 degrees, looking at the box centre `c` from
//!   `c + normalize(0.35, 0.25, 1) * 0.75 r / sin(20 degrees)` (`r` half the box
//!   diagonal), up +y;
//! - incoherent: 1,048,576 rays from points uniform on the sphere of radius `1.5 r`
//!   around `c`, each aimed at a uniform random point in the box.

use rt_geom::Mesh;
use rt_math::{DVec3, Ray};

/// A small, fast, seeded generator (SplitMix64), so the ray sets are the same on
/// every run.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The camera set for a mesh whose box has centre `c` and half-diagonal `r`.
fn camera_rays(c: DVec3, r: f64) -> Vec<Ray> {
    let (w, h) = (1024u32, 1024u32);
    let eye = c + DVec3::new(0.35, 0.25, 1.0).normalize() * 0.75 * r / 20f64.to_radians().sin();
    let forward = (c - eye).normalize();
    let right = forward.cross(DVec3::Y).normalize();
    let up = right.cross(forward);
    let half = 20f64.to_radians().tan();
    let mut rays = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let u = (2.0 * (f64::from(x) + 0.5) / f64::from(w) - 1.0) * half;
            let v = (1.0 - 2.0 * (f64::from(y) + 0.5) / f64::from(h)) * half;
            rays.push(Ray::new(eye, (forward + u * right + v * up).normalize()));
        }
    }
    rays
}

/// The incoherent set for a mesh whose box runs from `lo` to `hi` (centre `c`,
/// half-diagonal `r`).
fn incoherent_rays(lo: DVec3, hi: DVec3, c: DVec3, r: f64) -> Vec<Ray> {
    let mut rng = SplitMix(0x005e_ed0f_2026);
    (0..1 << 20)
        .map(|_| {
            // Uniform on the sphere (Archimedes: z uniform, angle uniform).
            let z = 2.0 * rng.next() - 1.0;
            let phi = std::f64::consts::TAU * rng.next();
            let s = (1.0 - z * z).sqrt();
            let origin = c + 1.5 * r * DVec3::new(s * phi.cos(), s * phi.sin(), z);
            let target = lo + (hi - lo) * DVec3::new(rng.next(), rng.next(), rng.next());
            Ray::new(origin, (target - origin).normalize())
        })
        .collect()
}

/// Both sets for `mesh`, named: the camera set, then the incoherent one, from the
/// mesh's bounding box.
pub(crate) fn sets_for(mesh: &Mesh) -> [(&'static str, Vec<Ray>); 2] {
    let bounds = mesh.bounds();
    let (lo, hi) = (bounds.min, bounds.max);
    let c = bounds.center();
    let r = 0.5 * (hi - lo).length();
    [
        ("camera", camera_rays(c, r)),
        ("incoherent", incoherent_rays(lo, hi, c, r)),
    ]
}
