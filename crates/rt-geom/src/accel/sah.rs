//! Our builder of obvhs's compressed 8-wide BVH layout ([`CwBvh`], described in
//! `wide.rs`): top-down, binned surface-area heuristic, writing the wide nodes
//! directly, with no binary tree in between.
//!
//! obvhs's own builder (PLOC, then a BVH2 of `2n - 1` nodes, then a conversion) needs
//! some 250 bytes per primitive while it runs; this one needs a 28-byte record per
//! primitive (its box and index) and its output (about 20 bytes per triangle of a
//! mesh, built exactly to size: subtrees built in parallel go into arrays of their
//! own, each appended and freed in turn, and no room is reserved for them before).
//! Our traversal runs 2-8% faster on its trees than on obvhs's (`cargo xtask
//! bench-meshes` measures both). The whole mesh build of the 871k-triangle dragon
//! (this tree and the rest of `Mesh`'s build) takes about 0.39 s on one thread and
//! 0.21 s on two (Embree 3's medium-quality build beside it: 0.26-0.29 s and 0.14-0.17
//! s; `cargo xtask bench-embree`).
//!
//! Binning is the inner loop: each primitive is binned about 33 times (counted on
//! the 202k-triangle dragon; the SAH's splits are uneven), so a centroid's three bins
//! come from one vector step ([`bins_of`]), each builder bins into one set of bins it empties after each
//! split (only the bins used), the sweeps read the bins' vectors as they are, and the
//! partition compares a value where it computed a bin.
//!
//! # The method
//!
//! A node's primitives are split in two by the best of the planes between 16 bins
//! along each axis of the centroids' box, by the surface-area heuristic (Wald,
//! "On fast Construction of SAH-based Bounding Volume Hierarchies", IEEE RT 2007); the
//! child with the largest surface area is split again, until the node has eight
//! children or every child has at most three primitives (the most a CWBVH leaf holds)
//! — the way Embree builds wide trees (Wald et al., "Embree: A Kernel Framework for
//! Efficient CPU Ray Tracing", SIGGRAPH 2014). Children of three primitives or fewer
//! become leaves, the others nodes, built the same way. Primitives whose centroids
//! coincide are split by count. Below depth [`SAH_DEPTH`] splits are by count at the
//! median, so no input can make the tree deeper than [`super::wide::MAX_DEPTH`].
//!
//! # Conservative quantisation
//!
//! Child boxes are stored as bytes relative to the node's low corner `p` in steps of
//! a power of two `2^(e - 127)` per axis (the smallest with `255` steps covering the
//! node). Box corners, `p` and the step are `f32`, so `(corner - p) / step` computed
//! in `f64` errs by far less than an `f32` ulp, and its floor (low planes) and ceiling
//! (high planes) enclose the box; only the traversal's own rounding remains, which
//! `bvh.rs` pads for.
//!
//! The build is deterministic: the same boxes give the same tree, whatever the number
//! of threads the binning of large runs is spread over.

use obvhs::aabb::Aabb as Aabb32;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::node::CwBvhNode;
use rayon::prelude::*;
use rt_math::Vec3A;

/// A primitive's box in the BVH's frame, rounded outward to `f32`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Box32 {
    pub(crate) min: [f32; 3],
    pub(crate) max: [f32; 3],
}

impl Box32 {
    const EMPTY: Box32 = Box32 {
        min: [f32::INFINITY; 3],
        max: [f32::NEG_INFINITY; 3],
    };

    // Boxes and centroids are never NaN, so plain comparisons (one instruction each)
    // serve for `min` and `max`.
    #[inline]
    fn grow(&mut self, other: &Box32) {
        for a in 0..3 {
            let (lo, hi) = (self.min[a], self.max[a]);
            self.min[a] = if other.min[a] < lo { other.min[a] } else { lo };
            self.max[a] = if other.max[a] > hi { other.max[a] } else { hi };
        }
    }

    #[inline]
    fn grow_point(&mut self, p: [f32; 3]) {
        self.grow(&Box32 { min: p, max: p });
    }

    /// Twice the centroid (the factor does not matter for binning).
    #[inline]
    fn centroid2(&self) -> [f32; 3] {
        [0, 1, 2].map(|a| self.min[a] + self.max[a])
    }

    /// Half the surface area (0 for an empty box).
    #[inline]
    fn half_area(&self) -> f32 {
        let d = [0, 1, 2].map(|a| (self.max[a] - self.min[a]).max(0.0));
        d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
    }
}

/// A primitive's box with its input index. The builder partitions these records
/// themselves (not indices to them), so every pass reads memory front to back.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Prim {
    pub(crate) bounds: Box32,
    pub(crate) index: u32,
}

/// Below this depth every split is a median split by count.
const SAH_DEPTH: usize = 30;
const BINS: usize = 16;
/// Runs of at least this many primitives are binned on several threads.
const PARALLEL_BINNING: usize = 1 << 16;
/// Inner children holding at least this many primitives in all are built on several
/// threads.
const PARALLEL_SUBTREES: usize = 1 << 14;
/// The most primitives a CWBVH leaf holds.
const LEAF_MAX: usize = 3;

/// A run of the index array with the bounds of its boxes and centroids.
#[derive(Clone, Copy, Debug)]
struct Run {
    begin: usize,
    end: usize,
    bounds: Box32,
    centroids: Box32,
}

impl Run {
    fn len(&self) -> usize {
        self.end - self.begin
    }
}

struct Builder<'a> {
    /// The primitives of the subtree being built; runs index into this slice.
    prims: &'a mut [Prim],
    nodes: Vec<CwBvhNode>,
    /// The primitives in leaf order (the tree's primitive numbering).
    order: Vec<u32>,
    /// Subtrees of this many primitives or more are built in parallel.
    parallel_subtrees: usize,
    /// The bins of the run being split, empty between splits (so that a split of a
    /// few primitives neither fills nor copies the whole array).
    bins: Box<Bins>,
}

/// Builds the tree over `prims` (all boxes non-empty and finite).
pub(crate) fn build(prims: Vec<Prim>) -> CwBvh {
    build_with(prims, PARALLEL_SUBTREES)
}

fn build_with(mut prims: Vec<Prim>, parallel_subtrees: usize) -> CwBvh {
    let n = prims.len();
    if n == 0 {
        return CwBvh {
            nodes: Vec::new(),
            primitive_indices: Vec::new(),
            total_aabb: Aabb32::empty(),
            exact_node_aabbs: None,
            uses_spatial_splits: false,
        };
    }
    let mut all = Run {
        begin: 0,
        end: n,
        bounds: Box32::EMPTY,
        centroids: Box32::EMPTY,
    };
    for p in &prims {
        all.bounds.grow(&p.bounds);
        all.centroids.grow_point(p.bounds.centroid2());
    }
    let mut builder = Builder {
        prims: &mut prims,
        nodes: Vec::new(),
        order: Vec::new(),
        parallel_subtrees,
        bins: Box::new(EMPTY_BINS),
    };
    builder.reserve_for(n);
    builder.nodes.push(CwBvhNode::default());
    if n <= LEAF_MAX {
        builder.node(0, one_child(all), 1);
    } else {
        builder.build_node(0, all, 1);
    }
    let Builder {
        mut nodes,
        mut order,
        ..
    } = builder;
    // The estimate of `reserve_for` is usually above the count: give the slack back.
    nodes.shrink_to_fit();
    order.shrink_to_fit();
    let b = all.bounds;
    CwBvh {
        nodes,
        primitive_indices: order,
        total_aabb: Aabb32::new(Vec3A::from(b.min), Vec3A::from(b.max)),
        exact_node_aabbs: None,
        uses_spatial_splits: false,
    }
}

fn one_child(run: Run) -> Children {
    let mut c = Children::default();
    c.push(run);
    c
}

/// Up to eight child runs.
#[derive(Default)]
struct Children {
    runs: [Option<Run>; 8],
    len: usize,
}

impl Children {
    fn push(&mut self, run: Run) {
        self.runs[self.len] = Some(run);
        self.len += 1;
    }

    fn iter(&self) -> impl Iterator<Item = Run> + '_ {
        self.runs[..self.len].iter().flatten().copied()
    }
}

impl Builder<'_> {
    /// Splits `run` into up to eight children and writes node `index` over them.
    fn build_node(&mut self, index: usize, run: Run, depth: usize) {
        // The splittable child with the largest area is split next (with the most
        // primitives, below the SAH depth, so that each level at least halves the
        // count); each child's key is found once, when it is made.
        let median = depth >= SAH_DEPTH;
        let key = |r: &Run| {
            if median {
                r.len() as f32
            } else {
                r.bounds.half_area()
            }
        };
        let mut keys = [0.0f32; 8];
        keys[0] = key(&run);
        let mut children = one_child(run);
        while children.len < 8 {
            let pick = (0..children.len)
                .filter_map(|k| children.runs[k].map(|r| (k, r)))
                .filter(|(_, r)| r.len() > LEAF_MAX)
                .max_by(|(a, _), (b, _)| keys[*a].total_cmp(&keys[*b]));
            let Some((k, r)) = pick else { break };
            let (left, right) = self.split(r, median);
            keys[k] = key(&left);
            keys[children.len] = key(&right);
            children.runs[k] = Some(left);
            children.push(right);
        }
        self.node(index, children, depth);
    }

    /// Writes node `index` over `children`, then builds the inner ones.
    fn node(&mut self, index: usize, children: Children, depth: usize) {
        let mut bounds = Box32::EMPTY;
        for c in children.iter() {
            bounds.grow(&c.bounds);
        }
        let p = bounds.min;
        let mut e = [0u8; 3];
        let mut step = [0.0f64; 3];
        for a in 0..3 {
            let need = (f64::from(bounds.max[a]) - f64::from(p[a])) / 255.0;
            // The smallest power of two at or above `need`, as a biased exponent.
            let x = super::round::f32_up(need);
            let bits = x.to_bits();
            let mut biased = bits >> 23;
            if bits & 0x7f_ffff != 0 {
                biased += 1;
            }
            let biased = biased.clamp(1, 254);
            e[a] = biased as u8;
            step[a] = f64::from(f32::from_bits(biased << 23));
        }
        let inv_step = step.map(|s| 1.0 / s);
        let mut node = CwBvhNode {
            p: p.into(),
            e,
            imask: 0,
            child_base_idx: self.nodes.len() as u32,
            primitive_base_idx: self.order.len() as u32,
            ..CwBvhNode::default()
        };
        let mut inner = Vec::new();
        let mut leaf_offset = 0u8;
        for (slot, c) in children.iter().enumerate() {
            let q = |v: f32, a: usize, up: bool| {
                // `step` is a power of two, so the product by its inverse is the
                // quotient, exactly.
                let x = (f64::from(v) - f64::from(p[a])) * inv_step[a];
                if up { ceil_byte(x) } else { floor_byte(x) }
            };
            node.child_min_x[slot] = q(c.bounds.min[0], 0, false);
            node.child_min_y[slot] = q(c.bounds.min[1], 1, false);
            node.child_min_z[slot] = q(c.bounds.min[2], 2, false);
            node.child_max_x[slot] = q(c.bounds.max[0], 0, true);
            node.child_max_y[slot] = q(c.bounds.max[1], 1, true);
            node.child_max_z[slot] = q(c.bounds.max[2], 2, true);
            if c.len() <= LEAF_MAX {
                let unary = [0, 0b0010_0000, 0b0110_0000, 0b1110_0000][c.len()];
                node.child_meta[slot] = leaf_offset | unary;
                leaf_offset += c.len() as u8;
                self.order
                    .extend(self.prims[c.begin..c.end].iter().map(|p| p.index));
            } else {
                node.imask |= 1 << slot;
                node.child_meta[slot] = (24 + slot as u8) | 0b0010_0000;
                inner.push(c);
            }
        }
        let first = self.nodes.len();
        self.nodes.resize(first + inner.len(), CwBvhNode::default());
        self.nodes[index] = node;
        let total: usize = inner.iter().map(Run::len).sum();
        if total < self.parallel_subtrees {
            for (k, c) in inner.into_iter().enumerate() {
                self.build_node(first + k, c, depth + 1);
            }
        } else {
            self.build_in_parallel(first, &inner, depth + 1);
        }
    }

    /// Builds the subtrees of the inner children `inner` (whose roots go to nodes
    /// `first..`) on several threads, each into its own arrays, then appends them in
    /// order with their indices moved: exactly the arrays the one-thread recursion
    /// writes, which appends each subtree in full before the next.
    fn build_in_parallel(&mut self, first: usize, inner: &[Run], depth: usize) {
        // The children's runs are disjoint; cut the slice into them, in order.
        let mut order: Vec<usize> = (0..inner.len()).collect();
        order.sort_by_key(|&k| inner[k].begin);
        let mut parts: Vec<Option<(&mut [Prim], Run)>> = inner.iter().map(|_| None).collect();
        let mut rest: &mut [Prim] = self.prims;
        let mut offset = 0;
        for &k in &order {
            let r = inner[k];
            let tail = std::mem::take(&mut rest);
            let (_, tail) = tail.split_at_mut(r.begin - offset);
            let (part, tail) = tail.split_at_mut(r.len());
            rest = tail;
            offset = r.end;
            let local = Run {
                begin: 0,
                end: r.len(),
                ..r
            };
            parts[k] = Some((part, local));
        }
        let built: Vec<(Vec<CwBvhNode>, Vec<u32>)> = parts
            .into_par_iter()
            .flatten()
            .map(|(prims, run)| {
                let mut sub = Builder {
                    prims,
                    nodes: Vec::new(),
                    order: Vec::new(),
                    parallel_subtrees: self.parallel_subtrees,
                    bins: Box::new(EMPTY_BINS),
                };
                sub.reserve_for(run.len());
                sub.nodes.push(CwBvhNode::default());
                sub.build_node(0, run, depth);
                (sub.nodes, sub.order)
            })
            .collect();
        for (k, (nodes, order)) in built.into_iter().enumerate() {
            // Room for this subtree alone, whose arrays are freed before the next is
            // appended, so the arrays' total stays that of the tree (see
            // `Builder::reserve_for`).
            self.nodes.reserve_exact(nodes.len() - 1);
            self.order.reserve_exact(order.len());
            // Local node `j >= 1` goes to `base + j - 1`, local node 0 to its slot.
            let base = (self.nodes.len() - 1) as u32;
            let primitive_offset = self.order.len() as u32;
            for (j, mut node) in nodes.into_iter().enumerate() {
                node.child_base_idx += base;
                node.primitive_base_idx += primitive_offset;
                if j == 0 {
                    self.nodes[first + k] = node;
                } else {
                    self.nodes.push(node);
                }
            }
            self.order.extend_from_slice(&order);
        }
    }

    /// Reserves the node and order arrays for a tree over `n` primitives that this
    /// builder builds alone: a wide node per about five primitives is typical (the
    /// vector grows if not), and reserving it all keeps growth by doubling from
    /// holding up to twice the room. A tree that will be built in parallel reserves
    /// nothing: its subtrees are built into arrays of their own and appended one by
    /// one, each freed once appended (`build_in_parallel`), so room reserved here
    /// would sit empty beside the subtrees' arrays, about 20 bytes a primitive more
    /// at the build's memory peak.
    fn reserve_for(&mut self, n: usize) {
        if n < self.parallel_subtrees {
            self.nodes.reserve_exact(n / 5 + 1);
            self.order.reserve_exact(n);
        }
    }

    /// Splits a run of more than one primitive in two non-empty runs.
    fn split(&mut self, run: Run, median: bool) -> (Run, Run) {
        let c = run.centroids;
        let extent = [0, 1, 2].map(|a| c.max[a] - c.min[a]);
        let plane = if median || extent.iter().all(|&d| !(d > 0.0)) {
            None
        } else {
            self.best_plane(&run, extent)
        };
        match plane {
            Some((axis, bin)) => {
                let k = bin_scale(extent[axis]);
                let lo = c.min[axis];
                // `bin_of(x, lo, k) < bin` for the plane's bin (in `1..BINS`): a
                // truncation below a whole number `bin >= 1` is below it exactly when
                // the value is, and a clamped one too; NaN, whose bin is 0, is on the
                // left as there (`!(x >= bin)`).
                let bin = bin as f32;
                partition(self.prims, run, |p| {
                    !((p.bounds.centroid2()[axis] - lo) * k >= bin)
                })
            }
            None => {
                // By count: the median along the longest centroid axis (or any, if
                // the centroids coincide).
                let axis = (0..3)
                    .max_by(|&a, &b| extent[a].total_cmp(&extent[b]))
                    .unwrap_or(0);
                let slice = &mut self.prims[run.begin..run.end];
                let half = slice.len() / 2;
                slice.select_nth_unstable_by(half, |p, q| {
                    let (cp, cq) = (p.bounds.centroid2()[axis], q.bounds.centroid2()[axis]);
                    cp.total_cmp(&cq).then(p.index.cmp(&q.index))
                });
                let mid = run.begin + half;
                (self.run(run.begin, mid), self.run(mid, run.end))
            }
        }
    }

    /// The bounds of a run of the index array.
    fn run(&self, begin: usize, end: usize) -> Run {
        let mut r = Run {
            begin,
            end,
            bounds: Box32::EMPTY,
            centroids: Box32::EMPTY,
        };
        for p in &self.prims[begin..end] {
            let b = &p.bounds;
            r.bounds.grow(b);
            r.centroids.grow_point(b.centroid2());
        }
        r
    }

    /// The axis and first right-hand bin of the cheapest SAH plane, or `None` if no
    /// plane separates the centroids.
    fn best_plane(&mut self, run: &Run, extent: [f32; 3]) -> Option<(usize, usize)> {
        let scale = extent.map(bin_scale);
        let lo = run.centroids.min;
        // A centroid's three bins are found together ([`bins_of`]); an axis with no
        // extent, whose bins the sweep below skips, maps everything to its bin 0
        // rather than being tested for in the loop.
        let lo3 = Vec3A::from(lo);
        let scale3 = Vec3A::from(std::array::from_fn(|a| {
            if extent[a] > 0.0 { scale[a] } else { 0.0 }
        }));
        let prims = &self.prims[run.begin..run.end];
        // Large runs are binned in parallel, each chunk into bins of its own. Bin
        // boxes merge by `min` and `max` and counts by sums, all exact, so the result
        // does not depend on the chunking or the thread count.
        let merged: Box<Bins>;
        let (bins, filled_bins) = if prims.len() >= PARALLEL_BINNING {
            let (bins, masks) = prims
                .par_chunks(PARALLEL_BINNING / 4)
                .map(|chunk| {
                    let mut bins = Box::new(EMPTY_BINS);
                    let masks = bin_into(chunk, &mut bins, lo3, scale3);
                    (bins, masks)
                })
                .reduce_with(|(mut x, m), (y, n)| {
                    for (x, y) in x.iter_mut().flatten().zip(y.iter().flatten()) {
                        // `y.min(x)` keeps `x` where the two are equal, as the bins do.
                        x.0 = y.0.min(x.0);
                        x.1 = y.1.max(x.1);
                        x.2 += y.2;
                    }
                    (x, [0, 1, 2].map(|a| m[a] | n[a]))
                })
                .expect("a run this long has chunks");
            merged = bins;
            (&*merged, masks)
        } else {
            let masks = bin_into(prims, &mut self.bins, lo3, scale3);
            (&*self.bins, masks)
        };
        let mut best: Option<(f32, usize, usize)> = None;
        for a in 0..3 {
            if !(extent[a] > 0.0) {
                continue;
            }
            // Only the planes just after a non-empty bin are candidates: the planes
            // across a gap of empty bins cut the same two sets, at the same cost, and
            // the first of them is the one kept (costs are compared with `<`, in
            // order of the plane). So the sweeps run over the non-empty bins alone
            // (few, for the many small runs near the leaves), and pick the plane the
            // sweep over all bins would: empty bins leave the boxes' `grow` and the
            // counts unchanged, so every cost has the same bits.
            let mut filled = [0usize; BINS];
            let mut len = 0;
            let mut mask = filled_bins[a];
            while mask != 0 {
                filled[len] = mask.trailing_zeros() as usize;
                len += 1;
                mask &= mask - 1;
            }
            if len < 2 {
                continue;
            }
            // Costs of the right-hand sides from each non-empty bin on: right-hand
            // sweep first.
            // The boxes grow as the bins did, and their areas are `Box32::half_area`'s.
            let mut right_cost = [0.0f32; BINS];
            let empty = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
            let grow = |(min, max, count): (Vec3A, Vec3A, u32), bin: &(Vec3A, Vec3A, u32)| {
                (bin.0.min(min), bin.1.max(max), count + bin.2)
            };
            let mut acc = empty;
            for j in (1..len).rev() {
                acc = grow(acc, &bins[a][filled[j]]);
                right_cost[j] = half_area(acc.0, acc.1) * acc.2 as f32;
            }
            let mut acc = empty;
            for j in 0..len - 1 {
                acc = grow(acc, &bins[a][filled[j]]);
                let cost = half_area(acc.0, acc.1) * acc.2 as f32 + right_cost[j + 1];
                if cost.is_finite() && best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, a, filled[j] + 1));
                }
            }
        }
        if prims.len() < PARALLEL_BINNING {
            // Empty the builder's bins for the next run: only those used.
            for (axis, mut mask) in self.bins.iter_mut().zip(filled_bins) {
                while mask != 0 {
                    axis[mask.trailing_zeros() as usize] = EMPTY_BIN;
                    mask &= mask - 1;
                }
            }
        }
        best.map(|(_, a, bin)| (a, bin))
    }
}

/// A bin of the SAH: the box around the primitives in it (as `Vec3A`s: `minps` and
/// `maxps` grow it where `Box32::grow` takes six scalar selects, with the same bits,
/// as `b.min(acc)` keeps `acc` where the two are equal, as `grow`'s `if b < acc`
/// does) and their count.
type Bin = (Vec3A, Vec3A, u32);
const EMPTY_BIN: Bin = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0);
/// The bins of the three axes.
type Bins = [[Bin; BINS]; 3];
const EMPTY_BINS: Bins = [[EMPTY_BIN; BINS]; 3];

/// Bins `prims` into `bins` (which must hold nothing in the bins it is given) by their
/// centroids, the bins of an axis `lo + i / scale` wide; returns the bins used, a
/// bit per bin and axis.
#[inline]
fn bin_into(prims: &[Prim], bins: &mut Bins, lo: Vec3A, scale: Vec3A) -> [u32; 3] {
    let mut used = [0u32; 3];
    for p in prims {
        let b = &p.bounds;
        let (min, max) = (Vec3A::from(b.min), Vec3A::from(b.max));
        let at = bins_of(min + max, lo, scale);
        for a in 0..3 {
            let bin = &mut bins[a][at[a]];
            bin.0 = min.min(bin.0);
            bin.1 = max.max(bin.1);
            bin.2 += 1;
            used[a] |= 1 << at[a];
        }
    }
    used
}

/// `x.floor().clamp(0.0, 255.0) as u8`, without the library call `floor` is in
/// baseline x86-64 (no SSE4.1): truncation is the floor of a value in `[0, 255)`.
#[inline]
fn floor_byte(x: f64) -> u8 {
    if x >= 255.0 {
        255
    } else if x > 0.0 {
        x as u8
    } else {
        0 // negative, zero or NaN
    }
}

/// `x.ceil().clamp(0.0, 255.0) as u8`, as [`floor_byte`]: the truncation, plus one
/// where it fell short.
#[inline]
fn ceil_byte(x: f64) -> u8 {
    if x > 254.0 {
        255
    } else if x > 0.0 {
        let t = x as u8;
        t + u8::from(f64::from(t) < x)
    } else {
        0 // negative, zero or NaN
    }
}

/// The factor mapping a centroid offset to a bin.
fn bin_scale(extent: f32) -> f32 {
    BINS as f32 * (1.0 - 1e-6) / extent
}

/// The bin of centroid coordinate `c`: the definition, which the builder computes in
/// cheaper forms ([`bins_of`] for binning, a comparison in `Builder::split`) that
/// the tests hold to it. (Through `i32`, whose saturating conversion gives the same
/// bin as `usize`'s for every input, negative and NaN included.)
#[cfg(test)]
fn bin_of(c: f32, lo: f32, scale: f32) -> usize {
    (((c - lo) * scale) as i32).clamp(0, BINS as i32 - 1) as usize
}

/// [`Box32::half_area`] of the box from `min` to `max`, the same arithmetic.
#[inline(always)]
fn half_area(min: Vec3A, max: Vec3A) -> f32 {
    let d = (max - min).to_array().map(|x| x.max(0.0));
    d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
}

/// The bins of a centroid `c` along the three axes: `bin_of` of each coordinate,
/// the same bins, with vector operations on all three at once. The product is
/// clamped to `[0, BINS - 1]` before it is truncated rather than after (the same bin
/// for every input, NaN included: `maxps` gives its second operand, `0`, for a
/// NaN), and the truncation of a value in that range is its floor: the nearest
/// integer (adding and taking away `2^23` rounds to it, exactly), less one where that
/// is above the value. The integer is then read from the bits of `floor + 2^23`
/// (masked to `BINS - 1`, which changes nothing in range and spares the bounds
/// checks where the bins are indexed).
#[inline(always)]
fn bins_of(c: Vec3A, lo: Vec3A, scale: Vec3A) -> [usize; 3] {
    const MAGIC: f32 = 8_388_608.0; // 2^23
    let x = ((c - lo) * scale)
        .max(Vec3A::ZERO)
        .min(Vec3A::splat((BINS - 1) as f32));
    let nearest = (x + Vec3A::splat(MAGIC)) - Vec3A::splat(MAGIC);
    let floor = nearest - Vec3A::select(nearest.cmpgt(x), Vec3A::ONE, Vec3A::ZERO);
    (floor + Vec3A::splat(MAGIC))
        .to_array()
        .map(|v| (v.to_bits().wrapping_sub(MAGIC.to_bits()) as usize) & (BINS - 1))
}

/// Moves the primitives of `run` for which `left` holds to its front; returns the two
/// runs, with their bounds (found on the way).
fn partition(prims: &mut [Prim], run: Run, left: impl Fn(&Prim) -> bool) -> (Run, Run) {
    let empty = |begin, end| Run {
        begin,
        end,
        bounds: Box32::EMPTY,
        centroids: Box32::EMPTY,
    };
    let (mut l, mut r) = (empty(run.begin, run.begin), empty(run.begin, run.end));
    // Both sides' boxes and centroid boxes as `Vec3A` (as in `best_plane`'s bins: the
    // same bits as `Box32::grow`), written back at the end.
    let mut acc = [[Vec3A::INFINITY, Vec3A::NEG_INFINITY]; 4];
    for k in run.begin..run.end {
        let p = prims[k];
        let side = if left(&p) {
            prims.swap(l.end, k);
            l.end += 1;
            0
        } else {
            2
        };
        let (min, max) = (Vec3A::from(p.bounds.min), Vec3A::from(p.bounds.max));
        let c = min + max;
        let [b, cb] = &mut acc[side..side + 2] else {
            unreachable!("two boxes a side")
        };
        *b = [min.min(b[0]), max.max(b[1])];
        *cb = [c.min(cb[0]), c.max(cb[1])];
    }
    let boxed = |[min, max]: [Vec3A; 2]| Box32 {
        min: min.to_array(),
        max: max.to_array(),
    };
    (l.bounds, l.centroids) = (boxed(acc[0]), boxed(acc[1]));
    (r.bounds, r.centroids) = (boxed(acc[2]), boxed(acc[3]));
    r.begin = l.end;
    (l, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_planes_are_the_clamped_floor_and_ceiling() {
        let mut xs = vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            -1e300,
            1e300,
        ];
        xs.extend((-4000..4000).map(|k| f64::from(k) * 0.0703125));
        xs.extend([
            254.0,
            254.5,
            254.999_999_9,
            255.0,
            255.000_01,
            0.5e-300,
            1.0 - 1e-16,
        ]);
        for x in xs {
            assert_eq!(floor_byte(x), x.floor().clamp(0.0, 255.0) as u8, "{x}");
            assert_eq!(ceil_byte(x), x.ceil().clamp(0.0, 255.0) as u8, "{x}");
        }
    }

    /// Bin coordinates that test a binning: NaN, infinities, signed zeros, huge and
    /// tiny values, every multiple of 1/64 across the bins and past both ends, and
    /// the floats on either side of each whole number (where truncation, rounding
    /// and comparison part).
    fn awkward_floats() -> Vec<f32> {
        let mut xs = vec![
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
            0.0,
            1e30,
            -1e30,
            f32::MIN_POSITIVE,
            1e-40,
        ];
        xs.extend((-700..1700).map(|k| k as f32 / 64.0));
        for k in 0..=17 {
            let x = k as f32;
            xs.extend([x.next_down(), x, x.next_up(), x + 0.5]);
        }
        xs.extend([
            15.999_999,
            2.0f32.powi(23),
            2.0f32.powi(31),
            2.0f32.powi(40),
        ]);
        xs
    }

    /// Where a centroid lies from the run's low corner, and its bins' widths.
    const FRAMES: [(f32, f32); 4] = [(0.0, 1.0), (-3.25, 0.37), (1e-3, 1e3), (2.5, 16.0)];

    #[test]
    fn bins_through_i32_are_the_bins_through_usize() {
        let usize_bin = |x: f32| (x as usize).min(BINS - 1);
        for x in awkward_floats() {
            assert_eq!(bin_of(x, 0.0, 1.0), usize_bin(x), "{x}");
        }
    }

    #[test]
    fn the_partition_test_is_the_bin_comparison() {
        let xs = awkward_floats();
        for (lo, scale) in FRAMES {
            for bin in 1..BINS {
                for &c in &xs {
                    let by_bin = bin_of(c, lo, scale) < bin;
                    let by_value = !((c - lo) * scale >= bin as f32);
                    assert_eq!(by_value, by_bin, "{c} {lo} {scale} {bin}");
                }
            }
        }
    }

    #[test]
    fn the_three_bins_at_once_are_the_bins_one_by_one() {
        let xs = awkward_floats();
        for (lo, scale) in FRAMES {
            for w in xs.chunks(3) {
                let c = [w[0], w.get(1).copied().unwrap_or(0.5), w[w.len() - 1]];
                let one_by_one = c.map(|x| bin_of(x, lo, scale));
                let at_once = bins_of(Vec3A::from(c), Vec3A::splat(lo), Vec3A::splat(scale));
                assert_eq!(at_once, one_by_one, "{c:?} {lo} {scale}");
            }
        }
    }

    /// Random small boxes (a seeded generator, so every run builds the same input).
    fn boxes(n: usize) -> Vec<Prim> {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        (0..n)
            .map(|i| {
                let c = [next(), next(), next()];
                let h = 0.01 * (next() + 1.0) + 1e-5;
                Prim {
                    bounds: Box32 {
                        min: c.map(|x| x - h),
                        max: c.map(|x| x + h),
                    },
                    index: i as u32,
                }
            })
            .collect()
    }

    #[test]
    fn the_tree_does_not_depend_on_threads_or_on_building_in_parallel() {
        let prims = boxes(60_000);
        let sequential = build_with(prims.clone(), usize::MAX);
        let pool = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
        };
        for threads in [1, 3] {
            let parallel = pool(threads).install(|| build_with(prims.clone(), 1000));
            assert!(parallel.nodes == sequential.nodes, "{threads} threads");
            assert_eq!(parallel.primitive_indices, sequential.primitive_indices);
            assert_no_slack(&parallel);
        }
        assert_no_slack(&sequential);
    }

    /// The built arrays hold no room beyond their contents (the mesh's memory).
    fn assert_no_slack(bvh: &CwBvh) {
        assert_eq!(bvh.nodes.capacity(), bvh.nodes.len());
        assert_eq!(
            bvh.primitive_indices.capacity(),
            bvh.primitive_indices.len()
        );
    }

    #[test]
    fn every_primitive_sits_in_one_leaf_whose_boxes_enclose_it() {
        let prims = boxes(5_000);
        let bvh = build(prims.clone());
        let mut seen = vec![0u32; prims.len()];
        // Walk the tree with the dequantised boxes of each node's children.
        let mut stack = vec![0usize];
        while let Some(index) = stack.pop() {
            let node = &bvh.nodes[index];
            let step = node
                .e
                .map(|e| f64::from(f32::from_bits(u32::from(e) << 23)));
            for slot in 0..8 {
                let meta = node.child_meta[slot];
                if meta == 0 {
                    continue;
                }
                let q = [
                    (node.child_min_x[slot], node.child_max_x[slot]),
                    (node.child_min_y[slot], node.child_max_y[slot]),
                    (node.child_min_z[slot], node.child_max_z[slot]),
                ];
                let plane = |a: usize, v: u8| f64::from(node.p[a]) + step[a] * f64::from(v);
                let inside = |b: &Box32| {
                    (0..3).all(|a| {
                        plane(a, q[a].0) <= f64::from(b.min[a])
                            && f64::from(b.max[a]) <= plane(a, q[a].1)
                    })
                };
                if meta & 0b1_1000 == 0b1_1000 {
                    let child = node.child_base_idx as usize
                        + (u32::from(node.imask) & ((1u32 << slot) - 1)).count_ones() as usize;
                    stack.push(child);
                } else {
                    let first = (node.primitive_base_idx + u32::from(meta & 0b1_1111)) as usize;
                    for i in first..first + (meta >> 5).count_ones() as usize {
                        let p = &prims[bvh.primitive_indices[i] as usize];
                        assert!(inside(&p.bounds), "primitive {i} outside its leaf box");
                        seen[p.index as usize] += 1;
                    }
                }
            }
        }
        assert!(
            seen.iter().all(|&n| n == 1),
            "every primitive in exactly one leaf"
        );
    }
}
