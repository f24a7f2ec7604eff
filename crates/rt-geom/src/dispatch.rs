//! Run-time choice of instruction set for the mesh traversal: the only module of the
//! crate allowed `unsafe`, for one reason.
//!
//! The release build targets baseline x86-64 (SSE2), so that one binary runs on every
//! x86-64 CPU. On one with AVX2 (and with it FMA, BMI1/2, LZCNT and POPCNT, the
//! x86-64-v3 level) the mesh queries run in a copy of the same code compiled for
//! those instructions: [`closest_triangle_v3`] and [`any_hit_v3`] are the baseline
//! functions ([`Mesh::closest_triangle_here`], [`Mesh::any_hit_here`]) inlined into a
//! function with `#[target_feature]`, so the compiler may use 256-bit vectors for the
//! eight child boxes of a node, `popcnt` and `tzcnt` for the child masks, and VEX
//! encodings everywhere. Rust never fuses a multiply and an add unless asked
//! (`mul_add`), and the rest of IEEE arithmetic is exact to the bit on every
//! instruction set, so both copies give the same answers bit for bit (the tests below
//! check it over many rays).
//!
//! Calling a `#[target_feature]` function is `unsafe` where the caller is not itself
//! compiled with those features: the CPU might lack them. Each call here is behind a
//! check of the CPU's features ([`has_v3`], std's cached CPUID probe), which is the
//! whole safety argument.
//!
//! [`prefetch`] is the other use: a hint that the traversal will soon read an address
//! (the node or triangles of a child it has just put on its stack), so that the
//! memory is on its way while it works on the nearer child. The instruction takes a
//! pointer, hence `unsafe` in Rust, but reads nothing the program sees and cannot
//! fault, whatever the address (Intel's SDM, `PREFETCHh`: "a hint ... does not
//! affect program behavior").

use crate::mesh::{Mesh, TriangleHit};
use rt_math::Ray;

/// The nearest triangle crossing (see [`Mesh::closest_triangle`]).
#[inline]
pub(crate) fn closest_triangle(
    mesh: &Mesh,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
) -> Option<TriangleHit> {
    #[cfg(target_arch = "x86_64")]
    if has_v3() {
        // SAFETY: `has_v3` found every feature `closest_triangle_v3` enables on this
        // CPU, so its instructions can run here; it is otherwise a safe function.
        #[allow(unsafe_code)]
        return unsafe { closest_triangle_v3(mesh, ray, t_min, t_max) };
    }
    mesh.closest_triangle_here(ray, t_min, t_max)
}

/// Whether any triangle crosses the ray (see [`Mesh::any_hit`]).
#[inline]
pub(crate) fn any_hit(mesh: &Mesh, ray: &Ray, t_min: f64, t_max: f64) -> bool {
    #[cfg(target_arch = "x86_64")]
    if has_v3() {
        // SAFETY: as in `closest_triangle`: `has_v3` found every feature `any_hit_v3`
        // enables.
        #[allow(unsafe_code)]
        return unsafe { any_hit_v3(mesh, ray, t_min, t_max) };
    }
    mesh.any_hit_here(ray, t_min, t_max)
}

/// Asks the CPU to bring the cache line of `address` in (see the module docs); no
/// effect but on timing. A no-op off x86-64.
#[inline(always)]
pub(crate) fn prefetch<T>(address: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: PREFETCHT0 is a hint: it dereferences nothing architecturally and
    // cannot fault on any address (Intel SDM vol. 2, PREFETCHh), and SSE, which it
    // needs, is in every x86-64 CPU.
    #[allow(unsafe_code)]
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>(address.cast::<i8>());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = address;
}

/// True if the CPU has every feature of the x86-64-v3 copies. std caches the CPUID
/// probe, so each check is a load and a test.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn has_v3() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
        && std::arch::is_x86_feature_detected!("bmi1")
        && std::arch::is_x86_feature_detected!("bmi2")
        && std::arch::is_x86_feature_detected!("lzcnt")
        && std::arch::is_x86_feature_detected!("popcnt")
}

/// [`Mesh::closest_triangle_here`] compiled for x86-64-v3.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
fn closest_triangle_v3(mesh: &Mesh, ray: &Ray, t_min: f64, t_max: f64) -> Option<TriangleHit> {
    mesh.closest_triangle_here(ray, t_min, t_max)
}

/// [`Mesh::any_hit_here`] compiled for x86-64-v3.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
fn any_hit_v3(mesh: &Mesh, ray: &Ray, t_min: f64, t_max: f64) -> bool {
    mesh.any_hit_here(ray, t_min, t_max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MeshBuilder;
    use rt_math::DVec3;

    /// A bumpy sheet of `n` x `n` quads: many triangles, edges and vertices for rays
    /// to meet exactly.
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

    /// Rays from all around, many through vertices and edges of the grid (the origin
    /// is on a grid line, the directions rational).
    fn rays() -> Vec<Ray> {
        let mut rays = Vec::new();
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in 0..20_000 {
            let origin = DVec3::new(
                next(),
                next(),
                2.0 * next() + if k % 2 == 0 { 2.0 } else { -2.0 },
            );
            let target = if k % 3 == 0 {
                // A grid vertex of the 40 x 40 sheet, in its plane z = 0 or near it.
                DVec3::new(
                    ((next() * 40.0).round()) / 40.0,
                    ((next() * 40.0).round()) / 40.0,
                    0.0,
                )
            } else {
                DVec3::new(next(), next(), 0.2 * next())
            };
            rays.push(Ray::new(origin, target - origin));
        }
        rays
    }

    #[test]
    fn a_prefetch_of_any_address_is_harmless() {
        let v = [1u64, 2, 3];
        for p in [
            v.as_ptr(),
            std::ptr::null(),
            usize::MAX as *const u64,
            v.as_ptr().wrapping_add(1 << 40),
        ] {
            prefetch(p);
        }
        assert_eq!(v, [1, 2, 3]);
    }

    #[test]
    fn every_instruction_set_gives_the_same_answers() {
        #[cfg(target_arch = "x86_64")]
        if !has_v3() {
            eprintln!("this CPU lacks AVX2: only the baseline copy runs, nothing to compare");
            return;
        }
        for compact in [false, true] {
            let mesh = sheet(40, compact);
            let mut hits = 0;
            for ray in rays() {
                let here = mesh.closest_triangle_here(&ray, 0.0, f64::INFINITY);
                let chosen = closest_triangle(&mesh, &ray, 0.0, f64::INFINITY);
                assert_eq!(
                    here.map(|h| (h.triangle, h.t.to_bits(), h.entering)),
                    chosen.map(|h| (h.triangle, h.t.to_bits(), h.entering)),
                    "{ray:?}"
                );
                hits += usize::from(here.is_some());
                for t_max in [0.5, 1.0, 3.0] {
                    assert_eq!(
                        mesh.any_hit_here(&ray, 0.0, t_max),
                        any_hit(&mesh, &ray, 0.0, t_max)
                    );
                }
            }
            assert!(hits > 5_000, "{hits}");
        }
    }
}
