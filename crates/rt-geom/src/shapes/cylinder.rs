//! The capped cylinder: axis along the object's z axis, centred on the origin. Place
//! and turn it with a transform.
//!
//! Scene file (`height` is the full height, centred on `center`; the axis is z until
//! the solid is turned):
//! ```toml
//! [solids.can]
//! cylinder = { center = [0, 0, -50], radius = 2, height = 5 }
//! ```
//!
//! A ray is intersected with the solid as the intersection of two parameter
//! intervals: where the ray is inside the infinite side surface `x² + y² <= r²`, and
//! where it is between the cap planes `|z| <= h/2` (the slab method of Kay and Kajiya,
//! "Ray Tracing Complex Scenes", SIGGRAPH 1986, applied to one slab and one quadric).
//! The ray enters at the larger lower bound and leaves at the smaller upper bound,
//! so a ray through an edge crosses there exactly once, whatever the rounding.

use crate::hit::{for_each_of_pair, nearest_of_pair};
use crate::{Aabb, Hit, SurfaceTag};
use rt_math::{DVec3, Ray};

/// The solid `x² + y² <= radius²`, `|z| <= height / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// The radius; positive.
    pub radius: f64,
    /// The full height, centred on the origin; positive.
    pub height: f64,
}

/// Which surface a crossing lies on (shared with the cone).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Face {
    /// The curved side.
    Side,
    /// One of the end discs.
    Cap,
}

/// A crossing found by the cheap test: its parameter and its face.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Crossing {
    pub(crate) t: f64,
    pub(crate) face: Face,
}

impl Cylinder {
    /// A cylinder of `radius` and full `height`, axis z, centred on the origin.
    pub const fn new(radius: f64, height: f64) -> Self {
        Self { radius, height }
    }

    /// Where the ray enters and leaves the solid, in order (equal for a ray that only
    /// touches it), or `None` if it misses.
    ///
    /// On a tie between the side and a cap (a ray through an edge) the side wins.
    fn crossings(&self, ray: &Ray) -> Option<(Crossing, Crossing)> {
        let side = self.side_interval(ray)?;
        let caps = slab(ray.origin.z, ray.dir.z, 0.5 * self.height)?;
        clip(side, caps)
    }

    /// The parameter interval where the ray is inside the infinite cylinder
    /// `x² + y² <= r²` (unbounded for a ray along the axis), or `None`.
    ///
    /// The quadratic in the xy projection, with the discriminant taken from the
    /// closest approach to the axis as [`crate::Sphere::crossings`] does (Haines et
    /// al., Ray Tracing Gems, 2019, ch. 7) and the cancellation-free root pair.
    fn side_interval(&self, ray: &Ray) -> Option<(f64, f64)> {
        let f = ray.origin.truncate();
        let d = ray.dir.truncate();
        let r2 = self.radius * self.radius;
        let a = d.length_squared();
        if a == 0.0 {
            return (f.length_squared() <= r2).then_some((f64::NEG_INFINITY, f64::INFINITY));
        }
        let b_half = -f.dot(d);
        let l = f + (b_half / a) * d;
        let disc = a * (r2 - l.length_squared());
        if !(disc >= 0.0) {
            return None;
        }
        let c = f.length_squared() - r2;
        let q = b_half + b_half.signum() * disc.sqrt();
        if q == 0.0 {
            // The ray starts on the side, tangent to it.
            return Some((0.0, 0.0));
        }
        let (t0, t1) = (c / q, q / a);
        Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
    }

    /// The outward unit normal at a point on `face`.
    #[inline]
    fn normal_at(point: DVec3, face: Face) -> DVec3 {
        match face {
            Face::Side => DVec3::new(point.x, point.y, 0.0).normalize(),
            Face::Cap => DVec3::new(0.0, 0.0, point.z.signum()),
        }
    }

    fn hit(ray: &Ray, crossing: Crossing, entering: bool, tag: SurfaceTag) -> Hit {
        let point = ray.at(crossing.t);
        let normal = Self::normal_at(point, crossing.face);
        Hit::leaf(crossing.t, point, normal, entering, tag)
    }

    /// The nearest crossing with `t_min < t < t_max`.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray, t_min: f64, t_max: f64, tag: SurfaceTag) -> Option<Hit> {
        let (crossing, entering) = nearest_of_pair(self.crossings(ray)?, |c| c.t, t_min, t_max)?;
        Some(Self::hit(ray, crossing, entering, tag))
    }

    /// True if the surface crosses the ray with `t_min < t < t_max` (shadow rays): the
    /// crossings alone, no hit record.
    #[inline]
    pub fn any_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        self.crossings(ray)
            .and_then(|pair| nearest_of_pair(pair, |c| c.t, t_min, t_max))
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
            |c| c.t,
            t_min,
            t_max,
            |crossing, entering| {
                out.push(Self::hit(ray, crossing, entering, tag));
            },
        );
    }

    /// True if `point` is inside or on the cylinder.
    #[inline]
    pub fn contains(&self, point: DVec3) -> bool {
        point.z.abs() <= 0.5 * self.height
            && point.x * point.x + point.y * point.y <= self.radius * self.radius
    }

    /// The tight bounding box.
    pub fn bounds(&self) -> Aabb {
        let corner = DVec3::new(self.radius, self.radius, 0.5 * self.height);
        Aabb::from_corners(-corner, corner)
    }
}

/// The part of the `side` interval inside the `caps` interval, each end labelled with
/// the face it lies on; on a tie the side wins. `None` if they do not meet.
#[inline]
pub(crate) fn clip(side: (f64, f64), caps: (f64, f64)) -> Option<(Crossing, Crossing)> {
    let at = |t, face| Crossing { t, face };
    let enter = if caps.0 > side.0 {
        at(caps.0, Face::Cap)
    } else {
        at(side.0, Face::Side)
    };
    let leave = if caps.1 < side.1 {
        at(caps.1, Face::Cap)
    } else {
        at(side.1, Face::Side)
    };
    (enter.t <= leave.t).then_some((enter, leave))
}

/// The parameter interval where `z = origin_z + t dir_z` lies in `[-half, half]`
/// (unbounded for a ray parallel to the planes), or `None`.
#[inline]
pub(crate) fn slab(origin_z: f64, dir_z: f64, half: f64) -> Option<(f64, f64)> {
    if dir_z == 0.0 {
        return (origin_z.abs() <= half).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let t0 = (-half - origin_z) / dir_z;
    let t1 = (half - origin_z) / dir_z;
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}
