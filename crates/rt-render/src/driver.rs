//! Rendering a film in bands of rows on a rayon pool, in place, reporting progress
//! by rows.

use rayon::prelude::*;
use rt_optics::{Film, PassPixel, Renderer, Tile, TileReport};

/// The most pixels one render holds: 16,384 x 16,384, a film of 3 GiB (12 bytes a
/// pixel). A larger film could be reserved under the system's overcommit and then
/// fail as the render fills it, by an out-of-memory kill rather than an error.
pub const MAX_FILM_PIXELS: u64 = 1 << 28;

/// Why a render could not run.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The image has more pixels than [`MAX_FILM_PIXELS`].
    #[error(
        "a {width}x{height} image has {} pixels, more than the {MAX_FILM_PIXELS} (16384 x 16384) one render may hold",
        u64::from(*width) * u64::from(*height)
    )]
    TooManyPixels {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// The worker threads could not be started.
    #[error("cannot start the render's threads: {0}")]
    Pool(rayon::ThreadPoolBuildError),
    /// The system refused the memory for the film (12 bytes a pixel).
    #[error(
        "a {width}x{height} image needs {:.1} GiB for its film, more memory than the system gives",
        f64::from(*width) * f64::from(*height) * 12.0 / f64::from(1u32 << 30)
    )]
    TooLarge {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
}

/// Rows per band, the unit of parallel work: enough bands to balance load on many
/// cores, few enough that scheduling costs nothing.
pub(crate) const BAND_ROWS: u32 = 4;

/// Rows per band with adaptive supersampling, where each band also traces the probes
/// of the rows above and below it: 16 rows cost 18 rows of probes.
pub(crate) const ADAPTIVE_BAND_ROWS: u32 = 16;

/// The stack of each render thread: a ray's walk through set operations recurses
/// once per level of the solid tree, and a scene's tree may be up to
/// `rt_scene::MAX_TREE_DEPTH` levels deep. Only the pages a walk touches are ever
/// mapped, so a deep stack costs nothing for the usual shallow scene.
const RENDER_STACK: usize = 64 << 20;

/// What a render reports as it goes: rows done, from the pool's threads, in any
/// order (a progress bar counts them). `()` reports nothing.
pub trait Progress: Sync {
    /// `rows` more rows of the region are done.
    fn rows_done(&self, rows: u64);
}

impl Progress for () {
    fn rows_done(&self, _rows: u64) {}
}

/// Renders the whole image with `threads` workers. The result does not depend on
/// `threads`: each pixel depends on its coordinates alone, and each band of rows is
/// written in place.
///
/// # Errors
///
/// An image past [`MAX_FILM_PIXELS`], a film the system has no memory for, or
/// threads that cannot start.
pub fn render(renderer: &Renderer<'_>, threads: usize) -> Result<Rendered, RenderError> {
    let image = renderer.image();
    let whole = Tile {
        x: 0,
        y: 0,
        width: image.width,
        height: image.height,
    };
    render_region(renderer, whole, false, threads, &())
}

/// What [`render`] and [`render_region`] give.
#[derive(Clone, Debug, PartialEq)]
pub struct Rendered {
    /// The region's colour, the region's size.
    pub film: Film,
    /// Its passes, one a pixel, if they were asked for (else empty).
    pub passes: Vec<PassPixel>,
    /// The number of camera samples traced.
    pub samples: u64,
}

/// Renders the pixels of `region` (a rectangle inside the image) with `threads`
/// workers, and their passes ([`rt_optics::passes`]) if `passes`, reporting rows
/// done to `progress`. The film holds the region alone; each pixel is the one a
/// render of the whole image gives ([`render`]), and the film's sample peak is the
/// largest over the region's samples, so the largest over any split of the image is
/// the whole render's.
///
/// # Errors
///
/// As [`render`].
///
/// # Panics
///
/// If `region` does not lie inside the image.
pub fn render_region(
    renderer: &Renderer<'_>,
    region: Tile,
    passes: bool,
    threads: usize,
    progress: &dyn Progress,
) -> Result<Rendered, RenderError> {
    let image = renderer.image();
    assert!(
        region.x + region.width <= image.width && region.y + region.height <= image.height,
        "the region must lie inside the image"
    );
    if u64::from(image.width) * u64::from(image.height) > MAX_FILM_PIXELS {
        return Err(RenderError::TooManyPixels {
            width: image.width,
            height: image.height,
        });
    }
    let too_large = || RenderError::TooLarge {
        width: region.width,
        height: region.height,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .stack_size(RENDER_STACK)
        .build()
        .map_err(RenderError::Pool)?;
    let mut film = Film::try_new(region.width, region.height).map_err(|_| too_large())?;
    let mut pass_pixels = Vec::new();
    if passes {
        pass_pixels
            .try_reserve_exact(region.len())
            .map_err(|_| too_large())?;
        pass_pixels.resize(region.len(), PassPixel::default());
    }
    let rows = if image.adaptive.is_some() {
        ADAPTIVE_BAND_ROWS
    } else {
        BAND_ROWS
    };
    let band_len = (region.width as usize * rows as usize).max(1);
    let mut pass_bands: Vec<Option<&mut [PassPixel]>> =
        pass_pixels.chunks_mut(band_len).map(Some).collect();
    pass_bands.resize_with(film.height().div_ceil(rows) as usize, || None);
    let bands: Vec<_> = film
        .bands_mut(rows)
        .zip(pass_bands)
        .map(|((tile, pixels), passes)| {
            let tile = Tile {
                x: region.x + tile.x,
                y: region.y + tile.y,
                ..tile
            };
            (tile, pixels, passes)
        })
        .collect();
    let report = pool.install(|| {
        bands
            .into_par_iter()
            .map(|(tile, pixels, passes)| {
                let report = renderer.render_tile(tile, pixels);
                if let Some(passes) = passes {
                    renderer.render_passes(tile, passes);
                }
                progress.rows_done(u64::from(tile.height));
                report
            })
            .reduce(TileReport::default, TileReport::merge)
    });
    film.set_sample_peak(report.sample_peak);
    Ok(Rendered {
        film,
        passes: pass_pixels,
        samples: report.samples,
    })
}
