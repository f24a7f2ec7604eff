//! A renderable scene (geometry with materials, lights, camera) and the Whitted
//! lighting recursion that shades a ray: matte light from the light sources, mirror
//! reflection and refraction, as the original program's `TraceRay` /
//! `CalculateLighting` do.
//!
//! # The recursion
//!
//! A ray carries an *intensity* (the fraction of what it finds that reaches the eye,
//! per channel), the refractive index of the medium it travels in, and a depth (0 for
//! a camera ray). A ray is dropped (it sees black) if its depth exceeds
//! [`TraceOptions::max_depth`] or every component of its intensity is below
//! [`TraceOptions::min_intensity`] (or zero), before any search for a hit. (The
//! original tests both after finding the hit, so a dim ray that misses still brings
//! its sliver of background; the difference is below `min_intensity * background`,
//! and the search is saved.) Otherwise it finds its closest hit; a miss sees
//! `intensity * background`, or `intensity` times the [`Environment`]'s radiance
//! along the ray where the scene has one ([`Scene::escaped`]). At a hit on a surface
//! of material `m`, with transparency `T = 1 - opacity` and Fresnel reflectance `R`:
//!
//! - **Matte**: `opacity * matte * intensity * E`, where `E` is
//!   [`Scene::direct_light`] and `matte` is the material's matte colour at the hit
//!   ([`Material::matte_at`]: textured or plain). The cutoff that drops a dim ray
//!   drops a dim matte term too: if every component of its weight `opacity * matte *
//!   intensity` is below [`TraceOptions::min_intensity`], the light it would add
//!   reaches the eye as faintly as through a dropped ray, and it is not gathered
//!   (no shadow rays are cast for it). The original gathers it; the difference is
//!   below `min_intensity * E` per term. Deep inside the gallery's glossy glass
//!   balls this saves 43% of the shadow rays; the gallery's `normalize` images
//!   move by at most one level of 255 (chessboard: 8% of its pixels), and the
//!   `srgb` one whose curve lifts the dark (`textured`) by up to two (41 pixels).
//! - **Refraction** (only if `T > 0`): a ray bent by Snell's law carries
//!   `(1 - R) T intensity` into the medium beyond the surface; under total internal
//!   reflection there is none, and `R = 1`.
//! - **Mirror reflection**: a ray along `d - 2 (d . n) n` carries
//!   `(T R + opacity * gloss) intensity`, in the same medium (`gloss` at the hit,
//!   [`Material::gloss_at`]). For an opaque surface the Fresnel part is zero: `R` is
//!   only computed for transparent ones.
//!
//! The three are summed in that order. Camera rays start in the ambient medium
//! ([`TraceOptions::ambient_ior`]), as in the original.
//!
//! Beyond the original (none of them on unless a scene asks):
//!
//! - **Emission** ([`Material::emission`]) is added first: `intensity * emission`.
//! - **Visible lights** ([`Light::seen_at`]): a ray that meets a visible sphere or
//!   area light before its closest solid brings back `intensity * radiance`
//!   ([`Light::radiance`]) and goes no further. Only scenes with a visible light
//!   look ([`Lights::any_visible`]).
//! - **Highlights** ([`Material::with_highlight`]) join the matte term, from the
//!   same shadow rays.
//! - **Rough surfaces** ([`Material::with_roughness`]) replace the mirror and
//!   refracted rays by rays about microfacet normals, split at the first rough
//!   surface of a camera sample; their patterns are seeded by the sample
//!   ([`Scene::trace_seeded`]).
//! - **Absorbing media** ([`Material::with_tint`]) dim what a ray brings back by
//!   the distance it travelled inside.
//!
//! [`Scene::trace_original`] is the same recursion by the original's own rules where
//! they differ (its depth count, dim rays, every matte term, ties): see
//! [`crate::Compat::Original`].
//!
//! # Normals
//!
//! [`Hit::normal`] points out of the solid. The matte term uses it as it is, as the
//! original does: a surface is lit on its outer side, even where a ray sees it from
//! inside a transparent solid. Snell's law and the Fresnel terms use the *facing*
//! normal, the outward one flipped if the ray comes from inside (`d . n > 0`), so that
//! `cos θi = -d . n_facing >= 0`. The mirror direction does not depend on the sign.
//!
//! On a mesh with vertex normals the matte term, the mirror and Snell's law use the
//! interpolated normal ([`Aggregate::shading_normal`]) in place of `n`; where it would
//! send the mirror or the refracted ray to the wrong side of the true surface, the
//! true normal is used for both. Rays always start off the surface by the true normal.
//!
//! # Media
//!
//! The medium beyond a surface is found, as in the original, by asking which solid
//! contains a point just past it (the hit point stepped off the surface by
//! [`offset_ray_origin`], on the far side): the material of
//! [`Aggregate::tag_at`] there (the innermost solid, so a glass ball inside a water
//! ball works both ways; found through [`Aggregate::tag_near`], which is told the
//! hit's solid and gives the same answer faster), or the ambient index if no solid
//! has a material there. One
//! exception: a ray *entering* a surface where no solid with a material holds the
//! point beyond (a complement, or an open mesh such as a scanned model with a few
//! holes) takes the index of the surface it crossed, so a glass scan still refracts;
//! it leaves into whatever contains the point past its exit, or the ambient medium.

use crate::compat::TIE_TOLERANCE;
use crate::microfacet::{ggx_visible_normal, smith_g1};
use crate::sampling::{correlated_multi_jitter, pcg_hash};
use crate::{Camera, Environment, Light, Lights, Material, Rgb, Surface};
use rt_geom::{Aggregate, Departure, Hit, SurfaceTag, offset_ray_origin};
use rt_math::{DVec2, DVec3, Ray};

/// Which solids block the light on its way to a surface.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShadowRule {
    /// The original program's rule: any solid between the point and the light blocks it
    /// fully, however transparent.
    #[default]
    Opaque,
    /// Light passes transparent solids, dimmed by their transparency: the shadow ray
    /// from the point to the light (a straight line, not bent by refraction, and with
    /// no Fresnel loss) is multiplied by `1 - opacity` of each surface it crosses,
    /// entering or leaving. So a closed solid of transparency `T` passes `T²` (the
    /// factor a camera ray straight through it carries, but for the Fresnel terms), a
    /// ring passes `T`, and a point inside a glass ball is lit through one surface.
    /// Any opaque surface blocks fully.
    Transparent,
}

/// Limits and media of the lighting recursion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceOptions {
    /// Deepest recursion (reflections plus refractions) followed; the original's 20.
    /// A camera ray has depth 0; a surface is shaded at depths `0..=max_depth`.
    pub max_depth: u32,
    /// A ray whose every intensity component is below this is dropped; the
    /// original's 0.001. So is a matte term whose weight is (see the module docs);
    /// 0 follows every ray and gathers every term.
    pub min_intensity: f64,
    /// Refractive index of the space between solids; the original's 1.0.
    pub ambient_ior: f64,
    /// Which solids cast shadows.
    pub shadows: ShadowRule,
    /// The most rays (the camera ray, reflections and refractions; shadow rays are
    /// not counted) one camera sample may trace: past it a ray sees black, as one
    /// past `max_depth` does. A ray tree doubles with each level a surface both
    /// reflects and refracts, so a box of mirrors around glass at `max_depth = 200`
    /// and `min_intensity = 0` would otherwise never finish. The default,
    /// [`MAX_RAYS`], is far above what any gallery scene's samples use.
    pub max_rays: u32,
}

/// The default of [`TraceOptions::max_rays`].
pub const MAX_RAYS: u32 = 10_000;

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            max_depth: 20,
            min_intensity: 0.001,
            ambient_ior: 1.0,
            shadows: ShadowRule::Opaque,
            max_rays: MAX_RAYS,
        }
    }
}

/// What one camera sample's recursion carries from ray to ray: working space for set
/// operators, whether a tie was met (the original's rules), and how many more rays it
/// may trace.
struct Walk<'s> {
    scratch: &'s mut Vec<Hit>,
    tie: bool,
    rays_left: u32,
    /// The seed of the patterns rough surfaces draw directions from: the camera
    /// sample's, then each branch's own below a rough surface.
    seed: u32,
    /// True below a rough surface that split the ray: later rough surfaces take one
    /// direction each.
    split: bool,
}

/// Everything that decides what a ray sees.
#[derive(Debug)]
pub struct Scene {
    /// The solids; each leaf's surface tag indexes `materials`.
    pub geometry: Aggregate,
    /// Materials, indexed by surface tag.
    pub materials: Vec<Material>,
    /// The lights.
    pub lights: Lights,
    /// What a ray that hits nothing sees (times its intensity), where there is no
    /// `environment`.
    pub background: Rgb,
    /// The sky a ray that hits nothing sees, by its direction, in place of
    /// `background` ([`Scene::escaped`]).
    pub environment: Option<Environment>,
    /// How film positions become rays.
    pub camera: Camera,
    /// Recursion limits and media.
    pub options: TraceOptions,
}

/// What a surface does with a ray that meets it, apart from the matte term: the
/// mirror ray and the refracted ray, and what fraction of the incoming intensity each
/// carries. See [`Scene::bounce`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounce {
    /// The mirror ray (unit direction), starting just off the surface on the side the
    /// ray came from.
    pub reflected: Ray,
    /// Its weight per channel: `T R + opacity * gloss`.
    pub reflected_weight: Rgb,
    /// The refracted ray, unless the surface is opaque or reflects totally.
    pub refracted: Option<Refraction>,
    /// The Fresnel reflectance `R`: 1 under total internal reflection, 0 (not
    /// computed) for an opaque surface.
    pub reflectance: f64,
}

impl Bounce {
    /// True if the mirror ray leaves on the side the incoming direction `dir` came
    /// from and the refracted ray, if any, goes on to the other side, judged by the
    /// surface's true normal `geometric`.
    pub fn keeps_sides(&self, dir: DVec3, geometric: DVec3) -> bool {
        let incoming = dir.dot(geometric);
        let back = self.reflected.dir.dot(geometric) * incoming < 0.0;
        let through = self
            .refracted
            .is_none_or(|r| r.ray.dir.dot(geometric) * incoming > 0.0);
        back && through
    }
}

/// What a point light gives a surface point ([`Scene::point_terms`]).
struct PointTerms {
    /// `cos / |L|^2` times the shadow factor: the matte term's weight.
    irradiance: f64,
    /// `1 / |L|^2` times the shadow factor: the highlight's.
    unblocked: f64,
    /// The unit direction to the light.
    to_light: DVec3,
}

/// The ray a transparent surface passes on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refraction {
    /// The bent ray (unit direction), starting just past the surface.
    pub ray: Ray,
    /// Its weight: `(1 - R) T`.
    pub weight: f64,
    /// The refractive index of the medium it travels in.
    pub ior: f64,
    /// The surface tag of the material whose interior that medium is, if it absorbs
    /// light ([`Material::absorption`]); `SurfaceTag::MAX` for a clear medium.
    pub absorbing: SurfaceTag,
}

/// The medium a ray travels in: its index, and the surface tag of the material
/// whose interior absorbs light along it ([`Material::absorption`]), or
/// [`CLEAR`] for a medium that absorbs nothing. A tag rather than the coefficients,
/// so that a medium stays two words in the recursion.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Medium {
    ior: f64,
    absorbing: SurfaceTag,
}

/// [`Medium::absorbing`] of a medium that absorbs nothing.
const CLEAR: SurfaceTag = SurfaceTag::MAX;

impl Medium {
    /// A clear medium of index `ior`.
    fn clear(ior: f64) -> Self {
        Self {
            ior,
            absorbing: CLEAR,
        }
    }

    /// True if it absorbs.
    #[inline]
    fn absorbs(&self) -> bool {
        self.absorbing != CLEAR
    }
}

/// The fraction of each channel left after `distance` through an interior of
/// absorption `absorption`: `exp(-absorption distance)` (1 for a channel it does not
/// absorb, even at an infinite distance).
fn beer_lambert(absorption: Rgb, distance: f64) -> Rgb {
    let t = |a: f64| if a > 0.0 { (-a * distance).exp() } else { 1.0 };
    Rgb::new(t(absorption.x), t(absorption.y), t(absorption.z))
}

impl Scene {
    /// Works out, once, which solids may block each point and sphere light from
    /// each region of each solid ([`Aggregate::prepare_shadows`]), so that shadow
    /// rays test only those: the same images, fewer tests. Call it after changing
    /// the geometry or the lights (a scene loaded by `rt-scene` comes prepared); a
    /// scene that is not prepared tests every solid.
    pub fn prepare_shadows(&mut self) {
        let balls: Vec<Option<(DVec3, f64)>> = self
            .lights
            .iter()
            .map(|light| match *light {
                Light::Point { position, .. } | Light::Spot { position, .. } => {
                    Some((position, 0.0))
                }
                Light::Sphere { centre, radius, .. } => Some((centre, radius.max(0.0))),
                Light::Area {
                    corner,
                    edge_u,
                    edge_v,
                    ..
                } => {
                    // The ball around the parallelogram: its centre, and half its
                    // longer diagonal.
                    let half = 0.5 * (edge_u + edge_v).length().max((edge_u - edge_v).length());
                    Some((corner + 0.5 * (edge_u + edge_v), half))
                }
                Light::Directional { .. } => None,
            })
            .collect();
        self.geometry.prepare_shadows(&balls);
    }

    /// The light a camera ray carries back to its origin, weighted by `intensity`
    /// (what fraction of it reaches the eye, per channel): [`Scene::trace_in`] from the
    /// ambient medium at depth 0.
    ///
    /// `scratch` is working space for set operators; reuse one per thread.
    pub fn trace(&self, ray: &Ray, intensity: Rgb, scratch: &mut Vec<Hit>) -> Rgb {
        self.trace_in(ray, intensity, self.options.ambient_ior, 0, scratch)
    }

    /// The light a ray carries back, for a ray travelling in a medium of index
    /// `medium_ior` at recursion depth `depth`: the full recursion of the module docs.
    /// Recurses at most `max_depth - depth` levels; allocates nothing.
    pub fn trace_in(
        &self,
        ray: &Ray,
        intensity: Rgb,
        medium_ior: f64,
        depth: u32,
        scratch: &mut Vec<Hit>,
    ) -> Rgb {
        let mut walk = self.walk(scratch, 0);
        self.trace_from::<false>(
            ray,
            Departure::ANYWHERE,
            intensity,
            Medium::clear(medium_ior),
            depth,
            &mut walk,
        )
    }

    /// A new sample's walk.
    fn walk<'s>(&self, scratch: &'s mut Vec<Hit>, seed: u32) -> Walk<'s> {
        Walk {
            scratch,
            tie: false,
            rays_left: self.options.max_rays,
            seed,
            split: false,
        }
    }

    /// [`Scene::trace`] for a camera ray of full intensity whose rough surfaces
    /// ([`Material::with_roughness`]) draw their directions from patterns seeded by
    /// `seed` (the renderer's [`crate::sampling::sample_seed`] of the pixel and
    /// sample; [`Scene::trace`] uses 0).
    pub fn trace_seeded(&self, ray: &Ray, seed: u32, scratch: &mut Vec<Hit>) -> Rgb {
        let mut walk = self.walk(scratch, seed);
        self.trace_from::<false>(
            ray,
            Departure::ANYWHERE,
            Rgb::ONE,
            Medium::clear(self.options.ambient_ior),
            0,
            &mut walk,
        )
    }

    /// The light a camera ray carries back by the original program's recursion
    /// ([`crate::Compat::Original`], rules 2 and 3), from the ambient medium at full
    /// intensity; `None` if the closest hit of some ray along it is a tie
    /// ([`Aggregate::is_tie`] within [`TIE_TOLERANCE`]), which makes the sample
    /// ambiguous. The rest of an ambiguous sample is not traced: the original
    /// abandons it too.
    pub fn trace_original(&self, ray: &Ray, scratch: &mut Vec<Hit>) -> Option<Rgb> {
        self.trace_original_seeded(ray, 0, scratch)
    }

    /// [`Scene::trace_original`] with rough surfaces seeded by `seed`, as
    /// [`Scene::trace_seeded`].
    pub fn trace_original_seeded(
        &self,
        ray: &Ray,
        seed: u32,
        scratch: &mut Vec<Hit>,
    ) -> Option<Rgb> {
        let mut walk = self.walk(scratch, seed);
        let colour = self.trace_from::<true>(
            ray,
            Departure::ANYWHERE,
            Rgb::ONE,
            Medium::clear(self.options.ambient_ior),
            0,
            &mut walk,
        );
        (!walk.tie).then_some(colour)
    }

    /// [`Scene::trace_in`] for a ray that starts at `from` (a secondary ray, which
    /// need not test the solid it leaves when it cannot meet it again). With
    /// `ORIGINAL`, the original program's recursion instead ([`crate::Compat::Original`]):
    /// a tie sets `walk.tie` and abandons the trace.
    fn trace_from<const ORIGINAL: bool>(
        &self,
        ray: &Ray,
        from: Departure,
        intensity: Rgb,
        medium: Medium,
        depth: u32,
        walk: &mut Walk<'_>,
    ) -> Rgb {
        if !ORIGINAL && (depth > self.options.max_depth || self.is_dropped(intensity)) {
            return Rgb::ZERO;
        }
        if walk.rays_left == 0 {
            return Rgb::ZERO;
        }
        walk.rays_left -= 1;
        let scratch = &mut *walk.scratch;
        let hit = self
            .geometry
            .closest_hit_from(ray, from, 0.0, f64::INFINITY, scratch);
        if let Some((t, radiance)) = self
            .lights
            .any_visible()
            .then(|| self.light_seen(ray, hit.as_ref().map_or(f64::INFINITY, |h| h.t)))
            .flatten()
        {
            let light = intensity * radiance;
            if medium.absorbs() {
                let absorption = self.material_of(medium.absorbing).absorption;
                return light * beer_lambert(absorption, t * ray.dir.length());
            }
            return light;
        }
        let Some(hit) = hit else {
            if medium.absorbs() {
                // Through an absorbing medium to infinity: only channels it does not
                // absorb get there.
                let absorption = self.material_of(medium.absorbing).absorption;
                return intensity * self.escaped(ray.dir) * beer_lambert(absorption, f64::INFINITY);
            }
            return intensity * self.escaped(ray.dir);
        };
        if ORIGINAL {
            if self
                .geometry
                .is_tie(ray, from, &hit, TIE_TOLERANCE, scratch)
            {
                walk.tie = true;
                return Rgb::ZERO;
            }
            // The original finds the hit before it checks the depth and the
            // intensity, and shades levels 1 to `max_depth` (depths below it here).
            if depth >= self.options.max_depth || self.is_dropped(intensity) {
                return Rgb::ZERO;
            }
        }
        let light = self.shade::<ORIGINAL>(ray, &hit, intensity, medium, depth, walk);
        if medium.absorbs() {
            let absorption = self.material_of(medium.absorbing).absorption;
            light * beer_lambert(absorption, hit.t * ray.dir.length())
        } else {
            light
        }
    }

    /// The nearest visible light `ray` meets before `t_max` ([`Light::seen_at`]):
    /// where, and its radiance.
    #[inline]
    fn light_seen(&self, ray: &Ray, t_max: f64) -> Option<(f64, Rgb)> {
        let mut seen: Option<(f64, &Light)> = None;
        for light in &self.lights {
            if let Some(t) = light.seen_at(ray, seen.map_or(t_max, |(t, _)| t)) {
                seen = Some((t, light));
            }
        }
        seen.map(|(t, light)| (t, light.radiance()))
    }

    /// True if a ray of this intensity is not followed.
    fn is_dropped(&self, intensity: Rgb) -> bool {
        let max = intensity.max_element();
        !(max > 0.0) || max < self.options.min_intensity
    }

    /// What `ray` meets first, for the passes ([`crate::passes`]): the surface's
    /// albedo, shading normal, distance and solid, or `None` where it meets nothing.
    pub fn first_surface(&self, ray: &Ray, scratch: &mut Vec<Hit>) -> Option<Surface> {
        let hit = self.geometry.closest_hit_from(
            ray,
            Departure::ANYWHERE,
            0.0,
            f64::INFINITY,
            scratch,
        )?;
        let material = self.material(&hit);
        let mesh_uv = self.mesh_uv(material, &hit);
        let colour = material.opacity
            * (material.matte_at(&hit, mesh_uv) + material.gloss_at(&hit, mesh_uv))
            + Rgb::splat(material.transparency());
        Some(Surface {
            albedo: colour.clamp(Rgb::ZERO, Rgb::ONE),
            normal: self.geometry.shading_normal(&hit),
            distance: (hit.point - ray.origin).length(),
            solid: self.geometry.input_index(hit.solid).unwrap_or(hit.solid),
        })
    }

    /// The material of surface tag `tag`.
    pub fn material_of(&self, tag: SurfaceTag) -> &Material {
        // Tags come from the scene builder, which sizes the table to match; an
        // out-of-range tag is a bug there, and the default keeps the render going.
        self.materials
            .get(tag as usize)
            .unwrap_or(&Material::DEFAULT)
    }

    fn material(&self, hit: &Hit) -> &Material {
        self.material_of(hit.tag)
    }

    /// The texture coordinates of `hit` on its mesh, if `material` has a texture
    /// that uses them (else no lookup is made).
    #[inline]
    fn mesh_uv(&self, material: &Material, hit: &Hit) -> Option<DVec2> {
        if material.uses_mesh_uvs() {
            self.geometry.surface_uv(hit)
        } else {
            None
        }
    }

    /// The light `ray` brings back from `hit`: matte, refraction, reflection. With
    /// `ORIGINAL`, by the original's rules ([`crate::Compat::Original`]).
    fn shade<const ORIGINAL: bool>(
        &self,
        ray: &Ray,
        hit: &Hit,
        intensity: Rgb,
        medium: Medium,
        depth: u32,
        walk: &mut Walk<'_>,
    ) -> Rgb {
        let medium_ior = medium.ior;
        let material = self.material(hit);
        let mesh_uv = self.mesh_uv(material, hit);
        let mut colour = match material.emission {
            None => Rgb::ZERO,
            Some(emission) => intensity * emission,
        };
        // Smooth shading: a mesh's interpolated vertex normal, where it has them.
        let shading = self.geometry.shading_normal(hit);
        // A texture scales `matte` and `gloss` (see `Material`), so where they are zero
        // their textures cannot make them otherwise, and the tests below hold.
        if material.has_highlight() {
            // Highlights: the matte term and the highlight from one pass over the
            // lights (one shadow ray each); a material without one takes the branch
            // below, unchanged.
            let smoothed;
            let lit = if shading == hit.normal {
                hit
            } else {
                smoothed = Hit {
                    normal: shading,
                    ..*hit
                };
                &smoothed
            };
            let view = -ray.dir.normalize();
            let (matte, specular) =
                self.lights_with_highlight(lit, view, material.shininess, walk.scratch);
            if material.opacity > 0.0 && material.matte != Rgb::ZERO {
                let weight = material.opacity * material.matte_at(hit, mesh_uv) * intensity;
                if ORIGINAL || !self.is_dropped(weight) {
                    colour += weight * matte;
                }
            }
            colour += intensity * material.specular * specular;
        } else if material.opacity > 0.0 && material.matte != Rgb::ZERO {
            let smoothed;
            let lit = if shading == hit.normal {
                hit
            } else {
                smoothed = Hit {
                    normal: shading,
                    ..*hit
                };
                &smoothed
            };
            let weight = material.opacity * material.matte_at(hit, mesh_uv) * intensity;
            // The original gathers every matte term.
            if ORIGINAL || !self.is_dropped(weight) {
                colour += weight * self.direct_light_for::<ORIGINAL>(lit, walk.scratch);
            }
        }
        if material.transparency() <= 0.0 && material.gloss == Rgb::ZERO {
            // Opaque matte: no secondary rays (and no cost for them).
            return colour;
        }
        if material.roughness > 0.0 {
            return colour
                + self.rough_rays::<ORIGINAL>(ray, hit, shading, intensity, medium, depth, walk);
        }
        let mut bounce = self.bounce_about(ray, hit, shading, medium_ior, mesh_uv);
        if shading != hit.normal && !bounce.keeps_sides(ray.dir, hit.normal) {
            // The shading normal tipped a ray through the surface: bend and mirror
            // about the true one.
            bounce = self.bounce_about(ray, hit, hit.normal, medium_ior, mesh_uv);
        }
        if let Some(refraction) = bounce.refracted {
            colour += self.trace_from::<ORIGINAL>(
                &refraction.ray,
                Departure::from_hit(hit, refraction.ray.dir),
                refraction.weight * intensity,
                Medium {
                    ior: refraction.ior,
                    absorbing: refraction.absorbing,
                },
                depth + 1,
                walk,
            );
            if ORIGINAL && walk.tie {
                return Rgb::ZERO;
            }
        }
        let reflected_intensity = bounce.reflected_weight * intensity;
        // The original traces a reflected ray only if it is bright enough (rt drops a
        // dim one at its start, before any search: the same light).
        if ORIGINAL && self.is_dropped(reflected_intensity) {
            return colour;
        }
        colour += self.trace_from::<ORIGINAL>(
            &bounce.reflected,
            Departure::from_hit(hit, bounce.reflected.dir),
            reflected_intensity,
            medium,
            depth + 1,
            walk,
        );
        colour
    }

    /// The light a rough surface ([`Material::with_roughness`]) brings back by its
    /// mirror and refracted rays, spread about microfacet normals drawn from the
    /// visible GGX normals around the shading normal `shading`: `rough_samples` of
    /// them where the camera sample first meets a rough surface, else one (see the
    /// material's docs). Each branch gets its own seed for the rough surfaces below
    /// it. Kept out of line, so that smooth shading stays as small as before.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn rough_rays<const ORIGINAL: bool>(
        &self,
        ray: &Ray,
        hit: &Hit,
        shading: DVec3,
        intensity: Rgb,
        medium: Medium,
        depth: u32,
        walk: &mut Walk<'_>,
    ) -> Rgb {
        let material = self.material(hit);
        let mesh_uv = self.mesh_uv(material, hit);
        let alpha = material.roughness;
        let n_rays = if walk.split {
            1
        } else {
            material.rough_samples.max(1)
        };
        let d = ray.dir.normalize();
        // The shading normal on the side the ray comes from, and a frame around it.
        let facing = if d.dot(shading) < 0.0 {
            shading
        } else {
            -shading
        };
        let (t1, t2) = facing.any_orthonormal_pair();
        let view = DVec3::new(-d.dot(t1), -d.dot(t2), -d.dot(facing));
        // Which side of the true surface the ray comes from.
        let incoming = d.dot(hit.normal);
        let (parent_seed, was_split) = (walk.seed, walk.split);
        walk.split = true;
        let pattern = pcg_hash(parent_seed ^ depth.wrapping_mul(0x9e37_79b9));
        let share = 1.0 / f64::from(n_rays);
        let mut colour = Rgb::ZERO;
        for j in 0..n_rays {
            let u = correlated_multi_jitter(j, n_rays, 1, pattern);
            let m = ggx_visible_normal(view, alpha, u);
            let m = (m.x * t1 + m.y * t2 + m.z * facing).normalize();
            let bounce = self.bounce_about(ray, hit, m, medium.ior, mesh_uv);
            walk.seed = pcg_hash(parent_seed.wrapping_add(j.wrapping_add(1)));
            if let Some(refraction) = bounce.refracted {
                let dir = refraction.ray.dir;
                // On through the true surface, and below the shading one.
                if dir.dot(hit.normal) * incoming > 0.0 {
                    let g = smith_g1(-dir.dot(facing) / dir.length(), alpha);
                    colour += self.trace_from::<ORIGINAL>(
                        &refraction.ray,
                        Departure::from_hit(hit, dir),
                        (refraction.weight * g * share) * intensity,
                        Medium {
                            ior: refraction.ior,
                            absorbing: refraction.absorbing,
                        },
                        depth + 1,
                        walk,
                    );
                }
            }
            let dir = bounce.reflected.dir;
            if dir.dot(hit.normal) * incoming < 0.0 {
                let g = smith_g1(dir.dot(facing) / dir.length(), alpha);
                colour += self.trace_from::<ORIGINAL>(
                    &bounce.reflected,
                    Departure::from_hit(hit, dir),
                    bounce.reflected_weight * (g * share) * intensity,
                    medium,
                    depth + 1,
                    walk,
                );
            }
            if ORIGINAL && walk.tie {
                break;
            }
        }
        (walk.seed, walk.split) = (parent_seed, was_split);
        colour
    }

    /// The mirror and refracted rays at `hit` for `ray`, travelling in a medium of
    /// index `medium_ior` (see the module docs for the normals and media).
    ///
    /// - Mirror direction `r = d - 2 (d . n) n` for the unit direction `d` (Whitted,
    ///   "An Improved Illumination Model for Shaded Display", CACM 23(6), 1980).
    /// - Snell's law `n1 sin θi = n2 sin θt`, as the vector
    ///   `t = η d + (η cos θi - cos θt) n_f` with `η = n1 / n2`,
    ///   `cos θt = sqrt(1 - η² (1 - cos² θi))`; total internal reflection when
    ///   `η² (1 - cos² θi) >= 1` (de Greve, "Reflections and Refractions in Ray
    ///   Tracing", 2006; Heckbert's form in Glassner, "An Introduction to Ray
    ///   Tracing", 1989).
    /// - Fresnel reflectance for unpolarised light, the mean of the s and p terms
    ///   (Hecht, "Optics", 5th ed., 4.6): `R = (Rs + Rp) / 2`,
    ///   `Rs = ((n1 cos θi - n2 cos θt) / (n1 cos θi + n2 cos θt))²`,
    ///   `Rp = ((n1 cos θt - n2 cos θi) / (n1 cos θt + n2 cos θi))²`; at normal
    ///   incidence both are `((n1 - n2) / (n1 + n2))²`.
    pub fn bounce(&self, ray: &Ray, hit: &Hit, medium_ior: f64) -> Bounce {
        let mesh_uv = self.mesh_uv(self.material(hit), hit);
        self.bounce_about(ray, hit, hit.normal, medium_ior, mesh_uv)
    }

    /// [`Scene::bounce`] with the directions taken about the unit normal `n` (a
    /// shading normal on the side of `hit.normal`); rays still start off the surface
    /// by `hit.normal`.
    /// `mesh_uv` are the hit's mesh texture coordinates for the gloss texture (see
    /// [`Scene::mesh_uv`]).
    fn bounce_about(
        &self,
        ray: &Ray,
        hit: &Hit,
        n: DVec3,
        medium_ior: f64,
        mesh_uv: Option<DVec2>,
    ) -> Bounce {
        let material = self.material(hit);
        let d = ray.dir.normalize();
        let geometric = hit.normal;
        let d_dot_n = d.dot(n);
        let mirror = d - 2.0 * d_dot_n * n;
        let reflected = Ray::new(offset_ray_origin(hit.point, geometric, mirror), mirror);
        let transparency = material.transparency().max(0.0);
        let mut reflectance = 0.0;
        let mut refracted = None;
        if transparency > 0.0 {
            let (facing, cos_i) = if d_dot_n < 0.0 {
                (n, -d_dot_n)
            } else {
                (-n, d_dot_n)
            };
            let cos_i = cos_i.min(1.0);
            // Stepped to the side the ray goes on to; a refracted ray starts here too.
            let past = offset_ray_origin(hit.point, geometric, d);
            let (n2, absorbing) = self.medium_past(hit, past);
            let n1 = medium_ior;
            let eta = n1 / n2;
            let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
            if sin2_t >= 1.0 {
                reflectance = 1.0;
            } else {
                let cos_t = (1.0 - sin2_t).sqrt();
                reflectance = fresnel_reflectance(n1, n2, cos_i, cos_t);
                let dir = eta * d + (eta * cos_i - cos_t) * facing;
                refracted = Some(Refraction {
                    ray: Ray::new(past, dir),
                    weight: (1.0 - reflectance) * transparency,
                    ior: n2,
                    absorbing,
                });
            }
        }
        Bounce {
            reflected,
            reflected_weight: Rgb::splat(transparency * reflectance)
                + material.opacity * material.gloss_at(hit, mesh_uv),
            refracted,
            reflectance,
        }
    }

    /// The refractive index of the medium at `past`, a point just beyond `hit`'s
    /// surface (see the module docs).
    fn medium_past(&self, hit: &Hit, past: DVec3) -> (f64, SurfaceTag) {
        let of = |tag: SurfaceTag| {
            let m = self.material_of(tag);
            (
                m.ior,
                if m.absorption == Rgb::ZERO {
                    CLEAR
                } else {
                    tag
                },
            )
        };
        match self.geometry.tag_near(hit.solid, past) {
            Some(tag) => of(tag),
            // Entering a surface where no solid with a material holds the point beyond:
            // a complement, or an open mesh such as a scanned model with holes. Take
            // the surface's own index, so a glass scan refracts.
            None if hit.entering => of(hit.tag),
            None => (self.options.ambient_ior, CLEAR),
        }
    }

    /// The light arriving at a hit from every light source, by the outward normal `n`
    /// of the hit (see the module docs), each light dimmed by what lies between
    /// (see [`ShadowRule`]):
    ///
    /// - a point light at offset `L`: `colour * max(0, n . L^) / |L|^2`, the original's
    ///   rule;
    /// - a directional light: `colour * max(0, n . (-direction^))`, no falloff;
    /// - a sphere light of `N` samples at surface points `s_i` with outward normals
    ///   `m_i`: `colour * (4 / N) * Σ max(0, m_i . (p - s_i)^) max(0, n . L_i^) / |L_i|²`.
    ///   That is the area form of the irradiance integral, `∫ Le cos θs cos θp / r² dA`
    ///   (pbrt-v4, 4.2), for a Lambertian ball of radiance `Le = colour / (π r²)` with
    ///   the spherical Fibonacci points as equal-area (`4 π r² / N`) quadrature nodes.
    ///   Since a uniform ball shines like a point at its centre onto anything outside
    ///   it, the sum tends to the point light's value as `N` grows, wherever the whole
    ///   ball is in view; where part of it is hidden, it is the penumbra. Samples on the
    ///   far side (`m_i . (p - s_i) <= 0`) cost no shadow ray. A point inside the ball
    ///   receives nothing from it.
    pub fn direct_light(&self, hit: &Hit, scratch: &mut Vec<Hit>) -> Rgb {
        self.direct_light_for::<false>(hit, scratch)
    }

    /// [`Scene::direct_light`], the same for both recursions. It is instantiated once
    /// for each (`ORIGINAL` is the recursion's) so that each has a single caller, which
    /// the optimiser inlines: with one function called from both, rt's own path lost
    /// that inlining and 1-4% of its speed.
    #[inline]
    fn direct_light_for<const ORIGINAL: bool>(&self, hit: &Hit, scratch: &mut Vec<Hit>) -> Rgb {
        let mut sum = Rgb::ZERO;
        for (k, light) in self.lights.iter().enumerate() {
            match *light {
                Light::Point { position, colour } => {
                    let w = self.point_irradiance(hit, position, k, scratch);
                    if w > 0.0 {
                        sum += colour * w;
                    }
                }
                Light::Spot {
                    position,
                    axis,
                    colour,
                    cos_inner,
                    cos_outer,
                    tightness,
                } => {
                    let to_point = (hit.point - position).normalize();
                    let f = Light::spot_factor(axis, cos_inner, cos_outer, tightness, to_point);
                    if f > 0.0 {
                        let w = self.point_irradiance(hit, position, k, scratch);
                        if w > 0.0 {
                            sum += colour * (f * w);
                        }
                    }
                }
                Light::Directional { direction, colour } => {
                    let to_light = -direction.normalize();
                    let cos = hit.normal.dot(to_light);
                    if !(cos > 0.0) {
                        continue;
                    }
                    let origin = offset_ray_origin(hit.point, hit.normal, to_light);
                    let shadow = Ray::new(origin, to_light);
                    let from = Departure::from_hit(hit, to_light);
                    let vis = self.transmittance(&shadow, from, f64::INFINITY, scratch);
                    if vis > 0.0 {
                        sum += colour * (cos * vis);
                    }
                }
                Light::Sphere {
                    centre,
                    radius,
                    colour,
                    samples,
                    ..
                } => {
                    if samples <= 1 || !(radius > 0.0) {
                        let w = self.point_irradiance(hit, centre, k, scratch);
                        if w > 0.0 {
                            sum += colour * w;
                        }
                        continue;
                    }
                    let mut w = 0.0;
                    for i in 0..samples {
                        let (s, normal) = Light::sphere_sample(centre, radius, i, samples);
                        let to_point = hit.point - s;
                        let cos_s = normal.dot(to_point) / to_point.length();
                        if !(cos_s > 0.0) {
                            continue;
                        }
                        w += cos_s * self.point_irradiance(hit, s, k, scratch);
                    }
                    if w > 0.0 {
                        sum += colour * (4.0 / f64::from(samples) * w);
                    }
                }
                Light::Area { colour, .. } => {
                    let (w, _) = self.area_terms(hit, k, light, scratch, |_| 0.0);
                    if w > 0.0 {
                        sum += colour * w;
                    }
                }
            }
        }
        sum
    }

    /// What `light`, a parallelogram light ([`Light::Area`], light number `k`; any
    /// other kind gives nothing), gives `hit`: the matte weight `(1 / N) Σ cos θs cos θp / d²`
    /// times each sample's shadow factor over its `N` sample points (the area form
    /// of the irradiance integral, pbrt-v4 4.2, with the points as equal-area nodes
    /// and the radiance of [`Light::radiance`]), and the same sum with `cos θp`
    /// replaced by `highlight(to_light)` of each sample's unit direction. Samples
    /// the panel does not shine towards cost no shadow ray, and nor does a point
    /// behind the panel's plane.
    #[inline]
    fn area_terms(
        &self,
        hit: &Hit,
        k: usize,
        light: &Light,
        scratch: &mut Vec<Hit>,
        highlight: impl Fn(DVec3) -> f64,
    ) -> (f64, f64) {
        let Light::Area {
            corner,
            edge_u,
            edge_v,
            samples_u,
            samples_v,
            ..
        } = *light
        else {
            return (0.0, 0.0);
        };
        let normal = edge_u.cross(edge_v).normalize_or_zero();
        if !(normal.dot(hit.point - corner) > 0.0) {
            return (0.0, 0.0);
        }
        let n = samples_u.max(1) * samples_v.max(1);
        let (mut w, mut h) = (0.0, 0.0);
        for i in 0..n {
            let s = Light::area_sample(corner, edge_u, edge_v, i, samples_u, samples_v);
            let to_point = hit.point - s;
            let cos_s = normal.dot(to_point) / to_point.length();
            if !(cos_s > 0.0) {
                continue;
            }
            if let Some(t) = self.point_terms(hit, s, k, scratch) {
                w += cos_s * t.irradiance;
                h += cos_s * t.unblocked * highlight(t.to_light);
            }
        }
        let scale = 1.0 / f64::from(n);
        (w * scale, h * scale)
    }

    /// The matte light at `hit` ([`Scene::direct_light`]'s sum, the same bits) and
    /// the Blinn-Phong highlight light for a viewer in unit direction `view` with
    /// exponent `shininess` (see [`Material::with_highlight`]): each light's colour
    /// times its falloff and shadow times `max(0, n . h)^shininess`. A sphere light's
    /// highlight is the mean over its samples, as its matte light is. Kept out of
    /// line, so that shading without highlights stays as small as before.
    #[inline(never)]
    fn lights_with_highlight(
        &self,
        hit: &Hit,
        view: DVec3,
        shininess: f64,
        scratch: &mut Vec<Hit>,
    ) -> (Rgb, Rgb) {
        let blinn = |to_light: DVec3| {
            let half = (to_light + view).normalize_or_zero();
            hit.normal.dot(half).max(0.0).powf(shininess)
        };
        let mut sum = Rgb::ZERO;
        let mut highlight = Rgb::ZERO;
        // Sky lights cast no highlight (see `Lights`).
        let sky_from = self.lights.first_sky();
        for (k, light) in self.lights.iter().enumerate() {
            match *light {
                Light::Point { position, colour } => {
                    if let Some(t) = self.point_terms(hit, position, k, scratch) {
                        sum += colour * t.irradiance;
                        highlight += colour * (t.unblocked * blinn(t.to_light));
                    }
                }
                Light::Spot {
                    position,
                    axis,
                    colour,
                    cos_inner,
                    cos_outer,
                    tightness,
                } => {
                    let to_point = (hit.point - position).normalize();
                    let f = Light::spot_factor(axis, cos_inner, cos_outer, tightness, to_point);
                    if f > 0.0 {
                        if let Some(t) = self.point_terms(hit, position, k, scratch) {
                            sum += colour * (f * t.irradiance);
                            highlight += colour * (f * t.unblocked * blinn(t.to_light));
                        }
                    }
                }
                Light::Directional { direction, colour } => {
                    let to_light = -direction.normalize();
                    let cos = hit.normal.dot(to_light);
                    if !(cos > 0.0) {
                        continue;
                    }
                    let origin = offset_ray_origin(hit.point, hit.normal, to_light);
                    let shadow = Ray::new(origin, to_light);
                    let from = Departure::from_hit(hit, to_light);
                    let vis = self.transmittance(&shadow, from, f64::INFINITY, scratch);
                    if vis > 0.0 {
                        sum += colour * (cos * vis);
                        if k < sky_from {
                            highlight += colour * (vis * blinn(to_light));
                        }
                    }
                }
                Light::Sphere {
                    centre,
                    radius,
                    colour,
                    samples,
                    ..
                } => {
                    if samples <= 1 || !(radius > 0.0) {
                        if let Some(t) = self.point_terms(hit, centre, k, scratch) {
                            sum += colour * t.irradiance;
                            highlight += colour * (t.unblocked * blinn(t.to_light));
                        }
                        continue;
                    }
                    let (mut w, mut h) = (0.0, 0.0);
                    for i in 0..samples {
                        let (s, normal) = Light::sphere_sample(centre, radius, i, samples);
                        let to_point = hit.point - s;
                        let cos_s = normal.dot(to_point) / to_point.length();
                        if !(cos_s > 0.0) {
                            continue;
                        }
                        if let Some(t) = self.point_terms(hit, s, k, scratch) {
                            w += cos_s * t.irradiance;
                            h += cos_s * t.unblocked * blinn(t.to_light);
                        }
                    }
                    if w > 0.0 {
                        sum += colour * (4.0 / f64::from(samples) * w);
                        highlight += colour * (4.0 / f64::from(samples) * h);
                    }
                }
                Light::Area { colour, .. } => {
                    let (w, h) = self.area_terms(hit, k, light, scratch, blinn);
                    if w > 0.0 {
                        sum += colour * w;
                        highlight += colour * h;
                    }
                }
            }
        }
        (sum, highlight)
    }

    /// What a point light at `position` (light number `light`) gives `hit`, if it is
    /// in front of the surface and not wholly blocked: [`Scene::point_irradiance`]'s
    /// value (the same bits), the falloff times the shadow factor without the cosine,
    /// and the unit direction to the light.
    fn point_terms(
        &self,
        hit: &Hit,
        position: DVec3,
        light: usize,
        scratch: &mut Vec<Hit>,
    ) -> Option<PointTerms> {
        let to_light = position - hit.point;
        let dist2 = to_light.length_squared();
        let dist = dist2.sqrt();
        let cos = hit.normal.dot(to_light) / dist;
        if !(cos > 0.0) {
            return None;
        }
        let origin = offset_ray_origin(hit.point, hit.normal, to_light);
        let shadow = Ray::new(origin, position - origin);
        let from = Departure::from_hit(hit, shadow.dir);
        let vis = self.transmittance_to(&shadow, from, 1.0, Some(light), scratch);
        (vis > 0.0).then(|| PointTerms {
            irradiance: cos / dist2 * vis,
            unblocked: vis / dist2,
            to_light: to_light / dist,
        })
    }

    /// `max(0, n . L^) / |L|^2` times the shadow factor, for a point light at
    /// `position` (of light number `light`); 0 if it is behind the surface or
    /// blocked.
    fn point_irradiance(
        &self,
        hit: &Hit,
        position: DVec3,
        light: usize,
        scratch: &mut Vec<Hit>,
    ) -> f64 {
        let to_light = position - hit.point;
        let dist2 = to_light.length_squared();
        let cos = hit.normal.dot(to_light) / dist2.sqrt();
        if !(cos > 0.0) {
            return 0.0;
        }
        let origin = offset_ray_origin(hit.point, hit.normal, to_light);
        let shadow = Ray::new(origin, position - origin);
        let from = Departure::from_hit(hit, shadow.dir);
        let vis = self.transmittance_to(&shadow, from, 1.0, Some(light), scratch);
        if vis > 0.0 { cos / dist2 * vis } else { 0.0 }
    }

    /// The fraction of light that travels along `shadow` for `0 < t < t_max`
    /// unblocked, by the scene's [`ShadowRule`]: 0 or 1 for the opaque rule (an any-hit
    /// query); for the transparent rule, the product of the transparencies of every
    /// surface crossed, found hit by hit along the same ray (each query starts at the
    /// last hit's `t`, so it always moves on and ends). (An any-hit query first, to
    /// settle the rays that meet nothing, was measured: 2-3.5% fewer instructions
    /// where most shadow rays are free, 2.3% more on the peer bunny, whose floor's
    /// shadow rays mostly meet the opaque bunny and were then traced twice.) `from` is where the shadow ray
    /// starts ([`Departure::ANYWHERE`] if not on a surface).
    pub fn transmittance(
        &self,
        shadow: &Ray,
        from: Departure,
        t_max: f64,
        scratch: &mut Vec<Hit>,
    ) -> f64 {
        self.transmittance_to(shadow, from, t_max, None, scratch)
    }

    /// [`Scene::transmittance`] for a shadow ray towards light number `light`, if
    /// known: the opaque rule then tests only the solids that may block that light
    /// from the ray's origin (see [`Scene::prepare_shadows`]), for the same answer.
    #[inline]
    fn transmittance_to(
        &self,
        shadow: &Ray,
        from: Departure,
        t_max: f64,
        light: Option<usize>,
        scratch: &mut Vec<Hit>,
    ) -> f64 {
        match self.options.shadows {
            ShadowRule::Opaque => {
                let blocked = match light {
                    Some(k) => self
                        .geometry
                        .any_hit_to_light(shadow, from, k, 0.0, t_max, scratch),
                    None => self
                        .geometry
                        .any_hit_from(shadow, from, 0.0, t_max, scratch),
                };
                if blocked { 0.0 } else { 1.0 }
            }
            ShadowRule::Transparent => {
                let mut factor = 1.0;
                let mut t_min = 0.0;
                // The solids that may block this light from here: the same for every
                // query along the shadow ray (all of them without culling).
                let mask = light
                    .and_then(|k| self.geometry.shadow_mask(shadow, from, k))
                    .unwrap_or(u64::MAX);
                let mut from = from;
                while let Some(hit) = self
                    .geometry
                    .closest_hit_among(shadow, from, t_min, t_max, mask, scratch)
                {
                    factor *= self.material(&hit).transparency().max(0.0);
                    if !(factor > 0.0) {
                        return 0.0;
                    }
                    t_min = hit.t;
                    // Later queries start at `t_min` on the hit's surface, not stepped
                    // off it: test every solid again.
                    from = Departure::ANYWHERE;
                }
                factor
            }
        }
    }
}

/// The Fresnel reflectance of unpolarised light, the mean of the s and p terms (see
/// [`Scene::bounce`]), for incidence from index `n1` into `n2` at cosines `cos_i` and
/// `cos_t`.
pub fn fresnel_reflectance(n1: f64, n2: f64, cos_i: f64, cos_t: f64) -> f64 {
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    0.5 * (rs * rs + rp * rp)
}
