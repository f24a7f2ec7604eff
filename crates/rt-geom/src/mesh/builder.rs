//! Building a mesh point by point and face by face, with every mistake reported by
//! index (the original program's `AddPoint(index, x, y, z)` and `AddTriangle(a, b, c)`).
//! Validation lives here, so a built [`Mesh`] never holds a face it cannot trace.

use super::triangle::triangle_normal;
use super::{Mesh, Parts};
use crate::SurfaceTag;
use crate::accel::bvh::BvhKind;
use rt_math::{DVec2, DVec3};
use std::fmt;

/// From this many triangles, a mesh is built compact unless the builder is told
/// otherwise (see [`MeshBuilder::compact`]).
pub const COMPACT_FROM: usize = 10_000;

/// A face whose area (or, for a polygon, whose smallest fan triangle's area) is below
/// this fraction of its longest edge squared counts as degenerate.
const DEGENERATE_AREA: f64 = 1e-12;

/// What is wrong with a point or face given to a [`MeshBuilder`]. Point and face
/// indices are the caller's (faces are numbered in the order they were accepted).
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// A point was added with an index other than the next one.
    WrongPointIndex {
        /// The index the next point must have (the number of points so far).
        expected: usize,
        /// The index it was given.
        given: usize,
    },
    /// A point has a coordinate that is NaN or infinite.
    NonFinitePoint {
        /// The point.
        index: usize,
    },
    /// A vertex normal is zero, NaN or infinite.
    InvalidNormal {
        /// The point it was given with.
        index: usize,
    },
    /// Some points have vertex normals and this one has none: normals are all or
    /// nothing.
    MissingNormal {
        /// The first point without one.
        index: usize,
    },
    /// A face has fewer than three points.
    TooFewPoints {
        /// The face.
        face: usize,
        /// How many points it has.
        count: usize,
    },
    /// A face names a point that has not been added.
    IndexOutOfRange {
        /// The face.
        face: usize,
        /// The point index it names.
        index: usize,
        /// How many points there are.
        point_count: usize,
    },
    /// A face names the same point twice.
    RepeatedIndex {
        /// The face.
        face: usize,
        /// The point index it repeats.
        index: usize,
    },
    /// A face has no area (its points coincide or are collinear).
    DegenerateFace {
        /// The face.
        face: usize,
        /// Its point indices.
        points: Vec<usize>,
    },
    /// A polygon is not convex (its fan triangles do not all face one way), so it
    /// cannot be split into triangles from its first point.
    NonConvexFace {
        /// The face.
        face: usize,
        /// Its point indices.
        points: Vec<usize>,
    },
    /// A face's texture coordinates do not match its points one for one.
    UvCount {
        /// The face.
        face: usize,
        /// How many points it has.
        points: usize,
        /// How many texture coordinates it was given.
        uvs: usize,
    },
    /// A texture coordinate is NaN or infinite.
    NonFiniteUv {
        /// The face.
        face: usize,
    },
    /// Some faces have texture coordinates and this one has none: texture
    /// coordinates are all or nothing.
    MissingUvs {
        /// The first face without them.
        face: usize,
    },
    /// A regular polyhedron was asked for with a scale that is not positive and finite.
    InvalidScale {
        /// The scale given.
        scale: f64,
    },
    /// The mesh would have no faces.
    Empty,
    /// More points or triangles than 32-bit indices can number.
    TooLarge,
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::WrongPointIndex { expected, given } => write!(
                f,
                "point given index {given}, but the next point must be number {expected}"
            ),
            MeshError::NonFinitePoint { index } => {
                write!(
                    f,
                    "point {index} has a coordinate that is not a finite number"
                )
            }
            MeshError::InvalidNormal { index } => {
                write!(f, "the normal of point {index} is zero or not finite")
            }
            MeshError::MissingNormal { index } => write!(
                f,
                "point {index} has no normal, but other points do (normals are all or none)"
            ),
            MeshError::TooFewPoints { face, count } => {
                write!(f, "face {face} has {count} points; a face needs at least 3")
            }
            MeshError::IndexOutOfRange {
                face,
                index,
                point_count,
            } => write!(
                f,
                "face {face} uses point {index}, but there are only {point_count} points"
            ),
            MeshError::RepeatedIndex { face, index } => {
                write!(f, "face {face} uses point {index} more than once")
            }
            MeshError::DegenerateFace { face, points } => {
                write!(f, "face {face} (points {points:?}) has no area")
            }
            MeshError::NonConvexFace { face, points } => {
                write!(f, "face {face} (points {points:?}) is not convex")
            }
            MeshError::UvCount { face, points, uvs } => write!(
                f,
                "face {face} has {points} points but {uvs} texture coordinates"
            ),
            MeshError::NonFiniteUv { face } => write!(
                f,
                "face {face} has a texture coordinate that is not a finite number"
            ),
            MeshError::MissingUvs { face } => write!(
                f,
                "face {face} has no texture coordinates, but other faces do (texture \
                 coordinates are all or none)"
            ),
            MeshError::InvalidScale { scale } => {
                write!(f, "scale {scale} is not a positive finite number")
            }
            MeshError::Empty => write!(f, "the mesh has no faces"),
            MeshError::TooLarge => {
                write!(
                    f,
                    "the mesh has more points or triangles than 32-bit indices allow"
                )
            }
        }
    }
}

impl std::error::Error for MeshError {}

/// Collects points and faces, checking each as it comes, then builds a [`Mesh`].
///
/// ```
/// use rt_geom::mesh::MeshBuilder;
/// use rt_math::DVec3;
///
/// let mut b = MeshBuilder::new().with_tag(7);
/// b.add_point(0, DVec3::new(0.0, 0.0, 0.0)).unwrap();
/// b.add_point(1, DVec3::new(1.0, 0.0, 0.0)).unwrap();
/// b.add_point(2, DVec3::new(0.0, 1.0, 0.0)).unwrap();
/// assert!(b.add_point(5, DVec3::ZERO).is_err()); // the next index is 3
/// b.add_triangle([0, 1, 2]).unwrap();
/// let mesh = b.build().unwrap();
/// assert_eq!(mesh.triangle_count(), 1);
/// assert!(!mesh.is_closed());
/// ```
#[derive(Clone, Debug, Default)]
pub struct MeshBuilder {
    points: Vec<DVec3>,
    /// Unit normals by point, NaN where a point has none; empty until the first
    /// normal is given (so a mesh without normals pays nothing for them).
    normals: Vec<DVec3>,
    normal_count: usize,
    /// Triangles as point indices, with their face and the face's own tag (the
    /// tags empty until the first face with a tag of its own).
    triangles: Vec<[u32; 3]>,
    /// The face of each triangle; empty while every face is one triangle.
    triangle_faces: Vec<u32>,
    triangle_tags: Vec<Option<SurfaceTag>>,
    /// Texture coordinates per triangle corner, while every face so far has them
    /// (once a face has none, any that do make the build fail, so they are not kept).
    triangle_uvs: Vec<[DVec2; 3]>,
    /// The first face added without texture coordinates.
    first_face_without_uvs: Option<usize>,
    /// True once a face was added with texture coordinates.
    any_uvs: bool,
    face_count: usize,
    tag: SurfaceTag,
    bvh: Option<BvhKind>,
    /// The layout asked for; `None`: compact from [`COMPACT_FROM`] triangles.
    compact: Option<bool>,
    /// Set to refuse the convex planes (`with_convex_planes(false)`).
    no_planes: bool,
    /// Compute vertex normals from the faces if none are given (`smooth()`).
    smooth: bool,
}

impl MeshBuilder {
    /// An empty builder; faces without a tag of their own get tag 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// Faces added without a tag of their own report `tag`.
    pub fn with_tag(mut self, tag: SurfaceTag) -> Self {
        self.tag = tag;
        self
    }

    /// Builds a compact mesh: triangles keep only their point indices, so the mesh
    /// holds about 40 bytes per triangle (BVH included) instead of about 110, for up
    /// to about 9% lower ray throughput, 0-5% for most ray sets measured (corner
    /// positions are then read through the indices instead of from a copy per
    /// triangle in BVH order; `cargo xtask bench-meshes` measures both). Embree's
    /// `RTC_SCENE_FLAG_COMPACT` makes the same trade.
    ///
    /// Without a choice ([`MeshBuilder::with_compact`]), a mesh of [`COMPACT_FROM`]
    /// triangles or more is built compact: there the memory saved (about 70 bytes per
    /// triangle, 60 MB for the Stanford dragon) outweighs a few percent of ray speed.
    /// Measured with the four traversals interleaved (`cargo xtask bench-meshes`) on
    /// the dragon at 11k, 47k and 202k triangles, compact rays ran at 0.91-1.03 of the
    /// fast layout's speed on camera rays and 0.94-1.10 on incoherent ones, while the
    /// import's peak memory fell from 128-167 to 55-93 bytes per triangle. Below
    /// that size the memory is small whichever the layout, and the fast one is kept.
    pub fn compact(self) -> Self {
        self.with_compact(true)
    }

    /// Builds a compact mesh (`true`, see [`MeshBuilder::compact`]) or the faster
    /// layout (`false`) whatever its size.
    pub fn with_compact(mut self, compact: bool) -> Self {
        self.compact = Some(compact);
        self
    }

    /// Shades the mesh smoothly even without vertex normals: [`MeshBuilder::build`]
    /// then gives each point the sum of the (area-weighted) normals of the triangles
    /// around it, normalised (Gouraud's averaging, weighted by area as in Max,
    /// "Weights for Computing Vertex Normals from Facet Normals", JGT 4(2), 1999).
    /// Normals given point by point take precedence.
    pub fn smooth(mut self) -> Self {
        self.smooth = true;
        self
    }

    /// Whether a closed convex mesh of at most 32 face planes (coplanar triangles of
    /// one tag count once) and no vertex normals is traced as the intersection of its
    /// face planes instead of through its BVH: the same surface, several times faster
    /// (see [`Mesh::convex_planes`]). On by default; off, for tests and measurements
    /// of the BVH path.
    pub fn with_convex_planes(mut self, on: bool) -> Self {
        self.no_planes = !on;
        self
    }

    /// Chooses the obvhs hierarchy (for measurements; the default is the faster one).
    pub fn with_bvh(mut self, kind: BvhKind) -> Self {
        self.bvh = Some(kind);
        self
    }

    /// The number of points added so far (the index the next one must have).
    pub fn point_count(&self) -> usize {
        self.points.len()
    }

    /// The number of faces accepted so far.
    pub fn face_count(&self) -> usize {
        self.face_count
    }

    /// Reserves room for `points` more points and `triangles` more triangles, so
    /// that a mesh of known size is built without the slack of growing arrays.
    pub fn reserve(&mut self, points: usize, triangles: usize) {
        self.points.reserve_exact(points);
        self.triangles.reserve_exact(triangles);
    }

    /// Adds point number `index`, which must be the next index (0, 1, 2, ...): the
    /// explicit index catches off-by-one mistakes in hand-written meshes.
    pub fn add_point(&mut self, index: usize, point: DVec3) -> Result<(), MeshError> {
        self.push_point(index, point, None)
    }

    /// Adds point number `index` with a vertex normal for smooth shading (any length
    /// but zero; it is normalised). Normals are all or nothing: if any point has one,
    /// [`MeshBuilder::build`] requires every point to.
    pub fn add_point_with_normal(
        &mut self,
        index: usize,
        point: DVec3,
        normal: DVec3,
    ) -> Result<(), MeshError> {
        let unit = normal
            .try_normalize()
            .ok_or(MeshError::InvalidNormal { index })?;
        self.push_point(index, point, Some(unit))
    }

    fn push_point(
        &mut self,
        index: usize,
        point: DVec3,
        normal: Option<DVec3>,
    ) -> Result<(), MeshError> {
        let expected = self.points.len();
        if index != expected {
            return Err(MeshError::WrongPointIndex {
                expected,
                given: index,
            });
        }
        if !point.is_finite() {
            return Err(MeshError::NonFinitePoint { index });
        }
        if index >= u32::MAX as usize {
            return Err(MeshError::TooLarge);
        }
        self.points.push(point);
        match normal {
            Some(n) => {
                self.normals.resize(index, DVec3::NAN);
                self.normals.push(n);
                self.normal_count += 1;
            }
            None if !self.normals.is_empty() => self.normals.push(DVec3::NAN),
            None => {}
        }
        Ok(())
    }

    /// Adds a triangle; seen from outside a closed solid, its points should run
    /// counter-clockwise. Returns the face's index.
    pub fn add_triangle(&mut self, points: [usize; 3]) -> Result<usize, MeshError> {
        self.add_face(&points, None)
    }

    /// Adds a planar convex quadrilateral, split from its first point.
    pub fn add_quad(&mut self, points: [usize; 4]) -> Result<usize, MeshError> {
        self.add_face(&points, None)
    }

    /// Adds a planar convex pentagon, split from its first point.
    pub fn add_pentagon(&mut self, points: [usize; 5]) -> Result<usize, MeshError> {
        self.add_face(&points, None)
    }

    /// Adds a convex polygon of three or more points, counter-clockwise seen from
    /// outside, with its own surface tag or the builder's. It is split into a fan of
    /// triangles from its first point. A rejected face leaves the builder unchanged.
    pub fn add_face(
        &mut self,
        points: &[usize],
        tag: Option<SurfaceTag>,
    ) -> Result<usize, MeshError> {
        self.push_face(points, None, tag)
    }

    /// [`MeshBuilder::add_face`] with texture coordinates, one per point, for image
    /// textures mapped by the mesh's own coordinates (`(0, 0)` the image's
    /// bottom-left corner, `(1, 1)` its top-right; see [`Mesh::uv_at`]). They are per
    /// face corner, so a point may have different ones in the faces around it (at a
    /// seam of the map). Texture coordinates are all or nothing: if any face has them,
    /// [`MeshBuilder::build`] requires every face to.
    pub fn add_face_with_uvs(
        &mut self,
        points: &[usize],
        uvs: &[DVec2],
        tag: Option<SurfaceTag>,
    ) -> Result<usize, MeshError> {
        self.push_face(points, Some(uvs), tag)
    }

    fn push_face(
        &mut self,
        points: &[usize],
        uvs: Option<&[DVec2]>,
        tag: Option<SurfaceTag>,
    ) -> Result<usize, MeshError> {
        let face = self.face_count;
        if let Some(uvs) = uvs {
            if uvs.len() != points.len() {
                return Err(MeshError::UvCount {
                    face,
                    points: points.len(),
                    uvs: uvs.len(),
                });
            }
            if !uvs.iter().all(|uv| uv.is_finite()) {
                return Err(MeshError::NonFiniteUv { face });
            }
        }
        if points.len() < 3 {
            return Err(MeshError::TooFewPoints {
                face,
                count: points.len(),
            });
        }
        for (i, &index) in points.iter().enumerate() {
            if index >= self.points.len() {
                return Err(MeshError::IndexOutOfRange {
                    face,
                    index,
                    point_count: self.points.len(),
                });
            }
            if points[..i].contains(&index) {
                return Err(MeshError::RepeatedIndex { face, index });
            }
        }
        if self.triangles.len() + points.len() - 2 > u32::MAX as usize {
            return Err(MeshError::TooLarge);
        }
        // The corners, on the stack for the common small faces (a heap allocation a
        // face was about a quarter of this function's instructions on a triangle mesh).
        let mut small = [DVec3::ZERO; 8];
        let large: Vec<DVec3>;
        let p: &[DVec3] = if points.len() <= small.len() {
            for (corner, &i) in small.iter_mut().zip(points) {
                *corner = self.points[i];
            }
            &small[..points.len()]
        } else {
            large = points.iter().map(|&i| self.points[i]).collect();
            &large
        };
        let longest_sq = (0..p.len())
            .map(|i| (p[(i + 1) % p.len()] - p[i]).length_squared())
            .fold(0.0, f64::max);
        let min_area2 = DEGENERATE_AREA * longest_sq;
        // Newell's normal of the polygon (Sutherland, Sproull, Schumacker, "A
        // Characterization of Ten Hidden-Surface Algorithms", 1974): robust for any
        // planar or nearly planar polygon.
        let newell: DVec3 = (0..p.len()).map(|i| p[i].cross(p[(i + 1) % p.len()])).sum();
        let owned = || points.to_vec();
        if !(newell.length() > min_area2) {
            return Err(MeshError::DegenerateFace {
                face,
                points: owned(),
            });
        }
        for i in 1..p.len() - 1 {
            let n = triangle_normal(p[0], p[i], p[i + 1]);
            if !(n.length() > min_area2) {
                return Err(MeshError::DegenerateFace {
                    face,
                    points: owned(),
                });
            }
            if !(n.dot(newell) > 0.0) {
                return Err(MeshError::NonConvexFace {
                    face,
                    points: owned(),
                });
            }
        }
        for i in 1..p.len() - 1 {
            self.triangles
                .push([points[0] as u32, points[i] as u32, points[i + 1] as u32]);
            // Faces of one triangle each need no map (triangle `i` is face `i`)
            // until the first polygon is split.
            if points.len() > 3 && self.triangle_faces.is_empty() {
                self.triangle_faces = (0..self.triangles.len() as u32 - 1).collect();
            }
            if !self.triangle_faces.is_empty() {
                self.triangle_faces.push(face as u32);
            }
            if tag.is_some() || !self.triangle_tags.is_empty() {
                self.triangle_tags.resize(self.triangles.len() - 1, None);
                self.triangle_tags.push(tag);
            }
            if let (Some(uv), None) = (uvs, self.first_face_without_uvs) {
                self.triangle_uvs.push([uv[0], uv[i], uv[i + 1]]);
            }
        }
        self.any_uvs |= uvs.is_some();
        if uvs.is_none() && self.first_face_without_uvs.is_none() {
            self.first_face_without_uvs = Some(face);
        }
        self.face_count += 1;
        Ok(face)
    }

    /// Builds the mesh and its BVH. Fails if there are no faces, if only some
    /// points have normals, or if only some faces have texture coordinates.
    ///
    /// The BVH of a large mesh is built on the current rayon pool: the global one, or
    /// the one a caller runs this in (`rayon::ThreadPool::install`); the tree is the
    /// same for any number of threads.
    pub fn build(self) -> Result<Mesh, MeshError> {
        if self.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        let normals = if self.normal_count == 0 {
            self.smooth
                .then(|| face_normals(&self.points, &self.triangles))
        } else if self.normal_count < self.points.len() {
            let index = self
                .normals
                .iter()
                .position(|n| n.is_nan())
                .unwrap_or(self.normals.len());
            return Err(MeshError::MissingNormal { index });
        } else {
            Some(self.normals)
        };
        let uvs = match (self.any_uvs, self.first_face_without_uvs) {
            (false, _) => Vec::new(),
            (true, Some(face)) => return Err(MeshError::MissingUvs { face }),
            (true, None) => self.triangle_uvs,
        };
        let tags = if self.triangle_tags.is_empty() {
            None
        } else {
            let mut tags = self.triangle_tags;
            tags.resize(self.triangles.len(), None);
            Some(tags.into_iter().map(|t| t.unwrap_or(self.tag)).collect())
        };
        let compact = self.compact.unwrap_or(self.triangles.len() >= COMPACT_FROM);
        Ok(Mesh::from_parts(Parts {
            points: self.points,
            normals,
            uvs,
            triangles: self.triangles,
            faces: self.triangle_faces,
            tags,
            tag: self.tag,
            face_count: self.face_count,
            kind: self.bvh.unwrap_or(BvhKind::Wide),
            compact,
            planes: !self.no_planes,
        }))
    }
}

/// Per point, the normalised sum of the unnormalised normals (twice the areas) of the
/// triangles that use it; `+z` for a point no triangle with area uses.
fn face_normals(points: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    let mut sums = vec![DVec3::ZERO; points.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            sums[i as usize] += n;
        }
    }
    sums.into_iter()
        .map(|n| n.try_normalize().unwrap_or(DVec3::Z))
        .collect()
}
