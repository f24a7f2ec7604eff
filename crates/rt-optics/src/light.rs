//! Light sources: the original program's point light, spot lights, and directional,
//! spherical and parallelogram area lights, and what a ray sees of a visible one. Only
//! the description lives here; how they light a surface (and what shadows them) is
//! `Scene::direct_light`.
//!
//! # Units
//!
//! The matte term is a Lambertian reflector: a surface of matte colour `ρ` under
//! irradiance `E` shows radiance `ρ E / π` (Lambert's law; pbrt-v4, 9.2). A point
//! light of colour `C` is then a source of intensity `π C`, so that a white surface
//! facing it at distance `d` shows `C / d²` (the original program's rule). An area
//! light of the same colour is a Lambertian emitter of the radiance
//! ([`Light::radiance`]) that gives the same light: a sphere light of radius `r` has
//! radiance `C / r²` (a uniform ball shines as a point of its power at its centre, so
//! it also has the point light's power, `4 π² C`), and a parallelogram of area `A`
//! has `π C / A` (it lights a point on its axis far away as the point light would).
//! A visible light shows that radiance to the camera, in mirrors and through glass.

use crate::Rgb;
use crate::sampling::{correlated_multi_jitter, spherical_fibonacci};
use rt_math::{DVec3, Ray};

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
    /// [`Light::Point`] of the same colour at its centre. It is not a solid: it
    /// blocks no light and nothing lights it, and unless `visible`, rays pass through
    /// it.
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
        /// Whether rays see it: a ray that meets the ball from outside before any
        /// solid brings back its [`Light::radiance`].
        visible: bool,
    },
    /// A glowing parallelogram (a one-sided Lambertian emitter, POV-Ray's
    /// `area_light` with its grid of `samples_u` x `samples_v`): soft shadows from a
    /// fixed stratified pattern of points ([`Light::area_sample`]). It shines to the
    /// side of `edge_u x edge_v` (the right-hand rule), with radiance
    /// [`Light::radiance`]: far away on that side, on its axis, it lights a point
    /// as a [`Light::Point`] of the same colour would. Like a sphere light it is
    /// not a solid.
    Area {
        /// One corner.
        corner: DVec3,
        /// The edge from `corner` to the next corner.
        edge_u: DVec3,
        /// The other edge from `corner`.
        edge_v: DVec3,
        /// Its colour and strength, as for a point light.
        colour: Rgb,
        /// Sample points along `edge_u` (at least 1).
        samples_u: u32,
        /// Sample points along `edge_v` (at least 1).
        samples_v: u32,
        /// Whether rays see it from its shining side (from behind it is not seen).
        visible: bool,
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

/// A scene's lights, in order (a shadow-culling table refers to them by number),
/// with a summary the shading reads on every ray: whether any is visible
/// ([`Light::seen_at`]), so that a scene without visible lights spends nothing on
/// looking for them. Reads as a slice of [`Light`]; built from a `Vec` (`.into()`)
/// or by [`Lights::push`], which keep the summary right.
///
/// The lights of a sky (`Environment::lights`) come last, added by
/// [`Lights::with_sky`]: they light matte surfaces like any directional light, but
/// cast no Blinn-Phong highlight, since a sky has no point to show one of (its
/// reflection is the mirror's to show); `K` of them would leave `K` spots.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Lights {
    list: Vec<Light>,
    any_visible: bool,
    /// The number of the first sky light (the count of lights if there is none).
    first_sky: usize,
}

impl Lights {
    /// No lights.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a light at the end, before any sky lights.
    pub fn push(&mut self, light: Light) {
        self.any_visible |= light.is_visible();
        self.list.insert(self.first_sky, light);
        self.first_sky += 1;
    }

    /// These lights followed by a sky's lights (see the type's docs).
    pub fn with_sky(mut self, sky: Vec<Light>) -> Self {
        self.any_visible |= sky.iter().any(Light::is_visible);
        self.list.extend(sky);
        self
    }

    /// The number of the first sky light: lights from it on cast no highlight.
    #[inline]
    pub fn first_sky(&self) -> usize {
        self.first_sky
    }

    /// True if some light is visible.
    #[inline]
    pub fn any_visible(&self) -> bool {
        self.any_visible
    }
}

impl From<Vec<Light>> for Lights {
    fn from(list: Vec<Light>) -> Self {
        let any_visible = list.iter().any(Light::is_visible);
        let first_sky = list.len();
        Self {
            list,
            any_visible,
            first_sky,
        }
    }
}

impl FromIterator<Light> for Lights {
    fn from_iter<I: IntoIterator<Item = Light>>(iter: I) -> Self {
        Self::from(iter.into_iter().collect::<Vec<_>>())
    }
}

impl std::ops::Deref for Lights {
    type Target = [Light];
    fn deref(&self) -> &[Light] {
        &self.list
    }
}

impl<'a> IntoIterator for &'a Lights {
    type Item = &'a Light;
    type IntoIter = std::slice::Iter<'a, Light>;
    fn into_iter(self) -> Self::IntoIter {
        self.list.iter()
    }
}

impl Light {
    /// True if rays see this light ([`Light::seen_at`]).
    pub fn is_visible(&self) -> bool {
        matches!(
            self,
            Light::Sphere { visible: true, .. } | Light::Area { visible: true, .. }
        )
    }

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

    /// The radiance a visible light shows (see the module docs): `colour / r²` for a
    /// sphere light, `π colour / A` for a parallelogram of area `A`; zero for the
    /// others, which have no surface to see.
    pub fn radiance(&self) -> Rgb {
        match *self {
            Light::Sphere { radius, colour, .. } if radius > 0.0 => colour / (radius * radius),
            Light::Area {
                edge_u,
                edge_v,
                colour,
                ..
            } => {
                let area = edge_u.cross(edge_v).length();
                if area > 0.0 {
                    colour * (std::f64::consts::PI / area)
                } else {
                    Rgb::ZERO
                }
            }
            _ => Rgb::ZERO,
        }
    }

    /// Where `ray` first sees this light, as a parameter `t` in `(0, t_max)`, if the
    /// light is visible and the ray meets it from the side it shines to: from
    /// outside a sphere light, from the front of a parallelogram.
    #[inline]
    pub fn seen_at(&self, ray: &Ray, t_max: f64) -> Option<f64> {
        match *self {
            Light::Sphere {
                centre,
                radius,
                visible: true,
                ..
            } => {
                // |o + t d - c|² = r², by the cancellation-free quadratic.
                let oc = ray.origin - centre;
                let a = ray.dir.length_squared();
                let half_b = oc.dot(ray.dir);
                let c = oc.length_squared() - radius * radius;
                if !(c > 0.0) || half_b >= 0.0 {
                    // Inside the ball, or moving away from it.
                    return None;
                }
                let disc = half_b * half_b - a * c;
                if !(disc >= 0.0) {
                    return None;
                }
                let q = -half_b + disc.sqrt();
                let t = c / q;
                (t > 0.0 && t < t_max).then_some(t)
            }
            Light::Area {
                corner,
                edge_u,
                edge_v,
                visible: true,
                ..
            } => {
                let normal = edge_u.cross(edge_v);
                let facing = ray.dir.dot(normal);
                if !(facing < 0.0) {
                    return None;
                }
                let t = (corner - ray.origin).dot(normal) / facing;
                if !(t > 0.0 && t < t_max) {
                    return None;
                }
                // The point's coordinates along the edges, by the dual basis.
                let p = ray.at(t) - corner;
                let n2 = normal.length_squared();
                let a = p.cross(edge_v).dot(normal) / n2;
                let b = edge_u.cross(p).dot(normal) / n2;
                ((0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b)).then_some(t)
            }
            _ => None,
        }
    }

    /// Sample `i` of the `samples_u` x `samples_v` points of a parallelogram light
    /// at `corner` with edges `edge_u` and `edge_v`: correlated multi-jittered points
    /// ([`correlated_multi_jitter`]), one in each cell of the grid and in each fine
    /// row and column, of one fixed pattern, so every surface point sees the same
    /// samples on every run and in every tile.
    pub fn area_sample(
        corner: DVec3,
        edge_u: DVec3,
        edge_v: DVec3,
        i: u32,
        samples_u: u32,
        samples_v: u32,
    ) -> DVec3 {
        /// The pattern's seed: any fixed number.
        const PATTERN: u32 = 0x2545_f491;
        let uv = correlated_multi_jitter(i, samples_u.max(1), samples_v.max(1), PATTERN);
        corner + uv.x * edge_u + uv.y * edge_v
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
