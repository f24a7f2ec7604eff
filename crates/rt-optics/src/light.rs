//! Light sources: the original program's point light, spot lights, and directional
//! and spherical area lights. Only the description lives here; how they light a surface (and what
//! shadows them) is `Scene::direct_light`.

use crate::Rgb;
use crate::sampling::spherical_fibonacci;
use rt_math::DVec3;

/// A light source. The set is closed, dispatched by `match`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A point light whose intensity falls off with the inverse square of distance:
    /// a surface point with unit normal `n` at offset `L` from the light receives
    /// `colour * max(0, n . L^) / |L|^2` (the original program's only light).
    Point {
        /// Where the light is.
        position: DVec3,
        /// Its colour and strength (components may exceed 1).
        colour: Rgb,
    },
    /// A light infinitely far away, such as the sun: parallel rays, no falloff. A
    /// point with unit normal `n` receives `colour * max(0, n . (-direction^))`, unless a
    /// solid lies anywhere along the ray from the point against `direction`.
    Directional {
        /// The way the light travels (from the light towards the scene; need not be
        /// unit length). Sunlight from straight above is `(0, -1, 0)`.
        direction: DVec3,
        /// Its colour and strength (irradiance on a surface facing it).
        colour: Rgb,
    },
    /// A glowing ball (a uniformly bright, Lambertian emitter): soft shadows with a
    /// penumbra. It is lit at `samples` fixed points of its surface (see
    /// [`Light::sphere_sample`]); seen from far away it gives the same light as a
    /// [`Light::Point`] of the same colour at its centre. It is not itself a solid:
    /// camera rays pass through it.
    Sphere {
        /// The centre.
        centre: DVec3,
        /// The radius; zero (or `samples <= 1`) makes it exactly a point light at
        /// `centre`.
        radius: f64,
        /// Its colour and strength, as for a point light at the centre.
        colour: Rgb,
        /// How many surface points are sampled, each with its own shadow ray; more
        /// give smoother penumbrae. 16 to 256 is sensible.
        samples: u32,
    },
    /// A point light that shines in a cone ([`Light::spot_factor`] gives its
    /// profile): POV-Ray's `spotlight` with its `radius`, `falloff` and `tightness`.
    /// Inside the cone it lights a point as a [`Light::Point`] of the same colour
    /// would, times the profile.
    Spot {
        /// Where the light is.
        position: DVec3,
        /// The cone's axis, unit length.
        axis: DVec3,
        /// Its colour and strength on the axis, as for a point light.
        colour: Rgb,
        /// The cosine of the half-angle of the fully lit cone.
        cos_inner: f64,
        /// The cosine of the half-angle past which no light goes (at most
        /// `cos_inner`).
        cos_outer: f64,
        /// The exponent of the cosine of the angle to the axis across the cone; 0
        /// for an even cone.
        tightness: f64,
    },
}

impl Light {
    /// A spot light's profile for a point in unit direction `to_point` from it
    /// (`axis` unit, the cosines and `tightness` as in [`Light::Spot`]): with `c`
    /// the cosine of the angle to the axis, `c^tightness` times 1 inside the inner
    /// cone, 0 outside the outer one, and between them the smooth step `3 s^2 - 2 s^3`
    /// of `s = (c - cos_outer) / (cos_inner - cos_outer)` (the profile of the
    /// RenderMan spotlight shader, Upstill, "The RenderMan Companion", 1990, listing
    /// 16.8, whose `coneangle`, `conedeltaangle` and `beamdistribution` are POV-Ray's
    /// `falloff`, `falloff - radius` and `tightness`).
    pub fn spot_factor(
        axis: DVec3,
        cos_inner: f64,
        cos_outer: f64,
        tightness: f64,
        to_point: DVec3,
    ) -> f64 {
        let c = axis.dot(to_point);
        if !(c > cos_outer) {
            return 0.0;
        }
        let edge = if c >= cos_inner {
            1.0
        } else {
            let s = (c - cos_outer) / (cos_inner - cos_outer);
            s * s * (3.0 - 2.0 * s)
        };
        if tightness > 0.0 {
            edge * c.powf(tightness)
        } else {
            edge
        }
    }

    /// A spot light at `position` pointing along `direction` (any non-zero length),
    /// fully lit within `radius` degrees of its axis and dark past `falloff` degrees
    /// (both from 0 to 90, `radius <= falloff`), with `tightness` as in
    /// [`Light::Spot`]. POV-Ray's defaults are 30, 45 and 0.
    ///
    /// ```
    /// use rt_math::DVec3;
    /// use rt_optics::{Light, Rgb};
    /// let lamp = Light::spot(DVec3::new(0.0, 5.0, 0.0), DVec3::NEG_Y, Rgb::ONE, 30.0, 45.0, 0.0);
    /// ```
    pub fn spot(
        position: DVec3,
        direction: DVec3,
        colour: Rgb,
        radius: f64,
        falloff: f64,
        tightness: f64,
    ) -> Self {
        Light::Spot {
            position,
            axis: direction.normalize(),
            colour,
            cos_inner: radius.to_radians().cos(),
            cos_outer: falloff.to_radians().cos(),
            tightness,
        }
    }

    /// Sample `i` of `samples` on a sphere light: its position and the outward unit
    /// normal there. The points are the spherical Fibonacci set (see
    /// [`spherical_fibonacci`]), fixed in world space, so a surface point sees the same
    /// samples on every run and in every tile, and the set has no seam where an
    /// orientation would have to flip.
    pub fn sphere_sample(centre: DVec3, radius: f64, i: u32, samples: u32) -> (DVec3, DVec3) {
        let normal = spherical_fibonacci(i, samples);
        (centre + radius * normal, normal)
    }
}
