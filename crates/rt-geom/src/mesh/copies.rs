//! Exact copies of triangles, found before the build so that the tree holds each
//! once. A copy has the same three point indices in the same order (so every ray's
//! test of it is the same arithmetic, bit for bit, and of triangles hit at the same
//! distance the lowest-numbered wins: the copy could never be reported) and the
//! same tag and texture coordinates. A closed mesh has none (each directed edge is
//! used once); a scanned or generated open one may hold a million.

use rayon::prelude::*;

/// The triangles the tree holds (the first of each set of copies, in input order)
/// and the copies left out.
pub(super) struct Copies {
    pub(super) kept: Vec<u32>,
    pub(super) dropped: Vec<u32>,
}

/// The copies among `triangles`, if there are any; `same(a, b)` says whether
/// triangles `a` and `b` (the same points in the same order) also agree in what else
/// they carry.
///
/// By sorting (hash, index) words on the pool, not a hash table: for the dragon's
/// 871,414 triangles a table of that size cost about 100 ms in cache misses, the sort
/// about a tenth of it. Copies then lie side by side, the first (lowest index) first.
pub(super) fn unique_triangles(
    triangles: &[[u32; 3]],
    same: impl Fn(usize, usize) -> bool,
) -> Option<Copies> {
    // Each triangle as one word: its 32-bit hash above its index, so that the sort
    // (of 8 bytes a triangle) puts equal hashes together, lowest index first.
    let mut keyed: Vec<u64> = triangles
        .par_iter()
        .with_min_len(1 << 14)
        .enumerate()
        .map(|(i, t)| (mix(t) >> 32) << 32 | i as u64)
        .collect();
    keyed.par_sort_unstable();
    let hash = |k: u64| k >> 32;
    let index = |k: u64| (k & 0xffff_ffff) as usize;
    let mut dropped = Vec::new();
    let mut run = 0;
    while run < keyed.len() {
        let mut end = run + 1;
        while end < keyed.len() && hash(keyed[end]) == hash(keyed[run]) {
            end += 1;
        }
        // A run of equal hashes (nearly always one triangle): each one that copies an
        // earlier one of the run is dropped.
        for k in run + 1..end {
            let i = index(keyed[k]);
            let copy = keyed[run..k].iter().any(|&key| {
                let j = index(key);
                triangles[j] == triangles[i] && same(j, i)
            });
            if copy {
                dropped.push(i as u32);
            }
        }
        run = end;
    }
    if dropped.is_empty() {
        return None;
    }
    drop(keyed);
    dropped.sort_unstable();
    let mut is_copy = vec![false; triangles.len()];
    for &i in &dropped {
        is_copy[i as usize] = true;
    }
    let kept = (0..triangles.len() as u32)
        .filter(|&i| !is_copy[i as usize])
        .collect();
    Some(Copies { kept, dropped })
}

/// A 64-bit hash of a triangle's point indices (a multiply-xorshift mix per word,
/// after the finaliser of MurmurHash3).
fn mix(t: &[u32; 3]) -> u64 {
    let mut h = 0x9e37_79b9_7f4a_7c15u64;
    for &v in t {
        h = (h ^ u64::from(v)).wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copies_in_the_same_order_and_alike_are_found() {
        let t = [
            [0, 1, 2],
            [1, 2, 0],
            [0, 1, 2],
            [3, 4, 5],
            [0, 1, 2],
            [2, 1, 0],
        ];
        // Rotations and reversals are other triangles; copy 4 differs otherwise.
        let copies = unique_triangles(&t, |a, b| a != 4 && b != 4).expect("a copy");
        assert_eq!(copies.dropped, [2]);
        assert_eq!(copies.kept, [0, 1, 3, 4, 5]);
        assert!(unique_triangles(&t[..2], |_, _| true).is_none());
    }
}
