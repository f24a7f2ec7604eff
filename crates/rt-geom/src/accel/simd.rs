//! Run-time choice of instruction set, and the prefetch hint: the only module of the
//! crate allowed `unsafe`, for these two reasons.
//!
//! The release build targets baseline x86-64 (SSE2), so that one binary runs on every
//! x86-64 CPU. On one with AVX2 (and with it FMA, BMI1/2, LZCNT and POPCNT, the
//! x86-64-v3 level), [`run`] runs a [`Kernel`] inside a function compiled with
//! `#[target_feature]` for those instructions; the mesh queries
//! ([`crate::Mesh::closest_triangle`], [`crate::Mesh::any_hit`]) pass theirs, whose
//! body (the traversal and the triangle test, all `#[inline(always)]`) is then
//! compiled for them: 256-bit vectors for the eight child boxes of a node, `popcnt`
//! and `tzcnt` for the child masks, VEX encodings everywhere. Rust never fuses a
//! multiply and an add unless asked (`mul_add`), and the rest of IEEE arithmetic is
//! exact to the bit on every instruction set, so both copies give the same answers
//! bit for bit (the mesh's tests check it over many rays).
//!
//! Calling a `#[target_feature]` function is `unsafe` where the caller is not itself
//! compiled with those features: the CPU might lack them. The call is behind a check
//! of the CPU's features ([`has_v3`], std's cached CPUID probe), which is the whole
//! safety argument.
//!
//! [`prefetch`] is a hint that the traversal will soon read an address (the node or
//! triangles of a child it has just put on its stack), so that the memory is on its
//! way while it works on the nearer child. The instruction takes a pointer, hence
//! `unsafe` in Rust, but reads nothing the program sees and cannot fault, whatever
//! the address (Intel's SDM, `PREFETCHh`: "a hint ... does not affect program
//! behavior").

/// Work to run in the copy compiled for the CPU ([`run`]). A trait rather than a
/// closure: implementations mark [`Kernel::run`] `#[inline(always)]`, which a
/// closure's body cannot be, so that the work is compiled inside the chosen copy
/// (a closure was left out of line, in baseline code).
pub(crate) trait Kernel {
    /// What the work gives.
    type Output;
    /// Does the work.
    fn run(self) -> Self::Output;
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
    kernel.run()
}

/// `kernel.run()` compiled for x86-64-v3.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
fn run_v3<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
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
        fn run(self) -> f64 {
            (1..self.0)
                .map(|i| (f64::from(i).sqrt() * 1.1 + 0.3) / 7.0)
                .sum()
        }
    }

    #[test]
    fn run_gives_what_the_baseline_gives() {
        assert_eq!(run(Sum(2000)).to_bits(), Sum(2000).run().to_bits());
    }
}
