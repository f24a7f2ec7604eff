//! The bulk constructor: a mesh from arrays of points and triangles, as a library
//! user holding a loaded model has them ([`Mesh::from_arrays`]).

use super::triangle::WatertightRay;
use super::{Mesh, MeshBuilder, MeshError, TriangleHit};
use rt_math::{DVec3, Ray};

/// What [`Mesh::from_arrays`] does with a triangle without area (its corners coincide
/// or are collinear, within the builder's tolerance): refuse the mesh, naming it, or
/// leave it out and report it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DegenerateFaces {
    /// A degenerate triangle is an error ([`MeshError::DegenerateFace`]).
    #[default]
    Refuse,
    /// Degenerate triangles are left out and listed in [`ArrayMesh::skipped`]
    /// (scanned models often have a few: the Stanford dragon has 108).
    Skip,
}

/// A mesh built by [`Mesh::from_arrays`], with the way back to the input's numbering.
#[derive(Debug)]
pub struct ArrayMesh {
    /// The mesh. Its triangles are numbered in the BVH's order.
    pub mesh: Mesh,
    /// The input triangles left out as degenerate, in input order (empty with
    /// [`DegenerateFaces::Refuse`]).
    pub skipped: Vec<usize>,
    /// The input number of each accepted face, in the order they were accepted;
    /// empty when none was skipped (then the two numberings are the same).
    accepted: Vec<u32>,
}

impl ArrayMesh {
    /// The input index (into the `triangles` given to [`Mesh::from_arrays`]) of the
    /// mesh's triangle `i` (as a hit names it: [`TriangleHit::triangle`],
    /// [`crate::Hit::prim`]).
    pub fn input_triangle(&self, i: usize) -> usize {
        let face = self.mesh.triangle_face(i);
        self.accepted.get(face).map_or(face, |&k| k as usize)
    }
}

impl Mesh {
    /// A mesh from `points` and `triangles` (indices into `points`, counter-clockwise
    /// seen from outside a closed solid), with the builder's checks: finite points,
    /// indices in range, no repeated corner, and degenerate triangles refused or
    /// skipped by `degenerate`. An error names the input triangle.
    ///
    /// The BVH is built on the current rayon pool (the global one, or the one a
    /// caller's `ThreadPool::install` runs it on); the tree is the same whatever the
    /// number of threads. The mesh takes the compact layout from
    /// [`super::COMPACT_FROM`] triangles on, as [`MeshBuilder::build`] does.
    ///
    /// ```
    /// use rt_geom::Mesh;
    /// use rt_geom::mesh::DegenerateFaces;
    /// use rt_math::{DVec3, Ray};
    ///
    /// let points = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(2.0, 0.0, 0.0)];
    /// // The second triangle has no area: its corners are collinear.
    /// let built = Mesh::from_arrays(&points, &[[0, 1, 2], [0, 1, 3]], DegenerateFaces::Skip)?;
    /// assert_eq!(built.skipped, [1]);
    /// let ray = Ray::new(DVec3::new(0.25, 0.25, 1.0), DVec3::NEG_Z);
    /// let hit = built.mesh.closest_triangle(&ray, 0.0, f64::INFINITY).unwrap();
    /// assert_eq!(built.input_triangle(hit.triangle), 0);
    /// let [wa, wb, wc] = built.mesh.barycentrics(&ray, &hit);
    /// assert!((wa - 0.5).abs() < 1e-12 && (wb - 0.25).abs() < 1e-12 && (wc - 0.25).abs() < 1e-12);
    /// # Ok::<(), rt_geom::MeshError>(())
    /// ```
    pub fn from_arrays(
        points: &[DVec3],
        triangles: &[[u32; 3]],
        degenerate: DegenerateFaces,
    ) -> Result<ArrayMesh, MeshError> {
        let mut builder = MeshBuilder::new();
        builder.reserve(points.len(), triangles.len());
        for (i, &p) in points.iter().enumerate() {
            builder.add_point(i, p)?;
        }
        let mut skipped = Vec::new();
        let mut accepted = Vec::new();
        for (k, t) in triangles.iter().enumerate() {
            match builder.add_triangle(t.map(|i| i as usize)) {
                Ok(_) => accepted.push(k as u32),
                Err(MeshError::DegenerateFace { .. }) if degenerate == DegenerateFaces::Skip => {
                    skipped.push(k);
                }
                Err(e) => return Err(e.for_face(k)),
            }
        }
        if skipped.is_empty() {
            accepted = Vec::new();
        }
        Ok(ArrayMesh {
            mesh: builder.build()?,
            skipped,
            accepted,
        })
    }

    /// The barycentric weights of the corners of the triangle `hit` names (as
    /// [`Mesh::triangle`] lists them) where `ray` crosses it, computed in the frame of
    /// the watertight test that found the hit (so they are all `>= 0` up to rounding
    /// and sum to 1). `ray` must be the ray of the query.
    pub fn barycentrics(&self, ray: &Ray, hit: &TriangleHit) -> [f64; 3] {
        let [a, b, c] = self.corners(hit.triangle);
        WatertightRay::new(ray).barycentrics(a, b, c)
    }
}

impl MeshError {
    /// The same error naming face `face` instead (for a face numbered by its input
    /// position rather than the builder's count).
    fn for_face(self, face: usize) -> MeshError {
        match self {
            MeshError::TooFewPoints { count, .. } => MeshError::TooFewPoints { face, count },
            MeshError::IndexOutOfRange {
                index, point_count, ..
            } => MeshError::IndexOutOfRange {
                face,
                index,
                point_count,
            },
            MeshError::RepeatedIndex { index, .. } => MeshError::RepeatedIndex { face, index },
            MeshError::DegenerateFace { points, .. } => MeshError::DegenerateFace { face, points },
            MeshError::NonConvexFace { points, .. } => MeshError::NonConvexFace { face, points },
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tetrahedron's four faces, with degenerate triangles mixed in.
    fn input() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let points = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            DVec3::new(2.0, 0.0, 0.0),
        ];
        let triangles = vec![
            [0, 2, 1],
            [0, 1, 4], // collinear
            [0, 1, 3],
            [0, 3, 2],
            [0, 0, 0], // repeated point: an error, not a degenerate face
            [1, 2, 3],
        ];
        (points, triangles)
    }

    #[test]
    fn degenerate_triangles_are_refused_or_skipped_and_numbers_map_back() {
        let (points, mut triangles) = input();
        triangles.remove(4);
        let err = Mesh::from_arrays(&points, &triangles, DegenerateFaces::Refuse).unwrap_err();
        assert!(
            matches!(err, MeshError::DegenerateFace { face: 1, .. }),
            "{err:?}"
        );

        let built = Mesh::from_arrays(&points, &triangles, DegenerateFaces::Skip).unwrap();
        assert_eq!(built.skipped, [1]);
        assert_eq!(built.mesh.triangle_count(), 4);
        assert!(built.mesh.is_closed());
        // Every accepted triangle maps back to the input triangle with its corners.
        let mut seen: Vec<usize> = (0..4)
            .map(|i| {
                let k = built.input_triangle(i);
                let mut a = built.mesh.triangle(i);
                let mut b = triangles[k].map(|p| p as usize);
                a.sort_unstable();
                b.sort_unstable();
                assert_eq!(a, b, "triangle {i} from input {k}");
                k
            })
            .collect();
        seen.sort_unstable();
        assert_eq!(seen, [0, 2, 3, 4]);
    }

    #[test]
    fn other_errors_name_the_input_triangle() {
        let (points, triangles) = input();
        let err = Mesh::from_arrays(&points, &triangles, DegenerateFaces::Skip).unwrap_err();
        assert!(
            matches!(err, MeshError::RepeatedIndex { face: 4, .. }),
            "{err:?}"
        );
        let err = Mesh::from_arrays(&points, &[[0, 1, 9]], DegenerateFaces::Skip).unwrap_err();
        assert!(
            matches!(
                err,
                MeshError::IndexOutOfRange {
                    face: 0,
                    index: 9,
                    ..
                }
            ),
            "{err:?}"
        );
    }

    #[test]
    fn barycentrics_locate_the_hit_point() {
        let (points, mut triangles) = input();
        triangles.remove(4);
        let built = Mesh::from_arrays(&points, &triangles, DegenerateFaces::Skip).unwrap();
        for (x, y) in [(0.2, 0.3), (0.6, 0.1), (0.05, 0.9)] {
            let ray = Ray::new(DVec3::new(x, y, -1.0), DVec3::Z);
            let hit = built
                .mesh
                .closest_triangle(&ray, 0.0, f64::INFINITY)
                .unwrap();
            let w = built.mesh.barycentrics(&ray, &hit);
            let corners = built.mesh.triangle(hit.triangle).map(|p| points[p]);
            let at: DVec3 = corners.iter().zip(w).map(|(&c, w)| w * c).sum();
            assert!(
                (at - ray.at(hit.t)).length() < 1e-12,
                "{at} against {}",
                ray.at(hit.t)
            );
            assert!(w.iter().all(|&w| w >= 0.0) && (w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }
}
