//! OpenEXR output, and the parts that `rt merge` puts together.
//!
//! Every EXR rt writes is linear f32 RGB (channels `R`, `G`, `B`), lossless (ZIP),
//! with the passes asked for beside them (`albedo.R/G/B`, `N.X/Y/Z`, `Z`, `id`: the
//! names compositors read). Its display window is the whole image; its data window
//! the pixels it holds, so a tile or a region says where it sits in OpenEXR's own
//! way and any EXR tool can place it. One text attribute, `rtImage`, records what
//! the image is: the scene file's hash, the frame, the settings that change pixels,
//! the tone map a merge applies, and for a tile its number ([`ImageInfo`]). A single
//! attribute, because the `exr` crate writes custom attributes in hash-map order,
//! and the bytes of a file must not depend on a process's hash seed.

use crate::write::EncodeError;
use exr::prelude::*;
use rt_optics::{Compat, Film, PassPixel, ToneMap};
use std::io::{Seek, Write};
use std::result::Result;

/// A pass: a layer of an EXR beside the colour ([`rt_optics::passes`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Pass {
    /// First-hit albedo: channels `albedo.R`, `albedo.G`, `albedo.B`.
    Albedo,
    /// First-hit shading normal in world space: `N.X`, `N.Y`, `N.Z`.
    Normal,
    /// Camera distance to the first hit: `Z` (`+inf` where nothing is hit).
    Depth,
    /// 1 + the number of the solid hit first, 0 for none: `id` (32-bit unsigned).
    Id,
}

impl Pass {
    /// Every pass, in the order records list them.
    pub const ALL: [Pass; 4] = [Pass::Albedo, Pass::Normal, Pass::Depth, Pass::Id];

    /// Its name in records and on `rt`'s command line.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Albedo => "albedo",
            Pass::Normal => "normal",
            Pass::Depth => "depth",
            Pass::Id => "id",
        }
    }
}

/// The name of the attribute that holds an [`ImageInfo`].
pub const INFO_ATTRIBUTE: &str = "rtImage";

/// The first line of an [`ImageInfo`]'s text: the format and its version.
const INFO_MAGIC: &str = "rt-image 1";

/// What an image is, as recorded in its EXR files: two parts belong to one image if
/// everything but [`ImageInfo::scene_name`], [`ImageInfo::sample_peak`] and
/// [`ImageInfo::tile`] agrees ([`ImageInfo::differs_from`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ImageInfo {
    /// The whole image's width in pixels.
    pub width: u32,
    /// The whole image's height in pixels.
    pub height: u32,
    /// The scene file as it was named on the command line (for messages only: the
    /// same file may sit at different paths on different machines).
    pub scene_name: String,
    /// FNV-1a (64-bit) of the scene file's bytes. Meshes and textures it reads are
    /// not hashed.
    pub scene_hash: u64,
    /// The frame rendered.
    pub frame: u32,
    /// Supersampling: `aa` x `aa` samples a pixel.
    pub aa: u32,
    /// Adaptive supersampling's contrast, if on.
    pub adaptive: Option<f64>,
    /// Whose rules formed the image.
    pub compat: Compat,
    /// The tone map that turns the linear image into a PNG.
    pub tonemap: ToneMap,
    /// The passes the file holds beside the colour, sorted.
    pub passes: Vec<Pass>,
    /// The part's [`Film::sample_peak`] (under the original's rules).
    pub sample_peak: Option<f32>,
    /// `(K, N)` for tile K of N (`rt render --tile`).
    pub tile: Option<(u32, u32)>,
}

/// FNV-1a, 64 bits (Fowler, Noll and Vo; the parameters of
/// <http://www.isthe.com/chongo/tech/comp/fnv/>): a fingerprint of a scene file.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// `name` with anything but printable ASCII escaped, at most 200 characters.
fn printable(name: &str) -> String {
    let escaped: String = name.escape_default().collect();
    if escaped.len() <= 200 {
        escaped
    } else {
        format!("{}...", &escaped[..197])
    }
}

impl ImageInfo {
    /// The record as text: one `key value` line each.
    pub fn to_text(&self) -> String {
        let mut lines = vec![INFO_MAGIC.to_owned()];
        lines.push(format!("scene-name {}", printable(&self.scene_name)));
        lines.extend(self.identity());
        if let Some(peak) = self.sample_peak {
            lines.push(format!("sample-peak {:#010x}", peak.to_bits()));
        }
        if let Some((k, n)) = self.tile {
            lines.push(format!("tile {k}/{n}"));
        }
        lines.join("\n")
    }

    /// The lines every part of one image shares.
    fn identity(&self) -> Vec<String> {
        let adaptive = self.adaptive.map_or_else(
            || "off".to_owned(),
            |c| format!("{c} {:#018x}", c.to_bits()),
        );
        let compat = match self.compat {
            Compat::Rt => "rt",
            Compat::Original => "original",
        };
        let tonemap = match self.tonemap {
            ToneMap::Normalize => "normalize".to_owned(),
            ToneMap::OriginalNormalize => "original-normalize".to_owned(),
            ToneMap::Srgb { exposure } => format!("srgb {exposure} {:#018x}", exposure.to_bits()),
            ToneMap::Filmic { exposure } => {
                format!("filmic {exposure} {:#018x}", exposure.to_bits())
            }
        };
        let passes: Vec<_> = self.passes.iter().map(|&p| p.name()).collect();
        vec![
            format!("scene-fnv1a64 {:016x}", self.scene_hash),
            format!("frame {}", self.frame),
            format!("size {}x{}", self.width, self.height),
            format!("aa {}", self.aa),
            format!("adaptive {adaptive}"),
            format!("compat {compat}"),
            format!("tonemap {tonemap}"),
            format!(
                "passes {}",
                if passes.is_empty() {
                    "none".to_owned()
                } else {
                    passes.join(",")
                }
            ),
        ]
    }

    /// What makes `other` a part of another image, if anything: the first line of
    /// the record that differs, as `(this, that)`.
    pub fn differs_from(&self, other: &ImageInfo) -> Option<(String, String)> {
        self.identity()
            .into_iter()
            .zip(other.identity())
            .find(|(a, b)| a != b)
    }

    /// Reads the record back from [`ImageInfo::to_text`]'s form.
    pub fn from_text(text: &str) -> Result<Self, String> {
        let mut lines = text.lines();
        if lines.next() != Some(INFO_MAGIC) {
            return Err(format!(
                "its rtImage record does not start with `{INFO_MAGIC}`"
            ));
        }
        let mut fields = std::collections::BTreeMap::new();
        for line in lines {
            let (key, value) = line.split_once(' ').unwrap_or((line, ""));
            fields.insert(key, value);
        }
        let field = |key: &str| {
            fields
                .get(key)
                .copied()
                .ok_or_else(|| format!("its rtImage record has no `{key}`"))
        };
        let bad = |key: &str, value: &str| format!("its rtImage record has a bad `{key} {value}`");
        let number = |key: &str| -> Result<u32, String> {
            let value = field(key)?;
            value.parse().map_err(|_| bad(key, value))
        };
        let bits = |key: &str, value: &str| -> Result<u64, String> {
            let hex = value.rsplit(' ').next().unwrap_or("");
            u64::from_str_radix(hex.trim_start_matches("0x"), 16).map_err(|_| bad(key, value))
        };
        let size = field("size")?;
        let (width, height) = size
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
            .ok_or_else(|| bad("size", size))?;
        let hash = field("scene-fnv1a64")?;
        let scene_hash = u64::from_str_radix(hash, 16).map_err(|_| bad("scene-fnv1a64", hash))?;
        let adaptive = match field("adaptive")? {
            "off" => None,
            value => Some(f64::from_bits(bits("adaptive", value)?)),
        };
        let compat = match field("compat")? {
            "rt" => Compat::Rt,
            "original" => Compat::Original,
            value => return Err(bad("compat", value)),
        };
        let tonemap = match field("tonemap")? {
            "normalize" => ToneMap::Normalize,
            "original-normalize" => ToneMap::OriginalNormalize,
            value if value.starts_with("filmic ") => ToneMap::Filmic {
                exposure: f64::from_bits(bits("tonemap", value)?),
            },
            value if value.starts_with("srgb ") => ToneMap::Srgb {
                exposure: f64::from_bits(bits("tonemap", value)?),
            },
            value => return Err(bad("tonemap", value)),
        };
        let passes = match field("passes")? {
            "none" => Vec::new(),
            value => value
                .split(',')
                .map(|name| {
                    [Pass::Albedo, Pass::Normal, Pass::Depth, Pass::Id]
                        .into_iter()
                        .find(|&p| p.name() == name)
                        .ok_or_else(|| bad("passes", value))
                })
                .collect::<Result<_, _>>()?,
        };
        let sample_peak = match fields.get("sample-peak") {
            None => None,
            Some(value) => Some(f32::from_bits(
                u32::try_from(bits("sample-peak", value)?)
                    .map_err(|_| bad("sample-peak", value))?,
            )),
        };
        let tile = match fields.get("tile") {
            None => None,
            Some(value) => Some(
                value
                    .split_once('/')
                    .and_then(|(k, n)| Some((k.parse().ok()?, n.parse().ok()?)))
                    .filter(|&(k, n): &(u32, u32)| k < n)
                    .ok_or_else(|| bad("tile", value))?,
            ),
        };
        Ok(Self {
            width,
            height,
            scene_name: field("scene-name")?.to_owned(),
            scene_hash,
            frame: number("frame")?,
            aa: number("aa")?,
            adaptive,
            compat,
            tonemap,
            passes,
            sample_peak,
            tile,
        })
    }
}

/// The pixels of an EXR file: a part of the image `info` describes, at `(x0, y0)`.
pub struct Part<'a> {
    /// What the image is (`None`: a bare EXR of the colour, the film's size, with no
    /// record).
    pub info: Option<&'a ImageInfo>,
    /// The part's left column in the image.
    pub x0: u32,
    /// The part's top row in the image.
    pub y0: u32,
    /// The colour, the part's size.
    pub film: &'a Film,
    /// The passes, one a pixel (empty unless `info.passes` names some).
    pub passes: &'a [PassPixel],
}

/// Writes `part` as an EXR file.
pub(crate) fn encode<W: Write + Seek>(part: &Part<'_>, out: &mut W) -> Result<(), EncodeError> {
    let film = part.film;
    let (w, h) = (film.width() as usize, film.height() as usize);
    let colour = |c: usize| FlatSamples::F32(film.pixels().iter().map(|p| p[c]).collect());
    let mut list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    list.push(AnyChannel::new("R", colour(0)));
    list.push(AnyChannel::new("G", colour(1)));
    list.push(AnyChannel::new("B", colour(2)));
    let passes = part.passes;
    let of = |f: fn(&PassPixel) -> f32| FlatSamples::F32(passes.iter().map(f).collect());
    for pass in part.info.map_or(&[][..], |info| &info.passes) {
        match pass {
            Pass::Albedo => {
                list.push(AnyChannel::new("albedo.R", of(|p| p.albedo[0])));
                list.push(AnyChannel::new("albedo.G", of(|p| p.albedo[1])));
                list.push(AnyChannel::new("albedo.B", of(|p| p.albedo[2])));
            }
            Pass::Normal => {
                list.push(AnyChannel::new("N.X", of(|p| p.normal[0])));
                list.push(AnyChannel::new("N.Y", of(|p| p.normal[1])));
                list.push(AnyChannel::new("N.Z", of(|p| p.normal[2])));
            }
            Pass::Depth => list.push(AnyChannel::new("Z", of(|p| p.depth))),
            Pass::Id => list.push(AnyChannel::new(
                "id",
                FlatSamples::U32(passes.iter().map(|p| p.id).collect()),
            )),
        }
    }
    let mut attributes = LayerAttributes::named("rgb");
    attributes.layer_position = Vec2(position(part.x0)?, position(part.y0)?);
    attributes.software_name = Some(Text::from(concat!("rt ", env!("CARGO_PKG_VERSION"))));
    let whole = match part.info {
        Some(info) => {
            let text = Text::new_or_none(info.to_text())
                .ok_or_else(|| EncodeError::Other("the image record is not plain text".into()))?;
            attributes
                .other
                .insert(Text::from(INFO_ATTRIBUTE), AttributeValue::Text(text));
            (info.width as usize, info.height as usize)
        }
        None => (w, h),
    };
    let layer = Layer::new(
        (w, h),
        attributes,
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list),
    );
    let whole = IntegerBounds::from_dimensions(whole);
    Ok(Image::new(ImageAttributes::new(whole), layer)
        .write()
        .non_parallel()
        .to_buffered(out)?)
}

fn position(v: u32) -> Result<i32, EncodeError> {
    i32::try_from(v).map_err(|_| EncodeError::Other(format!("position {v} is past EXR's range")))
}

/// An EXR file written by rt, as its header describes it.
#[derive(Clone, Debug)]
pub struct PartFile {
    /// Where it is.
    pub path: std::path::PathBuf,
    /// Its record.
    pub info: ImageInfo,
    /// Its data window: left column, top row, width and height in the image.
    pub x0: u32,
    /// See `x0`.
    pub y0: u32,
    /// See `x0`.
    pub width: u32,
    /// See `x0`.
    pub height: u32,
}

impl PartFile {
    /// The number of pixels it holds.
    pub(crate) fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// Why a part cannot be used: it cannot be read, or it is not one of ours.
#[derive(Debug, thiserror::Error)]
#[error("`{path}`: {message}")]
pub struct PartError {
    /// The file.
    pub path: String,
    /// What is wrong with it.
    pub message: String,
}

impl PartError {
    fn new(path: &std::path::Path, message: impl Into<String>) -> Self {
        Self {
            path: path.display().to_string(),
            message: message.into(),
        }
    }
}

/// Reads the header of the EXR file at `path` (not its pixels) and checks that it is
/// an image written by rt whose data window lies inside the image its record names.
pub fn read_header(path: &std::path::Path) -> Result<PartFile, PartError> {
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| PartError::new(path, format!("cannot read it as an EXR file: {e}")))?;
    let [header] = meta.headers.as_slice() else {
        return Err(PartError::new(
            path,
            format!(
                "it has {} parts; rt writes EXR files of one",
                meta.headers.len()
            ),
        ));
    };
    if header.deep {
        return Err(PartError::new(
            path,
            "it holds deep data, which rt does not write",
        ));
    }
    let Some(AttributeValue::Text(text)) =
        header.own_attributes.other.get(&Text::from(INFO_ATTRIBUTE))
    else {
        return Err(PartError::new(
            path,
            "it was not written by rt: it has no rtImage record of what it shows",
        ));
    };
    let info = ImageInfo::from_text(&text.to_string()).map_err(|e| PartError::new(path, e))?;
    if u64::from(info.width) * u64::from(info.height) > crate::MAX_FILM_PIXELS {
        return Err(PartError::new(
            path,
            format!(
                "it is a part of a {}x{} image, more than the {} pixels (16384 x 16384) one image may hold",
                info.width,
                info.height,
                crate::MAX_FILM_PIXELS
            ),
        ));
    }
    let display = header.shared_attributes.display_window;
    if display.position != Vec2(0, 0)
        || display.size != Vec2(info.width as usize, info.height as usize)
    {
        return Err(PartError::new(
            path,
            format!(
                "its display window ({}x{} at {}, {}) is not the {}x{} image its record names",
                display.size.0,
                display.size.1,
                display.position.0,
                display.position.1,
                info.width,
                info.height
            ),
        ));
    }
    let position = header.own_attributes.layer_position;
    let size = header.layer_size;
    let inside = position.0 >= 0
        && position.1 >= 0
        && size.0 >= 1
        && size.1 >= 1
        && position.0 as u64 + size.0 as u64 <= u64::from(info.width)
        && position.1 as u64 + size.1 as u64 <= u64::from(info.height);
    if !inside {
        return Err(PartError::new(
            path,
            format!(
                "its data window ({}x{} at {}, {}) does not lie inside the {}x{} image",
                size.0, size.1, position.0, position.1, info.width, info.height
            ),
        ));
    }
    Ok(PartFile {
        path: path.to_owned(),
        x0: position.0 as u32,
        y0: position.1 as u32,
        width: size.0 as u32,
        height: size.1 as u32,
        info,
    })
}

/// The names of the channels an image with `passes` has, and whether each is f32
/// (else u32).
fn channel_names(passes: &[Pass]) -> Vec<(&'static str, bool)> {
    let mut names = vec![("R", true), ("G", true), ("B", true)];
    for pass in passes {
        match pass {
            Pass::Albedo => {
                names.extend([("albedo.R", true), ("albedo.G", true), ("albedo.B", true)])
            }
            Pass::Normal => names.extend([("N.X", true), ("N.Y", true), ("N.Z", true)]),
            Pass::Depth => names.push(("Z", true)),
            Pass::Id => names.push(("id", false)),
        }
    }
    names
}

/// Decodes the pixels of `part` (whose header [`read_header`] checked): its colour
/// and its passes (empty if it has none), row-major. A file cut short or damaged
/// is an error here.
pub fn read_pixels(part: &PartFile) -> Result<(Vec<[f32; 3]>, Vec<PassPixel>), PartError> {
    let path = part.path.as_path();
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| PartError::new(path, format!("cannot decode its pixels: {e}")))?;
    let layer = image.layer_data;
    let n = part.len();
    if layer.size != Vec2(part.width as usize, part.height as usize) {
        return Err(PartError::new(
            path,
            "its pixels are not the size its header says",
        ));
    }
    let mut f32s: std::collections::HashMap<&str, &[f32]> = Default::default();
    let mut u32s: std::collections::HashMap<&str, &[u32]> = Default::default();
    for (name, is_f32) in channel_names(&part.info.passes) {
        let channel = layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.eq(name))
            .ok_or_else(|| PartError::new(path, format!("it has no channel `{name}`")))?;
        let ok = match (&channel.sample_data, is_f32) {
            (FlatSamples::F32(v), true) if v.len() == n => f32s.insert(name, v).is_none(),
            (FlatSamples::U32(v), false) if v.len() == n => u32s.insert(name, v).is_none(),
            _ => false,
        };
        if !ok {
            return Err(PartError::new(
                path,
                format!(
                    "its channel `{name}` is not {} samples of {}",
                    n,
                    if is_f32 { "f32" } else { "u32" }
                ),
            ));
        }
    }
    let colour = (0..n)
        .map(|i| [f32s["R"][i], f32s["G"][i], f32s["B"][i]])
        .collect();
    if part.info.passes.is_empty() {
        return Ok((colour, Vec::new()));
    }
    let get = |name: &str, i: usize, default: f32| f32s.get(name).map_or(default, |v| v[i]);
    let passes = (0..n)
        .map(|i| PassPixel {
            albedo: [
                get("albedo.R", i, 0.0),
                get("albedo.G", i, 0.0),
                get("albedo.B", i, 0.0),
            ],
            normal: [get("N.X", i, 0.0), get("N.Y", i, 0.0), get("N.Z", i, 0.0)],
            depth: get("Z", i, f32::INFINITY),
            id: u32s.get("id").map_or(rt_optics::NO_SOLID_ID, |v| v[i]),
        })
        .collect();
    Ok((colour, passes))
}
