//! Image files decoded for textures and skies: PNG, JPEG or OpenEXR (by the `image`
//! crate), turned into linear texels. 8- and 16-bit images are read as sRGB and the
//! sRGB curve is undone; floating-point ones (EXR) are linear already; a sky's
//! `encoding` may say otherwise ([`Encoding`]). Used by scene-file textures, the
//! `[sky]` image and the `map_Kd` images of OBJ material libraries. Each file is
//! decoded once per scene however many materials name it ([`Images`]), and within
//! limits: at most [`MAX_IMAGE_SIDE`] pixels a side and [`MAX_IMAGE_PIXELS`] pixels
//! in all, checked from the file's header before its pixels are decoded.

use rt_optics::texture::Texels;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The most pixels a side of a texture image may have.
pub const MAX_IMAGE_SIDE: u32 = 16_384;
/// The most pixels a texture image may have (64 megapixels: 768 MiB as linear
/// texels).
pub const MAX_IMAGE_PIXELS: u64 = 64 << 20;

/// Why an image cannot be used.
pub(crate) enum ImageError {
    /// It could not be read (missing, a folder, unreadable): the message.
    Io(String),
    /// It was read but is not a usable image: the message.
    Invalid(String),
}

/// How the values stored in an image file relate to light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Encoding {
    /// sRGB-encoded (IEC 61966-2-1): the curve is undone to get linear values.
    Srgb,
    /// Linear already: the values are used as they are (8- and 16-bit ones scaled to
    /// `0..=1`).
    Linear,
}

/// The image at `path` as linear texels (naming the file as `shown` in errors), its
/// encoding told by its kind: sRGB for 8- and 16-bit images, linear for
/// floating-point ones.
pub(crate) fn decode(path: &Path, shown: &str) -> Result<Texels, ImageError> {
    decode_as(path, shown, None)
}

/// The sRGB transfer function, inverted (IEC 61966-2-1): an encoded value in
/// `0..=1` to linear light. Values past 1 (a float image said to be sRGB) follow the
/// same formula.
fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The image at `path` as linear texels, read as `encoding` says, or by its kind
/// (see [`decode`]) where it says nothing.
pub(crate) fn decode_as(
    path: &Path,
    shown: &str,
    encoding: Option<Encoding>,
) -> Result<Texels, ImageError> {
    let io = |e: std::io::Error| ImageError::Io(format!("cannot read image `{shown}`: {e}"));
    if std::fs::metadata(path).map_err(io)?.is_dir() {
        return Err(ImageError::Io(format!(
            "cannot read image `{shown}`: it is a folder"
        )));
    }
    let invalid =
        |e: image::ImageError| ImageError::Invalid(format!("cannot read image `{shown}`: {e}"));
    let mut reader = image::ImageReader::open(path)
        .map_err(io)?
        .with_guessed_format()
        .map_err(io)?;
    let (w, h) = reader.into_dimensions().map_err(invalid)?;
    if w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE || u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
        return Err(ImageError::Invalid(format!(
            "image `{shown}` is {w} x {h} pixels, larger than a texture may be \
             ({MAX_IMAGE_SIDE} a side, {} megapixels in all)",
            MAX_IMAGE_PIXELS >> 20
        )));
    }
    reader = image::ImageReader::open(path)
        .map_err(io)?
        .with_guessed_format()
        .map_err(io)?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    // The largest decoded form is RGBA in `f32`, 16 bytes a pixel (an EXR's).
    limits.max_alloc = Some(MAX_IMAGE_PIXELS * 16);
    reader.limits(limits);
    let img = reader.decode().map_err(invalid)?;
    let float = matches!(
        img.color(),
        image::ColorType::Rgb32F | image::ColorType::Rgba32F
    );
    let encoding = encoding.unwrap_or(if float {
        Encoding::Linear
    } else {
        Encoding::Srgb
    });
    let (w, h) = (img.width(), img.height());
    let data: Vec<[f32; 3]> = if matches!(
        img.color(),
        image::ColorType::L8
            | image::ColorType::La8
            | image::ColorType::Rgb8
            | image::ColorType::Rgba8
    ) {
        // Eight bits: each of the 256 values converted once.
        let table: [f32; 256] = std::array::from_fn(|c| {
            let v = c as f32 / 255.0;
            match encoding {
                Encoding::Srgb => srgb_to_linear(v),
                Encoding::Linear => v,
            }
        });
        let rgb = img.to_rgb8();
        rgb.pixels()
            .map(|p| p.0.map(|c| table[usize::from(c)]))
            .collect()
    } else {
        let rgb = img.to_rgb32f();
        rgb.pixels()
            .map(|p| {
                p.0.map(|v| {
                    // A float file may hold negative or non-finite values; light is
                    // neither.
                    let v = if v.is_finite() { v.max(0.0) } else { 0.0 };
                    match encoding {
                        Encoding::Srgb => srgb_to_linear(v),
                        Encoding::Linear => v,
                    }
                })
            })
            .collect()
    };
    Texels::new(w, h, data).ok_or_else(|| ImageError::Invalid(format!("image `{shown}` is empty")))
}

/// The images a scene has decoded, by path (and encoding): a file named by 2,000
/// materials is decoded once.
#[derive(Default)]
pub(crate) struct Images {
    decoded: HashMap<(PathBuf, Option<Encoding>), Texels>,
}

impl Images {
    /// The texels of the image at `path` read as `encoding` says ([`decode_as`]),
    /// decoded on first use.
    pub(crate) fn get_as(
        &mut self,
        path: &Path,
        shown: &str,
        encoding: Option<Encoding>,
    ) -> Result<Texels, ImageError> {
        let key = (path.to_path_buf(), encoding);
        if let Some(texels) = self.decoded.get(&key) {
            return Ok(texels.clone());
        }
        let texels = decode_as(path, shown, encoding)?;
        self.decoded.insert(key, texels.clone());
        Ok(texels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_image_named_by_two_thousand_materials_is_decoded_once() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let path = dir.path().join("tile.png");
        image::RgbImage::from_pixel(4, 2, image::Rgb([255, 128, 0]))
            .save(&path)
            .expect("writes a PNG");
        let mut images = Images::default();
        let first = images
            .get_as(&path, "tile.png", None)
            .ok()
            .expect("decodes");
        // Gone from the disk, it is still there for every later material.
        std::fs::remove_file(&path).expect("removes");
        for _ in 0..2_000 {
            let again = images
                .get_as(&path, "tile.png", None)
                .ok()
                .expect("from the cache");
            assert!(again == first);
        }
        assert_eq!(images.decoded.len(), 1);
        assert!(matches!(decode(&path, "tile.png"), Err(ImageError::Io(_))));
    }
}
