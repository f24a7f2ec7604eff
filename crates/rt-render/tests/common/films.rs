//! Films for the PNG writer's test and benchmark (included by `#[path]` in both).

use rt_optics::Film;

/// Smooth gradients with noise in every fifth row (so that the filters differ from
/// row to row), values above 1 and exact zeros.
pub(crate) fn gradients(width: u32, height: u32) -> Film {
    let mut film = Film::new(width, height);
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for (i, p) in film.pixels_mut().iter_mut().enumerate() {
        let (x, y) = ((i as u32 % width) as f32, (i as u32 / width) as f32);
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let noise = if y as u32 % 5 == 3 {
            (state % 1000) as f32 / 1000.0
        } else {
            0.0
        };
        *p = [x / width as f32 * 1.3, y / height as f32, noise];
    }
    film
}
