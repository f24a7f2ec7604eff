//! Image files decoded for textures: PNG or JPEG (by the `image` crate), read as
//! sRGB and converted to linear texels. Used by scene-file textures and by the
//! `map_Kd` images of OBJ material libraries. Each file is decoded once per scene
//! however many materials name it ([`Images`]), and within limits: at most
//! [`MAX_IMAGE_SIDE`] pixels a side and [`MAX_IMAGE_PIXELS`] pixels in all, checked
//! from the file's header before its pixels are decoded.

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

/// The image at `path` as linear texels (naming the file as `shown` in errors).
pub(crate) fn decode(path: &Path, shown: &str) -> Result<Texels, ImageError> {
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
    limits.max_alloc = Some(MAX_IMAGE_PIXELS * 8);
    reader.limits(limits);
    let img = reader.decode().map_err(invalid)?;
    let rgb = img.to_rgb8();
    let (w, h) = rgb.dimensions();
    // The sRGB transfer function, inverted (IEC 61966-2-1).
    let linear = |c: u8| {
        let v = f32::from(c) / 255.0;
        if v <= 0.040_45 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    let data: Vec<[f32; 3]> = rgb.pixels().map(|p| p.0.map(linear)).collect();
    Texels::new(w, h, data).ok_or_else(|| ImageError::Invalid(format!("image `{shown}` is empty")))
}

/// The images a scene has decoded, by path: a file named by 2,000 materials is
/// decoded once.
#[derive(Default)]
pub(crate) struct Images {
    decoded: HashMap<PathBuf, Texels>,
}

impl Images {
    /// The texels of the image at `path`, decoded on first use.
    pub(crate) fn get(&mut self, path: &Path, shown: &str) -> Result<Texels, ImageError> {
        if let Some(texels) = self.decoded.get(path) {
            return Ok(texels.clone());
        }
        let texels = decode(path, shown)?;
        self.decoded.insert(path.to_path_buf(), texels.clone());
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
        let first = images.get(&path, "tile.png").ok().expect("decodes");
        // Gone from the disk, it is still there for every later material.
        std::fs::remove_file(&path).expect("removes");
        for _ in 0..2_000 {
            let again = images.get(&path, "tile.png").ok().expect("from the cache");
            assert!(again == first);
        }
        assert_eq!(images.decoded.len(), 1);
        assert!(matches!(decode(&path, "tile.png"), Err(ImageError::Io(_))));
    }
}
