//! Our own traversal of obvhs's compressed 8-wide BVH layout ([`CwBvh`]).
//!
//! obvhs's traversal visits a node's children in the fixed order of the ray's octant
//! and tests the primitives of every leaf child of a node before any of its inner
//! children; its stack holds 32 groups. Here every hit child, leaf or inner, is put on
//! a stack of `(child, entry distance)` sorted far to near, so the nearest child is
//! visited first and an entry whose box starts beyond the best hit so far is dropped
//! when it is popped (Wald et al., "Embree: A Kernel Framework for Efficient CPU Ray
//! Tracing", SIGGRAPH 2014, §3.3, describe the same ordered wide traversal). Children
//! are tested eight at a time by a slab test written as plain loops over `[f32; 8]`,
//! which the compiler turns into SIMD.
//!
//! The layout (Ylitie, Karras, Laine, HPG 2017, as obvhs stores it): a node keeps its
//! box's low corner `p`, a power-of-two scale per axis `2^(e - 127)`, and for each of
//! its eight child slots the child box quantised to bytes, `p + scale * q`, rounded
//! outward. `child_meta` tells inner children (`24 + slot`, the node index is
//! `child_base_idx` plus the number of inner slots before it) from leaves (offset of
//! the first primitive from `primitive_base_idx` in the low five bits, the count in
//! unary in the high three), `0` for an empty slot.
//!
//! The ray is the conservative `f32` ray of [`super::bvh`]: its origin is a little
//! before every hit, so entry distances are clamped at zero, and its `tmax` is rounded
//! up. Component inverses follow obvhs's `safe_inverse` (a component below
//! `f32::EPSILON` in size is inverted as `±1 / f32::EPSILON`), whose effect on the
//! boxes the padding of [`super::bvh`] accounts for.

use super::simd::Isa;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::ray::Ray as Ray32;
use rt_math::{Vec3A, Vec4};

/// The deepest tree traversed here (nested calls, one per few levels, take what the
/// stack cannot hold); deeper trees are traversed as a BVH2.
pub(crate) const MAX_DEPTH: usize = 64;

/// A stack entry: an inner node (`code < LEAF`) or a leaf (`LEAF | first << 2 |
/// count`), with the distance at which the ray enters its box.
#[derive(Clone, Copy, Default)]
struct Entry {
    code: u32,
    t: f32,
}

const LEAF: u32 = 1 << 31;

/// The per-ray constants of the slab test.
struct SlabRay {
    origin: Vec3A,
    inv: Vec3A,
}

impl SlabRay {
    #[inline(always)]
    fn new(ray: &Ray32) -> Self {
        // obvhs's `Ray::new` has inverted the direction already, by `safe_inverse`
        // (finite: a component below `f32::EPSILON` in size gives `±1 / EPSILON`).
        SlabRay {
            origin: ray.origin,
            inv: ray.inv_direction,
        }
    }
}

/// A node's eight child boxes in the frame's `f32`, converted once for all the rays
/// that test them: the quantised planes (in `I`'s layout), the node's low corner and
/// per-axis scale (a plane lies at `p + scale * q`).
struct ChildPlanes<I: Isa> {
    q: I::Planes,
    p: Vec3A,
    extent: Vec3A,
}

impl<I: Isa> ChildPlanes<I> {
    #[inline(always)]
    fn of(isa: I, node: &CwBvhNode) -> Self {
        let [ex, ey, ez] = node.e.map(|e| f32::from_bits(u32::from(e) << 23));
        let u = |bytes: &[u8; 8]| u64::from_le_bytes(*bytes);
        ChildPlanes {
            q: isa.planes(
                [
                    u(&node.child_min_x),
                    u(&node.child_min_y),
                    u(&node.child_min_z),
                ],
                [
                    u(&node.child_max_x),
                    u(&node.child_max_y),
                    u(&node.child_max_z),
                ],
            ),
            p: Vec3A::from(node.p),
            extent: Vec3A::new(ex, ey, ez),
        }
    }

    /// The ray's entry distances into the eight boxes within `[0, t_max]` (infinity
    /// where it misses), and the mask of the slots it hits (empty slots included: the
    /// caller masks them).
    #[inline(always)]
    fn entries(&self, isa: I, ray: &SlabRay, t_max: f32) -> ([f32; 8], u32) {
        let scale = (self.extent * ray.inv).to_array();
        let offset = ((self.p - ray.origin) * ray.inv).to_array();
        isa.entries(&self.q, scale, offset, t_max)
    }
}

/// The ray's entry distances into the eight child boxes of `node` within `[0, t_max]`,
/// and the mask of the slots it hits (empty slots never are).
#[inline(always)]
fn child_entries(isa: impl Isa, node: &CwBvhNode, ray: &SlabRay, t_max: f32) -> ([f32; 8], u32) {
    let (near, mask) = ChildPlanes::of(isa, node).entries(isa, ray, t_max);
    (near, mask & nonempty_slots(node))
}

/// The mask of a node's non-empty child slots (non-zero `child_meta` bytes), without
/// branches: the high bit of each byte of `high` is set where the byte is non-zero,
/// and the multiplication gathers those bits into the top byte.
#[inline(always)]
fn nonempty_slots(node: &CwBvhNode) -> u32 {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    let m = u64::from_le_bytes(node.child_meta);
    let high = ((m & LOW7).wrapping_add(LOW7) | m) & !LOW7;
    ((high >> 7).wrapping_mul(0x0102_0408_1020_4080) >> 56) as u32
}

/// The stack code of child slot `c` of `node` (which must not be empty).
#[inline(always)]
fn child_code(node: &CwBvhNode, c: usize) -> u32 {
    let meta = u32::from(node.child_meta[c]);
    if meta & 0b1_1000 == 0b1_1000 {
        let slot = (meta & 0b1_1111) - 24;
        node.child_base_idx + (u32::from(node.imask) & ((1u32 << slot) - 1)).count_ones()
    } else {
        let first = node.primitive_base_idx + (meta & 0b1_1111);
        let count = (meta >> 5).count_ones();
        LEAF | first << 2 | count
    }
}

/// Prefetches inner node `code` (both cache lines an 80-byte node may straddle).
#[inline(always)]
fn prefetch_node(bvh: &CwBvh, code: u32) {
    let at = bvh.nodes.as_ptr().wrapping_add(code as usize);
    super::simd::prefetch(at);
    super::simd::prefetch(at.cast::<u8>().wrapping_add(64));
}

/// A stack entry with the distance it is sorted by.
trait Sorted: Copy {
    fn t(&self) -> f32;
}

impl Sorted for Entry {
    #[inline(always)]
    fn t(&self) -> f32 {
        self.t
    }
}

impl Sorted for PacketEntry {
    #[inline(always)]
    fn t(&self) -> f32 {
        self.t
    }
}

/// Pushes `entry` onto `stack[..top]`, whose entries from `base` on (the children of
/// the node at hand) are sorted far to near: an insertion, so that the nearest is on
/// top.
#[inline(always)]
fn push_sorted<E: Sorted>(stack: &mut [E; STACK], base: usize, top: &mut usize, entry: E) {
    let mut j = *top;
    while j > base && stack[j - 1].t() < entry.t() {
        stack[j] = stack[j - 1];
        j -= 1;
    }
    stack[j] = entry;
    *top += 1;
}

/// The primitives of a leaf code.
#[inline(always)]
fn leaf_range(code: u32) -> std::ops::Range<usize> {
    let first = ((code & !LEAF) >> 2) as usize;
    first..first + (code & 3) as usize
}

/// What a closest-hit traversal asks of the primitives: a trait rather than a closure,
/// so that the test of a primitive can be `#[inline(always)]` into the traversal (a
/// closure's body cannot be marked so, and the compiler left the triangle test out of
/// line, where it missed the traversal's run-time instruction set: `simd.rs`).
pub(crate) trait PrimitiveTest {
    /// Tests primitive `i`: the new `tmax` (`f32` in the frame) if it found a nearer
    /// hit, `None` otherwise.
    fn test(&mut self, i: usize) -> Option<f32>;

    /// Primitive `i` will soon be tested: a chance to prefetch its data.
    #[inline(always)]
    fn prefetch(&self, _i: usize) {}
}

impl<F: FnMut(usize) -> Option<f32>> PrimitiveTest for F {
    #[inline(always)]
    fn test(&mut self, i: usize) -> Option<f32> {
        self(i)
    }
}

/// Closest-hit traversal: `test` tests each primitive whose box the ray reaches
/// before the best hit so far.
#[inline(always)]
pub(crate) fn closest_hit(isa: impl Isa, bvh: &CwBvh, ray: &Ray32, mut test: impl PrimitiveTest) {
    if !bvh.nodes.is_empty() {
        let mut t_max = ray.tmax;
        closest_from(isa, bvh, &SlabRay::new(ray), 0, &mut t_max, &mut test);
    }
}

/// The stack is small, so that setting it up costs little per ray; a traversal that
/// would overflow it continues below the current node in a nested call.
const STACK: usize = 32;

/// [`closest_from`] called for a subtree the stack cannot hold: a call of its own,
/// so that the traversal itself is inlined into its callers (and compiled with their
/// target features, see `dispatch.rs`) while the rare deep case recurses here.
#[inline(never)]
fn closest_nested(
    isa: impl Isa,
    bvh: &CwBvh,
    slab: &SlabRay,
    root: u32,
    t_max: &mut f32,
    test: &mut impl PrimitiveTest,
) {
    closest_from(isa, bvh, slab, root, t_max, test);
}

/// [`closest_hit`] below node `root`, with the current `t_max`.
#[inline(always)]
fn closest_from(
    isa: impl Isa,
    bvh: &CwBvh,
    slab: &SlabRay,
    root: u32,
    t_max: &mut f32,
    test: &mut impl PrimitiveTest,
) {
    let mut stack = [Entry::default(); STACK];
    let mut top = 0usize;
    let mut current = Entry { code: root, t: 0.0 };
    loop {
        if current.t <= *t_max {
            if current.code & LEAF != 0 {
                for i in leaf_range(current.code) {
                    if let Some(t) = test.test(i) {
                        *t_max = t;
                    }
                }
            } else if top + 8 > STACK {
                closest_nested(isa, bvh, slab, current.code, t_max, test);
            } else {
                let node = &bvh.nodes[current.code as usize];
                let (entries, mut mask) = child_entries(isa, node, slab, *t_max);
                // Push the hit children far to near (insertion into the sorted top of
                // the stack), then continue with the nearest.
                let base = top;
                while mask != 0 {
                    let c = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let entry = Entry {
                        code: child_code(node, c),
                        t: entries[c],
                    };
                    // Its memory is fetched while nearer children are worked on.
                    if entry.code & LEAF == 0 {
                        prefetch_node(bvh, entry.code);
                    } else {
                        test.prefetch(leaf_range(entry.code).start);
                    }
                    push_sorted(&mut stack, base, &mut top, entry);
                }
            }
        }
        if top == 0 {
            return;
        }
        top -= 1;
        current = stack[top];
    }
}

/// The most rays traced together by a packet query (`Mesh::closest_triangles`).
pub const PACKET: usize = 8;

/// What a packet traversal asks of the primitives: a leaf's primitive is loaded once
/// ([`PacketTest::load`]) and tested against each ray of the packet that reaches it.
pub(crate) trait PacketTest {
    /// A primitive's data, loaded once for all the rays that test it.
    type Prim;

    /// Loads primitive `i`.
    fn load(&self, i: usize) -> Self::Prim;

    /// Tests primitive `i` (loaded as `prim`) against ray `r` of the packet: the ray's
    /// new `tmax` if it found a nearer hit, `None` otherwise.
    fn test(&mut self, r: usize, prim: &Self::Prim, i: usize) -> Option<f32>;

    /// Primitive `i` will soon be tested: a chance to prefetch its data.
    #[inline(always)]
    fn prefetch(&self, _i: usize) {}
}

/// A stack entry of the packet traversal: a node or leaf code (as [`Entry`]), the
/// rays of the packet that hit its box, and the nearest of their entry distances.
#[derive(Clone, Copy, Default)]
struct PacketEntry {
    code: u32,
    rays: u32,
    t: f32,
}

/// The transpose of an 8 x 8 bit matrix held row by row in the bytes of `x` (bit
/// `8 i + j` goes to bit `8 j + i`), by three rounds of swapping blocks (Warren,
/// "Hacker's Delight", 2nd ed., 2013, §7-3).
#[inline(always)]
fn transpose8(mut x: u64) -> u64 {
    let t = (x ^ (x >> 7)) & 0x00aa_00aa_00aa_00aa;
    x ^= t ^ (t << 7);
    let t = (x ^ (x >> 14)) & 0x0000_cccc_0000_cccc;
    x ^= t ^ (t << 14);
    let t = (x ^ (x >> 28)) & 0x0000_0000_f0f0_f0f0;
    x ^= t ^ (t << 28);
    x
}

/// Closest-hit traversal of up to [`PACKET`] rays together: the rays of `active`
/// (bit `r` for `rays[r]`). Each node is fetched and dequantised once for all of
/// them, and each ray tests it as [`closest_hit`] would; a child is visited by the
/// rays that hit it, nearest first by the nearest of their entries, and a ray leaves
/// an entry once its best hit is nearer than the entry's distance. Every ray tests
/// every primitive whose box it reaches before its best hit, as [`closest_hit`] does,
/// so the answers are the same where the test's answer does not depend on the order
/// primitives are tested in.
#[inline(always)]
pub(crate) fn closest_hit_packet(
    isa: impl Isa,
    bvh: &CwBvh,
    rays: &[Ray32; PACKET],
    active: u32,
    mut test: impl PacketTest,
) {
    if bvh.nodes.is_empty() || active == 0 {
        return;
    }
    let slabs: [SlabRay; PACKET] = std::array::from_fn(|r| SlabRay::new(&rays[r]));
    let mut t_max: [f32; PACKET] = std::array::from_fn(|r| rays[r].tmax);
    let root = PacketEntry {
        code: 0,
        rays: active,
        t: 0.0,
    };
    packet_from(isa, bvh, &slabs, root, &mut t_max, &mut test);
}

/// [`packet_from`] called for a subtree the stack cannot hold (see
/// [`closest_nested`]).
#[inline(never)]
fn packet_nested(
    isa: impl Isa,
    bvh: &CwBvh,
    slabs: &[SlabRay; PACKET],
    root: PacketEntry,
    t_max: &mut [f32; PACKET],
    test: &mut impl PacketTest,
) {
    packet_from(isa, bvh, slabs, root, t_max, test);
}

/// The rays of `rays` whose best hit is not nearer than `t`.
#[inline(always)]
fn still_open(t_max: &[f32; PACKET], rays: u32, t: f32) -> u32 {
    let t = Vec4::splat(t);
    let lo = Vec4::from_slice(&t_max[..4]).cmpge(t).bitmask();
    let hi = Vec4::from_slice(&t_max[4..]).cmpge(t).bitmask();
    rays & (lo | hi << 4)
}

/// [`closest_hit_packet`] below `root`.
#[inline(always)]
fn packet_from(
    isa: impl Isa,
    bvh: &CwBvh,
    slabs: &[SlabRay; PACKET],
    root: PacketEntry,
    t_max: &mut [f32; PACKET],
    test: &mut impl PacketTest,
) {
    let mut stack = [PacketEntry::default(); STACK];
    let mut top = 0usize;
    let mut current = root;
    loop {
        let open = still_open(t_max, current.rays, current.t);
        if open != 0 {
            if current.code & LEAF != 0 {
                for i in leaf_range(current.code) {
                    let prim = test.load(i);
                    let mut rays = open;
                    while rays != 0 {
                        let r = rays.trailing_zeros() as usize;
                        rays &= rays - 1;
                        if let Some(t) = test.test(r, &prim, i) {
                            t_max[r] = t;
                        }
                    }
                }
            } else if top + 8 > STACK {
                let entry = PacketEntry {
                    rays: open,
                    ..current
                };
                packet_nested(isa, bvh, slabs, entry, t_max, test);
            } else {
                let node = &bvh.nodes[current.code as usize];
                let planes = ChildPlanes::of(isa, node);
                let nonempty = nonempty_slots(node);
                // Per ray, which children it hits (byte `r` of `hits`), and per child
                // the nearest entry of the rays that hit it.
                let mut hits = 0u64;
                let mut nearest = [Vec4::INFINITY; 2];
                let mut rays = open;
                while rays != 0 {
                    let r = rays.trailing_zeros() as usize;
                    rays &= rays - 1;
                    let (near, mask) = planes.entries(isa, &slabs[r], t_max[r]);
                    hits |= u64::from(mask & nonempty) << (8 * r);
                    // Missed slots' distances are infinite. (An empty slot's may not
                    // be; it is never read.)
                    for h in 0..2 {
                        nearest[h] = nearest[h].min(Vec4::from_slice(&near[4 * h..4 * h + 4]));
                    }
                }
                // Byte `c`: the rays that hit child `c`.
                let by_child = transpose8(hits).to_le_bytes();
                let mut entries = [0.0f32; 8];
                entries[..4].copy_from_slice(&nearest[0].to_array());
                entries[4..].copy_from_slice(&nearest[1].to_array());
                // The children any ray hits: the OR of the bytes of `hits`.
                let mut any = hits | hits >> 32;
                any |= any >> 16;
                any |= any >> 8;
                let mut mask = (any & 0xff) as u32;
                let base = top;
                while mask != 0 {
                    let c = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let entry = PacketEntry {
                        code: child_code(node, c),
                        rays: u32::from(by_child[c]),
                        t: entries[c],
                    };
                    if entry.code & LEAF == 0 {
                        prefetch_node(bvh, entry.code);
                    } else {
                        test.prefetch(leaf_range(entry.code).start);
                    }
                    push_sorted(&mut stack, base, &mut top, entry);
                }
            }
        }
        if top == 0 {
            return;
        }
        top -= 1;
        current = stack[top];
    }
}

/// What an any-hit packet traversal asks of the primitives (see [`PacketTest`]).
pub(crate) trait PacketAnyTest {
    /// A primitive's data, loaded once for all the rays that test it.
    type Prim;

    /// Loads primitive `i`.
    fn load(&self, i: usize) -> Self::Prim;

    /// True if primitive `i` (loaded as `prim`) blocks ray `r` of the packet.
    fn test(&mut self, r: usize, prim: &Self::Prim, i: usize) -> bool;
}

/// Any-hit traversal of up to [`PACKET`] rays together (shadow rays): the rays of
/// `active` visit the tree as in [`closest_hit_packet`], in no particular order, and
/// a ray leaves the traversal at its first blocking primitive. Returns the mask of
/// the rays that found one: for each, what [`any_leaf`] with a test that stops at a
/// blocking primitive answers, since both visit every primitive whose box the ray
/// crosses until one blocks.
#[inline(always)]
pub(crate) fn any_hit_packet(
    isa: impl Isa,
    bvh: &CwBvh,
    rays: &[Ray32; PACKET],
    active: u32,
    mut test: impl PacketAnyTest,
) -> u32 {
    if bvh.nodes.is_empty() || active == 0 {
        return 0;
    }
    let packet = ShadowPacket {
        slabs: std::array::from_fn(|r| SlabRay::new(&rays[r])),
        t_max: std::array::from_fn(|r| rays[r].tmax),
    };
    let mut blocked = 0;
    any_packet_from(isa, bvh, &packet, (0, active), &mut blocked, &mut test);
    blocked
}

/// The rays of a shadow packet as the slab test takes them, with their far ends.
struct ShadowPacket {
    slabs: [SlabRay; PACKET],
    t_max: [f32; PACKET],
}

/// [`any_packet_from`] for a subtree the stack cannot hold (see [`closest_nested`]).
#[inline(never)]
fn any_packet_nested(
    isa: impl Isa,
    bvh: &CwBvh,
    packet: &ShadowPacket,
    root: (u32, u32),
    blocked: &mut u32,
    test: &mut impl PacketAnyTest,
) {
    any_packet_from(isa, bvh, packet, root, blocked, test);
}

/// [`any_hit_packet`] below `root` (a node code and the rays that visit it); sets the
/// bits of `blocked` of the rays that find a blocking primitive.
#[inline(always)]
fn any_packet_from(
    isa: impl Isa,
    bvh: &CwBvh,
    packet: &ShadowPacket,
    root: (u32, u32),
    blocked: &mut u32,
    test: &mut impl PacketAnyTest,
) {
    let (slabs, t_max) = (&packet.slabs, &packet.t_max);
    let rays = root.1;
    let mut stack = [(0u32, 0u32); STACK];
    let mut top = 0usize;
    let mut current = root;
    loop {
        let open = current.1 & !*blocked;
        if open != 0 {
            let code = current.0;
            if code & LEAF != 0 {
                for i in leaf_range(code) {
                    let prim = test.load(i);
                    let mut rays = open & !*blocked;
                    while rays != 0 {
                        let r = rays.trailing_zeros() as usize;
                        rays &= rays - 1;
                        if test.test(r, &prim, i) {
                            *blocked |= 1 << r;
                        }
                    }
                }
            } else if top + 8 > STACK {
                any_packet_nested(isa, bvh, packet, (code, open), blocked, test);
            } else {
                let node = &bvh.nodes[code as usize];
                let planes = ChildPlanes::of(isa, node);
                let nonempty = nonempty_slots(node);
                let mut hits = 0u64;
                let mut rays = open;
                while rays != 0 {
                    let r = rays.trailing_zeros() as usize;
                    rays &= rays - 1;
                    let (_, mask) = planes.entries(isa, &slabs[r], t_max[r]);
                    hits |= u64::from(mask & nonempty) << (8 * r);
                }
                let by_child = transpose8(hits).to_le_bytes();
                for (c, &rays) in by_child.iter().enumerate() {
                    if rays != 0 {
                        let code = child_code(node, c);
                        if code & LEAF == 0 {
                            prefetch_node(bvh, code);
                        }
                        stack[top] = (code, u32::from(rays));
                        top += 1;
                    }
                }
            }
        }
        // Done when the stack is empty or every ray of this traversal is blocked.
        if top == 0 || rays & !*blocked == 0 {
            return;
        }
        top -= 1;
        current = stack[top];
    }
}

/// Visits every primitive in a leaf whose box the ray crosses within `[0, tmax]`, in
/// no particular order, until `visit` returns true; returns whether it did.
#[inline(always)]
pub(crate) fn any_leaf(
    isa: impl Isa,
    bvh: &CwBvh,
    ray: &Ray32,
    mut visit: impl FnMut(usize) -> bool,
) -> bool {
    !bvh.nodes.is_empty() && any_from(isa, bvh, &SlabRay::new(ray), ray.tmax, 0, &mut visit)
}

/// [`any_from`] for a subtree the stack cannot hold (see [`closest_nested`]).
#[inline(never)]
fn any_nested(
    isa: impl Isa,
    bvh: &CwBvh,
    slab: &SlabRay,
    t_max: f32,
    root: u32,
    visit: &mut impl FnMut(usize) -> bool,
) -> bool {
    any_from(isa, bvh, slab, t_max, root, visit)
}

/// [`any_leaf`] below node `root`.
#[inline(always)]
fn any_from(
    isa: impl Isa,
    bvh: &CwBvh,
    slab: &SlabRay,
    t_max: f32,
    root: u32,
    visit: &mut impl FnMut(usize) -> bool,
) -> bool {
    let mut stack = [0u32; STACK];
    let mut top = 0usize;
    let mut current = root;
    loop {
        if current & LEAF != 0 {
            for i in leaf_range(current) {
                if visit(i) {
                    return true;
                }
            }
        } else if top + 8 > STACK {
            if any_nested(isa, bvh, slab, t_max, current, visit) {
                return true;
            }
        } else {
            let node = &bvh.nodes[current as usize];
            let (_, mut mask) = child_entries(isa, node, slab, t_max);
            while mask != 0 {
                let c = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let code = child_code(node, c);
                if code & LEAF == 0 {
                    prefetch_node(bvh, code);
                }
                stack[top] = code;
                top += 1;
            }
        }
        if top == 0 {
            return false;
        }
        top -= 1;
        current = stack[top];
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn transpose8_swaps_rows_and_columns() {
        let mut state = 0x0123_4567_89ab_cdefu64;
        for _ in 0..1000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let t = super::transpose8(state);
            for i in 0..8 {
                for j in 0..8 {
                    assert_eq!(state >> (8 * i + j) & 1, t >> (8 * j + i) & 1);
                }
            }
        }
    }

    use super::*;
    use crate::accel::sah::{Box32, Prim};
    use crate::accel::simd::Baseline;

    /// `n` copies of one box: every child of every node is hit, so the stack fills
    /// and the traversal must continue in nested calls.
    fn stack_of_boxes(n: usize) -> CwBvh {
        let prims = (0..n)
            .map(|i| Prim {
                bounds: Box32 {
                    min: [-0.5; 3],
                    max: [0.5; 3],
                },
                index: i as u32,
            })
            .collect();
        crate::accel::sah::build(prims)
    }

    fn ray_through_the_box() -> Ray32 {
        Ray32::new(
            [-2.0, 0.1, 0.2].into(),
            [1.0, 0.0, 0.0].into(),
            0.0,
            f32::INFINITY,
        )
    }

    #[test]
    fn every_primitive_is_visited_once_however_deep_the_stack() {
        for n in [1, 2, 3, 4, 9, 100, 50_000] {
            let bvh = stack_of_boxes(n);
            let mut seen = vec![0u32; n];
            let stopped = any_leaf(Baseline, &bvh, &ray_through_the_box(), |i| {
                seen[i] += 1;
                false
            });
            assert!(!stopped);
            assert!(seen.iter().all(|&k| k == 1), "{n} boxes");
            let mut tested = vec![0u32; n];
            closest_hit(Baseline, &bvh, &ray_through_the_box(), |i| {
                tested[i] += 1;
                None
            });
            assert!(tested.iter().all(|&k| k == 1), "{n} boxes, closest hit");
        }
    }

    #[test]
    fn a_ray_beside_the_boxes_visits_nothing() {
        let bvh = stack_of_boxes(1000);
        let ray = Ray32::new(
            [-2.0, 0.7, 0.0].into(),
            [1.0, 0.0, 0.0].into(),
            0.0,
            f32::INFINITY,
        );
        assert!(!any_leaf(Baseline, &bvh, &ray, |_| true));
        // And a hit shrinks the range: after the first, only the rest of its leaf (at
        // most three primitives in all) is tested.
        let bvh = stack_of_boxes(64);
        let mut tested = 0;
        closest_hit(Baseline, &bvh, &ray_through_the_box(), |_| {
            tested += 1;
            Some(-1.0)
        });
        assert!(
            tested <= 3,
            "entries beyond the best hit are dropped: {tested}"
        );
    }
}
