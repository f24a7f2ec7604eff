//! The PNG writer: every compression level gives the film's tone-mapped bytes back
//! when decoded, and the same file at any thread count.

use rt_optics::ToneMap;
use rt_render::{OutputFormat, PngCompression, write_image};

#[path = "common/films.rs"]
mod films;

#[test]
fn every_level_decodes_to_the_tone_mapped_bytes_and_threads_change_no_byte() {
    let dir = tempfile::tempdir().unwrap();
    for (w, h) in [(1, 1), (7, 3), (300, 500), (2000, 40), (40, 2000)] {
        let film = films::gradients(w, h);
        for tonemap in [ToneMap::Srgb { exposure: 1.0 }, ToneMap::Normalize] {
            let mapping = tonemap.mapping(&film);
            let mut expected = vec![0u8; 3 * (w * h) as usize];
            for (y, row) in expected.chunks_mut(3 * w as usize).enumerate() {
                mapping.row(&film, y as u32, row);
            }
            for compression in [
                PngCompression::Fast,
                PngCompression::Balanced,
                PngCompression::High,
            ] {
                let mut files = Vec::new();
                for threads in [1, 2, 3] {
                    let path = dir.path().join(format!("{w}x{h}-{threads}.png"));
                    write_image(
                        &film,
                        &tonemap,
                        OutputFormat::Png,
                        compression,
                        threads,
                        &path,
                    )
                    .unwrap();
                    files.push(std::fs::read(&path).unwrap());
                }
                assert!(
                    files.iter().all(|f| f == &files[0]),
                    "{w}x{h} {compression:?}"
                );
                let decoded = image::load_from_memory(&files[0]).unwrap().to_rgb8();
                assert_eq!((decoded.width(), decoded.height()), (w, h));
                assert!(
                    decoded.as_raw() == &expected,
                    "{w}x{h} {compression:?} {tonemap:?}"
                );
            }
        }
    }
}
