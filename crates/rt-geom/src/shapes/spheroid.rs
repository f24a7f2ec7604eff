//! The spheroid (ellipsoid): three semi-axes along the object's x, y and z axes,
//! centred on the origin. Place and turn it with a transform.
//!
//! Scene file:
//! ```toml
//! [solids.egg]
//! spheroid = { center = [0, 0, -50], radii = [4, 2, 1] }
//! ```

use crate::hit::{for_each_of_pair, nearest_of_pair};
use crate::{Aabb, Hit, Sphere, SurfaceTag};
use rt_math::{DVec3, Ray};

/// The unit sphere that a spheroid becomes when each axis is divided by its semi-axis.
const UNIT_SPHERE: Sphere = Sphere::new(DVec3::ZERO, 1.0);

/// The solid `x²/a² + y²/b² + z²/c² <= 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spheroid {
    /// The semi-axes `(a, b, c)` along x, y and z; each positive.
    pub semi_axes: DVec3,
}

impl Spheroid {
    /// A spheroid with semi-axes `a`, `b`, `c` along x, y, z.
    pub const fn new(a: f64, b: f64, c: f64) -> Self {
        Self {
            semi_axes: DVec3::new(a, b, c),
        }
    }

    /// The ray parameters where the ray enters and leaves, in order, or `None` if it
    /// misses; a tangent ray gives two equal parameters.
    ///
    /// Dividing each coordinate by its semi-axis maps the spheroid onto the unit
    /// sphere. The map is linear and the direction is left unnormalised, so `t` means
    /// the same point in both spaces and [`Sphere::crossings`]' precise quadratic
    /// applies unchanged.
    #[inline]
    pub fn crossings(&self, ray: &Ray) -> Option<(f64, f64)> {
        let scaled = Ray::new(ray.origin / self.semi_axes, ray.dir / self.semi_axes);
        UNIT_SPHERE.crossings(&scaled)
    }

    /// The outward unit normal at a point on the surface: the normalised gradient
    /// `(x/a², y/b², z/c²)` of the implicit function.
    #[inline]
    pub fn normal_at(&self, point: DVec3) -> DVec3 {
        (point / (self.semi_axes * self.semi_axes)).normalize()
    }

    /// The nearest crossing with `t_min < t < t_max`.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray, t_min: f64, t_max: f64, tag: SurfaceTag) -> Option<Hit> {
        let (t, entering) = nearest_of_pair(self.crossings(ray)?, |t| *t, t_min, t_max)?;
        let point = ray.at(t);
        Some(Hit::leaf(t, point, self.normal_at(point), entering, tag))
    }

    /// True if the surface crosses the ray with `t_min < t < t_max` (shadow rays): the
    /// crossings alone, no hit record.
    #[inline]
    pub fn any_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        self.crossings(ray)
            .and_then(|pair| nearest_of_pair(pair, |t| *t, t_min, t_max))
            .is_some()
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
        let Some(pair) = self.crossings(ray) else {
            return;
        };
        for_each_of_pair(
            pair,
            |t| *t,
            t_min,
            t_max,
            |t, entering| {
                let point = ray.at(t);
                out.push(Hit::leaf(t, point, self.normal_at(point), entering, tag));
            },
        );
    }

    /// True if `point` is inside or on the spheroid.
    #[inline]
    pub fn contains(&self, point: DVec3) -> bool {
        (point / self.semi_axes).length_squared() <= 1.0
    }

    /// The tight bounding box.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_corners(-self.semi_axes, self.semi_axes)
    }
}
