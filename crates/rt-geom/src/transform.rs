//! Affine transforms of solids: the object-to-world map, its inverse, and the matrix
//! that carries normals (the inverse transpose).

use crate::Aabb;
use rt_math::{DAffine3, DMat3, DVec3, Ray};

/// An invertible affine map from a solid's own space to world space.
///
/// Rays go into object space by the inverse; since an affine map preserves the ray
/// parameter when the direction is left unnormalised, a hit's `t` means the same
/// point in both spaces. Normals come back by the inverse transpose, then are
/// renormalised (Pharr, Jakob, Humphreys, pbrt-v4, 3.10.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    to_world: DAffine3,
    to_object: DAffine3,
    normal_to_world: DMat3,
}

/// See [`Transform::stretch_to_world`]; padded for the rounding of the products.
fn stretch(m: &DMat3) -> f64 {
    let g = m.transpose() * *m;
    let rows = [g.row(0), g.row(1), g.row(2)];
    let bound = rows
        .iter()
        .map(|r| r.abs().element_sum())
        .fold(0.0, f64::max);
    bound.sqrt() * (1.0 + 1e-12)
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform {
        to_world: DAffine3::IDENTITY,
        to_object: DAffine3::IDENTITY,
        normal_to_world: DMat3::IDENTITY,
    };

    /// The transform for an object-to-world map, or `None` if it is singular or not
    /// finite.
    pub fn from_affine(to_world: DAffine3) -> Option<Self> {
        let det = to_world.matrix3.determinant();
        if !det.is_finite() || det == 0.0 || !to_world.translation.is_finite() {
            return None;
        }
        let to_object = to_world.inverse();
        // A finite map can still have an infinite inverse (a scale of 5e-324).
        if !to_object.matrix3.is_finite() || !to_object.translation.is_finite() {
            return None;
        }
        Some(Self {
            to_world,
            to_object,
            normal_to_world: to_object.matrix3.transpose(),
        })
    }

    /// A move by `offset`.
    pub fn translate(offset: DVec3) -> Self {
        Self {
            to_world: DAffine3::from_translation(offset),
            to_object: DAffine3::from_translation(-offset),
            normal_to_world: DMat3::IDENTITY,
        }
    }

    /// A right-handed rotation by `degrees` about the line through `pivot` along `axis`
    /// (`axis` need not be unit; a zero axis gives `None`).
    pub fn rotate_about(pivot: DVec3, axis: DVec3, degrees: f64) -> Option<Self> {
        let axis = axis.try_normalize()?;
        let rotation = DAffine3::from_axis_angle(axis, degrees.to_radians());
        let map = DAffine3::from_translation(pivot) * rotation * DAffine3::from_translation(-pivot);
        Self::from_affine(map)
    }

    /// A scale by `factors` (per axis) about `pivot`; `None` if a factor is zero.
    pub fn scale_about(pivot: DVec3, factors: DVec3) -> Option<Self> {
        let map = DAffine3::from_translation(pivot)
            * DAffine3::from_scale(factors)
            * DAffine3::from_translation(-pivot);
        Self::from_affine(map)
    }

    /// `self` first, then `next`.
    pub fn then(&self, next: &Transform) -> Transform {
        Transform {
            to_world: next.to_world * self.to_world,
            to_object: self.to_object * next.to_object,
            normal_to_world: next.normal_to_world * self.normal_to_world,
        }
    }

    /// True if both maps are finite and invertible: what [`Transform::from_affine`]
    /// checks, for a composition (by [`Transform::then`]) of valid transforms, which
    /// can overflow (translations of 1e30, a scale of 0.5 a frame for 2,000 frames).
    pub fn is_valid(&self) -> bool {
        let finite = |m: &DAffine3| m.matrix3.is_finite() && m.translation.is_finite();
        let det = self.to_world.matrix3.determinant();
        finite(&self.to_world) && finite(&self.to_object) && det.is_finite() && det != 0.0
    }

    /// The object-to-world map.
    pub fn to_world(&self) -> &DAffine3 {
        &self.to_world
    }

    /// True if this is exactly a pure translation (no rotation or scale).
    pub fn is_translation(&self) -> bool {
        self.to_world.matrix3 == DMat3::IDENTITY
    }

    /// A world point in object space.
    #[inline]
    pub fn point_to_object(&self, p: DVec3) -> DVec3 {
        self.to_object.transform_point3(p)
    }

    /// An object point in world space.
    #[inline]
    pub fn point_to_world(&self, p: DVec3) -> DVec3 {
        self.to_world.transform_point3(p)
    }

    /// A world ray in object space, with the same parameterisation.
    #[inline]
    pub fn ray_to_object(&self, ray: &Ray) -> Ray {
        Ray::new(
            self.to_object.transform_point3(ray.origin),
            self.to_object.transform_vector3(ray.dir),
        )
    }

    /// An upper bound on how much the map to world space stretches a length: a ball
    /// of radius `r` in object space fits in one of radius `r * stretch_to_world()`.
    /// The Gershgorin bound on the largest eigenvalue of `MᵀM`, square-rooted: 1 (to
    /// rounding) for rotations, exact for uniform scales.
    pub fn stretch_to_world(&self) -> f64 {
        stretch(&self.to_world.matrix3)
    }

    /// [`Transform::stretch_to_world`] for the map to object space.
    pub fn stretch_to_object(&self) -> f64 {
        stretch(&self.to_object.matrix3)
    }

    /// An object-space unit normal in world space, unit length.
    #[inline]
    pub fn normal_to_world(&self, n: DVec3) -> DVec3 {
        (self.normal_to_world * n).normalize()
    }

    /// The world box around an object box (the box of its eight transformed corners).
    pub fn bounds_to_world(&self, b: Aabb) -> Aabb {
        if b.is_empty() || !b.is_finite() {
            return if b.is_empty() {
                Aabb::EMPTY
            } else {
                Aabb::INFINITE
            };
        }
        b.corners().into_iter().fold(Aabb::EMPTY, |acc, c| {
            let p = self.point_to_world(c);
            acc.union(Aabb::from_corners(p, p))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_about_a_pivot_keeps_the_pivot() {
        let pivot = DVec3::new(1.0, 2.0, 3.0);
        let t = Transform::rotate_about(pivot, DVec3::X, 90.0).unwrap();
        assert!((t.point_to_world(pivot) - pivot).length() < 1e-12);
        let p = t.point_to_world(pivot + DVec3::Y);
        assert!((p - (pivot + DVec3::Z)).length() < 1e-12);
    }

    #[test]
    fn composition_applies_in_order_and_inverts() {
        let a = Transform::translate(DVec3::new(1.0, 0.0, 0.0));
        let b = Transform::rotate_about(DVec3::ZERO, DVec3::Z, 90.0).unwrap();
        let ab = a.then(&b);
        let p = ab.point_to_world(DVec3::ZERO);
        assert!((p - DVec3::Y).length() < 1e-12);
        assert!(ab.point_to_object(p).length() < 1e-12);
    }

    #[test]
    fn normals_use_the_inverse_transpose() {
        // Squash y by 1/2: a 45-degree normal tilts towards y.
        let t = Transform::scale_about(DVec3::ZERO, DVec3::new(1.0, 0.5, 1.0)).unwrap();
        let n = t.normal_to_world(DVec3::new(1.0, 1.0, 0.0).normalize());
        let expected = DVec3::new(1.0, 2.0, 0.0).normalize();
        assert!((n - expected).length() < 1e-12);
        assert!(Transform::scale_about(DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0)).is_none());
    }
}
