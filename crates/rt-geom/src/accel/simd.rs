//! Run-time choice of instruction set, the node test in each, and the prefetch hint:
//! the only module of the crate allowed `unsafe`, for these reasons.
//!
//! The release build targets baseline x86-64 (SSE2), so that one binary runs on every
//! x86-64 CPU. On one with AVX2 (and with it FMA, BMI1/2, LZCNT and POPCNT, the
//! x86-64-v3 level), [`run`] runs a [`Kernel`] inside a function compiled with
//! `#[target_feature]` for those instructions; the mesh queries
//! ([`crate::Mesh::closest_triangle`], [`crate::Mesh::closest_triangles`],
//! [`crate::Mesh::any_hit`]) pass theirs, whose body (the traversal and the triangle
//! test, all `#[inline(always)]`) is then compiled for them: `popcnt` and `tzcnt`
//! for the child masks, VEX encodings everywhere. Rust never fuses a multiply and an
//! add unless asked (`mul_add`), and the rest of IEEE arithmetic is exact to the bit
//! on every instruction set, so both copies give the same answers bit for bit (the
//! mesh's tests check it over many rays).
//!
//! The compiler does not widen the node test's two 4-lane halves (glam's `Vec4`) to
//! one 8-lane vector by itself, so the kernel is handed an [`Isa`], the instruction
//! set as a value: [`Baseline`] (the halves) or, inside the v3 copy only, [`V3`],
//! whose node test is written with AVX2 intrinsics (`mod v3`): the same operations
//! in the same order on all eight child slots at once, so the same bits (measured:
//! single camera rays 8-19% faster, packets about 19%, on the bunny).
//!
//! Calling a `#[target_feature]` function is `unsafe` where the caller is not itself
//! compiled with those features: the CPU might lack them. Every such call is behind a
//! check of the CPU's features ([`has_v3`], std's cached CPUID probe): directly in
//! [`run`], and in [`V3`]'s methods through the type itself, of which a value exists
//! only inside [`run_v3`], past that check. That is the whole safety argument, plus
//! one store to a local array (its own `SAFETY` note).
//!
//! [`prefetch`] is a hint that the traversal will soon read an address (the node or
//! triangles of a child it has just put on its stack), so that the memory is on its
//! way while it works on the nearer child. The instruction takes a pointer, hence
//! `unsafe` in Rust, but reads nothing the program sees and cannot fault, whatever
//! the address (Intel's SDM, `PREFETCHh`: "a hint ... does not affect program
//! behavior").

use rt_math::Vec4;

/// Work to run in the copy compiled for the CPU ([`run`]). A trait rather than a
/// closure: implementations mark [`Kernel::run`] `#[inline(always)]`, which a
/// closure's body cannot be, so that the work is compiled inside the chosen copy
/// (a closure was left out of line, in baseline code).
pub(crate) trait Kernel {
    /// What the work gives.
    type Output;
    /// Does the work, with the instructions of `isa` where it asks for them.
    fn run(self, isa: impl Isa) -> Self::Output;
}

/// Runs `kernel`, compiled for x86-64-v3 where the CPU has it (see the module docs).
#[inline(always)]
pub(crate) fn run<K: Kernel>(kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if has_v3() {
        // SAFETY: `has_v3` found every feature `run_v3` enables on this CPU, so its
        // instructions can run here; it is otherwise a safe function.
        #[allow(unsafe_code)]
        return unsafe { run_v3(kernel) };
    }
    kernel.run(Baseline)
}

/// `kernel.run()` compiled for x86-64-v3, with the [`V3`] kernels.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
fn run_v3<K: Kernel>(kernel: K) -> K::Output {
    kernel.run(V3 { _checked: () })
}

/// The node test of the wide BVH in an instruction set: what the traversal
/// (`wide.rs`) asks of [`Baseline`] or [`V3`], which it is given as a value.
///
/// A node's child boxes arrive as quantised planes, eight bytes an axis and side
/// (slot `k` in byte `k`), and the ray's per-axis `scale` and `offset` that map a
/// plane `q` to its distance `q * scale + offset` (a product then a sum, two
/// roundings, in both sets). Both compute the same values to the bit.
pub(crate) trait Isa: Copy {
    /// A node's planes, converted to `f32` once for all the rays that test them.
    type Planes: Copy;

    /// Converts a node's planes: `lo` the low planes of x, y, z, `hi` the high ones.
    fn planes(self, lo: [u64; 3], hi: [u64; 3]) -> Self::Planes;

    /// The distances at which the ray enters the eight boxes within `[0, t_max]`
    /// (infinity where it misses), and the mask of those it hits (the bits of empty
    /// slots mean nothing: the caller masks them).
    fn entries(
        self,
        planes: &Self::Planes,
        scale: [f32; 3],
        offset: [f32; 3],
        t_max: f32,
    ) -> ([f32; 8], u32);
}

/// The build's own instruction set (SSE2 on x86-64): four lanes at a time, through
/// glam's `Vec4`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Baseline;

impl Isa for Baseline {
    /// Slots 0-3 and 4-7 of the low and the high planes of each axis.
    type Planes = [[[Vec4; 2]; 3]; 2];

    #[inline(always)]
    fn planes(self, lo: [u64; 3], hi: [u64; 3]) -> Self::Planes {
        let half = |bytes: u64, h: usize| {
            let b = bytes.to_le_bytes();
            Vec4::from_array(std::array::from_fn(|k| f32::from(b[4 * h + k])))
        };
        let both = |bytes: u64| [half(bytes, 0), half(bytes, 1)];
        [lo.map(both), hi.map(both)]
    }

    #[inline(always)]
    fn entries(
        self,
        planes: &Self::Planes,
        scale: [f32; 3],
        offset: [f32; 3],
        t_max: f32,
    ) -> ([f32; 8], u32) {
        let [lo, hi] = planes;
        let mut near = [Vec4::ZERO; 2];
        let mut far = [Vec4::splat(t_max); 2];
        for axis in 0..3 {
            let (s, o) = (Vec4::splat(scale[axis]), Vec4::splat(offset[axis]));
            // Both planes' distances, then the nearer is the entry and the farther the
            // exit: the same values as choosing the planes by the direction's sign (the
            // scale has that sign, and no distance is NaN: the inverse is finite), with
            // no branch. `max` and `min` are `maxps` and `minps`, which pick as the
            // comparisons `a > b` and `a < b` do.
            for h in 0..2 {
                let (t_lo, t_hi) = (lo[axis][h] * s + o, hi[axis][h] * s + o);
                near[h] = near[h].max(t_lo.min(t_hi));
                far[h] = far[h].min(t_lo.max(t_hi));
            }
        }
        let hit = [near[0].cmple(far[0]), near[1].cmple(far[1])];
        let mut entries = [0.0f32; 8];
        for h in 0..2 {
            let e = Vec4::select(hit[h], near[h], Vec4::INFINITY);
            entries[4 * h..4 * h + 4].copy_from_slice(&e.to_array());
        }
        (entries, hit[0].bitmask() | hit[1].bitmask() << 4)
    }
}

/// x86-64-v3 (AVX2): all eight slots in one 256-bit vector. A value exists only
/// inside [`run_v3`], which runs only once [`has_v3`] has found the CPU's features,
/// so holding one is the proof that its instructions can run.
#[derive(Clone, Copy, Debug)]
pub(crate) struct V3 {
    _checked: (),
}

#[cfg(target_arch = "x86_64")]
impl Isa for V3 {
    type Planes = [[std::arch::x86_64::__m256; 3]; 2];

    #[inline(always)]
    fn planes(self, lo: [u64; 3], hi: [u64; 3]) -> Self::Planes {
        // SAFETY: a `V3` exists only where the CPU has AVX2 (see the type's docs),
        // which is all `v3::planes` needs.
        #[allow(unsafe_code)]
        unsafe {
            v3::planes(lo, hi)
        }
    }

    #[inline(always)]
    fn entries(
        self,
        planes: &Self::Planes,
        scale: [f32; 3],
        offset: [f32; 3],
        t_max: f32,
    ) -> ([f32; 8], u32) {
        // SAFETY: as for `planes`: this CPU has AVX2.
        #[allow(unsafe_code)]
        unsafe {
            v3::entries(planes, scale, offset, t_max)
        }
    }
}

/// The AVX2 node test: [`Baseline`]'s, eight lanes at a time, the same operations
/// in the same order (`vmulps` then `vaddps`, never fused; `vminps`/`vmaxps` with
/// the operands in `Vec4`'s order), so the same bits.
#[cfg(target_arch = "x86_64")]
mod v3 {
    use std::arch::x86_64::*;

    #[target_feature(enable = "avx2")]
    pub(super) fn planes(lo: [u64; 3], hi: [u64; 3]) -> [[__m256; 3]; 2] {
        // Eight bytes, zero-extended to eight `i32`, converted exactly to `f32`.
        let convert =
            |b: u64| _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_cvtsi64_si128(b as i64)));
        [lo.map(convert), hi.map(convert)]
    }

    #[target_feature(enable = "avx2")]
    pub(super) fn entries(
        planes: &[[__m256; 3]; 2],
        scale: [f32; 3],
        offset: [f32; 3],
        t_max: f32,
    ) -> ([f32; 8], u32) {
        let [lo, hi] = planes;
        let mut near = _mm256_setzero_ps();
        let mut far = _mm256_set1_ps(t_max);
        for axis in 0..3 {
            let (s, o) = (_mm256_set1_ps(scale[axis]), _mm256_set1_ps(offset[axis]));
            let t_lo = _mm256_add_ps(_mm256_mul_ps(lo[axis], s), o);
            let t_hi = _mm256_add_ps(_mm256_mul_ps(hi[axis], s), o);
            near = _mm256_max_ps(near, _mm256_min_ps(t_lo, t_hi));
            far = _mm256_min_ps(far, _mm256_max_ps(t_lo, t_hi));
        }
        // `_CMP_LE_OS` is `cmpleps`, `Vec4::cmple`'s comparison.
        let hit = _mm256_cmp_ps::<_CMP_LE_OS>(near, far);
        let entries = _mm256_blendv_ps(_mm256_set1_ps(f32::INFINITY), near, hit);
        let mut out = [0.0f32; 8];
        // SAFETY: `out` is 32 writable bytes; `storeu` needs no alignment.
        #[allow(unsafe_code)]
        unsafe {
            _mm256_storeu_ps(out.as_mut_ptr(), entries);
        }
        (out, _mm256_movemask_ps(hit) as u32)
    }
}

/// True if the CPU has every feature of [`run_v3`]. std caches the CPUID probe, so
/// each check is a load and a test.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn has_v3() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
        && std::arch::is_x86_feature_detected!("bmi1")
        && std::arch::is_x86_feature_detected!("bmi2")
        && std::arch::is_x86_feature_detected!("lzcnt")
        && std::arch::is_x86_feature_detected!("popcnt")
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

#[cfg(test)]
mod tests {
    use super::*;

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

    /// Floating-point work whose every rounding shows in the bits.
    struct Sum(u32);

    impl Kernel for Sum {
        type Output = f64;
        #[inline(always)]
        fn run(self, _: impl Isa) -> f64 {
            (1..self.0)
                .map(|i| (f64::from(i).sqrt() * 1.1 + 0.3) / 7.0)
                .sum()
        }
    }

    /// Random node tests, run through [`run`] (so in [`V3`] where the CPU has it)
    /// and in [`Baseline`]: the entries and masks of both, to the bit.
    struct NodeTests(u64);

    impl Kernel for NodeTests {
        type Output = usize;

        #[inline(always)]
        fn run(self, isa: impl Isa) -> usize {
            let mut state = self.0;
            let mut next = move || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                state
            };
            let mut hits = 0;
            for _ in 0..100_000 {
                let lo = [next(), next(), next()];
                let hi = [next(), next(), next()];
                let float = |bits: u64, range: f32| {
                    ((bits >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0) * range
                };
                let scale = [0, 1, 2].map(|_| float(next(), 0.01));
                let offset = [0, 1, 2].map(|_| float(next(), 2.0));
                let t_max = float(next(), 3.0).abs();
                let (a, m) = isa.entries(&isa.planes(lo, hi), scale, offset, t_max);
                let (b, n) = Baseline.entries(&Baseline.planes(lo, hi), scale, offset, t_max);
                assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits));
                assert_eq!(m, n);
                hits += m.count_ones() as usize;
            }
            hits
        }
    }

    #[test]
    fn every_instruction_set_gives_the_same_node_test() {
        #[cfg(target_arch = "x86_64")]
        if !has_v3() {
            eprintln!("this CPU lacks AVX2: only the baseline node test runs");
        }
        let hits = run(NodeTests(0x9e37_79b9_7f4a_7c15));
        // Both hits and misses were compared (of 800,000 slots).
        assert!(hits > 1_000 && hits < 799_000, "{hits}");
    }

    #[test]
    fn run_gives_what_the_baseline_gives() {
        assert_eq!(run(Sum(2000)).to_bits(), Sum(2000).run(Baseline).to_bits());
    }
}
