//! Helpers for the end-to-end tests: find the repository's files, render scenes at
//! small sizes, and turn images into reviewable, stable snapshot text.

pub mod fuzz;

use rt_optics::{Film, ImageSettings, ToneMap};
use rt_scene::LoadedScene;
use std::path::{Path, PathBuf};

/// The repository's root folder.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests crate lives one folder below the root")
        .to_path_buf()
}

/// Loads `scenes/NAME.toml`, panicking with the diagnostic if it is invalid.
pub fn load_scene(name: &str) -> LoadedScene {
    let path = repo_root().join("scenes").join(format!("{name}.toml"));
    rt_scene::load(&path).unwrap_or_else(|e| panic!("{}", e.one_line()))
}

/// Renders a loaded scene at `width` x `height` with `aa` x `aa` samples a pixel,
/// by the scene's image formation rules (`[image] compat`), on the calling thread.
pub fn render(loaded: &LoadedScene, width: u32, height: u32, aa: u32) -> Film {
    let image = ImageSettings::new(width, height, aa).with_compat(loaded.image.compat);
    loaded.renderer(image).render()
}

/// The 64-bit FNV-1a hash of some bytes: a stable fingerprint for snapshots.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A text picture of an 8-bit RGB image for snapshots a person can review: one
/// character per cell of `cols` x `rows`, by the mean luminance of the cell.
pub fn ascii_art(rgb8: &[u8], width: u32, height: u32, cols: u32, rows: u32) -> String {
    const RAMP: &[u8] = b" .:-=+*#%@";
    let mut out = String::new();
    for row in 0..rows {
        for col in 0..cols {
            let (x0, x1) = (
                col * width / cols,
                ((col + 1) * width / cols).max(col * width / cols + 1),
            );
            let (y0, y1) = (
                row * height / rows,
                ((row + 1) * height / rows).max(row * height / rows + 1),
            );
            let mut sum = 0.0;
            let mut n = 0.0;
            for y in y0..y1.min(height) {
                for x in x0..x1.min(width) {
                    let i = 3 * (y * width + x) as usize;
                    let [r, g, b] = [rgb8[i], rgb8[i + 1], rgb8[i + 2]].map(f64::from);
                    sum += 0.2126 * r + 0.7152 * g + 0.0722 * b;
                    n += 1.0;
                }
            }
            let level = if n > 0.0 { sum / n / 255.0 } else { 0.0 };
            let idx = ((level * (RAMP.len() - 1) as f64).round() as usize).min(RAMP.len() - 1);
            out.push(char::from(RAMP[idx]));
        }
        out.push('\n');
    }
    out
}

/// The snapshot text of a rendered film: size, hash of the tone-mapped bytes and a
/// text picture.
pub fn image_snapshot(film: &Film, tonemap: &ToneMap) -> String {
    let bytes = tonemap.to_rgb8(film);
    format!(
        "{}x{} fnv1a {:016x}\n{}",
        film.width(),
        film.height(),
        fnv1a(&bytes),
        ascii_art(&bytes, film.width(), film.height(), 48, 24)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_reference_values() {
        // Published test vectors of FNV-1a 64.
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn ascii_art_shows_bright_and_dark() {
        let img = [0, 0, 0, 255, 255, 255];
        assert_eq!(ascii_art(&img, 2, 1, 2, 1), " @\n");
    }
}
