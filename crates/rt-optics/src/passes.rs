//! Passes (arbitrary output values) for compositing and denoising: what the camera
//! sees first at each pixel, beside the light it brings back.
//!
//! A pixel's passes come from the same camera rays as its colour (the same sample
//! positions and lens positions, [`crate::Renderer::render_passes`]), traced only to
//! their first surface:
//!
//! - **albedo**: the first surface's colour, averaged over the pixel's `aa²` samples
//!   ([`Surface::albedo`]); a sample that meets nothing counts the colour it sees
//!   ([`crate::Scene::escaped`]: the sky, or the background), clamped to `0..=1`;
//! - **normal**: its outward shading normal in world space, averaged over the samples
//!   and not renormalised (what denoisers such as Intel Open Image Denoise take);
//! - **depth**: the distance from the ray's origin to the surface along the probe
//!   sample (the sub-pixel sample nearest the pixel's centre), `+inf` where it meets
//!   nothing;
//! - **id**: 1 + the number of the solid the probe sample meets, in the order the
//!   scene's solids were given ([`rt_geom::Aggregate::input_index`]; for a scene
//!   file, the order of its `[[objects]]`), [`NO_SOLID_ID`] where it meets nothing.
//!
//! Depth and id are not averaged: a mean of two distances or two numbers at an edge
//! names neither surface.

use crate::Rgb;
use rt_math::DVec3;

/// The id pass where a ray meets nothing.
pub const NO_SOLID_ID: u32 = 0;

/// The passes of one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassPixel {
    /// Mean first-hit albedo, linear RGB in `0..=1`.
    pub albedo: [f32; 3],
    /// Mean first-hit shading normal (zero where every sample misses).
    pub normal: [f32; 3],
    /// Distance to the probe sample's first surface, `f32::INFINITY` for none.
    pub depth: f32,
    /// 1 + the probe sample's solid number, [`NO_SOLID_ID`] for none.
    pub id: u32,
}

impl Default for PassPixel {
    fn default() -> Self {
        Self {
            albedo: [0.0; 3],
            normal: [0.0; 3],
            depth: f32::INFINITY,
            id: NO_SOLID_ID,
        }
    }
}

/// What a camera ray meets first ([`crate::Scene::first_surface`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// The surface's colour: `opacity (matte + gloss) + (1 - opacity)` per channel,
    /// each colour as textured at the hit, clamped to `0..=1`. So a matte surface
    /// gives its matte colour, a perfect mirror its gloss colour and clear glass
    /// white (a constant albedo is what Open Image Denoise advises for perfectly
    /// specular surfaces).
    pub albedo: Rgb,
    /// The outward unit shading normal in world space (a mesh's interpolated vertex
    /// normal where it has them).
    pub normal: DVec3,
    /// Distance from the ray's origin to the hit.
    pub distance: f64,
    /// The solid's number in the order the scene's solids were given
    /// ([`rt_geom::Aggregate::input_index`]).
    pub solid: u32,
}

/// Sums a pixel's samples into its passes.
#[derive(Debug, Default)]
pub(crate) struct PassSum {
    albedo: Rgb,
    normal: DVec3,
    samples: u32,
}

impl PassSum {
    /// Adds one sample: its first surface, or `background` (clamped) as the albedo of
    /// a ray that meets nothing.
    pub(crate) fn add(&mut self, surface: Option<&Surface>, background: Rgb) {
        match surface {
            Some(s) => {
                self.albedo += s.albedo;
                self.normal += s.normal;
            }
            None => self.albedo += background.clamp(Rgb::ZERO, Rgb::ONE),
        }
        self.samples += 1;
    }

    /// The pixel: the means, with the probe sample's depth and id.
    pub(crate) fn finish(&self, probe: Option<&Surface>) -> PassPixel {
        let n = f64::from(self.samples.max(1));
        let f = |v: DVec3| [(v.x / n) as f32, (v.y / n) as f32, (v.z / n) as f32];
        PassPixel {
            albedo: f(self.albedo),
            normal: f(self.normal),
            depth: probe.map_or(f32::INFINITY, |s| s.distance as f32),
            id: probe.map_or(NO_SOLID_ID, |s| s.solid.saturating_add(1)),
        }
    }
}
