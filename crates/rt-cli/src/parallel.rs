//! Rendering a film in bands of rows on a rayon pool, in place, with an optional
//! progress bar.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use rt_optics::{Film, Renderer, TileReport};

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
    if u64::from(image.width) * u64::from(image.height) > MAX_FILM_PIXELS {
        return Err(RenderError::TooManyPixels {
            width: image.width,
            height: image.height,
        });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .stack_size(RENDER_STACK)
        .build()
        .map_err(RenderError::Pool)?;
    let mut film = renderer.try_film().map_err(|_| RenderError::TooLarge {
        width: image.width,
        height: image.height,
    })?;
    let bar = progress_bar(u64::from(film.height()), progress);
    let rows = if image.adaptive.is_some() {
        ADAPTIVE_BAND_ROWS
    } else {
        BAND_ROWS
    };
    let bands: Vec<_> = film.bands_mut(rows).collect();
    let report = pool.install(|| {
        bands
            .into_par_iter()
            .map(|(tile, pixels)| {
                let report = renderer.render_tile(tile, pixels);
                bar.inc(u64::from(tile.height));
                report
            })
            .reduce(TileReport::default, TileReport::merge)
    });
    bar.finish_and_clear();
    film.set_sample_peak(report.sample_peak);
    Ok((film, report.samples))
}

fn progress_bar(rows: u64, visible: bool) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::stderr());
    // The template is a constant known to be valid; fall back to the default style.
    let style = ProgressStyle::with_template(
        "{spinner} {elapsed_precise} [{wide_bar}] {percent:>3}% rows, ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}
