//! The scene file's schema, as serde reads it. Every value that a later check may
//! reject is `Spanned`, so the error can point at it.
//!
//! Only shape and structure are checked here (unknown keys, types); ranges, names and
//! cycles are checked in `build`.

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde_spanned::Spanned;
use std::collections::BTreeMap;
use std::fmt;

/// A whole scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct SceneFile {
    pub version: Option<Spanned<i64>>,
    /// Read by `compose.rs` before this schema is (and taken out of the tree): here
    /// so that the keys an unknown key is told of include it.
    #[allow(dead_code)]
    pub include: Option<de::IgnoredAny>,
    pub image: Option<ImageDef>,
    pub camera: Option<Spanned<CameraDef>>,
    pub render: Option<RenderDef>,
    pub sky: Option<Spanned<SkyDef>>,
    pub animation: Option<AnimationDef>,
    pub limits: Option<LimitsDef>,
    #[serde(default)]
    pub materials: BTreeMap<Spanned<String>, Spanned<MaterialDef>>,
    #[serde(default)]
    pub lights: Vec<Spanned<LightDef>>,
    #[serde(default)]
    pub solids: BTreeMap<Spanned<String>, Spanned<NodeDef>>,
    #[serde(default)]
    pub objects: Vec<Spanned<NodeDef>>,
}

/// `[image]`: size, supersampling, tone mapping.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct ImageDef {
    pub width: Option<Spanned<i64>>,
    pub height: Option<Spanned<i64>>,
    pub aa: Option<Spanned<i64>>,
    /// Adaptive supersampling: the contrast at which a pixel is refined.
    pub adaptive: Option<Spanned<f64>>,
    pub tonemap: Option<ToneMapDef>,
    pub exposure: Option<Spanned<f64>>,
    /// Whose rules form the image: rt's, or the original program's.
    pub compat: Option<CompatDef>,
}

/// `[image] compat`: whose image formation rules to follow.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum CompatDef {
    Rt,
    Original,
}

/// The tone-mapping rule by name.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum ToneMapDef {
    Normalize,
    Srgb,
    Filmic,
}

/// `[camera]`: the original's zoom camera, or a look-at camera.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct CameraDef {
    pub zoom: Option<Spanned<f64>>,
    pub eye: Option<Spanned<Vec3>>,
    pub target: Option<Spanned<Vec3>>,
    pub up: Option<Spanned<Vec3>>,
    pub fov: Option<Spanned<f64>>,
    /// Thin lens: the lens radius (0 is a pinhole).
    pub aperture: Option<Spanned<f64>>,
    /// Thin lens: the distance in focus (default: eye to target).
    pub focus_distance: Option<Spanned<f64>>,
}

/// `[animation]`: how many frames an animated scene has, and its motion blur.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct AnimationDef {
    pub frames: Option<Spanned<i64>>,
    /// Motion blur: `[open, close]`, fractions of a frame interval.
    pub shutter: Option<Spanned<Vec<Spanned<f64>>>>,
    /// Motion blur: the number of instants of the shutter the scene is built at.
    pub motion_samples: Option<Spanned<i64>>,
}

/// `[limits]`: how large a scene may grow (`docs/limits.md`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct LimitsDef {
    pub nesting: Option<Spanned<i64>>,
    pub primitives: Option<Spanned<i64>>,
    pub mesh_elements: Option<Spanned<i64>>,
}

/// `[render]`: the lighting recursion's limits and media, and the background.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct RenderDef {
    pub background: Option<Spanned<Colour>>,
    pub max_depth: Option<Spanned<i64>>,
    pub min_intensity: Option<Spanned<f64>>,
    pub max_rays: Option<Spanned<i64>>,
    pub ambient_ior: Option<Spanned<Ior>>,
    pub shadows: Option<ShadowDef>,
}

/// `[sky]`: what rays that meet nothing see (a constant, a gradient or an
/// equirectangular image), and whether it lights matte surfaces.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct SkyDef {
    /// A constant sky.
    pub color: Option<Spanned<Colour>>,
    /// A vertical gradient.
    pub gradient: Option<Spanned<GradientDef>>,
    /// An equirectangular image file, relative to the scene file.
    pub image: Option<Spanned<String>>,
    /// Image: how its values relate to light (default: by the file's kind).
    pub encoding: Option<Spanned<EncodingDef>>,
    /// Image: degrees about the up axis.
    pub rotate: Option<Spanned<f64>>,
    /// The zenith's direction (default `+y`).
    pub up: Option<Spanned<Vec3>>,
    /// A factor on the sky's radiance.
    pub strength: Option<Spanned<f64>>,
    /// How many directions the sky lights matte surfaces through (0: none).
    pub light_samples: Option<Spanned<i64>>,
}

/// `[sky] gradient = { zenith, horizon, nadir }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct GradientDef {
    pub zenith: Spanned<Colour>,
    pub horizon: Spanned<Colour>,
    /// Default: the horizon's colour.
    pub nadir: Option<Spanned<Colour>>,
}

/// `[sky] encoding`: how an image's values relate to light.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum EncodingDef {
    Srgb,
    Linear,
}

/// The shadow rule by name.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum ShadowDef {
    Opaque,
    Transparent,
}

/// `[materials.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct MaterialDef {
    pub matte: Option<Spanned<Colour>>,
    /// A texture that multiplies the matte colour.
    pub texture: Option<Spanned<TextureDef>>,
    pub gloss: Option<Spanned<Colour>>,
    pub balance: Option<Spanned<f64>>,
    pub opacity: Option<Spanned<f64>>,
    pub ior: Option<Spanned<Ior>>,
    /// The strength of the Blinn-Phong highlight, per channel.
    pub specular: Option<Spanned<Colour>>,
    /// The highlight's exponent.
    pub shininess: Option<Spanned<f64>>,
    /// Radiance the surface gives off by itself (seen, not sampled as a light).
    pub emission: Option<Spanned<Colour>>,
    /// The GGX width of rough mirror and refraction (0: smooth).
    pub roughness: Option<Spanned<f64>>,
    /// How many directions a rough surface spreads its rays over.
    pub rough_samples: Option<Spanned<i64>>,
    /// Coloured glass: the colour white light keeps after `tint-distance` inside.
    pub tint: Option<Spanned<Colour>>,
    /// The distance at which the interior leaves `tint`.
    pub tint_distance: Option<Spanned<f64>>,
}

/// `texture = { kind = "chess" | "checker", ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct TextureDef {
    pub kind: TextureKind,
    /// Chess: the side of the 8 x 8 squares' area, centred on the solid's origin.
    pub inner: Option<Spanned<f64>>,
    pub light: Option<Spanned<Colour>>,
    pub dark: Option<Spanned<Colour>>,
    pub border: Option<Spanned<Colour>>,
    /// Checker: the cell size.
    pub size: Option<Spanned<f64>>,
    pub a: Option<Spanned<Colour>>,
    pub b: Option<Spanned<Colour>>,
    /// Image: the PNG or JPEG file (sRGB), relative to the scene file.
    pub file: Option<Spanned<String>>,
    /// Image: `planar` (default), `spherical` or `uv` (the mesh's coordinates).
    pub mapping: Option<Spanned<String>>,
    /// Image, planar: the image's bottom-left corner, and its width and height edges.
    pub origin: Option<Vec3>,
    pub u_edge: Option<Spanned<Vec3>>,
    pub v_edge: Option<Spanned<Vec3>>,
    /// Image, spherical: the centre of the directions.
    pub center: Option<Vec3>,
}

/// The kinds of texture.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum TextureKind {
    Chess,
    Checker,
    Image,
}

/// `[[lights]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct LightDef {
    pub kind: Option<LightKind>,
    pub position: Option<Spanned<Vec3>>,
    pub color: Option<Spanned<Colour>>,
    /// Directional lights: the way the light travels.
    pub direction: Option<Spanned<Vec3>>,
    /// Sphere lights: the ball's radius.
    pub radius: Option<Spanned<f64>>,
    /// Sphere lights: how many points of the ball are sampled.
    pub samples: Option<Spanned<i64>>,
    /// Spot lights: a point on the cone's axis (instead of `direction`).
    pub point_at: Option<Spanned<Vec3>>,
    /// Spot lights: the half-angle in degrees past which no light goes.
    pub falloff: Option<Spanned<f64>>,
    /// Spot lights: the exponent of the cosine across the cone.
    pub tightness: Option<Spanned<f64>>,
    /// Sphere and area lights: whether rays see them.
    pub visible: Option<Spanned<bool>>,
    /// Area lights: the parallelogram's edges, centred on `position`.
    pub edge_u: Option<Spanned<Vec3>>,
    pub edge_v: Option<Spanned<Vec3>>,
    /// Area lights: sample points along `edge-u` and `edge-v`.
    pub grid: Option<Spanned<[i64; 2]>>,
}

/// The kind of a light.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum LightKind {
    Point,
    Directional,
    Sphere,
    Spot,
    Area,
}

/// A solid: exactly one shape key (a primitive, a set operation on named solids, or
/// `solid`, a reference to a named solid), with an optional material and transform.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct NodeDef {
    pub sphere: Option<Spanned<SphereDef>>,
    pub spheroid: Option<Spanned<SpheroidDef>>,
    pub cuboid: Option<Spanned<CuboidDef>>,
    pub cylinder: Option<Spanned<CylinderDef>>,
    pub cone: Option<Spanned<ConeDef>>,
    pub torus: Option<Spanned<TorusDef>>,
    pub ring: Option<Spanned<RingDef>>,
    pub disc: Option<Spanned<DiscDef>>,
    pub plane: Option<Spanned<PlaneDef>>,
    pub tetrahedron: Option<Spanned<PolyhedronDef>>,
    pub cube: Option<Spanned<PolyhedronDef>>,
    pub octahedron: Option<Spanned<PolyhedronDef>>,
    pub icosahedron: Option<Spanned<PolyhedronDef>>,
    pub dodecahedron: Option<Spanned<PolyhedronDef>>,
    pub mesh: Option<Spanned<MeshDef>>,
    pub solid: Option<Spanned<String>>,
    pub union: Option<Spanned<Vec<Spanned<String>>>>,
    pub intersection: Option<Spanned<Vec<Spanned<String>>>>,
    pub difference: Option<Spanned<Vec<Spanned<String>>>>,
    pub complement: Option<Spanned<String>>,
    pub group: Option<Spanned<Vec<Spanned<String>>>>,
    /// The pivot of a set operation's or group's rotations and scales (default: the
    /// origin).
    pub center: Option<Spanned<Vec3>>,
    pub material: Option<Spanned<String>>,
    #[serde(default)]
    pub transform: Vec<Spanned<StepDef>>,
    /// Steps applied once more per frame, after `transform` (frame `f`: `f` times).
    #[serde(default)]
    pub animate: Vec<Spanned<StepDef>>,
}

/// `sphere = { center, radius }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct SphereDef {
    #[serde(default)]
    pub center: Vec3,
    pub radius: Spanned<f64>,
}

/// `spheroid = { center, radii = [a, b, c] }`: semi-axes along x, y, z.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct SpheroidDef {
    #[serde(default)]
    pub center: Vec3,
    pub radii: Spanned<Vec3>,
}

/// `cuboid = { center, half-size = [a, b, c] }` or `cuboid = { min, max }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct CuboidDef {
    pub center: Option<Spanned<Vec3>>,
    pub half_size: Option<Spanned<Vec3>>,
    pub min: Option<Spanned<Vec3>>,
    pub max: Option<Spanned<Vec3>>,
}

/// `cylinder = { center, radius, height }`: axis z, capped, `height` the full height.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct CylinderDef {
    #[serde(default)]
    pub center: Vec3,
    pub radius: Spanned<f64>,
    pub height: Spanned<f64>,
}

/// `cone = { center, bottom-radius, top-radius, height }`: axis z, capped.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct ConeDef {
    #[serde(default)]
    pub center: Vec3,
    pub bottom_radius: Spanned<f64>,
    #[serde(default)]
    pub top_radius: Option<Spanned<f64>>,
    pub height: Spanned<f64>,
}

/// `torus = { center, major, minor }`: in the xy plane, axis z.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct TorusDef {
    #[serde(default)]
    pub center: Vec3,
    pub major: Spanned<f64>,
    pub minor: Spanned<f64>,
}

/// `ring = { center, inner, outer }`: a flat annulus in the xy plane.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct RingDef {
    #[serde(default)]
    pub center: Vec3,
    pub inner: Spanned<f64>,
    pub outer: Spanned<f64>,
}

/// `disc = { center, radius }`: a flat disc in the xy plane.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct DiscDef {
    #[serde(default)]
    pub center: Vec3,
    pub radius: Spanned<f64>,
}

/// `plane = { point, normal }`: the half-space behind the plane through `point`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct PlaneDef {
    #[serde(default)]
    pub point: Vec3,
    pub normal: Spanned<Vec3>,
}

/// `icosahedron = { center, scale }` (and the other regular polyhedra).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct PolyhedronDef {
    #[serde(default)]
    pub center: Vec3,
    pub scale: Spanned<f64>,
}

/// `mesh = { file = "models/bunny.obj" }`, or an inline mesh
/// `mesh = { points = [[x, y, z], ...], faces = [[0, 1, 2], ...] }` (faces
/// counter-clockwise seen from outside, three or more points each).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct MeshDef {
    pub file: Option<Spanned<String>>,
    /// Build the compact layout (less memory, somewhat slower rays).
    pub compact: Option<bool>,
    /// Shade smoothly with normals averaged from the faces, where none are given.
    pub smooth: Option<bool>,
    pub points: Option<Vec<Spanned<Vec3>>>,
    pub faces: Option<Vec<Spanned<Vec<Spanned<i64>>>>>,
    /// Inline meshes: texture coordinates `[u, v]`, one per point.
    pub uvs: Option<Spanned<Vec<Spanned<Vec2>>>>,
}

/// One transform step: exactly one key.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct StepDef {
    pub translate: Option<Vec3>,
    pub rotate_x: Option<f64>,
    pub rotate_y: Option<f64>,
    pub rotate_z: Option<f64>,
    pub rotate: Option<Spanned<RotateDef>>,
    pub scale: Option<Spanned<ScaleDef>>,
}

/// `rotate = { axis, angle, about }`: about a line through `about` (default: the
/// solid's centre).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(crate) struct RotateDef {
    pub axis: Spanned<Vec3>,
    pub angle: f64,
    pub about: Option<Vec3>,
}

/// `scale = s` or `scale = [sx, sy, sz]`, about the solid's centre.
#[derive(Debug)]
pub(crate) struct ScaleDef(pub [f64; 3]);

/// Three numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Vec3(pub [f64; 3]);

/// A colour: `[r, g, b]` or `"#rrggbb"`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Colour(pub [f64; 3]);

/// A refractive index: a number or one of the named substances.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Ior {
    Value(f64),
    Named(String),
}

/// The largest size of a number in a scene: squares and fourth powers of coordinates
/// (a torus's quartic) must not overflow, and sums of translations must stay finite.
/// The observable universe is about 1e27 metres across.
pub(crate) const MAX_MAGNITUDE: f64 = 1e30;

/// Reads exactly three finite numbers from a sequence (TOML allows `inf` and `nan`,
/// which no point, direction, colour or scale may hold).
fn three_numbers<'de, A: SeqAccess<'de>>(seq: A) -> Result<[f64; 3], A::Error> {
    finite_numbers(seq, &"three numbers")
}

/// Reads exactly `N` finite numbers from a sequence; `what` says how many.
fn finite_numbers<'de, A: SeqAccess<'de>, const N: usize>(
    mut seq: A,
    what: &'static &'static str,
) -> Result<[f64; N], A::Error> {
    let mut out = [0.0; N];
    for (i, slot) in out.iter_mut().enumerate() {
        let x: f64 = seq
            .next_element()?
            .ok_or_else(|| de::Error::invalid_length(i, what))?;
        if !x.is_finite() {
            return Err(de::Error::invalid_value(
                de::Unexpected::Float(x),
                &"a finite number",
            ));
        }
        if x.abs() > MAX_MAGNITUDE {
            return Err(de::Error::custom(format!(
                "number {x:e} is too large: numbers in a scene are of size at most 1e30"
            )));
        }
        *slot = x;
    }
    let mut len = out.len();
    while seq.next_element::<de::IgnoredAny>()?.is_some() {
        len += 1;
    }
    if len != out.len() {
        return Err(de::Error::invalid_length(len, what));
    }
    Ok(out)
}

/// Two numbers: texture coordinates `[u, v]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Vec2(pub [f64; 2]);

impl<'de> Deserialize<'de> for Vec2 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vec2;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("two numbers [u, v]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Vec2, A::Error> {
                finite_numbers(seq, &"two numbers").map(Vec2)
            }
        }
        d.deserialize_seq(V)
    }
}

impl<'de> Deserialize<'de> for Vec3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vec3;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("three numbers [x, y, z]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Vec3, A::Error> {
                three_numbers(seq).map(Vec3)
            }
        }
        d.deserialize_seq(V)
    }
}

impl<'de> Deserialize<'de> for Colour {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Colour;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a colour: [r, g, b], \"#rrggbb\" or { rgb = [r, g, b], luminosity = k }",
                )
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Colour, A::Error> {
                three_numbers(seq).map(Colour)
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Colour, E> {
                parse_hex(s)
                    .map(Colour)
                    .ok_or_else(|| de::Error::invalid_value(de::Unexpected::Str(s), &self))
            }
            /// The original program's colour with a luminosity factor: every component
            /// multiplied by `luminosity`.
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<Colour, A::Error> {
                let mut rgb: Option<Colour> = None;
                let mut luminosity: Option<f64> = None;
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "rgb" if rgb.is_none() => rgb = Some(map.next_value()?),
                        "luminosity" if luminosity.is_none() => {
                            luminosity = Some(map.next_value()?);
                        }
                        "rgb" | "luminosity" => return Err(de::Error::duplicate_field("rgb")),
                        other => {
                            return Err(de::Error::unknown_field(other, &["rgb", "luminosity"]));
                        }
                    }
                }
                let rgb = rgb.ok_or_else(|| de::Error::missing_field("rgb"))?;
                let k = luminosity.unwrap_or(1.0);
                if !(k.is_finite() && k >= 0.0) {
                    return Err(de::Error::invalid_value(
                        de::Unexpected::Float(k),
                        &"a luminosity >= 0",
                    ));
                }
                Ok(Colour(rgb.0.map(|c| c * k)))
            }
        }
        d.deserialize_any(V)
    }
}

/// `#rrggbb` to components in `0..=1`.
fn parse_hex(s: &str) -> Option<[f64; 3]> {
    let hex = s.strip_prefix('#')?;
    if hex.len() != 6 || !hex.is_ascii() {
        return None;
    }
    let mut out = [0.0; 3];
    for (i, slot) in out.iter_mut().enumerate() {
        let byte = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).ok()?;
        *slot = f64::from(byte) / 255.0;
    }
    Some(out)
}

impl<'de> Deserialize<'de> for ScaleDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ScaleDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a scale factor or three factors [sx, sy, sz]")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScaleDef, E> {
                Ok(ScaleDef([v; 3]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScaleDef, E> {
                // Scene-sized integers are exact in f64.
                Ok(ScaleDef([v as f64; 3]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<ScaleDef, A::Error> {
                three_numbers(seq).map(ScaleDef)
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for Ior {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Ior;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a refractive index: a number or a name such as \"glass\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Ior, E> {
                Ok(Ior::Value(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Ior, E> {
                Ok(Ior::Value(v as f64))
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Ior, E> {
                Ok(Ior::Named(s.to_owned()))
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_colours() {
        assert_eq!(parse_hex("#ff0080"), Some([1.0, 0.0, 128.0 / 255.0]));
        assert_eq!(parse_hex("ff0080"), None);
        assert_eq!(parse_hex("#ff00"), None);
        assert_eq!(parse_hex("#gg0000"), None);
    }
}
