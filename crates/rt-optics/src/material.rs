//! Surface materials: the original program's matte, gloss, opacity and refractive
//! index per solid, with optional textures for the matte and gloss colours.

use crate::{Rgb, Texture};
use rt_geom::Hit;
use rt_math::DVec2;

/// How a surface reflects and transmits light.
///
/// `matte` and `gloss` are the effective colours after the original's matte/gloss
/// balance `g` (matte = (1 - g) m, gloss = g G; see [`Material::balanced`]).
///
/// A texture makes a colour vary over the surface: where one is set, the colour at a
/// hit is the plain colour times the texture's there, channel by channel
/// ([`Material::matte_at`], [`Material::gloss_at`]). So the plain colour scales the
/// texture: white shows it as it is, and the balance's `1 - g` and `g` apply to a
/// texture as to a plain colour. A material without textures shades exactly as
/// before they existed, bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Diffuse (matte) reflectance per channel, `0..=1`; with
    /// [`Material::matte_texture`], the factor the texture is scaled by.
    pub matte: Rgb,
    /// Mirror (gloss) reflectance per channel, `0..=1`; with
    /// [`Material::gloss_texture`], the factor the texture is scaled by.
    pub gloss: Rgb,
    /// `1` for an opaque solid, `0` for a fully transparent one.
    pub opacity: f64,
    /// Refractive index of the solid's interior.
    pub ior: f64,
    /// A texture for the matte colour (its colours should lie in `0..=1`).
    pub matte_texture: Option<Texture>,
    /// A texture for the gloss colour (its colours should lie in `0..=1`).
    pub gloss_texture: Option<Texture>,
    /// The strength of the specular highlight per channel (Blinn-Phong, see
    /// [`Material::with_highlight`]); zero (the default) for none.
    pub specular: Rgb,
    /// The highlight's exponent: larger is smaller and sharper (POV-Ray's `roughness`
    /// is its reciprocal). Unused while `specular` is zero.
    pub shininess: f64,
    /// How much of each channel the solid's interior absorbs per unit length
    /// (Beer-Lambert: light that travels `d` inside keeps `exp(-absorption d)`), for
    /// coloured glass; zero (the default) for a clear interior. See
    /// [`Material::with_tint`].
    pub absorption: Rgb,
    /// Light the surface gives off by itself, as a radiance per channel (what a ray
    /// that meets it brings back, before the other terms): a glowing solid that is
    /// seen, in mirrors and through glass, but that lights nothing (it is not
    /// sampled as a light; put a light inside or behind it for that). `None` (the
    /// default) for none: an option rather than a zero colour, so that shading asks
    /// one question of every surface rather than three.
    pub emission: Option<Rgb>,
    /// The width `α` of the GGX distribution of microfacet normals that spreads the
    /// mirror and refracted rays ([`Material::with_roughness`]); zero (the default)
    /// for a perfectly smooth surface.
    pub roughness: f64,
    /// How many directions a rough surface spreads its rays over, where a camera
    /// sample first meets one (see [`Material::with_roughness`]); at least 1.
    pub rough_samples: u32,
}

impl Material {
    /// The original's default: white matte, no gloss, opaque, glass index, no textures.
    pub const DEFAULT: Material = Material {
        matte: Rgb::ONE,
        gloss: Rgb::ZERO,
        opacity: 1.0,
        ior: 1.55,
        matte_texture: None,
        gloss_texture: None,
        specular: Rgb::ZERO,
        shininess: 50.0,
        absorption: Rgb::ZERO,
        emission: None,
        roughness: 0.0,
        rough_samples: 16,
    };

    /// An opaque matte surface of the given colour.
    pub fn matte(colour: Rgb) -> Self {
        Self {
            matte: colour,
            ..Self::DEFAULT
        }
    }

    /// A perfect mirror reflecting `colour` per channel (no matte term, opaque).
    ///
    /// ```
    /// use rt_optics::{Material, Rgb};
    /// let chrome = Material::mirror(Rgb::splat(0.9));
    /// assert_eq!((chrome.matte, chrome.gloss), (Rgb::ZERO, Rgb::splat(0.9)));
    /// ```
    pub fn mirror(colour: Rgb) -> Self {
        Self {
            matte: Rgb::ZERO,
            gloss: colour,
            ..Self::DEFAULT
        }
    }

    /// Clear glass (or water, diamond...) of refractive index `ior`: fully
    /// transparent, no matte or mirror colour of its own; it reflects and refracts by
    /// Fresnel's equations. [`crate::material::named_ior`] gives the original's
    /// named indices.
    ///
    /// ```
    /// use rt_optics::{Material, named_ior};
    /// let water = Material::glass(named_ior("water").unwrap());
    /// assert_eq!((water.opacity, water.ior), (0.0, 1.333));
    /// ```
    pub fn glass(ior: f64) -> Self {
        Self {
            matte: Rgb::ZERO,
            gloss: Rgb::ZERO,
            opacity: 0.0,
            ior,
            ..Self::DEFAULT
        }
    }

    /// A matte surface of colour `matte` with a mirror coat of colour `gloss` on top
    /// (both terms in full: make their sum at most 1 per channel to keep energy).
    pub fn glossy(matte: Rgb, gloss: Rgb) -> Self {
        Self {
            matte,
            gloss,
            ..Self::DEFAULT
        }
    }

    /// This material with a specular highlight of strength `specular` (per channel)
    /// and exponent `shininess` (at least 1): Blinn's model (J. F. Blinn, "Models of
    /// light reflection for computer synthesized pictures", SIGGRAPH 1977), the
    /// highlight term of Whitted's 1980 model with the half vector. Each light adds
    /// `specular * colour * (n . h)^shininess` times the light's falloff and shadow
    /// (as the matte term has them), where `h` is the unit vector halfway between the
    /// directions to the light and to the eye, and `n` the shading normal; only where
    /// the light is in front of the surface. Transparent surfaces get it too (glass
    /// shows its highlights). Zero `specular` shades exactly as without it.
    ///
    /// ```
    /// use rt_optics::{Material, Rgb};
    /// let plastic = Material::matte(Rgb::new(0.6, 0.1, 0.1)).with_highlight(Rgb::splat(0.4), 80.0);
    /// assert_eq!(plastic.shininess, 80.0);
    /// ```
    pub fn with_highlight(self, specular: Rgb, shininess: f64) -> Self {
        Self {
            specular,
            shininess,
            ..self
        }
    }

    /// This material with an interior that leaves `colour` (each component in
    /// `0 < c <= 1`) of white light after `distance` (> 0): absorption `-ln(c) /
    /// distance` per channel (the Beer-Lambert law; POV-Ray's `fade_colour` and
    /// `fade_distance` name the same idea). It takes effect where a ray travels inside
    /// the solid, as the medium there is found (by containment, as for the index).
    ///
    /// ```
    /// use rt_optics::{Material, Rgb};
    /// let ruby = Material::glass(1.77).with_tint(Rgb::new(0.9, 0.1, 0.2), 1.0);
    /// assert!((ruby.absorption.x - -(0.9f64).ln()).abs() < 1e-15);
    /// ```
    pub fn with_tint(self, colour: Rgb, distance: f64) -> Self {
        let a = |c: f64| if c >= 1.0 { 0.0 } else { -c.ln() / distance };
        Self {
            absorption: Rgb::new(a(colour.x), a(colour.y), a(colour.z)),
            ..self
        }
    }

    /// This material glowing with radiance `emission` (see [`Material::emission`]).
    ///
    /// ```
    /// use rt_optics::{Material, Rgb};
    /// let neon = Material::matte(Rgb::ZERO).with_emission(Rgb::new(4.0, 0.5, 2.0));
    /// assert_eq!(neon.emission, Some(Rgb::new(4.0, 0.5, 2.0)));
    /// ```
    pub fn with_emission(self, emission: Rgb) -> Self {
        Self {
            emission: (emission != Rgb::ZERO).then_some(emission),
            ..self
        }
    }

    /// This material with rough mirror and refraction: GGX microfacets of width
    /// `roughness` (`α`, from 0 for a perfect surface to about 1 for a very rough
    /// one; Walter, Marschner, Li, Torrance, "Microfacet Models for Refraction
    /// through Rough Surfaces", EGSR 2007), spread over `samples` directions.
    ///
    /// Where a camera sample first meets a rough surface, its mirror and refracted
    /// rays become `samples` pairs, each about a microfacet normal drawn from the
    /// distribution of the normals the ray can see (Heitz, "Sampling the GGX
    /// Distribution of Visible Normals", JCGT 7(4), 2018) by a fixed stratified
    /// pattern shuffled by the pixel, the sample and the depth; each ray carries
    /// the smooth surface's weight for that normal (Fresnel by the microfacet)
    /// times Smith's masking `G1` of its direction, divided by `samples`, and none
    /// where it would leave on the wrong side. So a rough mirror never returns more
    /// than the smooth one. Rough surfaces further along those rays take one
    /// direction each (drawn differently for each branch), so a path costs
    /// `samples` times more, not `samples` to the power of its depth. Roughness 0
    /// shades exactly as a smooth surface.
    ///
    /// ```
    /// use rt_optics::{Material, Rgb};
    /// let brushed = Material::mirror(Rgb::splat(0.8)).with_roughness(0.2, 16);
    /// assert_eq!((brushed.roughness, brushed.rough_samples), (0.2, 16));
    /// ```
    pub fn with_roughness(self, roughness: f64, samples: u32) -> Self {
        Self {
            roughness,
            rough_samples: samples.max(1),
            ..self
        }
    }

    /// True if the material has a specular highlight.
    #[inline]
    pub fn has_highlight(&self) -> bool {
        self.specular != Rgb::ZERO
    }

    /// This material with opacity `opacity` (`0` clear, `1` opaque).
    pub fn with_opacity(self, opacity: f64) -> Self {
        Self { opacity, ..self }
    }

    /// This material with refractive index `ior`.
    pub fn with_ior(self, ior: f64) -> Self {
        Self { ior, ..self }
    }

    /// The original's balance: `matte = (1 - g) m`, `gloss = g G`, for `g` in `0..=1`.
    pub fn balanced(matte: Rgb, gloss: Rgb, balance: f64) -> Self {
        Self {
            matte: (1.0 - balance) * matte,
            gloss: balance * gloss,
            ..Self::DEFAULT
        }
    }

    /// This material with its matte colour textured (see the type's docs).
    pub fn with_matte_texture(self, texture: Texture) -> Self {
        Self {
            matte_texture: Some(texture),
            ..self
        }
    }

    /// This material with its gloss colour textured (see the type's docs).
    pub fn with_gloss_texture(self, texture: Texture) -> Self {
        Self {
            gloss_texture: Some(texture),
            ..self
        }
    }

    /// The matte colour at `hit`: `matte`, times the matte texture there if there is
    /// one. `mesh_uv` are the hit's texture coordinates on its mesh, if any (see
    /// [`Texture::colour_at_hit`]); only needed if [`Material::uses_mesh_uvs`].
    #[inline]
    pub fn matte_at(&self, hit: &Hit, mesh_uv: Option<DVec2>) -> Rgb {
        match &self.matte_texture {
            None => self.matte,
            Some(texture) => self.matte * texture.colour_at_hit(hit, mesh_uv),
        }
    }

    /// The gloss colour at `hit`: `gloss`, times the gloss texture there if there is
    /// one (`mesh_uv` as for [`Material::matte_at`]).
    #[inline]
    pub fn gloss_at(&self, hit: &Hit, mesh_uv: Option<DVec2>) -> Rgb {
        match &self.gloss_texture {
            None => self.gloss,
            Some(texture) => self.gloss * texture.colour_at_hit(hit, mesh_uv),
        }
    }

    /// True if a texture of the material is an image mapped by mesh texture
    /// coordinates ([`Texture::uses_mesh_uvs`]).
    #[inline]
    pub fn uses_mesh_uvs(&self) -> bool {
        [&self.matte_texture, &self.gloss_texture]
            .into_iter()
            .flatten()
            .any(Texture::uses_mesh_uvs)
    }

    /// `1 - opacity`.
    pub fn transparency(&self) -> f64 {
        1.0 - self.opacity
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The original program's named refractive indices.
pub const NAMED_IORS: [(&str, f64); 8] = [
    ("vacuum", 1.0),
    ("air", 1.0003),
    ("ice", 1.31),
    ("water", 1.333),
    ("gasoline", 1.398),
    ("glass", 1.55),
    ("sapphire", 1.77),
    ("diamond", 2.419),
];

/// The refractive index of a named substance, if it is one of [`NAMED_IORS`].
pub fn named_ior(name: &str) -> Option<f64> {
    NAMED_IORS.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}
