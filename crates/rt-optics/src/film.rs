//! The film: a linear RGB `f32` image, and the tiles it is rendered in.

/// A rectangle of pixels, the unit of parallel work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Tile {
    /// The number of pixels.
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// True if the tile has no pixels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A linear RGB image, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    width: u32,
    height: u32,
    pixels: Vec<[f32; 3]>,
    /// The largest component of any sample the pixels were averaged from, where the
    /// renderer recorded it (see [`Film::sample_peak`]).
    sample_peak: Option<f32>,
}

impl Film {
    /// A black film.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![[0.0; 3]; width as usize * height as usize],
            sample_peak: None,
        }
    }

    /// A black film, or the error of allocating its pixels (12 bytes each) where the
    /// system refuses that much memory: what a front end calls for an image size a
    /// user asked for, so that too large a one is an error and not an abort.
    pub fn try_new(width: u32, height: u32) -> Result<Self, std::collections::TryReserveError> {
        let n = width as usize * height as usize;
        let mut pixels = Vec::new();
        pixels.try_reserve_exact(n)?;
        pixels.resize(n, [0.0; 3]);
        Ok(Self {
            width,
            height,
            pixels,
            sample_peak: None,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// All pixels, row-major.
    pub fn pixels(&self) -> &[[f32; 3]] {
        &self.pixels
    }

    /// All pixels, row-major, to write.
    pub fn pixels_mut(&mut self) -> &mut [[f32; 3]] {
        &mut self.pixels
    }

    /// The film's rows cut into bands of `rows` rows (the last may be shorter), each
    /// with the tile it covers, for rendering in place in parallel.
    pub fn bands_mut(&mut self, rows: u32) -> impl Iterator<Item = (Tile, &mut [[f32; 3]])> {
        let (width, height) = (self.width, self.height);
        let rows = rows.max(1);
        self.pixels
            .chunks_mut((width as usize * rows as usize).max(1))
            .zip((0..height).step_by(rows as usize))
            .map(move |(pixels, y)| {
                let tile = Tile {
                    x: 0,
                    y,
                    width,
                    height: rows.min(height - y),
                };
                (tile, pixels)
            })
    }

    /// The pixel at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// The image cut into tiles of at most `size` x `size`, row by row.
    pub fn tiles(&self, size: u32) -> Vec<Tile> {
        let size = size.max(1);
        let mut tiles = Vec::new();
        for y in (0..self.height).step_by(size as usize) {
            for x in (0..self.width).step_by(size as usize) {
                tiles.push(Tile {
                    x,
                    y,
                    width: size.min(self.width - x),
                    height: size.min(self.height - y),
                });
            }
        }
        tiles
    }

    /// Copies a tile's pixels (row-major within the tile) into place.
    ///
    /// # Panics
    /// If the tile does not lie inside the film or `pixels` is not its size.
    pub fn put_tile(&mut self, tile: Tile, pixels: &[[f32; 3]]) {
        assert!(tile.x + tile.width <= self.width && tile.y + tile.height <= self.height);
        assert_eq!(pixels.len(), tile.len());
        let w = tile.width as usize;
        for (row, src) in pixels.chunks_exact(w).enumerate() {
            let start = (tile.y as usize + row) * self.width as usize + tile.x as usize;
            self.pixels[start..start + w].copy_from_slice(src);
        }
    }

    /// The largest component of any pixel (0 for a black film).
    pub fn max_component(&self) -> f32 {
        self.pixels.iter().flatten().copied().fold(0.0, f32::max)
    }

    /// The largest R, G or B of any *sample* the pixels were averaged from, before
    /// the average, if the renderer recorded it: it does under
    /// [`crate::Compat::Original`], whose `normalize` divides by it
    /// ([`crate::ToneMap::OriginalNormalize`]). Ambiguous samples (see there) do not
    /// count; the repaired value that replaces one never exceeds it.
    pub fn sample_peak(&self) -> Option<f32> {
        self.sample_peak
    }

    /// Records [`Film::sample_peak`] (a front end that renders the film in tiles
    /// sets the largest of the tiles' [`crate::render::TileReport::sample_peak`]).
    pub fn set_sample_peak(&mut self, peak: Option<f32>) {
        self.sample_peak = peak;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_film_too_large_to_allocate_is_an_error() {
        // 4e9 x 4e9 pixels: far more memory than any machine has.
        assert!(Film::try_new(u32::MAX, u32::MAX).is_err());
        assert_eq!(Film::try_new(3, 2).unwrap(), Film::new(3, 2));
    }

    #[test]
    fn tiles_cover_the_film_once() {
        let mut film = Film::new(70, 33);
        let tiles = film.tiles(32);
        assert_eq!(tiles.len(), 3 * 2);
        assert_eq!(tiles.iter().map(Tile::len).sum::<usize>(), 70 * 33);
        for (i, tile) in tiles.iter().enumerate() {
            film.put_tile(*tile, &vec![[i as f32, 0.0, 1.0]; tile.len()]);
        }
        assert_eq!(film.pixel(69, 32), [5.0, 0.0, 1.0]);
        assert_eq!(film.pixel(0, 0), [0.0, 0.0, 1.0]);
        assert_eq!(film.max_component(), 5.0);
    }
}
