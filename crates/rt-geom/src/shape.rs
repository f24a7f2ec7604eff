//! The closed set of primitive shapes, dispatched by `match` (no trait objects in the
//! hot path).

use crate::{Aabb, Hit, Sphere, SurfaceTag};
use crate::{Cone, Cylinder, Spheroid};
use crate::{Cuboid, Plane, Ring, Torus};
use rt_math::{DVec3, Ray};

/// A primitive shape in its own coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// See [`Sphere`].
    Sphere(Sphere),
    /// See [`Spheroid`].
    Spheroid(Spheroid),
    /// See [`Cylinder`].
    Cylinder(Cylinder),
    /// See [`Cone`].
    Cone(Cone),
    /// See [`Cuboid`].
    Cuboid(Cuboid),
    /// See [`Torus`].
    Torus(Torus),
    /// See [`Ring`].
    Ring(Ring),
    /// See [`Plane`].
    Plane(Plane),
}

impl Shape {
    /// True if the surface crosses the ray with `t_min < t < t_max` (shadow rays);
    /// the convex shapes answer from their crossings without building a hit record.
    #[inline]
    pub fn any_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        match self {
            Shape::Sphere(s) => s.any_hit(ray, t_min, t_max),
            Shape::Spheroid(s) => s.any_hit(ray, t_min, t_max),
            Shape::Cuboid(s) => s.any_hit(ray, t_min, t_max),
            Shape::Cylinder(s) => s.any_hit(ray, t_min, t_max),
            Shape::Cone(s) => s.any_hit(ray, t_min, t_max),
            Shape::Torus(s) => s.any_hit(ray, t_min, t_max),
            _ => self.closest_hit(ray, t_min, t_max, 0).is_some(),
        }
    }

    /// The nearest crossing with `t_min < t < t_max`.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray, t_min: f64, t_max: f64, tag: SurfaceTag) -> Option<Hit> {
        match self {
            Shape::Sphere(s) => s.closest_hit(ray, t_min, t_max, tag),
            Shape::Spheroid(s) => s.closest_hit(ray, t_min, t_max, tag),
            Shape::Cylinder(s) => s.closest_hit(ray, t_min, t_max, tag),
            Shape::Cone(s) => s.closest_hit(ray, t_min, t_max, tag),
            Shape::Cuboid(s) => s.closest_hit(ray, t_min, t_max, tag),
            Shape::Torus(s) => s.closest_hit(ray, t_min, t_max, tag),
            Shape::Ring(s) => s.closest_hit(ray, t_min, t_max, tag),
            Shape::Plane(s) => s.closest_hit(ray, t_min, t_max, tag),
        }
    }

    /// Appends every crossing with `t_min < t < t_max`, nearest first.
    pub fn append_hits(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        tag: SurfaceTag,
        out: &mut Vec<Hit>,
    ) {
        match self {
            Shape::Sphere(s) => s.append_hits(ray, t_min, t_max, tag, out),
            Shape::Spheroid(s) => s.append_hits(ray, t_min, t_max, tag, out),
            Shape::Cylinder(s) => s.append_hits(ray, t_min, t_max, tag, out),
            Shape::Cone(s) => s.append_hits(ray, t_min, t_max, tag, out),
            Shape::Cuboid(s) => s.append_hits(ray, t_min, t_max, tag, out),
            Shape::Torus(s) => s.append_hits(ray, t_min, t_max, tag, out),
            Shape::Ring(s) => s.append_hits(ray, t_min, t_max, tag, out),
            Shape::Plane(s) => s.append_hits(ray, t_min, t_max, tag, out),
        }
    }

    /// True if `point` is inside or on the shape.
    #[inline]
    pub fn contains(&self, point: DVec3) -> bool {
        match self {
            Shape::Sphere(s) => s.contains(point),
            Shape::Spheroid(s) => s.contains(point),
            Shape::Cylinder(s) => s.contains(point),
            Shape::Cone(s) => s.contains(point),
            Shape::Cuboid(s) => s.contains(point),
            Shape::Torus(s) => s.contains(point),
            Shape::Ring(s) => s.contains(point),
            Shape::Plane(s) => s.contains(point),
        }
    }

    /// The tight bounding box.
    pub fn bounds(&self) -> Aabb {
        match self {
            Shape::Sphere(s) => s.bounds(),
            Shape::Spheroid(s) => s.bounds(),
            Shape::Cylinder(s) => s.bounds(),
            Shape::Cone(s) => s.bounds(),
            Shape::Cuboid(s) => s.bounds(),
            Shape::Torus(s) => s.bounds(),
            Shape::Ring(s) => s.bounds(),
            Shape::Plane(s) => s.bounds(),
        }
    }
}
