//! `rt merge`: [`rt_render::merge_parts`] with the output written by the same
//! encoders as `rt render`, so the bytes are those of rendering the image in one go.

use crate::args::{MergeArgs, ToneMapArg};
use crate::{EXIT_INVALID_SCENE, EXIT_IO, EXIT_USAGE};
use rt_optics::{Compat, ToneMap};
use rt_render::exr::ImageInfo;
use rt_render::{Destination, Encoded, MergeErrorKind, OutputFormat};
use std::process::ExitCode;
use std::time::Instant;

/// Runs `rt merge`.
pub(crate) fn run(args: &MergeArgs) -> Result<(), ExitCode> {
    let start = Instant::now();
    let (format, stdout) = crate::output_format(&args.output, args.format)?;
    let merged = rt_render::merge_parts(&args.parts).map_err(|e| {
        let code = match e.kind {
            MergeErrorKind::TooMany => EXIT_USAGE,
            MergeErrorKind::Unreadable => EXIT_IO,
            MergeErrorKind::Mismatch => EXIT_INVALID_SCENE,
        };
        fail(code, e)
    })?;
    let (width, height) = (merged.film.width(), merged.film.height());
    let tonemap = tone_map(&merged.info, args);
    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
        std::num::NonZero::get,
    );
    let encoded = match format {
        OutputFormat::Png => Encoded::Png {
            film: &merged.film,
            tonemap: &tonemap,
            compression: args.png_compression.into(),
        },
        OutputFormat::Exr => Encoded::Exr(rt_render::exr::Part {
            info: Some(&merged.info),
            x0: 0,
            y0: 0,
            film: &merged.film,
            passes: &merged.passes,
        }),
    };
    let destination = if stdout {
        Destination::Stdout
    } else {
        Destination::File(&args.output)
    };
    rt_render::write_encoded(&encoded, threads, destination).map_err(|e| fail(EXIT_IO, e))?;
    if !args.quiet {
        eprintln!(
            "merged {} part{} into {}: {width}x{height} in {:.3} s",
            merged.parts,
            if merged.parts == 1 { "" } else { "s" },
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
fn tone_map(info: &ImageInfo, args: &MergeArgs) -> ToneMap {
    let exposure = args.exposure.unwrap_or(match info.tonemap {
        ToneMap::Srgb { exposure } | ToneMap::Filmic { exposure } => exposure,
        ToneMap::Normalize | ToneMap::OriginalNormalize => 0.0,
    });
    let normalize = match info.compat {
        Compat::Original => ToneMap::OriginalNormalize,
        Compat::Rt => ToneMap::Normalize,
    };
    match args.tonemap {
        Some(ToneMapArg::Normalize) => normalize,
        Some(ToneMapArg::Srgb) => ToneMap::Srgb { exposure },
        Some(ToneMapArg::Filmic) => ToneMap::Filmic { exposure },
        None => match info.tonemap {
            ToneMap::Srgb { .. } => ToneMap::Srgb { exposure },
            ToneMap::Filmic { .. } => ToneMap::Filmic { exposure },
            other => other,
        },
    }
}
