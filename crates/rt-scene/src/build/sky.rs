//! `[sky]`: the environment rays that meet nothing see (`color`, `gradient` or an
//! equirectangular `image`), checked and turned into an [`Environment`], and the
//! directional lights of its sky light (`light-samples`).

use super::{
    BuildError, MAX_LIGHT, MAX_LIGHT_SAMPLES, MAX_SHADOW_RAYS, Result, finite, light_colour,
    load_texels_as, non_negative, vec3,
};
use crate::format::{EncodingDef, RenderDef, SkyDef};
use crate::texels::{Encoding, Images};
use rt_math::DVec3;
use rt_optics::{Environment, Light};
use serde_spanned::Spanned;
use std::ops::Range;

/// The sky `def` describes, and its lights (none without `light-samples`), to be
/// added after `lights`, the scene's own. `render` is the file's `[render]` table,
/// whose `background` the sky replaces (giving both is an error).
pub(super) fn sky(
    def: &Spanned<SkyDef>,
    render: Option<&RenderDef>,
    lights: &[Light],
    bases: &crate::compose::Bases,
) -> Result<(Environment, Vec<Light>)> {
    let s = def.get_ref();
    if let Some(background) = render.and_then(|r| r.background.as_ref()) {
        return Err(BuildError::new(
            background.span(),
            "`[render] background` and `[sky]` both say what a ray that meets nothing sees",
            "give one of the two",
        )
        .with_help(
            "remove `background`: the sky replaces it (`[sky] color = [r, g, b]` is a constant sky)",
        ));
    }
    let kinds: Vec<(&str, Range<usize>)> = [
        ("color", s.color.as_ref().map(Spanned::span)),
        ("gradient", s.gradient.as_ref().map(Spanned::span)),
        ("image", s.image.as_ref().map(Spanned::span)),
    ]
    .into_iter()
    .filter_map(|(key, span)| Some((key, span?)))
    .collect();
    if let [(first, _), (second, span), ..] = kinds.as_slice() {
        return Err(BuildError::new(
            span.clone(),
            format!(
                "a sky is one of `color`, `gradient` or `image`, not both `{first}` and `{second}`"
            ),
            "a second kind of sky",
        ));
    }
    let kind = kinds.first().map_or("", |(key, _)| *key);
    let unused = |key: &str, span: Option<Range<usize>>| -> Result<()> {
        match span {
            Some(span) => Err(BuildError::new(
                span,
                format!("`{key}` is not used by a `{kind}` sky"),
                "remove it",
            )
            .with_help(match key {
                "rotate" => "`rotate` turns an image about the up axis; a constant or a gradient looks the same turned",
                "up" => "a constant sky is the same in every direction",
                _ => "`encoding` says how an image file's values relate to light",
            })),
            None => Ok(()),
        }
    };
    if kind != "image" {
        unused("encoding", s.encoding.as_ref().map(Spanned::span))?;
        unused("rotate", s.rotate.as_ref().map(Spanned::span))?;
    }
    if kind == "color" {
        unused("up", s.up.as_ref().map(Spanned::span))?;
    }
    let up = match &s.up {
        Some(v) => {
            let up = vec3(v);
            if up.length_squared() == 0.0 || !up.length_squared().is_finite() {
                return Err(BuildError::new(
                    v.span(),
                    "the sky's `up` must be a direction",
                    "expected a non-zero direction",
                ));
            }
            up
        }
        None => DVec3::Y,
    };
    let strength = match &s.strength {
        Some(v) => {
            let k = non_negative(v, "sky strength")?;
            if k > MAX_LIGHT {
                return Err(BuildError::new(
                    v.span(),
                    format!("sky strength {k} is too large"),
                    "expected at most 1e6",
                ));
            }
            k
        }
        None => 1.0,
    };
    let environment = if let Some(c) = &s.color {
        Environment::uniform(light_colour(c, "sky colour")?)
    } else if let Some(g) = &s.gradient {
        let g = g.get_ref();
        let horizon = light_colour(&g.horizon, "sky horizon colour")?;
        let nadir = match &g.nadir {
            Some(c) => light_colour(c, "sky nadir colour")?,
            None => horizon,
        };
        Environment::gradient(
            up,
            light_colour(&g.zenith, "sky zenith colour")?,
            horizon,
            nadir,
        )
    } else if let Some(file) = &s.image {
        let path = bases.at(file.span().start).join(file.get_ref());
        let encoding = s.encoding.as_ref().map(|e| match e.get_ref() {
            EncodingDef::Srgb => Encoding::Srgb,
            EncodingDef::Linear => Encoding::Linear,
        });
        let texels = load_texels_as(&mut Images::default(), &path, file.span(), encoding)?;
        let rotate = match &s.rotate {
            Some(r) => finite(r, "sky rotation `rotate`")?,
            None => 0.0,
        };
        Environment::image(texels, up, rotate, 1.0)
    } else {
        return Err(BuildError::new(
            def.span(),
            "a sky needs `color`, `gradient` or `image`",
            "none of them here",
        )
        .with_help(
            "for example `gradient = { zenith = [0.2, 0.4, 0.9], horizon = [0.9, 0.9, 1.0] }`",
        ));
    };
    let environment = if strength == 1.0 {
        environment
    } else {
        environment.scaled(strength)
    };
    let samples: u32 = super::int_in(
        s.light_samples.as_ref(),
        0,
        0,
        MAX_LIGHT_SAMPLES,
        "sky light-samples",
    )?;
    let used: usize = lights
        .iter()
        .map(|light| match light {
            Light::Sphere { samples, .. } => (*samples).max(1) as usize,
            _ => 1,
        })
        .sum();
    if used + samples as usize > MAX_SHADOW_RAYS {
        return Err(BuildError::new(
            s.light_samples.as_ref().map_or(def.span(), Spanned::span),
            format!(
                "the lights and the sky would send {} shadow rays from every lit point, more than the limit of {MAX_SHADOW_RAYS}",
                used + samples as usize
            ),
            "too many sky light samples",
        )
        .with_help("use fewer `light-samples`, or fewer `samples` on sphere lights"));
    }
    let sky_lights = environment.lights(samples);
    Ok((environment, sky_lights))
}
