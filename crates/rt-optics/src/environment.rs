//! The sky: what a ray that escapes the scene sees, by its direction. A constant, a
//! vertical gradient, or an equirectangular (latitude-longitude) image, turned to any
//! orientation; optionally it lights matte surfaces through a fixed set of directions
//! ([`Environment::lights`]). Only the description and its lookup live here; the
//! recursion asks [`Scene::escaped`] what a ray that meets nothing sees. No IO: an image
//! arrives decoded, as linear texels.
//!
//! A scene without an environment sees its constant `background`, exactly as before.
//!
//! # Directions
//!
//! Every variant has an *up* axis, the direction of the zenith (`+y` unless told
//! otherwise). An image sky has a whole frame: in its own coordinates `+y` is up and
//! the image's centre lies towards `-z`, where the default camera looks; the frame is
//! placed in the scene by [`Environment::image`]'s `up` and `rotate`.
//!
//! # Sky light
//!
//! The sky lights a matte surface of unit normal `n` with `E = ∫ L(ω) max(0, n . ω)
//! dω` over the sphere; the renderer shows a white matte surface under irradiance `E`
//! as `E / π` (the Lambertian BRDF `ρ / π`, by which a light of colour `C` is a
//! source of intensity `π C`). [`Environment::lights`] replaces the integral by a
//! sum over `K` directions `ω_i` of equal solid angle `4π / K` (the spherical
//! Fibonacci points, [`crate::sampling::spherical_fibonacci`], their pole along up):
//! `E / π ≈ (4 / K) Σ L(ω_i) max(0, n . ω_i)`. Each term is a [`Light::Directional`]
//! of colour `(4 / K) L(ω_i)` travelling along `-ω_i`, so it is shadowed like any
//! directional light: every matte hit sends one shadow ray per direction above its
//! horizon (about `K / 2`). For a surface facing up the sum over the Fibonacci rows
//! is the midpoint rule in `cos θ`, exact for a uniform sky (for even `K`); for any
//! other normal the error under a uniform sky is at most 1.6% at `K = 64`, 0.25% at
//! `K = 256` and 0.05% at `K = 1024` (the worst of 2,000 normals,
//! `tests/environment.rs`). The sky is sampled at the `K` points, not averaged
//! around them, so a small bright patch of an image (a sun) is caught or missed by
//! the points that happen to fall on it.

use crate::light::Light;
use crate::sampling::spherical_fibonacci;
use crate::texture::Texels;
use crate::{Rgb, Scene};
use rt_math::{DMat3, DQuat, DVec3};
use std::f64::consts::{PI, TAU};

/// What a ray that escapes sees. A closed set, dispatched by `match`.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    /// The same radiance in every direction.
    Uniform {
        /// The radiance (components may exceed 1).
        radiance: Rgb,
    },
    /// A vertical gradient by the sine of the elevation `s = d^ . up`:
    /// `horizon + s (zenith - horizon)` above the horizon and
    /// `horizon + (-s) (nadir - horizon)` below it. Above the horizon this is
    /// POV-Ray's `sky_sphere { pigment { gradient y color_map { [0 horizon] [1
    /// zenith] } } }`, whose pigment is evaluated at the point where the ray meets the
    /// unit sphere (POV-Ray 3.7 reference, "Sky Sphere" and the `gradient` pattern);
    /// below it the map goes on to `nadir` instead of repeating.
    Gradient {
        /// The zenith's direction, unit length.
        up: DVec3,
        /// The colour straight up.
        zenith: Rgb,
        /// The colour at the horizon.
        horizon: Rgb,
        /// The colour straight down.
        nadir: Rgb,
    },
    /// An equirectangular (latitude-longitude, plate carrée) image: for a direction
    /// `d` in the sky's own frame (`d = frame^T d_world`, `+y` up, the image's centre
    /// towards `-z`), the longitude `φ = atan2(d.x, -d.z)` (0 at the centre, growing
    /// towards `+x`, to the right of a viewer looking down `-z`) gives
    /// `u = 1/2 + φ / 2π`, and the elevation `θ = atan2(d.y, |(d.x, d.z)|)` gives
    /// `v = 1/2 + θ / π`: the top row is the zenith, the middle row the horizon, and the
    /// image is seen from inside the sphere the right way round (the usual layout of
    /// panoramas; pbrt-v4's `ImageInfiniteLight` uses the equal-area octahedral map
    /// instead). Filtered bilinearly ([`Texels::bilinear`]), wrapping in longitude and
    /// clamped at the poles; times `strength`.
    Image {
        /// The image, linear RGB.
        texels: Texels,
        /// The sky's frame in the scene: its columns are the scene directions of
        /// the sky's `+x`, `+y` (up) and `+z` axes. Orthonormal and right-handed.
        frame: DMat3,
        /// The factor every texel is multiplied by.
        strength: f64,
    },
}

impl Environment {
    /// A sky of `radiance` everywhere.
    pub fn uniform(radiance: Rgb) -> Self {
        Environment::Uniform { radiance }
    }

    /// A gradient sky (see [`Environment::Gradient`]) with its zenith along `up`
    /// (any length; a zero or non-finite `up` is taken as `+y`).
    ///
    /// ```
    /// use rt_math::DVec3;
    /// use rt_optics::{Environment, Rgb};
    /// let sky = Environment::gradient(DVec3::Y, Rgb::new(0.2, 0.4, 1.0), Rgb::ONE, Rgb::ZERO);
    /// assert_eq!(sky.radiance(DVec3::new(0.0, 3.0, 0.0)), Rgb::new(0.2, 0.4, 1.0));
    /// assert_eq!(sky.radiance(DVec3::X), Rgb::ONE);
    /// ```
    pub fn gradient(up: DVec3, zenith: Rgb, horizon: Rgb, nadir: Rgb) -> Self {
        Environment::Gradient {
            up: unit_or_y(up),
            zenith,
            horizon,
            nadir,
        }
    }

    /// An image sky (see [`Environment::Image`]) whose frame is turned by `rotate`
    /// degrees about its up axis (right-handed, as a solid's `rotate-y`: 90 takes the
    /// image's centre from `-z` to `-x`), then tilted so that its up axis, `+y`, lies
    /// along `up` by the shortest turn (a zero or non-finite `up` is taken as `+y`).
    /// Any orientation is some `up` and `rotate`.
    pub fn image(texels: Texels, up: DVec3, rotate: f64, strength: f64) -> Self {
        let tilt = DQuat::from_rotation_arc(DVec3::Y, unit_or_y(up));
        let turn = DQuat::from_rotation_y(rotate.to_radians());
        Environment::Image {
            texels,
            frame: DMat3::from_quat(tilt * turn),
            strength,
        }
    }

    /// The same sky `factor` times as bright.
    pub fn scaled(self, factor: f64) -> Self {
        match self {
            Environment::Uniform { radiance } => Environment::Uniform {
                radiance: radiance * factor,
            },
            Environment::Gradient {
                up,
                zenith,
                horizon,
                nadir,
            } => Environment::Gradient {
                up,
                zenith: zenith * factor,
                horizon: horizon * factor,
                nadir: nadir * factor,
            },
            Environment::Image {
                texels,
                frame,
                strength,
            } => Environment::Image {
                texels,
                frame,
                strength: strength * factor,
            },
        }
    }

    /// The direction of the zenith, unit length (`+y` for a uniform sky).
    pub fn up(&self) -> DVec3 {
        match self {
            Environment::Uniform { .. } => DVec3::Y,
            Environment::Gradient { up, .. } => *up,
            Environment::Image { frame, .. } => frame.y_axis,
        }
    }

    /// The radiance seen along `dir` (any non-zero length; a zero or non-finite one
    /// sees the horizon's colour, or the image's centre row). Kept out of line, so
    /// that the recursion's miss path stays as small as before for scenes without a
    /// sky.
    #[inline(never)]
    pub fn radiance(&self, dir: DVec3) -> Rgb {
        match self {
            Environment::Uniform { radiance } => *radiance,
            Environment::Gradient {
                up,
                zenith,
                horizon,
                nadir,
            } => {
                // Written as a blend of the two ends, so that each end is exact.
                let s = dir.dot(*up) / dir.length();
                let (end, t) = if s >= 0.0 {
                    (*zenith, s.min(1.0))
                } else if s < 0.0 {
                    (*nadir, (-s).min(1.0))
                } else {
                    return *horizon;
                };
                (1.0 - t) * *horizon + t * end
            }
            Environment::Image {
                texels,
                frame,
                strength,
            } => {
                let (u, v) = equirect_uv(frame.transpose() * dir);
                texels.bilinear(u, v, false) * *strength
            }
        }
    }

    /// `samples` directional lights that stand for the sky's light on matte
    /// surfaces (see the module docs): light `i` travels along `-ω_i`, the spherical
    /// Fibonacci point `i` of `samples` with its pole turned to [`Environment::up`],
    /// with colour `(4 / samples) L(ω_i)`. Directions where the sky is black are left
    /// out (they would add nothing and cost a shadow ray). Empty for 0 samples.
    pub fn lights(&self, samples: u32) -> Vec<Light> {
        if samples == 0 {
            return Vec::new();
        }
        let pole = DQuat::from_rotation_arc(DVec3::Z, self.up());
        let weight = 4.0 / f64::from(samples);
        (0..samples)
            .filter_map(|i| {
                let omega = pole * spherical_fibonacci(i, samples);
                let colour = weight * self.radiance(omega);
                (colour.max_element() > 0.0).then_some(Light::Directional {
                    direction: -omega,
                    colour,
                })
            })
            .collect()
    }
}

/// The equirectangular coordinates `(u, v)` of a direction in the sky's own frame
/// (see [`Environment::Image`]).
fn equirect_uv(d: DVec3) -> (f64, f64) {
    let phi = d.x.atan2(-d.z);
    // atan2 keeps the elevation precise near the poles, where asin of `y / |d|`
    // would not.
    let theta = d.y.atan2(d.x.hypot(d.z));
    (0.5 + phi / TAU, 0.5 + theta / PI)
}

/// `v` made unit length, or `+y` if it has none.
fn unit_or_y(v: DVec3) -> DVec3 {
    v.try_normalize().unwrap_or(DVec3::Y)
}

impl Scene {
    /// What a ray in direction `dir` that meets nothing sees (before its intensity):
    /// the environment's radiance if the scene has one, else the constant background.
    #[inline]
    pub fn escaped(&self, dir: DVec3) -> Rgb {
        match &self.environment {
            None => self.background,
            Some(sky) => sky.radiance(dir),
        }
    }
}
