//! `rt merge`: EXR parts of one image (tiles, regions, or a whole render) put back
//! together, checked first: the parts must come from one image (the same scene
//! file, frame, size and settings, as their `rtImage` records say) and cover it
//! exactly once. Only then are their pixels decoded and the image written, by the
//! same encoders as `rt render`, so the bytes are those of rendering it in one go.

use crate::args::{MAX_TASKS, MergeArgs, ToneMapArg};
use crate::exr::{self, PartFile};
use crate::output::{self, Destination, Encoded, OutputFormat};
use crate::{EXIT_INVALID_SCENE, EXIT_IO, usage};
use rt_optics::{Compat, Film, PassPixel, ToneMap};
use std::process::ExitCode;
use std::time::Instant;

/// The most parts one merge takes: as many as the tiles an image may be cut into.
pub const MAX_PARTS: usize = MAX_TASKS as usize;

/// The most tiles or pixels one message lists before "and N more".
const LISTED: usize = 8;

/// Runs `rt merge`.
pub(crate) fn run(args: &MergeArgs) -> Result<(), ExitCode> {
    let start = Instant::now();
    let (format, stdout) = crate::output_format(&args.output, args.format)?;
    if args.parts.len() > MAX_PARTS {
        return Err(usage(format!(
            "{} parts given; one merge takes at most {MAX_PARTS}",
            args.parts.len()
        )));
    }
    let mut parts = Vec::with_capacity(args.parts.len());
    for path in &args.parts {
        parts.push(exr::read_header(path).map_err(|e| fail(EXIT_IO, e))?);
    }
    // A fixed order, so that messages and the merged record do not depend on the
    // order the shell listed the files in.
    parts.sort_by(|a, b| a.path.cmp(&b.path));
    check_one_image(&parts).map_err(|m| fail(EXIT_INVALID_SCENE, m))?;
    check_tiles(&parts).map_err(|m| fail(EXIT_INVALID_SCENE, m))?;
    check_cover(&parts).map_err(|m| fail(EXIT_INVALID_SCENE, m))?;

    let first = &parts[0].info;
    let (width, height) = (first.width, first.height);
    let mut film = Film::try_new(width, height).map_err(|_| {
        fail(
            EXIT_IO,
            format!("a {width}x{height} image needs more memory than the system gives"),
        )
    })?;
    let mut passes = Vec::new();
    if !first.passes.is_empty() {
        let n = film.pixels().len();
        passes.try_reserve_exact(n).map_err(|_| {
            fail(
                EXIT_IO,
                format!(
                    "the passes of a {width}x{height} image need more memory than the system gives"
                ),
            )
        })?;
        passes.resize(n, PassPixel::default());
    }
    let mut peak: Option<f32> = None;
    for part in &parts {
        let (colour, part_passes) = exr::read_pixels(part).map_err(|e| fail(EXIT_IO, e))?;
        let tile = rt_optics::Tile {
            x: part.x0,
            y: part.y0,
            width: part.width,
            height: part.height,
        };
        film.put_tile(tile, &colour);
        let w = part.width as usize;
        for (row, src) in part_passes.chunks_exact(w.max(1)).enumerate() {
            let at = (part.y0 as usize + row) * width as usize + part.x0 as usize;
            passes[at..at + w].copy_from_slice(src);
        }
        peak = match (peak, part.info.sample_peak) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
    }
    film.set_sample_peak(peak);

    let info = exr::ImageInfo {
        sample_peak: peak,
        tile: None,
        ..first.clone()
    };
    let tonemap = tone_map(first, args);
    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
        std::num::NonZero::get,
    );
    let encoded = match format {
        OutputFormat::Png => Encoded::Png {
            film: &film,
            tonemap: &tonemap,
            compression: args.png_compression,
        },
        OutputFormat::Exr => Encoded::Exr(exr::Part {
            info: Some(&info),
            x0: 0,
            y0: 0,
            film: &film,
            passes: &passes,
        }),
    };
    let destination = if stdout {
        Destination::Stdout
    } else {
        Destination::File(&args.output)
    };
    output::write_encoded(&encoded, threads, destination).map_err(|e| fail(EXIT_IO, e))?;
    if !args.quiet {
        eprintln!(
            "merged {} part{} into {}: {width}x{height} in {:.3} s",
            parts.len(),
            if parts.len() == 1 { "" } else { "s" },
            destination.shown(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// Prints `message` as an error and gives exit code `code`.
fn fail(code: u8, message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(code)
}

/// The tone map the parts were rendered with, or the command line's.
fn tone_map(info: &exr::ImageInfo, args: &MergeArgs) -> ToneMap {
    let exposure = args.exposure.unwrap_or(match info.tonemap {
        ToneMap::Srgb { exposure } => exposure,
        ToneMap::Normalize | ToneMap::OriginalNormalize => 0.0,
    });
    let normalize = match info.compat {
        Compat::Original => ToneMap::OriginalNormalize,
        Compat::Rt => ToneMap::Normalize,
    };
    match args.tonemap {
        Some(ToneMapArg::Normalize) => normalize,
        Some(ToneMapArg::Srgb) => ToneMap::Srgb { exposure },
        None => match info.tonemap {
            ToneMap::Srgb { .. } => ToneMap::Srgb { exposure },
            other => other,
        },
    }
}

/// Every part's record agrees with the first's.
fn check_one_image(parts: &[PartFile]) -> Result<(), String> {
    let first = &parts[0];
    for part in &parts[1..] {
        if let Some((ours, theirs)) = first.info.differs_from(&part.info) {
            return Err(format!(
                "`{}` is not a part of the image `{}` belongs to: its record says `{theirs}` where the other says `{ours}`",
                part.path.display(),
                first.path.display()
            ));
        }
    }
    Ok(())
}

/// `items` as "a, b and c", at most [`LISTED`] of them and a count of the rest.
fn listing(items: &[String]) -> String {
    let shown = &items[..items.len().min(LISTED)];
    let rest = items.len() - shown.len();
    let mut text = shown.join(", ");
    if rest > 0 {
        text += &format!(" and {rest} more");
    }
    text
}

/// Where the parts are tiles of `rt render --tile`: all of one split, each tile
/// once, none missing, each where its number puts it.
fn check_tiles(parts: &[PartFile]) -> Result<(), String> {
    let Some((_, n)) = parts.iter().find_map(|p| p.info.tile) else {
        return Ok(());
    };
    let height = u64::from(parts[0].info.height);
    let mut seen: Vec<Option<&PartFile>> = vec![None; n as usize];
    for part in parts {
        let Some((k, m)) = part.info.tile else {
            // A region among tiles: the cover check names what overlaps.
            continue;
        };
        if m != n {
            return Err(format!(
                "`{}` is tile {k} of {m}, but other parts are tiles of {n}: tiles of different splits do not fit together",
                part.path.display()
            ));
        }
        let (a, b) = crate::farm::share(height, k, n);
        if (
            part.x0,
            u64::from(part.y0),
            part.width,
            u64::from(part.height),
        ) != (0, a, parts[0].info.width, b - a)
        {
            return Err(format!(
                "`{}` says it is tile {k} of {n}, but it does not hold rows {a} to {} of the whole width",
                part.path.display(),
                b - 1
            ));
        }
        if let Some(other) = seen[k as usize].replace(part) {
            return Err(format!(
                "tile {k} of {n} is given twice: `{}` and `{}`",
                other.path.display(),
                part.path.display()
            ));
        }
    }
    if parts.iter().all(|p| p.info.tile.is_some()) {
        let missing: Vec<String> = (0..n)
            .filter(|&k| seen[k as usize].is_none())
            .map(|k| {
                let (a, b) = crate::farm::share(height, k, n);
                format!("tile {k} (rows {a} to {})", b - 1)
            })
            .collect();
        if !missing.is_empty() {
            return Err(format!(
                "{} of the {n} tiles {} missing: {}",
                missing.len(),
                if missing.len() == 1 { "is" } else { "are" },
                listing(&missing)
            ));
        }
    }
    Ok(())
}

/// The parts cover every pixel of the image exactly once (checked on a map of the
/// image, 4 bytes a pixel, before any pixel is decoded).
fn check_cover(parts: &[PartFile]) -> Result<(), String> {
    let (width, height) = (parts[0].info.width as usize, parts[0].info.height as usize);
    let mut owner: Vec<u32> = Vec::new();
    owner
        .try_reserve_exact(width * height)
        .map_err(|_| format!("a {width}x{height} image is too large to check"))?;
    owner.resize(width * height, 0);
    for (i, part) in parts.iter().enumerate() {
        for y in part.y0 as usize..part.y0 as usize + part.height as usize {
            let row = &mut owner[y * width + part.x0 as usize..][..part.width as usize];
            if let Some(dx) = row.iter().position(|&o| o != 0) {
                let other = &parts[row[dx] as usize - 1];
                return Err(format!(
                    "`{}` and `{}` overlap: both hold pixel ({}, {y})",
                    other.path.display(),
                    part.path.display(),
                    part.x0 as usize + dx
                ));
            }
            row.fill(i as u32 + 1);
        }
    }
    let uncovered = owner.iter().filter(|&&o| o == 0).count();
    if uncovered > 0 {
        let (mut x0, mut y0, mut x1, mut y1) = (width, height, 0, 0);
        for (at, _) in owner.iter().enumerate().filter(|(_, o)| **o == 0) {
            let (x, y) = (at % width, at / width);
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
        return Err(format!(
            "the parts leave {uncovered} of the image's {} pixels uncovered, within columns {x0} to {x1} and rows {y0} to {y1}",
            width * height
        ));
    }
    Ok(())
}
