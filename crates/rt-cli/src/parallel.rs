//! Rendering a film in bands of rows on a rayon pool, in place, with an optional
//! progress bar.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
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

/// Renders the whole film with `threads` workers. A progress bar with ETA is drawn on
/// stderr when `progress` is set. The result does not depend on `threads`: each pixel
/// depends on its coordinates alone, and each band is written in place. Also returns
/// the number of camera samples traced.
pub fn render_parallel(
    renderer: &Renderer<'_>,
    threads: usize,
    progress: bool,
) -> Result<(Film, u64), RenderError> {
    let image = renderer.image();
    let whole = Tile {
        x: 0,
        y: 0,
        width: image.width,
        height: image.height,
    };
    let bar = progress_bar(u64::from(image.height), progress);
    let rendered = render_region(renderer, whole, false, threads, &bar)?;
    bar.finish_and_clear();
    Ok((rendered.film, rendered.samples))
}

/// What [`render_region`] gives.
pub(crate) struct Rendered {
    /// The region's colour, the region's size.
    pub film: Film,
    /// Its passes, one a pixel, if they were asked for (else empty).
    pub passes: Vec<PassPixel>,
    /// The number of camera samples traced.
    pub samples: u64,
}

/// Renders the pixels of `region` (a rectangle of the image) with `threads` workers,
/// and their passes if `passes`, counting its rows on `bar`. The film holds the
/// region alone; each pixel is the one a render of the whole image gives (see
/// [`render_parallel`]), and so is the film's sample peak.
pub(crate) fn render_region(
    renderer: &Renderer<'_>,
    region: Tile,
    passes: bool,
    threads: usize,
    bar: &ProgressBar,
) -> Result<Rendered, RenderError> {
    let image = renderer.image();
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
                bar.inc(u64::from(tile.height));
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

/// A progress bar over `rows` rows on stderr, hidden unless `visible`: elapsed time,
/// the bar, the share done, a message (the frame, over many) and the time left.
pub(crate) fn progress_bar(rows: u64, visible: bool) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::stderr());
    // The template is a constant known to be valid; fall back to the default style.
    let style = ProgressStyle::with_template(
        "{spinner} {elapsed_precise} [{wide_bar}] {percent:>3}%{msg}, ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}
