//! Triangle meshes: built point by point and face by face ([`MeshBuilder`]), traced
//! through one obvhs BVH each (and slivers across the axes, if they would crowd it,
//! through a tree of oriented boxes beside it: [`Mesh::oriented_triangle_count`]),
//! with the watertight triangle test, and closed meshes
//! usable in set operations through a robust [`Mesh::contains`]. A closed convex mesh
//! of at most 32 face planes and no vertex normals (the regular polyhedra) is traced
//! by its face planes instead, the same surface faster ([`Mesh::convex_planes`],
//! [`MeshBuilder::with_convex_planes`]).
//!
//! A [`Mesh`] is immutable once built and is shared by [`std::sync::Arc`]: a scene that
//! places the same mesh many times (`Solid::Mesh(arc.clone()).transformed(t)`) keeps
//! one copy of its triangles and one BVH. Rays reach it in the mesh's own space.
//!
//! Hits follow the conventions of every shape (see the crate docs): `t_min < t <
//! t_max`, `Hit::normal` is the unit geometric normal of the triangle hit, on the side
//! its counter-clockwise winding faces, and `Hit::entering` is `dir · normal < 0`, which
//! for a closed, outward-wound mesh means the ray enters the solid. Each face's
//! surface tag is reported, and [`Hit::prim`] names the triangle. Interpolated vertex
//! normals for smooth shading come from [`Mesh::normal_at`], which
//! [`crate::Aggregate::shading_normal`] asks for a hit on a mesh anywhere in a solid's
//! tree ([`Hit::mesh`] says which); texture coordinates, given per face corner
//! ([`MeshBuilder::add_face_with_uvs`]), are interpolated by [`Mesh::uv_at`].
//!
//! Scene file (once rt-scene reads meshes; the polyhedra of [`polyhedra`] by name):
//! ```toml
//! [solids.ico]
//! icosahedron = { center = [-2, 0, -50], scale = 1 }
//! ```

mod arrays;
mod builder;
mod convex;
mod copies;

pub mod polyhedra;
pub mod triangle;

pub use crate::accel::bvh::BvhKind;
pub use crate::accel::wide::PACKET;
pub use arrays::{ArrayMesh, DegenerateFaces};
pub use builder::{COMPACT_FROM, MeshBuilder, MeshError};

use crate::accel::bvh::Bvh;
use crate::accel::oriented::{OrientedTree, split_skewed};
use crate::accel::simd::{Baseline, Isa};
use crate::hit::{count_of_pair, for_each_of_pair, nearest_of_pair};
use crate::{Aabb, Hit, SurfaceTag};
use convex::ConvexPlanes;
use rayon::prelude::*;
use rt_math::{DVec2, DVec3, Ray};
use std::fmt;
use triangle::{WatertightRay, closest_point, triangle_normal};

/// The least cosine between the directions of a packet's first and last rays for the
/// packet to be traced together (`Mesh::coherent`).
const COHERENT_COS: f64 = 0.9;
/// The farthest a packet's last ray may start from its first ray's origin, as a
/// fraction of the mesh's diagonal, for the packet to be traced together
/// (`Mesh::coherent`).
const COHERENT_SPREAD: f64 = 0.125;

/// Crossings closer than this (relative to `max(1, |t|)`) with opposite senses are a
/// ray grazing the mesh, and cancel (the value `csg.rs` uses for simultaneity).
const SAME_T: f64 = 1e-12;

/// A point closer to the surface than this fraction of the mesh's size counts as on
/// it, so inside.
const ON_SURFACE: f64 = 1e-12;

/// The padding of the oriented tree's boxes, relative to the mesh's size: far above
/// their rounding errors and the on-surface tolerance ([`ON_SURFACE`]), far below any
/// triangle's width that matters.
const ORIENTED_PAD: f64 = 1e-9;

/// The directions [`Mesh::contains`] counts crossings along, tried in order until one
/// gives a clean count. Chosen off every axis, diagonal and polyhedron symmetry line.
const CONTAINS_DIRECTIONS: [DVec3; 3] = [
    DVec3::new(0.285_437_521_9, 0.503_297_310_4, 0.815_618_943_3),
    DVec3::new(-0.712_393_816_5, 0.136_578_002_7, -0.688_343_512_1),
    DVec3::new(0.224_911_073_4, -0.951_262_334_8, 0.210_864_917_6),
];

/// A closest-hit result before the full [`Hit`] record is made: which triangle, where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// The triangle, as numbered by the mesh (see [`Mesh::triangle`]).
    pub triangle: usize,
    /// The ray parameter.
    pub t: f64,
    /// True if the ray meets the triangle's front.
    pub entering: bool,
}

/// The triangle test of a closest-hit query, kept by the BVH's traversal (a type
/// of its own so that it is inlined there: see `accel::bvh::ClosestTest`).
struct Nearest<'a, F> {
    /// The ray's frame, set up by `start` once the ray is found to reach the box
    /// (most camera rays of a small mesh miss it: they skip the division).
    test: WatertightRay,
    ray: &'a Ray,
    corners: F,
    /// Where triangle 0's hot data starts, and the bytes a triangle.
    hot: (*const u8, usize),
    t_min: f64,
    best: Option<TriangleHit>,
}

/// Tests triangle `i` (corners `a, b, c`) for a hit nearer than `t_far`, the distance
/// of `best` (or the query's far end if there is none yet), and keeps it in `best`: its
/// `t` if it is kept. A hit at exactly `t_far` is kept if `best` holds a triangle of a
/// higher index: of the triangles at the nearest distance the lowest-numbered wins,
/// whatever order the traversal tests them in (single rays and packets do differ).
#[inline(always)]
fn keep_nearer(
    ray: &WatertightRay,
    [a, b, c]: [DVec3; 3],
    i: usize,
    t_min: f64,
    t_far: f64,
    best: &mut Option<TriangleHit>,
) -> Option<f64> {
    let crossing = ray.intersect(a, b, c, t_min, t_far.next_up())?;
    if crossing.t == t_far && best.is_none_or(|b| b.triangle < i) {
        return None;
    }
    *best = Some(TriangleHit {
        triangle: i,
        t: crossing.t,
        entering: crossing.entering,
    });
    Some(crossing.t)
}

impl<F: Fn(usize) -> [DVec3; 3]> crate::accel::bvh::ClosestTest for &mut Nearest<'_, F> {
    #[inline(always)]
    fn start(&mut self) {
        self.test = WatertightRay::new(self.ray);
    }

    #[inline(always)]
    fn test(&mut self, i: usize, t_far: f64) -> Option<f64> {
        keep_nearer(
            &self.test,
            (self.corners)(i),
            i,
            self.t_min,
            t_far,
            &mut self.best,
        )
    }

    #[inline(always)]
    fn prefetch(&self, i: usize) {
        let (base, size) = self.hot;
        crate::accel::simd::prefetch(base.wrapping_add(i * size));
    }
}

/// The triangle test of a packet query: [`Nearest`] for each ray of a packet.
struct NearestPacket<F> {
    tests: [WatertightRay; PACKET],
    corners: F,
    hot: (*const u8, usize),
    t_min: f64,
    best: [Option<TriangleHit>; PACKET],
}

impl<F: Fn(usize) -> [DVec3; 3]> crate::accel::bvh::PacketClosestTest for NearestPacket<F> {
    type Prim = [DVec3; 3];

    #[inline(always)]
    fn load(&self, i: usize) -> [DVec3; 3] {
        (self.corners)(i)
    }

    #[inline(always)]
    fn test(&mut self, r: usize, prim: &[DVec3; 3], i: usize, t_far: f64) -> Option<f64> {
        keep_nearer(
            &self.tests[r],
            *prim,
            i,
            self.t_min,
            t_far,
            &mut self.best[r],
        )
    }

    #[inline(always)]
    fn prefetch(&self, i: usize) {
        let (base, size) = self.hot;
        crate::accel::simd::prefetch(base.wrapping_add(i * size));
    }
}

/// A packet query ([`Mesh::closest_triangles`]) for the copy compiled for the CPU.
struct PacketQuery<'a> {
    mesh: &'a Mesh,
    rays: &'a [Ray],
    t_min: f64,
    t_max: f64,
    out: &'a mut [Option<TriangleHit>],
}

impl crate::accel::simd::Kernel for PacketQuery<'_> {
    type Output = ();

    #[inline(always)]
    fn run(self, isa: impl Isa) {
        for (rays, out) in self.rays.chunks(PACKET).zip(self.out.chunks_mut(PACKET)) {
            self.mesh
                .closest_packet_here(isa, rays, self.t_min, self.t_max, out);
        }
    }
}

/// The triangle test of an any-hit packet query: does triangle `i` block ray `r`.
struct BlockerPacket<F> {
    tests: [WatertightRay; PACKET],
    corners: F,
    t_min: f64,
    t_max: [f64; PACKET],
}

impl<F: Fn(usize) -> [DVec3; 3]> crate::accel::bvh::PacketAnyTest for BlockerPacket<F> {
    type Prim = [DVec3; 3];

    #[inline(always)]
    fn load(&self, i: usize) -> [DVec3; 3] {
        (self.corners)(i)
    }

    #[inline(always)]
    fn test(&mut self, r: usize, &[a, b, c]: &[DVec3; 3], _: usize) -> bool {
        self.tests[r]
            .intersect(a, b, c, self.t_min, self.t_max[r])
            .is_some()
    }
}

/// An any-hit packet query ([`Mesh::any_hits`]) for the copy compiled for the CPU.
struct AnyPacketQuery<'a> {
    mesh: &'a Mesh,
    rays: &'a [Ray],
    t_min: f64,
    t_max: &'a [f64],
    out: &'a mut [bool],
}

impl crate::accel::simd::Kernel for AnyPacketQuery<'_> {
    type Output = ();

    #[inline(always)]
    fn run(self, isa: impl Isa) {
        let chunks = self.rays.chunks(PACKET).zip(self.t_max.chunks(PACKET));
        for ((rays, t_max), out) in chunks.zip(self.out.chunks_mut(PACKET)) {
            let blocked = self.mesh.any_packet_here(isa, rays, self.t_min, t_max);
            for (r, out) in out.iter_mut().enumerate() {
                *out = blocked >> r & 1 != 0;
            }
        }
    }
}

/// A mesh query, run through `accel::simd` in the copy compiled for the CPU: the
/// closest triangle (`ANY = false`) or whether any is hit (`ANY = true`).
struct Query<'a, const ANY: bool> {
    mesh: &'a Mesh,
    ray: &'a Ray,
    t_min: f64,
    t_max: f64,
}

impl crate::accel::simd::Kernel for Query<'_, false> {
    type Output = Option<TriangleHit>;

    #[inline(always)]
    fn run(self, isa: impl Isa) -> Option<TriangleHit> {
        self.mesh
            .closest_triangle_here(isa, self.ray, self.t_min, self.t_max)
    }
}

impl crate::accel::simd::Kernel for Query<'_, true> {
    type Output = bool;

    #[inline(always)]
    fn run(self, isa: impl Isa) -> bool {
        self.mesh
            .any_hit_here(isa, self.ray, self.t_min, self.t_max)
    }
}

/// A triangle mesh with its BVH. See the module docs.
pub struct Mesh {
    points: Vec<DVec3>,
    normals: Option<Vec<DVec3>>,
    /// Per triangle, in BVH order, the texture coordinates of its corners; empty if
    /// the mesh has none.
    uvs: Vec<[DVec2; 3]>,
    /// Per triangle, in BVH order: the corner positions (the traversal's hot data, read
    /// front to back; empty for a compact mesh, which reads them through the point
    /// indices, see [`MeshBuilder::compact`]), the point indices, the face it came
    /// from, and its tag.
    corners: Vec<[DVec3; 3]>,
    triangles: Vec<[u32; 3]>,
    faces: Vec<u32>,
    tags: Vec<SurfaceTag>,
    /// The tag of every triangle when `tags` is empty (all faces share one tag, the
    /// common case, which then costs nothing per triangle).
    tag: SurfaceTag,
    /// The tag of the first face added, which [`Mesh::interior_tag`] reports.
    interior_tag: SurfaceTag,
    face_count: usize,
    closed: bool,
    /// The distance below which a point counts as on the surface.
    on_surface: f64,
    /// The tight box around all triangles.
    bounds: Aabb,
    /// The BVH over triangles `0..k`, in the tree's order.
    bvh: Bvh,
    /// The oriented tree over the skewed triangles (`k..k + oriented.len()`), which
    /// an axis-aligned box bounds badly; usually empty (see `accel/oriented.rs`).
    oriented: OrientedTree,
    /// For a closed convex mesh of few faces, its face planes, which answer every ray
    /// query in place of the BVH (see `convex.rs`).
    convex: Option<ConvexPlanes>,
}

impl fmt::Debug for Mesh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Mesh")
            .field("points", &self.points.len())
            .field("faces", &self.face_count)
            .field("triangles", &self.triangles.len())
            .field("vertex_normals", &self.normals.is_some())
            .field("uvs", &!self.uvs.is_empty())
            .field("closed", &self.closed)
            .field("bvh", &self.bvh)
            .field("oriented", &self.oriented.len())
            .field(
                "convex_planes",
                &self.convex.as_ref().map(ConvexPlanes::len),
            )
            .finish()
    }
}

/// The mesh's two trees over `subset` of its `n` triangles (all if `None`; input
/// indices, ascending): the BVH over those an axis-aligned box bounds well and the
/// oriented tree (boxes padded by `pad`) over the skewed rest, with the input index
/// of each of their positions, the BVH's first.
fn build_trees(
    subset: Option<&[u32]>,
    n: usize,
    corners_of: impl Fn(usize) -> [DVec3; 3] + Sync,
    box_of: impl Fn(usize) -> Aabb + Sync,
    kind: BvhKind,
    pad: f64,
) -> (Bvh, OrientedTree, Vec<u32>) {
    let count = subset.map_or(n, <[u32]>::len);
    let input = |k: usize| subset.map_or(k as u32, |s| s[k]);
    match split_skewed(count, |k| corners_of(input(k) as usize)) {
        None => {
            let (bvh, order) = Bvh::build(count, |k| box_of(input(k) as usize), kind);
            let order = match subset {
                None => order,
                Some(_) => order.iter().map(|&k| input(k as usize)).collect(),
            };
            (bvh, OrientedTree::default(), order)
        }
        Some((aligned, skewed)) => {
            let ((bvh, first), (oriented, second)) = rayon::join(
                || {
                    let box_of = |j: usize| box_of(input(aligned[j] as usize) as usize);
                    Bvh::build(aligned.len(), box_of, kind)
                },
                || {
                    let corners_of = |j: usize| corners_of(input(skewed[j] as usize) as usize);
                    OrientedTree::build(skewed.len(), corners_of, pad)
                },
            );
            let order = first
                .iter()
                .map(|&j| aligned[j as usize])
                .chain(second.iter().map(|&j| skewed[j as usize]))
                .map(|k| input(k as usize))
                .collect();
            (bvh, oriented, order)
        }
    }
}

/// Meshes are equal if they hold the same points, normals and triangles with the same
/// tags and texture coordinates (the BVH follows from those).
impl PartialEq for Mesh {
    fn eq(&self, other: &Self) -> bool {
        self.points == other.points
            && self.normals == other.normals
            && self.triangles == other.triangles
            && self.uvs == other.uvs
            && self.faces == other.faces
            && self.tags == other.tags
            && (!self.tags.is_empty() || self.tag == other.tag)
    }
}

/// What [`MeshBuilder::build`] hands over: validated points and triangles (in the
/// order faces were added), the face of each triangle (empty: triangle `i` is face
/// `i`), their tags (`None`: all `tag`), and how to build.
struct Parts {
    points: Vec<DVec3>,
    normals: Option<Vec<DVec3>>,
    /// Per triangle, its corners' texture coordinates; empty for none.
    uvs: Vec<[DVec2; 3]>,
    triangles: Vec<[u32; 3]>,
    faces: Vec<u32>,
    tags: Option<Vec<SurfaceTag>>,
    tag: SurfaceTag,
    face_count: usize,
    kind: BvhKind,
    compact: bool,
    /// Whether a closed convex mesh of few faces may be traced by its planes.
    planes: bool,
}

impl Mesh {
    /// Assembles a validated mesh: builds the BVH and stores the triangles in its order.
    fn from_parts(parts: Parts) -> Mesh {
        let Parts {
            points,
            normals,
            uvs,
            triangles,
            faces,
            tags,
            tag,
            face_count,
            kind,
            compact,
            planes,
        } = parts;
        // One tag for all: keep none per triangle, and that one as the mesh's.
        let tag = match &tags {
            Some(t) if t.iter().all(|&x| x == t[0]) => t[0],
            _ => tag,
        };
        let tags = tags.filter(|t| t.iter().any(|&x| x != t[0]));
        // Triangles are still in the order faces were added: the first is face 0's.
        let interior_tag = tags.as_ref().map_or(tag, |t| t[0]);
        let corners_of = |t: &[u32; 3]| t.map(|i| points[i as usize]);
        let box_of = |i: usize| {
            let [a, b, c] = corners_of(&triangles[i]);
            Aabb::from_corners(a.min(b).min(c), a.max(b).max(c))
        };
        // Exact copies of a triangle (the same points in the same order, tag and
        // texture coordinates) stay out of the tree: a ray could only ever report
        // the first, and a million copies of one triangle would each be tested.
        let same = |a: usize, b: usize| {
            tags.as_ref().is_none_or(|t| t[a] == t[b]) && (uvs.is_empty() || uvs[a] == uvs[b])
        };
        // Whether the mesh is closed, and its copies, are found beside the BVH's
        // build, on the same pool, where the build's serial top levels leave threads
        // idle. (Every copy counts for closedness: a copied face leaves the mesh open,
        // as it is.) A mesh with copies, which is rare, is built again without them.
        // The mesh's size, which every tolerance is a fraction of.
        let bounds = triangles
            .par_iter()
            .with_min_len(1 << 12)
            .map(|t| {
                let [a, b, c] = corners_of(t);
                Aabb::from_corners(a.min(b).min(c), a.max(b).max(c))
            })
            .reduce(|| Aabb::EMPTY, Aabb::union);
        let size = bounds
            .min
            .abs()
            .max(bounds.max.abs())
            .max(bounds.max - bounds.min)
            .max_element();
        let trees = |subset: Option<&[u32]>| {
            build_trees(
                subset,
                triangles.len(),
                |i| corners_of(&triangles[i]),
                box_of,
                kind,
                ORIENTED_PAD * size,
            )
        };
        let ((closed, copies), (bvh, oriented, order)) = rayon::join(
            || {
                // A closed mesh uses each directed edge once, so it has no copies.
                let closed = is_closed(&triangles, points.len());
                let copies = if closed {
                    None
                } else {
                    copies::unique_triangles(&triangles, same)
                };
                (closed, copies)
            },
            || trees(None),
        );
        let (bvh, oriented, order) = match copies {
            None => (bvh, oriented, order),
            Some(copies) => {
                drop((bvh, oriented, order));
                let (bvh, oriented, mut order) = trees(Some(&copies.kept));
                // The copies after the trees' triangles: numbered, never traced.
                order.extend_from_slice(&copies.dropped);
                (bvh, oriented, order)
            }
        };
        // Each array in the tree's order; the old order is freed at once, not kept
        // (as a shadowed binding would be) through the allocation of the corners below.
        let triangles: Vec<[u32; 3]> = {
            let old = triangles;
            order.iter().map(|&i| old[i as usize]).collect()
        };
        // With no face map (every face one triangle), the face of a triangle is its
        // input index.
        let tags = tags.map_or_else(Vec::new, |t| order.iter().map(|&i| t[i as usize]).collect());
        let uvs = if uvs.is_empty() {
            uvs
        } else {
            let old = uvs;
            order.iter().map(|&i| old[i as usize]).collect()
        };
        let faces = if faces.is_empty() {
            order
        } else {
            let old = faces;
            let faces = order.iter().map(|&i| old[i as usize]).collect();
            drop(order);
            faces
        };
        // A compact mesh reads corners through the point indices: number the points
        // in the order the triangles (in BVH order) first use them, so that corners
        // read together lie together.
        let (points, normals, triangles) = if compact {
            renumber_points(points, normals, triangles)
        } else {
            (points, normals, triangles)
        };
        let corners = if compact {
            Vec::new()
        } else {
            triangles
                .iter()
                .map(|t| t.map(|i| points[i as usize]))
                .collect()
        };
        let on_surface = ON_SURFACE * size;
        // Vertex normals and texture coordinates interpolate over the triangle
        // actually hit, which the planes do not tell apart on a face of several
        // triangles.
        let convex = if planes && closed && normals.is_none() && uvs.is_empty() {
            let corners_of = |i: usize| triangles[i].map(|p| points[p as usize]);
            let tag_of = |i: usize| tags.get(i).copied().unwrap_or(tag);
            ConvexPlanes::of(&points, corners_of, tag_of, triangles.len(), size)
        } else {
            None
        };
        Mesh {
            points,
            normals,
            uvs,
            corners,
            triangles,
            faces,
            tags,
            tag,
            interior_tag,
            face_count,
            closed,
            on_surface,
            bounds,
            bvh,
            oriented,
            convex,
        }
    }

    /// The corner positions of triangle `i`.
    #[inline(always)]
    fn corners(&self, i: usize) -> [DVec3; 3] {
        match self.corners.get(i) {
            Some(&corners) => corners,
            None => self.indexed_corners(i),
        }
    }

    /// The corner positions of triangle `i`, through its point indices.
    #[inline(always)]
    fn indexed_corners(&self, i: usize) -> [DVec3; 3] {
        self.triangles[i].map(|p| self.points[p as usize])
    }

    /// The nearest crossing with `t_min < t < t_max`.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        if let Some(convex) = &self.convex {
            // The face planes, as `closest_triangle` traces them, keeping the span's
            // other end for `Hit::pair_gap` (where `count_hits` lists the pair: not for a
            // graze).
            let span = convex.span_with_faces(ray)?;
            let (t, entering) = nearest_of_pair((span.enter, span.leave), |t| *t, t_min, t_max)?;
            let triangle = span.triangle(entering);
            let hit = TriangleHit {
                triangle: triangle as usize,
                t,
                entering,
            };
            let listed = span.leave - span.enter > SAME_T * span.leave.abs().max(1.0);
            let record = self.hit_record(ray, &hit);
            return Some(match (listed, entering) {
                (false, _) => record,
                (true, true) => record.with_pair(span.leave),
                (true, false) => record.with_pair(span.enter),
            });
        }
        let hit = self.closest_triangle(ray, t_min, t_max)?;
        Some(self.hit_record(ray, &hit))
    }

    /// The first stage of [`Mesh::closest_hit`]: which triangle is hit nearest, and
    /// where, without the surface record. On an x86-64 CPU with AVX2 the traversal
    /// runs in a copy compiled for it, chosen at run time (`accel/simd.rs`): the same
    /// answers, bit for bit.
    #[inline]
    pub fn closest_triangle(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<TriangleHit> {
        crate::accel::simd::run(Query::<false> {
            mesh: self,
            ray,
            t_min,
            t_max,
        })
    }

    /// [`Mesh::closest_triangle`] for many rays: `out[k]` is the answer for `rays[k]`,
    /// bit for bit. The rays are traced in packets of [`PACKET`] consecutive rays that
    /// share each node's fetch and decoding, and each triangle's loads, which pays for
    /// coherent rays (those of neighbouring pixels, or a hit's shadow rays towards
    /// one light). A packet whose first and last rays differ much in direction or
    /// origin is traced ray by ray instead, which is cheaper for scattered rays. Of
    /// triangles hit at exactly the same distance, both report the lowest-numbered,
    /// so the order of the traversal does not matter.
    ///
    /// # Panics
    ///
    /// If `out` is not as long as `rays`.
    ///
    /// # Example
    ///
    /// A row of rays, as from neighbouring pixels, down onto a unit square:
    /// ```
    /// use rt_geom::MeshBuilder;
    /// use rt_math::{DVec3, Ray};
    ///
    /// let mut b = MeshBuilder::new();
    /// for (i, (x, y)) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].into_iter().enumerate() {
    ///     b.add_point(i, DVec3::new(x, y, 0.0)).unwrap();
    /// }
    /// b.add_quad([0, 1, 2, 3]).unwrap();
    /// let mesh = b.build().unwrap();
    /// let rays: Vec<Ray> = (0..20)
    ///     .map(|k| Ray::new(DVec3::new(0.05 + 0.06 * k as f64, 0.5, 2.0), -DVec3::Z))
    ///     .collect();
    /// let mut hits = vec![None; rays.len()];
    /// mesh.closest_triangles(&rays, 0.0, f64::INFINITY, &mut hits);
    /// for (ray, hit) in rays.iter().zip(&hits) {
    ///     assert_eq!(*hit, mesh.closest_triangle(ray, 0.0, f64::INFINITY));
    /// }
    /// assert_eq!(hits.iter().filter(|h| h.is_some()).count(), 16);
    /// ```
    pub fn closest_triangles(
        &self,
        rays: &[Ray],
        t_min: f64,
        t_max: f64,
        out: &mut [Option<TriangleHit>],
    ) {
        assert_eq!(rays.len(), out.len(), "one answer for each ray");
        crate::accel::simd::run(PacketQuery {
            mesh: self,
            rays,
            t_min,
            t_max,
            out,
        });
    }

    /// [`Mesh::closest_triangle`] in the build's baseline instruction set (or, inlined
    /// into `accel/simd.rs`, in the one the CPU was found to have).
    #[inline(always)]
    pub(crate) fn closest_triangle_here(
        &self,
        isa: impl Isa,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
    ) -> Option<TriangleHit> {
        if let Some(convex) = &self.convex {
            let span = convex.span_with_faces(ray)?;
            let (t, entering) = nearest_of_pair((span.enter, span.leave), |t| *t, t_min, t_max)?;
            let triangle = span.triangle(entering);
            return Some(TriangleHit {
                triangle: triangle as usize,
                t,
                entering,
            });
        }
        // The layout is chosen once per query, not per triangle: a branch per
        // triangle measured 9% slower on coherent rays.
        if self.corners.is_empty() {
            self.closest_triangle_by(isa, ray, t_min, t_max, |i| self.indexed_corners(i))
        } else {
            self.closest_triangle_by(isa, ray, t_min, t_max, |i| self.corners[i])
        }
    }

    /// [`Mesh::closest_triangles`] for one packet of at most [`PACKET`] rays, in the
    /// build's baseline instruction set (or, inlined into `accel/simd.rs`, in the one
    /// the CPU was found to have).
    #[inline(always)]
    fn closest_packet_here(
        &self,
        isa: impl Isa,
        rays: &[Ray],
        t_min: f64,
        t_max: f64,
        out: &mut [Option<TriangleHit>],
    ) {
        if self.convex.is_some() || !self.coherent(rays) {
            for (ray, out) in rays.iter().zip(out.iter_mut()) {
                *out = self.closest_triangle_here(isa, ray, t_min, t_max);
            }
        } else if self.corners.is_empty() {
            self.closest_packet_by(isa, rays, t_min, t_max, out, |i| self.indexed_corners(i));
        } else {
            self.closest_packet_by(isa, rays, t_min, t_max, out, |i| self.corners[i]);
        }
    }

    /// Whether a packet's rays look alike enough to be traced together: its last
    /// ray's direction within [`COHERENT_COS`] of its first ray's, and its origin
    /// within [`COHERENT_SPREAD`] of the mesh's diagonal of the first's (as the rays
    /// of neighbouring pixels, or shadow rays from nearby points to one light, are).
    /// Rays that are not, such as those of scattered hits, part at the first nodes and
    /// leave the packet traversal's shared work to one ray at a time, which costs
    /// more than tracing them alone: packets of the bunny's incoherent rays
    /// (`cargo xtask bench-embree`'s set) took 32% more instructions than the same rays
    /// one by one. Those are traced one by one, which costs coherent packets about 1%
    /// (checking every ray, not the ends, 3.5%). Either way the answers are the same,
    /// bit for bit.
    #[inline(always)]
    fn coherent(&self, rays: &[Ray]) -> bool {
        let (Some(first), Some(last)) = (rays.first(), rays.last()) else {
            return true;
        };
        let diagonal_sq = (self.bounds.max - self.bounds.min).length_squared();
        let cos = first.dir.dot(last.dir);
        (last.origin - first.origin).length_squared()
            <= COHERENT_SPREAD * COHERENT_SPREAD * diagonal_sq
            && cos > 0.0
            && cos * cos
                >= COHERENT_COS
                    * COHERENT_COS
                    * first.dir.length_squared()
                    * last.dir.length_squared()
    }

    #[inline(always)]
    fn closest_packet_by(
        &self,
        isa: impl Isa,
        rays: &[Ray],
        t_min: f64,
        t_max: f64,
        out: &mut [Option<TriangleHit>],
        corners: impl Fn(usize) -> [DVec3; 3],
    ) {
        let hot = if self.corners.is_empty() {
            (self.triangles.as_ptr().cast::<u8>(), size_of::<[u32; 3]>())
        } else {
            (self.corners.as_ptr().cast::<u8>(), size_of::<[DVec3; 3]>())
        };
        let mut nearest = NearestPacket {
            tests: std::array::from_fn(|r| match rays.get(r) {
                Some(ray) => WatertightRay::new(ray),
                None => WatertightRay::new(&rays[0]),
            }),
            corners,
            hot,
            t_min,
            best: [None; PACKET],
        };
        self.bvh
            .closest_hit_packet(isa, rays, t_min, t_max, &mut nearest);
        if self.oriented.len() > 0 {
            for (r, ray) in rays.iter().enumerate() {
                let mut best = nearest.best[r];
                let test = nearest.tests[r];
                self.closest_oriented(&test, ray, t_min, t_max, &nearest.corners, &mut best);
                nearest.best[r] = best;
            }
        }
        out.copy_from_slice(&nearest.best[..rays.len()]);
    }

    #[inline(always)]
    fn closest_triangle_by(
        &self,
        isa: impl Isa,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        corners: impl Fn(usize) -> [DVec3; 3],
    ) -> Option<TriangleHit> {
        // The hot data of triangle `i`, for prefetching: its corners, or in the
        // compact layout its point indices.
        let hot = if self.corners.is_empty() {
            (self.triangles.as_ptr().cast::<u8>(), size_of::<[u32; 3]>())
        } else {
            (self.corners.as_ptr().cast::<u8>(), size_of::<[DVec3; 3]>())
        };
        let mut nearest = Nearest {
            test: WatertightRay::UNSET,
            ray,
            corners,
            hot,
            t_min,
            best: None,
        };
        self.bvh.closest_hit(isa, ray, t_min, t_max, &mut nearest);
        if self.oriented.len() > 0 {
            let test = WatertightRay::new(ray);
            self.closest_oriented(
                &test,
                ray,
                t_min,
                t_max,
                &nearest.corners,
                &mut nearest.best,
            );
        }
        nearest.best
    }

    /// Carries a closest-hit query on into the oriented tree: its triangles are
    /// numbered after the BVH's, so of hits at the same distance the BVH's still win.
    #[inline(never)]
    fn closest_oriented(
        &self,
        test: &WatertightRay,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        corners: impl Fn(usize) -> [DVec3; 3],
        best: &mut Option<TriangleHit>,
    ) {
        let first = self.bvh.primitive_count();
        let t_far = best.map_or(t_max, |b| b.t);
        self.oriented.closest_hit(ray, t_min, t_far, |k, t_far| {
            keep_nearer(test, corners(first + k), first + k, t_min, t_far, best)
        });
    }

    /// The full hit record of a triangle hit (the second stage).
    #[inline]
    pub fn hit_record(&self, ray: &Ray, hit: &TriangleHit) -> Hit {
        let [a, b, c] = self.corners(hit.triangle);
        let point = ray.at(hit.t);
        let normal = triangle_normal(a, b, c).normalize();
        Hit {
            t: hit.t,
            point,
            normal,
            entering: hit.entering,
            tag: self.triangle_tag(hit.triangle),
            solid: crate::hit::NO_SOLID,
            prim: hit.triangle as u32,
            mesh: 0,
            local: point,
            local_normal: normal,
            pair_gap: crate::hit::NO_PAIR,
        }
    }

    /// True if any triangle crosses the ray with `t_min < t < t_max` (shadow rays:
    /// stops at the first one found, in no particular order). Dispatched as
    /// [`Mesh::closest_triangle`] is.
    #[inline]
    pub fn any_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        crate::accel::simd::run(Query::<true> {
            mesh: self,
            ray,
            t_min,
            t_max,
        })
    }

    /// [`Mesh::any_hit`] in the build's baseline instruction set (see
    /// [`Mesh::closest_triangle_here`]).
    #[inline(always)]
    pub(crate) fn any_hit_here(&self, isa: impl Isa, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        if let Some(convex) = &self.convex {
            return convex
                .span(ray)
                .is_some_and(|span| nearest_of_pair(span, |t| *t, t_min, t_max).is_some());
        }
        let test = WatertightRay::new(ray);
        let crosses = |[a, b, c]: [DVec3; 3]| test.intersect(a, b, c, t_min, t_max).is_some();
        let hit = if self.corners.is_empty() {
            self.bvh
                .any_hit(isa, ray, t_min, t_max, |i| crosses(self.indexed_corners(i)))
        } else {
            self.bvh
                .any_hit(isa, ray, t_min, t_max, |i| crosses(self.corners[i]))
        };
        hit || (self.oriented.len() > 0 && self.any_oriented(&test, ray, t_min, t_max))
    }

    /// True if a triangle of the oriented tree crosses the ray with `t_min < t <
    /// t_max`. Out of line, so that meshes without one trace the code they did.
    #[inline(never)]
    fn any_oriented(&self, test: &WatertightRay, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        let first = self.bvh.primitive_count();
        self.oriented.any_leaf(ray, t_min, t_max, |k| {
            let [a, b, c] = self.corners(first + k);
            test.intersect(a, b, c, t_min, t_max).is_some()
        })
    }

    /// [`Mesh::any_hit`] for many rays, each with its own far end (shadow rays
    /// towards lights at different distances): `out[k]` is `any_hit(&rays[k], t_min,
    /// t_max[k])`. Traced in packets of [`PACKET`] consecutive rays as
    /// [`Mesh::closest_triangles`] is; a ray leaves its packet at the first triangle
    /// that blocks it.
    ///
    /// # Panics
    ///
    /// If `t_max` or `out` is not as long as `rays`.
    pub fn any_hits(&self, rays: &[Ray], t_min: f64, t_max: &[f64], out: &mut [bool]) {
        assert_eq!(rays.len(), t_max.len(), "one far end for each ray");
        assert_eq!(rays.len(), out.len(), "one answer for each ray");
        crate::accel::simd::run(AnyPacketQuery {
            mesh: self,
            rays,
            t_min,
            t_max,
            out,
        });
    }

    /// [`Mesh::any_hits`] for one packet of at most [`PACKET`] rays: the mask of the
    /// blocked ones.
    #[inline(always)]
    fn any_packet_here(&self, isa: impl Isa, rays: &[Ray], t_min: f64, t_max: &[f64]) -> u32 {
        if self.convex.is_some() || !self.coherent(rays) {
            return rays
                .iter()
                .zip(t_max)
                .enumerate()
                .fold(0, |m, (r, (ray, &t))| {
                    m | u32::from(self.any_hit_here(isa, ray, t_min, t)) << r
                });
        }
        let tests = std::array::from_fn(|r| WatertightRay::new(rays.get(r).unwrap_or(&rays[0])));
        let far = std::array::from_fn(|r| t_max.get(r).copied().unwrap_or(0.0));
        let mut blocked = self.any_bvh_packet(isa, rays, t_min, t_max, tests, far);
        if self.oriented.len() > 0 {
            for (r, ray) in rays.iter().enumerate() {
                if blocked >> r & 1 == 0 && self.any_oriented(&tests[r], ray, t_min, t_max[r]) {
                    blocked |= 1 << r;
                }
            }
        }
        blocked
    }

    /// The BVH's part of [`Mesh::any_packet_here`].
    #[inline(always)]
    fn any_bvh_packet(
        &self,
        isa: impl Isa,
        rays: &[Ray],
        t_min: f64,
        t_max: &[f64],
        tests: [WatertightRay; PACKET],
        far: [f64; PACKET],
    ) -> u32 {
        if self.corners.is_empty() {
            let mut test = BlockerPacket {
                tests,
                corners: |i| self.indexed_corners(i),
                t_min,
                t_max: far,
            };
            self.bvh.any_hit_packet(isa, rays, t_min, t_max, &mut test)
        } else {
            let mut test = BlockerPacket {
                tests,
                corners: |i| self.corners[i],
                t_min,
                t_max: far,
            };
            self.bvh.any_hit_packet(isa, rays, t_min, t_max, &mut test)
        }
    }

    /// Appends every crossing with `t_min < t < t_max`, nearest first. A crossing
    /// through a shared edge or vertex is reported once; a ray that only grazes the
    /// surface (touching a silhouette edge) reports nothing there. Allocates only if
    /// `out` must grow.
    pub fn append_hits(&self, ray: &Ray, t_min: f64, t_max: f64, out: &mut Vec<Hit>) {
        if let Some(convex) = &self.convex {
            if let Some(span) = convex_crossing_span(convex, ray) {
                for_each_of_pair(
                    (span.enter, span.leave),
                    |t| *t,
                    t_min,
                    t_max,
                    |t, entering| {
                        let triangle = span.triangle(entering);
                        let hit = TriangleHit {
                            triangle: triangle as usize,
                            t,
                            entering,
                        };
                        out.push(self.hit_record(ray, &hit));
                    },
                );
            }
            return;
        }
        let start = out.len();
        let test = WatertightRay::new(ray);
        self.bvh
            .for_each_candidate(Baseline, ray, t_min, t_max, |i| {
                let [a, b, c] = self.corners(i);
                if let Some(crossing) = test.intersect(a, b, c, t_min, t_max) {
                    out.push(self.hit_record(
                        ray,
                        &TriangleHit {
                            triangle: i,
                            t: crossing.t,
                            entering: crossing.entering,
                        },
                    ));
                }
            });
        let first = self.bvh.primitive_count();
        self.oriented.any_leaf(ray, t_min, t_max, |k| {
            let [a, b, c] = self.corners(first + k);
            if let Some(crossing) = test.intersect(a, b, c, t_min, t_max) {
                let hit = TriangleHit {
                    triangle: first + k,
                    t: crossing.t,
                    entering: crossing.entering,
                };
                out.push(self.hit_record(ray, &hit));
            }
            false
        });
        out[start..].sort_unstable_by(|a, b| a.t.total_cmp(&b.t));
        // Cancel an entering and a leaving crossing at the same place: a graze, or two
        // parts of the surface touching.
        let mut kept = start;
        for read in start..out.len() {
            let hit = out[read];
            if kept > start {
                let last = out[kept - 1];
                if last.entering != hit.entering
                    && (hit.t - last.t).abs() <= SAME_T * hit.t.abs().max(1.0)
                {
                    kept -= 1;
                    continue;
                }
            }
            out[kept] = hit;
            kept += 1;
        }
        out.truncate(kept);
    }

    /// For a mesh traced by its face planes ([`Mesh::convex_planes`]), appends every
    /// crossing with `t_min < t < t_max` as a light record (see [`crate::csg`]), its
    /// triangle in [`crate::csg::Crossing::aux`]; any other mesh appends nothing
    /// (set operations ask this only of convex ones).
    pub(crate) fn append_crossings(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        out: &mut Vec<crate::csg::Crossing>,
    ) {
        let Some(convex) = &self.convex else { return };
        if let Some(span) = convex_crossing_span(convex, ray) {
            for_each_of_pair(
                (span.enter, span.leave),
                |t| *t,
                t_min,
                t_max,
                |t, entering| {
                    let triangle = span.triangle(entering);
                    out.push(crate::csg::Crossing::leaf(t, entering, triangle));
                },
            );
        }
    }

    /// The number of crossings [`Mesh::append_hits`] would append, without their
    /// records for a mesh traced by its face planes ([`Mesh::convex_planes`]); any
    /// other mesh makes the records in `scratch` (left as it was) and counts them.
    pub fn count_hits(&self, ray: &Ray, t_min: f64, t_max: f64, scratch: &mut Vec<Hit>) -> usize {
        let Some(convex) = &self.convex else {
            let start = scratch.len();
            self.append_hits(ray, t_min, t_max, scratch);
            let n = scratch.len() - start;
            scratch.truncate(start);
            return n;
        };
        convex_crossing_span(convex, ray).map_or(0, |span| {
            count_of_pair((span.enter, span.leave), t_min, t_max)
        })
    }

    /// True if `point` is inside or on the mesh. Only a closed mesh (see
    /// [`Mesh::is_closed`]) has an inside; an open one contains nothing.
    ///
    /// Counts signed crossings of a ray from the point (leaving +1, entering -1),
    /// which is the mesh's winding number about the point. The watertight test's
    /// symbolic perturbation (see [`triangle`]) makes that count exact even when the ray
    /// passes through edges and vertices or grazes the surface, so no case is
    /// ambiguous. As a guard against rounding in extreme cases, a count other than 0
    /// or 1 retries along other directions, and finally falls back to summing solid
    /// angles ([`Mesh::winding_number`]).
    pub fn contains(&self, point: DVec3) -> bool {
        let b = self.bounds;
        let near = Aabb::from_corners(b.min - self.on_surface, b.max + self.on_surface);
        if !self.closed || !near.contains(point) {
            return false;
        }
        if let Some(convex) = &self.convex {
            return convex.contains(point, self.on_surface);
        }
        for dir in CONTAINS_DIRECTIONS {
            match self.crossing_number(point, dir) {
                Crossings::OnSurface => return true,
                Crossings::Count(0) => return false,
                Crossings::Count(1) => return true,
                Crossings::Count(_) => {}
            }
        }
        self.winding_number(point) > 0.5
    }

    /// The signed number of crossings (leaving +1, entering -1) along the ray from
    /// `point` in direction `dir` (non-zero); or that the point is on the surface
    /// (within `1e-12` of the mesh's size of a triangle).
    /// For a closed mesh the count is the winding number about `point`, whatever the
    /// direction: [`Mesh::contains`] uses fixed directions, tests use grazing ones.
    pub fn crossing_number(&self, point: DVec3, dir: DVec3) -> Crossings {
        let dir = dir.try_normalize().unwrap_or(CONTAINS_DIRECTIONS[0]);
        let ray = Ray::new(point, dir);
        let test = WatertightRay::new(&ray);
        let tol = self.on_surface;
        let mut count = 0;
        let mut on_surface = false;
        // Every triangle within `tol` of the point is a candidate: its padded box holds
        // the start of the ray.
        let mut visit = |i: usize| {
            let [a, b, c] = self.corners(i);
            if let Some(crossing) = test.intersect(a, b, c, 0.0, f64::INFINITY) {
                count += if crossing.entering { -1 } else { 1 };
            }
            let near_box = point.cmpge(a.min(b).min(c) - tol).all()
                && point.cmple(a.max(b).max(c) + tol).all();
            if near_box && (closest_point(point, a, b, c) - point).length() <= tol {
                on_surface = true;
            }
        };
        self.bvh
            .for_each_candidate(Baseline, &ray, -tol, f64::INFINITY, &mut visit);
        let first = self.bvh.primitive_count();
        self.oriented.any_leaf(&ray, -tol, f64::INFINITY, |k| {
            visit(first + k);
            false
        });
        if on_surface {
            Crossings::OnSurface
        } else {
            Crossings::Count(count)
        }
    }

    /// The generalised winding number about `point`: the signed solid angle of all
    /// triangles over `4π` (1 inside a closed outward mesh, 0 outside). Exact and
    /// never ambiguous but linear in the triangle count; [`Mesh::contains`] needs it
    /// only as a last resort. Van Oosterom and Strackee, "The Solid Angle of a Plane
    /// Triangle", IEEE Trans. Biomed. Eng. 30(2), 1983; Jacobson, Kavan and
    /// Sorkine-Hornung, "Robust Inside-Outside Segmentation using Generalized Winding
    /// Numbers", SIGGRAPH 2013.
    pub fn winding_number(&self, point: DVec3) -> f64 {
        let total: f64 = (0..self.triangles.len())
            .map(|i| {
                let [a, b, c] = self.corners(i);
                let (a, b, c) = (a - point, b - point, c - point);
                let (la, lb, lc) = (a.length(), b.length(), c.length());
                let numerator = a.dot(b.cross(c));
                let denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
                2.0 * numerator.atan2(denominator)
            })
            .sum();
        total / (4.0 * std::f64::consts::PI)
    }

    /// The tight bounding box.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// True if the mesh has the compact layout (see [`MeshBuilder::compact`]).
    pub fn is_compact(&self) -> bool {
        self.corners.is_empty()
    }

    /// True if every edge is shared by exactly two triangles that run along it in
    /// opposite directions: the mesh bounds a solid and is consistently wound.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The heap memory the mesh holds (its arrays and its BVH), in bytes.
    pub fn heap_bytes(&self) -> usize {
        let vec3 = size_of::<DVec3>();
        self.points.capacity() * vec3
            + self.corners.capacity() * 3 * vec3
            + self.normals.as_ref().map_or(0, |n| n.capacity() * vec3)
            + self.uvs.capacity() * size_of::<[DVec2; 3]>()
            + self.triangles.capacity() * size_of::<[u32; 3]>()
            + self.faces.capacity() * size_of::<u32>()
            + self.tags.capacity() * size_of::<SurfaceTag>()
            + self.bvh.heap_bytes()
            + self.oriented.heap_bytes()
            + self.convex.as_ref().map_or(0, ConvexPlanes::heap_bytes)
    }

    /// The number of face planes that trace the mesh in place of its BVH, if it is a
    /// closed convex mesh of few faces (see [`MeshBuilder::with_convex_planes`]).
    pub fn convex_planes(&self) -> Option<usize> {
        self.convex.as_ref().map(ConvexPlanes::len)
    }

    /// The number of triangles (a quad counts two, a pentagon three).
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The number of triangles rays are traced against: [`Mesh::triangle_count`] less
    /// the exact copies (the same points in the same order, tag and texture
    /// coordinates as an earlier triangle), which a ray could never report. Copies
    /// are numbered after all the others.
    pub fn traced_triangle_count(&self) -> usize {
        self.bvh.primitive_count() + self.oriented.len()
    }

    /// How many of the traced triangles are slivers that an axis-aligned box bounds
    /// badly, traced through an oriented tree beside the BVH (numbered after the
    /// BVH's): a fan of thin triangles around a vertex, say, which would otherwise
    /// leave every ray in thousands of overlapping boxes. They are taken out only
    /// when their boxes crowd the mesh (their areas sum to more than 16 times the
    /// mesh box's), so most meshes have none. The answers are the same either way.
    pub fn oriented_triangle_count(&self) -> usize {
        self.oriented.len()
    }

    /// The number of faces, as added to the builder.
    pub fn face_count(&self) -> usize {
        self.face_count
    }

    /// The points, as numbered by the builder (a compact mesh renumbers them, in the
    /// order its triangles in BVH order first use them; [`Mesh::triangle`] always
    /// indexes this slice).
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }

    /// The unit vertex normals, one per point, if they were given.
    pub fn vertex_normals(&self) -> Option<&[DVec3]> {
        self.normals.as_deref()
    }

    /// True if the faces were given texture coordinates
    /// ([`MeshBuilder::add_face_with_uvs`]).
    pub fn has_uvs(&self) -> bool {
        !self.uvs.is_empty()
    }

    /// The texture coordinates of triangle `i`'s corners, in the order of
    /// [`Mesh::triangle`], if the mesh has them.
    pub fn triangle_uvs(&self, i: usize) -> Option<[DVec2; 3]> {
        self.uvs.get(i).copied()
    }

    /// The texture coordinates at `point` (in the mesh's own space, on or near
    /// triangle `i`: a hit's [`Hit::local`] with its [`Hit::prim`]), interpolated
    /// from the triangle's corners by the point's barycentric weights (those of its
    /// projection onto the triangle's plane: Ericson, "Real-Time Collision Detection",
    /// 2005, 3.4, so no ray is needed); `None` if the mesh has no texture coordinates
    /// or there is no triangle `i`.
    pub fn uv_at(&self, i: usize, point: DVec3) -> Option<DVec2> {
        let uv = self.uvs.get(i)?;
        let [wa, wb, wc] = self.weights_at(i, point);
        Some(wa * uv[0] + wb * uv[1] + wc * uv[2])
    }

    /// The unit vertex normal interpolated at `point` (as for [`Mesh::uv_at`]) and
    /// normalised (Phong); `None` if the mesh has no vertex normals, there is no
    /// triangle `i`, or the normals cancel there.
    pub fn normal_at(&self, i: usize, point: DVec3) -> Option<DVec3> {
        let normals = self.normals.as_ref()?;
        let corners = self.triangles.get(i)?;
        let weights = self.weights_at(i, point);
        let n: DVec3 = corners
            .iter()
            .zip(weights)
            .map(|(&p, w)| w * normals[p as usize])
            .sum();
        n.try_normalize()
    }

    /// The barycentric weights of triangle `i`'s corners at `point`: those of the
    /// point's projection onto the triangle's plane (Ericson, "Real-Time Collision
    /// Detection", 2005, 3.4), so no ray is needed. `i` must be a triangle.
    fn weights_at(&self, i: usize, point: DVec3) -> [f64; 3] {
        let [a, b, c] = self.corners(i);
        let (e1, e2, d) = (b - a, c - a, point - a);
        let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let (d1, d2) = (d.dot(e1), d.dot(e2));
        // Built faces have area, so the determinant is positive.
        let det = d11 * d22 - d12 * d12;
        let wb = (d22 * d1 - d12 * d2) / det;
        let wc = (d11 * d2 - d12 * d1) / det;
        [1.0 - wb - wc, wb, wc]
    }

    /// The point indices of triangle `i` (triangles are numbered in BVH order, not in
    /// the order faces were added; see [`Mesh::triangle_face`]).
    pub fn triangle(&self, i: usize) -> [usize; 3] {
        self.triangles[i].map(|p| p as usize)
    }

    /// The face triangle `i` belongs to, numbered as the builder accepted them.
    pub fn triangle_face(&self, i: usize) -> usize {
        self.faces[i] as usize
    }

    /// The surface tag of triangle `i`.
    pub fn triangle_tag(&self, i: usize) -> SurfaceTag {
        self.tags.get(i).copied().unwrap_or(self.tag)
    }

    /// The tag that stands for the material of the mesh's inside (what
    /// [`crate::Solid::tag_at`] reports for a point in a closed mesh): the tag of the
    /// first face added. Faces may carry tags of their own; a mesh is one solid, so one
    /// of them must speak for its interior, and the first is the predictable choice.
    pub fn interior_tag(&self) -> SurfaceTag {
        self.interior_tag
    }

    /// Which obvhs hierarchy the mesh uses.
    pub fn bvh_kind(&self) -> BvhKind {
        self.bvh.kind()
    }

    /// The normal for shading at a hit, in the mesh's own space: the vertex normals
    /// interpolated at the hit point, normalised (Phong, "Illumination for Computer
    /// Generated Pictures", CACM 18(6), 1975; see [`Mesh::normal_at`]), or the
    /// geometric normal if the mesh has no vertex normals. `ray` must be the ray that
    /// gave `hit`.
    pub fn shading_normal(&self, ray: &Ray, hit: &TriangleHit) -> DVec3 {
        self.normal_at(hit.triangle, ray.at(hit.t))
            .unwrap_or_else(|| {
                let [a, b, c] = self.corners(hit.triangle);
                triangle_normal(a, b, c).normalize()
            })
    }
}

/// What [`Mesh::crossing_number`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossings {
    /// The point is on the surface (within `1e-12` of the mesh's size).
    OnSurface,
    /// The signed number of crossings: leaving minus entering.
    Count(i32),
}

/// True if every directed edge appears once and its reverse once.
/// Renumbers the points in the order `triangles` first use them; points no triangle
/// uses keep their relative order at the end.
fn renumber_points(
    points: Vec<DVec3>,
    normals: Option<Vec<DVec3>>,
    mut triangles: Vec<[u32; 3]>,
) -> (Vec<DVec3>, Option<Vec<DVec3>>, Vec<[u32; 3]>) {
    const UNSEEN: u32 = u32::MAX;
    let mut new_index = vec![UNSEEN; points.len()];
    let mut next = 0u32;
    for t in &mut triangles {
        for p in t.iter_mut() {
            let slot = &mut new_index[*p as usize];
            if *slot == UNSEEN {
                *slot = next;
                next += 1;
            }
            *p = *slot;
        }
    }
    for slot in &mut new_index {
        if *slot == UNSEEN {
            *slot = next;
            next += 1;
        }
    }
    let permute = |values: Vec<DVec3>| {
        let mut out = vec![DVec3::ZERO; values.len()];
        for (old, v) in values.into_iter().enumerate() {
            out[new_index[old] as usize] = v;
        }
        out
    };
    let normals = normals.map(permute);
    (permute(points), normals, triangles)
}

fn is_closed(triangles: &[[u32; 3]], point_count: usize) -> bool {
    // Every edge used exactly twice, once in each direction. The directed edges
    // `a -> b` are bucketed by their lower end (a counting sort: two passes, no
    // comparison sort of the whole), each kept as `hi << 1 | (a > b)` for the higher
    // end `hi`; sorted, a closed mesh's bucket holds pairs `2k, 2k + 1` of one edge,
    // `a < b` first. (An edge used more than twice breaks a pair: `2k, 2k, ..`.)
    // Point indices below 2^31 leave room for the direction bit, and fewer than 2^32
    // edges fit the `u32` counts; bigger meshes, beyond the importers' limits, take
    // the slower test.
    if point_count >= 1 << 31 || 3 * triangles.len() > u32::MAX as usize {
        return is_closed_by_search(triangles);
    }
    let edges = || {
        triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
    };
    let mut start = vec![0u32; point_count + 1];
    for (a, b) in edges() {
        if a == b {
            return false;
        }
        start[a.min(b) as usize + 1] += 1;
    }
    for v in 0..point_count {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut slots = vec![0u32; start[point_count] as usize];
    for (a, b) in edges() {
        let lo = a.min(b) as usize;
        slots[fill[lo] as usize] = a.max(b) << 1 | u32::from(a > b);
        fill[lo] += 1;
    }
    drop(fill);
    (0..point_count).all(|v| {
        let bucket = &mut slots[start[v] as usize..start[v + 1] as usize];
        bucket.sort_unstable();
        bucket.len().is_multiple_of(2)
            && bucket
                .chunks(2)
                .all(|pair| pair[0] & 1 == 0 && pair[1] == pair[0] | 1)
    })
}

/// [`is_closed`] for any point indices: the directed edges sorted, each unique and
/// its reverse present.
fn is_closed_by_search(triangles: &[[u32; 3]]) -> bool {
    let mut edges: Vec<u64> = triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| u64::from(t[k]) << 32 | u64::from(t[(k + 1) % 3])))
        .collect();
    edges.par_sort_unstable();
    edges.windows(2).all(|w| w[0] != w[1])
        && edges
            .par_iter()
            .all(|&e| edges.binary_search(&e.rotate_left(32)).is_ok())
}

/// Where a line crosses a convex mesh's surface by its face planes, or `None`: a line
/// that only touches the solid (an edge or a vertex) enters and leaves at once, a
/// graze, which reports nothing (as a grazing ray through the BVH does).
#[inline(always)]
fn convex_crossing_span(convex: &ConvexPlanes, ray: &Ray) -> Option<convex::Span> {
    convex
        .span_with_faces(ray)
        .filter(|s| s.leave - s.enter > SAME_T * s.leave.abs().max(1.0))
}

#[cfg(test)]
mod closed_tests {
    use super::*;

    #[test]
    fn packets_of_alike_rays_are_traced_together_and_others_not() {
        let mut b = MeshBuilder::new();
        for (i, (x, y)) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .into_iter()
            .enumerate()
        {
            b.add_point(i, DVec3::new(x, y, 0.0)).unwrap();
        }
        b.add_quad([0, 1, 2, 3]).unwrap();
        let mesh = b.build().unwrap();
        let eye = DVec3::new(0.5, 0.5, 3.0);
        let pixels: Vec<Ray> = (0..8)
            .map(|k| Ray::new(eye, DVec3::new(0.01 * k as f64, 0.0, -1.0)))
            .collect();
        assert!(mesh.coherent(&pixels));
        assert!(mesh.coherent(&pixels[..1]) && mesh.coherent(&[]));
        let mut turned = pixels.clone();
        turned[7].dir = DVec3::new(1.0, 0.0, -1.0);
        assert!(!mesh.coherent(&turned), "45 degrees apart");
        let mut apart = pixels.clone();
        apart[7].origin = eye + DVec3::new(0.5, 0.0, 0.0);
        assert!(!mesh.coherent(&apart), "a third of the diagonal apart");
        let mut reversed = pixels;
        reversed[7].dir = -reversed[7].dir;
        assert!(!mesh.coherent(&reversed));
    }

    #[test]
    fn the_pairing_test_agrees_with_the_search() {
        let cube: Vec<[u32; 3]> = vec![
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        let mut cases = vec![(cube.clone(), true)];
        // A face missing, a face twice, a face turned over, a face split off.
        cases.push((cube[1..].to_vec(), false));
        cases.push(([cube.clone(), vec![cube[0]]].concat(), false));
        let mut turned = cube.clone();
        turned[3] = [4, 7, 6];
        cases.push((turned, false));
        let mut split = cube.clone();
        split[0] = [8, 2, 1];
        cases.push((split, false));
        // Two cubes sharing nothing, and sharing an edge (used four times).
        let far: Vec<[u32; 3]> = cube.iter().map(|t| t.map(|i| i + 8)).collect();
        cases.push(([cube.clone(), far].concat(), true));
        let touching: Vec<[u32; 3]> = cube
            .iter()
            .map(|t| t.map(|i| if i == 0 || i == 1 { i } else { i + 8 }))
            .collect();
        cases.push(([cube.clone(), touching].concat(), false));
        for (k, (triangles, closed)) in cases.iter().enumerate() {
            let points = 1 + triangles.iter().flatten().max().copied().unwrap_or(0) as usize;
            assert_eq!(is_closed(triangles, points), *closed, "case {k}");
            assert_eq!(is_closed_by_search(triangles), *closed, "case {k}");
        }
    }
}

/// The copy of the mesh queries compiled for the CPU's instruction set
/// (`accel/simd.rs`) against the baseline one.
#[cfg(test)]
mod simd_tests {
    use super::*;
    use crate::MeshBuilder;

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
    fn every_instruction_set_gives_the_same_answers() {
        #[cfg(target_arch = "x86_64")]
        if !crate::accel::simd::has_v3() {
            eprintln!("this CPU lacks AVX2: only the baseline copy runs, nothing to compare");
            return;
        }
        for compact in [false, true] {
            let mesh = sheet(40, compact);
            let mut hits = 0;
            for ray in rays() {
                let here = mesh.closest_triangle_here(Baseline, &ray, 0.0, f64::INFINITY);
                let chosen = mesh.closest_triangle(&ray, 0.0, f64::INFINITY);
                assert_eq!(
                    here.map(|h| (h.triangle, h.t.to_bits(), h.entering)),
                    chosen.map(|h| (h.triangle, h.t.to_bits(), h.entering)),
                    "{ray:?}"
                );
                hits += usize::from(here.is_some());
                for t_max in [0.5, 1.0, 3.0] {
                    assert_eq!(
                        mesh.any_hit_here(Baseline, &ray, 0.0, t_max),
                        mesh.any_hit(&ray, 0.0, t_max)
                    );
                }
            }
            assert!(hits > 5_000, "{hits}");
            // Packets: in the baseline copy, against single rays in the chosen one.
            let rays = rays();
            for (k, chunk) in rays.chunks(PACKET).enumerate() {
                let t_max: Vec<f64> = (0..chunk.len())
                    .map(|r| [0.5, 1.0, 3.0][(k + r) % 3])
                    .collect();
                let blocked = mesh.any_packet_here(Baseline, chunk, 0.0, &t_max);
                for (r, ray) in chunk.iter().enumerate() {
                    assert_eq!(blocked >> r & 1 != 0, mesh.any_hit(ray, 0.0, t_max[r]));
                }
            }
            for chunk in rays.chunks(PACKET) {
                let mut out = [None; PACKET];
                let out = &mut out[..chunk.len()];
                mesh.closest_packet_here(Baseline, chunk, 0.0, f64::INFINITY, out);
                for (ray, hit) in chunk.iter().zip(out.iter()) {
                    let chosen = mesh.closest_triangle(ray, 0.0, f64::INFINITY);
                    assert_eq!(
                        hit.map(|h| (h.triangle, h.t.to_bits(), h.entering)),
                        chosen.map(|h| (h.triangle, h.t.to_bits(), h.entering)),
                        "{ray:?} in a packet"
                    );
                }
            }
        }
    }
}
