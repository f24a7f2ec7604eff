//! Image files decoded for textures: PNG or JPEG (by the `image` crate), read as
//! sRGB and converted to linear texels. Used by scene-file textures and by the
//! `map_Kd` images of OBJ material libraries.

use rt_optics::texture::Texels;
use std::path::Path;

/// The image at `path` as linear texels, or a message saying why it cannot be read
/// (naming the file as `shown`).
pub(crate) fn decode(path: &Path, shown: &str) -> Result<Texels, String> {
    let img = image::open(path).map_err(|e| format!("cannot read image `{shown}`: {e}"))?;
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
    Texels::new(w, h, data).ok_or_else(|| format!("image `{shown}` is empty"))
}
