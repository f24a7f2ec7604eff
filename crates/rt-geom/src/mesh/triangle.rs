//! The watertight ray-triangle test: one ray against one triangle, in `f64`, with no
//! gaps along shared edges or at shared vertices. No acceleration, no allocation.
//!
//! Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013.
//! The ray is made the `+z` axis of a sheared frame (a permutation of the axes so that
//! `z` is the direction's largest component, then a shear), every vertex is mapped into
//! that frame by the same formula, and the three 2D edge functions are evaluated at the
//! origin. Because a shared vertex maps to the same two floats in every triangle, and
//! the edge function of `P -> Q` is exactly the negation of that of `Q -> P`, two
//! triangles sharing an edge always agree about which side of it the ray passes.
//!
//! The paper repeats the edge functions in double precision when a single-precision
//! one is exactly zero; this test already runs in `f64`. An edge function that is
//! still exactly zero (the ray meets the edge's line) is decided by a symbolic
//! perturbation instead: the ray is taken to pass at an infinitesimal offset
//! `(ε, -ε²)` in the sheared plane, which reduces to a rule on the direction of the
//! projected edge (Edelsbrunner and Mücke, "Simulation of Simplicity", ACM TOG 9(1),
//! 1990; the same idea as the rasteriser's top-left rule). Every triangle of a ray's
//! query shares the one perturbation, so a crossing through an edge or a vertex of a
//! closed mesh is reported by exactly one of the triangles there, and a ray that only
//! grazes a silhouette edge is reported by both or by neither (one entering, one
//! leaving). Signed crossing counts are therefore exact, which is what
//! [`super::Mesh::contains`] and all-hits queries for set operations need.

use rt_math::{DVec3, Ray};

/// The per-ray part of the watertight test: the axis permutation and the shear.
/// Compute it once per ray, then test any number of triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WatertightRay {
    origin: DVec3,
    /// The sheared frame as three rows: with axes `kx`, `ky`, `kz` (`kz` the
    /// direction's largest component) and the shear `sx = d[kx] sz`, `sy = d[ky] sz`, the rows are `e[kx] - sx e[kz]`, `e[ky] - sy e[kz]` and `e[kz]`, so a
    /// dot product with them computes `p[kx] - sx p[kz]` with the same two roundings
    /// as the paper's formula (the terms with zero weight are exact), without
    /// indexing by a ray-dependent axis.
    row_x: DVec3,
    row_y: DVec3,
    row_z: DVec3,
    /// The scale `1 / d[kz]`.
    sz: f64,
}

/// Where a ray crosses a triangle: the parameter and the sense.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleCrossing {
    /// The ray parameter.
    pub t: f64,
    /// True if the ray meets the triangle's front (the side its counter-clockwise
    /// winding faces, see [`triangle_normal`]), i.e. enters a closed outward-wound mesh.
    /// It is the sign of the test's determinant, which is `-dir · normal` up to
    /// rounding, so it agrees with `dir · normal < 0` except for edge-on triangles,
    /// and it is consistent with the edge decisions that accepted the hit.
    pub entering: bool,
}

impl WatertightRay {
    /// A frame to overwrite before use (a query sets its ray's frame up only once the
    /// ray is found to reach the mesh's box): every crossing test against it misses.
    pub(crate) const UNSET: WatertightRay = WatertightRay {
        origin: DVec3::ZERO,
        row_x: DVec3::ZERO,
        row_y: DVec3::ZERO,
        row_z: DVec3::ZERO,
        sz: 0.0,
    };

    /// The sheared frame of `ray`. `ray.dir` must be non-zero and finite.
    #[inline(always)]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Swapping keeps the frame's handedness, so the winding of a triangle (and so
        // the sign of `det` below) means the same for every ray.
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let unit = |k: usize| DVec3::AXES[k];
        // One division: the shear by the reciprocal differs from the paper's quotients
        // in the last bit at most, and is the same for every triangle of the ray, which
        // is all watertightness needs.
        let sz = 1.0 / d[kz];
        let (sx, sy) = (d[kx] * sz, d[ky] * sz);
        Self {
            origin: ray.origin,
            row_x: unit(kx) - sx * unit(kz),
            row_y: unit(ky) - sy * unit(kz),
            row_z: unit(kz),
            sz,
        }
    }

    /// A vertex relative to the ray origin, sheared: `(x, y)` in the plane across the
    /// ray, and the unscaled depth `z`.
    #[inline(always)]
    fn project(&self, v: DVec3) -> (f64, f64, f64) {
        let p = v - self.origin;
        (p.dot(self.row_x), p.dot(self.row_y), p.dot(self.row_z))
    }

    /// The crossing of the ray with triangle `(a, b, c)` with `t_min < t < t_max`, if
    /// any. Edge-on triangles (whose projection has no area) are never hit. Always
    /// inlined: as a call it measured up to 12% slower on coherent rays.
    #[inline(always)]
    pub fn intersect(
        &self,
        a: DVec3,
        b: DVec3,
        c: DVec3,
        t_min: f64,
        t_max: f64,
    ) -> Option<TriangleCrossing> {
        let (ax, ay, az) = self.project(a);
        let (bx, by, bz) = self.project(b);
        let (cx, cy, cz) = self.project(c);
        // The edge function of P -> Q is Qx Py - Qy Px: U for B -> C, V for C -> A,
        // W for A -> B (so U weighs A, V weighs B, W weighs C).
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        // Two edge functions of opposite strict signs: a miss whatever the ties. (The
        // common case, decided without the tie rule.) Non-short-circuit `|` and `&`:
        // one branch, not one per comparison, as the signs are unpredictable.
        let negative = (u < 0.0) | (v < 0.0) | (w < 0.0);
        let positive = (u > 0.0) | (v > 0.0) | (w > 0.0);
        if negative & positive {
            return None;
        }
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let su = edge_sign(u, cx - bx, cy - by);
            let sv = edge_sign(v, ax - cx, ay - cy);
            let sw = edge_sign(w, bx - ax, by - ay);
            if su != sv || sv != sw || su == 0 {
                return None;
            }
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let t = self.sz * (u * az + v * bz + w * cz) / det;
        if t > t_min && t < t_max {
            Some(TriangleCrossing {
                t,
                entering: det > 0.0,
            })
        } else {
            None
        }
    }

    /// The barycentric weights of `a`, `b` and `c` at the point where the ray meets
    /// the plane of the triangle (summing to 1; meaningful for a reported crossing).
    /// Kept apart from [`WatertightRay::intersect`] so that only the kept hit pays.
    pub fn barycentrics(&self, a: DVec3, b: DVec3, c: DVec3) -> [f64; 3] {
        let (ax, ay, _) = self.project(a);
        let (bx, by, _) = self.project(b);
        let (cx, cy, _) = self.project(c);
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let det = u + v + w;
        [u / det, v / det, w / det]
    }
}

/// The sign of an edge function `f` (`+1` or `-1`), with an exact zero decided by the
/// perturbation of the ray by `(ε, -ε²)`: then the sign is that of the edge direction
/// `(dx, dy)`'s `y`, or of its `x` if `y` is zero too. Swapping the edge's ends negates
/// both `f` and the direction, so the result is antisymmetric as the neighbour needs.
/// A zero-length projected edge gives 0 (the triangle is edge-on and is rejected).
#[inline(always)]
fn edge_sign(f: f64, dx: f64, dy: f64) -> i8 {
    if f > 0.0 {
        1
    } else if f < 0.0 {
        -1
    } else if dy > 0.0 || (dy == 0.0 && dx > 0.0) {
        1
    } else if dy < 0.0 || dx < 0.0 {
        -1
    } else {
        0
    }
}

/// The unnormalised normal `(b - a) x (c - a)`: it points to the side from which
/// `a, b, c` appear counter-clockwise, and its length is twice the area.
#[inline]
pub fn triangle_normal(a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    (b - a).cross(c - a)
}

/// The point of triangle `(a, b, c)` nearest to `p`, by the Voronoi regions of its
/// vertices, edges and face (Ericson, "Real-Time Collision Detection", 2005, 5.1.5).
pub fn closest_point(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + d1 / (d1 - d3) * ab;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + d2 / (d2 - d6) * ac;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: DVec3 = DVec3::new(0.0, 0.0, 0.0);
    const B: DVec3 = DVec3::new(1.0, 0.0, 0.0);
    const C: DVec3 = DVec3::new(0.0, 1.0, 0.0);

    #[test]
    fn hits_the_front_and_back_with_the_right_sense() {
        let down = WatertightRay::new(&Ray::new(DVec3::new(0.25, 0.25, 2.0), DVec3::NEG_Z));
        let hit = down.intersect(A, B, C, 0.0, f64::INFINITY).unwrap();
        assert_eq!(hit.t, 2.0);
        assert!(hit.entering, "the normal is +z, the ray goes down");
        let up = WatertightRay::new(&Ray::new(DVec3::new(0.25, 0.25, -2.0), DVec3::Z * 4.0));
        let hit = up.intersect(A, B, C, 0.0, f64::INFINITY).unwrap();
        assert_eq!(hit.t, 0.5);
        assert!(!hit.entering);
        assert_eq!(up.barycentrics(A, B, C), [0.5, 0.25, 0.25]);
        assert!(up.intersect(A, B, C, 0.0, 0.5).is_none());
    }

    #[test]
    fn misses_outside_and_edge_on() {
        let ray = WatertightRay::new(&Ray::new(DVec3::new(0.75, 0.75, 1.0), DVec3::NEG_Z));
        assert!(ray.intersect(A, B, C, 0.0, f64::INFINITY).is_none());
        let flat = WatertightRay::new(&Ray::new(DVec3::new(-1.0, 0.25, 0.0), DVec3::X));
        assert!(flat.intersect(A, B, C, 0.0, f64::INFINITY).is_none());
    }

    #[test]
    fn closest_points_in_every_region() {
        assert_eq!(
            closest_point(DVec3::new(0.25, 0.25, 3.0), A, B, C),
            DVec3::new(0.25, 0.25, 0.0)
        );
        assert_eq!(closest_point(DVec3::new(-1.0, -1.0, 1.0), A, B, C), A);
        assert_eq!(closest_point(DVec3::new(2.0, -0.5, 0.0), A, B, C), B);
        assert_eq!(
            closest_point(DVec3::new(0.5, -2.0, 0.0), A, B, C),
            DVec3::new(0.5, 0.0, 0.0)
        );
        assert_eq!(
            closest_point(DVec3::new(1.0, 1.0, 0.0), A, B, C),
            DVec3::new(0.5, 0.5, 0.0)
        );
    }

    #[test]
    fn a_shared_edge_is_hit_exactly_once() {
        // Two triangles of a square, sharing the diagonal B -> C / C -> B.
        let d = DVec3::new(1.0, 1.0, 0.0);
        let ray = WatertightRay::new(&Ray::new(DVec3::new(0.5, 0.5, 1.0), DVec3::NEG_Z));
        let first = ray.intersect(A, B, C, 0.0, f64::INFINITY).is_some();
        let second = ray.intersect(B, d, C, 0.0, f64::INFINITY).is_some();
        assert!(first != second, "{first} {second}");
    }
}
