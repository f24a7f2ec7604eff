//! Acceleration: the BVH that meshes and the scene's solids are traced through.
//!
//! - `bvh.rs`: the frame. A [`bvh::Bvh`] maps each `f64` ray into a conservative
//!   `f32` segment (clipped to the padded bounds, scaled to the unit box) and back,
//!   so that `f32` boxes never lose a hit; primitives are asked through trait
//!   visitors ([`bvh::ClosestTest`]) that inline into the traversal.
//! - `sah.rs`: the builder, binned SAH writing obvhs's compressed 8-wide nodes.
//! - `wide.rs`: the node format's reading (dequantised child boxes) and the ordered
//!   closest-hit and any-hit traversals, which prefetch each child they push.
//! - `oriented.rs`: a binary tree of oriented boxes for the slivers an axis-aligned
//!   box bounds badly (a fan of thin triangles), all in `f64`, beside a mesh's BVH.
//! - `round.rs`: directed rounding to `f32`, shared by the frame and the builder.
//! - `simd.rs`: the run-time choice of instruction set and the prefetch hint, the
//!   crate's only `unsafe`.
//!
//! Dependencies run one way: `bvh` uses `sah`, `wide` and `round`; `sah` uses
//! `round`; `wide` uses `simd`; `oriented` stands alone; nothing here uses the shapes or the meshes.

//!
//! Measured and left out (callgrind, 100,000 of the glmark2 bunny's camera rays,
//! `cargo xtask bench-embree`'s set): a pre-filter of each leaf's triangles in `f32`
//! lanes, from 16-bit copies of their corners (18 bytes a triangle, within the
//! memory bound) with a proven error bound, the exact `f64` test kept for the
//! triangles it could not rule out. It ruled out 97-99.6% of the misses, yet the
//! queries took 12% more instructions (1,211 to 1,359 a ray): the exact test rejects
//! a triangle it misses in about 40 instructions, and the pre-filter of a leaf (nine
//! words to widen and convert, the sheared corners, three edge functions and their
//! bounds) cost about 170, while a camera ray meets 0.8 leaves of 2-3 triangles. In
//! wall time (the full dragon, `embree_rays`, two interleaved runs) camera rays were
//! 18% slower and incoherent ones 3-9% faster. Leaves stored as `f32` would skip the
//! conversion but exceed 64 bytes a triangle beside the `f64` points the exact test
//! needs.

pub(crate) mod bvh;
pub(crate) mod oriented;
pub(crate) mod round;
pub(crate) mod sah;
pub(crate) mod simd;
pub(crate) mod wide;
