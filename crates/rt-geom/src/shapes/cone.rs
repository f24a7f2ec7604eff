//! The capped cone and truncated cone: axis along the object's z axis, from radius
//! `r0` at `z = -h/2` to radius `r1` at `z = +h/2`. `r1 = 0` is a pointed cone (apex
//! at the top), `r0 = r1` a cylinder. Place and turn it with a transform.
//!
//! Scene file (`height` is the full height, centred on `center`; `top-radius` may be
//! left out for a pointed cone):
//! ```toml
//! [solids.lampshade]
//! cone = { center = [0, 0, -20], bottom-radius = 2, top-radius = 0.5, height = 3 }
//! ```
//!
//! Intersection is the cylinder's interval method (see [`crate::Cylinder`]): the
//! interval where the ray is inside the side quadric, clipped to the slab between the
//! cap planes. The side quadric `x² + y² = r(z)²` is a *double* cone, whose inside
//! along a steep ray is two half-lines, one in each nappe. The slab lies within one
//! nappe (the apex is at or beyond a cap plane), and the solid is convex, so at most
//! one of the two clipped pieces is really there; the other can only be a sliver at
//! the apex made by rounding, and the longer piece is kept.

use crate::cylinder::{Crossing, Face, clip, slab};
use crate::hit::{SPAWN_OFFSET, for_each_of_pair, nearest_of_pair};
use crate::{Aabb, Hit, SurfaceTag};
use rt_math::{DVec2, DVec3, Ray};

/// The solid `|z| <= h/2`, `x² + y² <= r(z)²`, with `r` linear from `r0` at
/// `z = -h/2` to `r1` at `z = h/2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// The radius `r0` of the bottom, at `z = -height/2`; at least zero.
    pub bottom_radius: f64,
    /// The radius `r1` of the top, at `z = +height/2`; at least zero, and not zero
    /// when `bottom_radius` is.
    pub top_radius: f64,
    /// The full height `h`, centred on the origin; positive.
    pub height: f64,
}

impl Cone {
    /// A cone from `bottom_radius` at `z = -height/2` to `top_radius` at `z = +height/2`.
    pub const fn new(bottom_radius: f64, top_radius: f64, height: f64) -> Self {
        Self {
            bottom_radius,
            top_radius,
            height,
        }
    }

    /// The slope `k = dr/dz` of the side.
    #[inline]
    fn slope(&self) -> f64 {
        (self.top_radius - self.bottom_radius) / self.height
    }

    /// The side's radius at height `z`: `(1 - s) r0 + s r1` with `s = (z + h/2) / h`,
    /// exact at both caps (so exactly zero at an apex).
    #[inline]
    fn radius_at(&self, z: f64) -> f64 {
        let s = (z + 0.5 * self.height) / self.height;
        (1.0 - s) * self.bottom_radius + s * self.top_radius
    }

    /// Where the ray enters and leaves the solid, in order (equal for a ray that only
    /// touches it), or `None` if it misses. On a tie between side and cap the side wins.
    fn crossings(&self, ray: &Ray) -> Option<(Crossing, Crossing)> {
        let caps = slab(ray.origin.z, ray.dir.z, 0.5 * self.height)?;
        let [first, second] = self.side_pieces(ray);
        longer(clip(first?, caps), second.and_then(|s| clip(s, caps)))
    }

    /// The parameter intervals, in order, where the ray is inside the double cone
    /// `x² + y² <= w(t)²`, `w(t) = r(z(t))`: none, one (perhaps unbounded), or two
    /// half-lines.
    ///
    /// With `u = (x0, y0, w(0))`, `v = (dx, dy, dw/dt)` and `M = diag(1, 1, -1)`,
    /// `q(t) = (u + t v)ᵀ M (u + t v) = A t² + 2 B t + C`. The discriminant is taken
    /// from the Binet–Cauchy identity, `B² - AC = (u×v)x² + (u×v)y² - (u×v)z²`, which
    /// keeps its digits for a ray passing near the apex, where `B²` and `AC` nearly
    /// cancel (the cone's analogue of the sphere's closest-approach discriminant,
    /// Haines et al., Ray Tracing Gems, 2019, ch. 7). The roots come from the
    /// cancellation-free pair `s = -(B + sign(B) sqrt(B² - AC))`, `t = s/A`, `C/s`
    /// (Press et al., Numerical Recipes, 3rd ed., 5.6). Where the crossing itself is
    /// ill-conditioned (a ray tangent to the side, or nearly along a side line close
    /// to the apex) `t` loses digits, but the point stays on the surface.
    fn side_pieces(&self, ray: &Ray) -> [Option<(f64, f64)>; 2] {
        const ALL: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);
        let (o, d) = (ray.origin, ray.dir);
        let u = DVec3::new(o.x, o.y, self.radius_at(o.z));
        let v = DVec3::new(d.x, d.y, self.slope() * d.z);
        let a = v.x * v.x + v.y * v.y - v.z * v.z;
        let b = u.x * v.x + u.y * v.y - u.z * v.z;
        let c = u.x * u.x + u.y * u.y - u.z * u.z;
        let n = u.cross(v);
        let disc = n.x * n.x + n.y * n.y - n.z * n.z;
        if a == 0.0 {
            // Parallel to a generator: q is linear (or constant).
            let piece = if b > 0.0 {
                Some((f64::NEG_INFINITY, -0.5 * c / b))
            } else if b < 0.0 {
                Some((-0.5 * c / b, f64::INFINITY))
            } else {
                (c <= 0.0).then_some(ALL)
            };
            return [piece, None];
        }
        if disc < 0.0 || (disc == 0.0 && a < 0.0) {
            // q keeps the sign of A, except perhaps at one point.
            return [(a < 0.0).then_some(ALL), None];
        }
        let s = -(b + b.signum() * disc.sqrt());
        let (t0, t1) = if s == 0.0 { (0.0, 0.0) } else { (s / a, c / s) };
        let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        if a > 0.0 {
            [Some((t0, t1)), None]
        } else {
            [Some((f64::NEG_INFINITY, t0)), Some((t1, f64::INFINITY))]
        }
    }

    /// The hit record for a crossing, with its outward unit normal.
    ///
    /// On the side the normal is the normalised gradient `(x/ρ, y/ρ, -k)` of
    /// `ρ - r(z)`, `ρ = sqrt(x² + y²)`, `k = dr/dz`. Near an apex the azimuth
    /// `(x, y)/ρ` of a computed point is not to be trusted: where a ray nearly along a
    /// side line passes the apex, its crossing is the meeting of two nearly parallel
    /// lines, and rounding can put it on the far side of the axis. So within
    /// [`SPAWN_OFFSET`] times the cone's size of the axis (closer than a spawned ray
    /// could clear the tip anyway) the side line in the ray's own plane is used, on
    /// the side the ray comes from (entering) or goes to (leaving): an outward normal
    /// of the apex that agrees with the sense of any side crossing, touching or not.
    /// A ray along the axis gets the axis.
    fn hit(&self, ray: &Ray, crossing: Crossing, entering: bool, tag: SurfaceTag) -> Hit {
        let point = ray.at(crossing.t);
        let k = self.slope();
        let side = |azimuth: DVec2| DVec3::new(azimuth.x, azimuth.y, -k).normalize();
        let normal = match crossing.face {
            Face::Cap => DVec3::new(0.0, 0.0, point.z.signum()),
            Face::Side => {
                let rho = point.x.hypot(point.y);
                let apex_zone =
                    SPAWN_OFFSET * self.height.max(self.bottom_radius).max(self.top_radius);
                if rho > apex_zone {
                    side(point.truncate() / rho)
                } else {
                    let across = ray.dir.truncate();
                    let across = if entering { -across } else { across };
                    across
                        .try_normalize()
                        .map_or(DVec3::new(0.0, 0.0, -k.signum()), side)
                }
            }
        };
        Hit::leaf(crossing.t, point, normal, entering, tag)
    }

    /// The nearest crossing with `t_min < t < t_max`.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray, t_min: f64, t_max: f64, tag: SurfaceTag) -> Option<Hit> {
        let (crossing, entering) = nearest_of_pair(self.crossings(ray)?, |c| c.t, t_min, t_max)?;
        Some(self.hit(ray, crossing, entering, tag))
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
                out.push(self.hit(ray, crossing, entering, tag));
            },
        );
    }

    /// True if `point` is inside or on the cone.
    #[inline]
    pub fn contains(&self, point: DVec3) -> bool {
        let r = self.radius_at(point.z);
        point.z.abs() <= 0.5 * self.height && point.x * point.x + point.y * point.y <= r * r
    }

    /// The tight bounding box.
    pub fn bounds(&self) -> Aabb {
        let r = self.bottom_radius.max(self.top_radius);
        let corner = DVec3::new(r, r, 0.5 * self.height);
        Aabb::from_corners(-corner, corner)
    }
}

/// The longer of two spans, or the one there is (see the module docs for why only one
/// is real).
fn longer(
    a: Option<(Crossing, Crossing)>,
    b: Option<(Crossing, Crossing)>,
) -> Option<(Crossing, Crossing)> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if a.1.t - a.0.t >= b.1.t - b.0.t { a } else { b }),
        (a, b) => a.or(b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normal_at_an_apex_faces_the_ray() {
        let up = Cone::new(2.0, 0.0, 4.0);
        let apex = Crossing {
            t: 1.0,
            face: Face::Side,
        };
        // Along the axis: the axis.
        let down = Ray::new(DVec3::new(0.0, 0.0, 3.0), DVec3::NEG_Z);
        assert_eq!(up.hit(&down, apex, true, 0).normal, DVec3::Z);
        // Across the apex: the side line in the ray's plane, on the ray's side.
        let across = Ray::new(DVec3::new(-1.0, 0.0, 2.0), DVec3::X);
        let n = DVec3::new(1.0, 0.0, 0.5).normalize();
        assert_eq!(up.hit(&across, apex, false, 0).normal, n);
        assert_eq!(
            up.hit(&across, apex, true, 0).normal,
            n * DVec3::new(-1.0, 1.0, 1.0)
        );
        let pointed_down = Cone::new(0.0, 2.0, 4.0);
        let up_axis = Ray::new(DVec3::new(0.0, 0.0, -3.0), DVec3::Z);
        assert_eq!(
            pointed_down.hit(&up_axis, apex, true, 0).normal,
            DVec3::NEG_Z
        );
    }

    #[test]
    fn of_two_slivers_the_longer_is_kept() {
        let span = |t0, t1| {
            Some((
                Crossing {
                    t: t0,
                    face: Face::Cap,
                },
                Crossing {
                    t: t1,
                    face: Face::Side,
                },
            ))
        };
        assert_eq!(longer(span(1.0, 1.0), span(1.0, 3.0)).unwrap().1.t, 3.0);
        assert_eq!(longer(span(1.0, 3.0), span(3.0, 3.0)).unwrap().0.t, 1.0);
        assert_eq!(longer(None, span(2.0, 3.0)).unwrap().0.t, 2.0);
        assert!(longer(None, None).is_none());
    }
}
