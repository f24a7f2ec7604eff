//! The command line, as clap reads it.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::num::NonZero;
use std::path::PathBuf;

const EXIT_CODES: &str = "\
Exit codes:
  0  success
  2  usage error (bad arguments, unknown output format, a frame the scene does not have)
  3  invalid scene file (the message names file, line and column)
  4  a file could not be read or written, or the render failed (e.g. an image of
     more than 16384 x 16384 pixels)
  130, 143  interrupted by SIGINT or SIGTERM (the image being written is removed)
Every limit a scene or a file can reach is listed in docs/limits.md.";

/// Renders Whitted-style ray-traced images from scene files.
#[derive(Debug, Parser)]
#[command(name = "rt", version, about, after_help = EXIT_CODES)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene file to a PNG (8-bit, tone-mapped) or EXR (linear f32 RGB) image.
    #[command(after_help = EXIT_CODES)]
    Render(RenderArgs),
    /// Check a scene file without rendering it.
    #[command(after_help = EXIT_CODES)]
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
    },
}

/// Arguments of `rt render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// The image to write; its extension (.png or .exr) picks the format.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Image width in pixels (default: the scene's).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub width: Option<u32>,
    /// Image height in pixels (default: the scene's).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub height: Option<u32>,
    /// Supersampling: N x N samples a pixel (default: the scene's).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=32))]
    pub aa: Option<u32>,
    /// Adaptive supersampling: a pixel gets all N x N samples only where the centre
    /// samples around it differ by more than contrast C (0 to 1; e.g. 0.05), else
    /// its centre sample (default: the scene's, else off).
    #[arg(long, value_name = "C", allow_negative_numbers = true, value_parser = parse_contrast, conflicts_with = "no_adaptive")]
    pub adaptive: Option<f64>,
    /// Every pixel gets all N x N samples, whatever the scene file says.
    #[arg(long)]
    pub no_adaptive: bool,
    /// Worker threads, 1 to 1024 (default: all available cores). The image is the
    /// same for any.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_threads)]
    pub threads: Option<NonZero<usize>>,
    /// Tone mapping for PNG output (default: the scene's).
    #[arg(long, value_enum)]
    pub tonemap: Option<ToneMapArg>,
    /// Exposure in stops for `srgb` tone mapping (default: the scene's).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_exposure)]
    pub exposure: Option<f64>,
    /// Whose rules form the image (default: the scene's `[image] compat`): `rt`, or
    /// `original` for the original program's sample positions, recursion, repair of
    /// ambiguous samples and `normalize`.
    #[arg(long, value_enum)]
    pub compat: Option<CompatArg>,
    /// How hard to compress PNG output; the pixels are the same.
    #[arg(long, value_enum, default_value_t)]
    pub png_compression: crate::PngCompression,
    /// Render a range of frames of an animated scene: `A-B` or `A-B:STEP` (inclusive),
    /// or one frame `N`. The output name must then hold a run of `#` where the
    /// zero-padded frame number goes, e.g. `-o out/frame####.png`.
    #[arg(long, value_parser = parse_frames)]
    pub frames: Option<FrameRange>,
    /// With --frames: skip frames whose output file already exists and is a complete
    /// image.
    #[arg(long, requires = "frames")]
    pub resume: bool,
    /// Print nothing but errors.
    #[arg(short, long)]
    pub quiet: bool,
}

/// An inclusive range of frames with a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    /// The first frame.
    pub first: u32,
    /// The last frame (inclusive).
    pub last: u32,
    /// The step between frames, at least 1.
    pub step: u32,
}

impl FrameRange {
    /// The frames, in order.
    pub fn frames(&self) -> impl Iterator<Item = u32> {
        (self.first..=self.last).step_by(self.step as usize)
    }

    /// The last frame of [`FrameRange::frames`] (`last` itself only if the steps
    /// land on it).
    pub fn final_frame(&self) -> u32 {
        self.first + (self.last - self.first) / self.step * self.step
    }
}

/// `N`, `A-B` or `A-B:STEP`.
fn parse_frames(text: &str) -> Result<FrameRange, String> {
    let number = |s: &str| {
        s.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{s}` is not a frame number (a whole number >= 0)"))
    };
    let (range, step) = match text.split_once(':') {
        Some((range, step)) => (range, number(step)?),
        None => (text, 1),
    };
    if step == 0 {
        return Err("the frame step must be at least 1".into());
    }
    let (first, last) = match range.split_once('-') {
        Some((a, b)) => (number(a)?, number(b)?),
        None => {
            let n = number(range)?;
            (n, n)
        }
    };
    if first > last {
        return Err(format!(
            "the range {first}-{last} is empty: the first frame is after the last"
        ));
    }
    Ok(FrameRange { first, last, step })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thread_counts_are_bounded() {
        assert_eq!(parse_threads("2").map(NonZero::get), Ok(2));
        assert_eq!(parse_threads("1024").map(NonZero::get), Ok(1024));
        for bad in ["0", "1025", "100000", "-1", "two", ""] {
            assert!(parse_threads(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn exposures_are_finite_numbers() {
        assert_eq!(parse_exposure("-2"), Ok(-2.0));
        assert_eq!(parse_exposure("1.5"), Ok(1.5));
        for bad in ["nan", "inf", "-inf", "1e400", "two", ""] {
            assert!(parse_exposure(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_final_frame_is_the_last_the_steps_reach() {
        for (text, last) in [("0-899", 899), ("0-905:100", 900), ("7", 7), ("3-4:5", 3)] {
            let range = parse_frames(text).unwrap();
            assert_eq!(range.final_frame(), last, "{text}");
            assert_eq!(range.frames().last(), Some(last), "{text}");
        }
        let all = parse_frames("0-4294967295:4294967295").unwrap();
        assert_eq!(all.final_frame(), u32::MAX);
    }

    #[test]
    fn frame_ranges() {
        assert_eq!(
            parse_frames("0-899"),
            Ok(FrameRange {
                first: 0,
                last: 899,
                step: 1
            })
        );
        assert_eq!(
            parse_frames("10-20:5")
                .unwrap()
                .frames()
                .collect::<Vec<_>>(),
            [10, 15, 20]
        );
        assert_eq!(parse_frames("7").unwrap().frames().collect::<Vec<_>>(), [7]);
        assert!(parse_frames("5-2").is_err());
        assert!(parse_frames("1-2:0").is_err());
        assert!(parse_frames("a-2").is_err());
    }
}

/// Tone-mapping rules selectable on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ToneMapArg {
    /// Divide by the image's largest component, no gamma (the original program's rule).
    Normalize,
    /// Exposure, then the sRGB transfer curve.
    Srgb,
}

/// Image formation rules selectable on the command line (see `rt_optics::Compat`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CompatArg {
    /// rt's own: pixel-centred samples, tone maps that round.
    Rt,
    /// The original program's: corner samples, its recursion, ties repaired, its
    /// `normalize` by the largest sample, truncated.
    Original,
}

/// The most worker threads accepted: more than the machines this runs on have cores,
/// and few enough to start at once (on this project's machine 4096 threads take 12 s
/// to start and a hundred thousand several minutes).
const MAX_THREADS: usize = 1024;

/// A thread count, 1 to [`MAX_THREADS`].
fn parse_threads(text: &str) -> Result<NonZero<usize>, String> {
    match text.trim().parse::<usize>().ok().and_then(NonZero::new) {
        Some(n) if n.get() <= MAX_THREADS => Ok(n),
        _ => Err(format!(
            "expected a thread count from 1 to {MAX_THREADS}, not `{text}`"
        )),
    }
}

/// An exposure in stops: any finite number (`nan` or `inf` would turn every pixel
/// into the same value).
fn parse_exposure(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(stops) if stops.is_finite() => Ok(stops),
        _ => Err(format!(
            "expected an exposure in stops, a finite number such as 0, 1.5 or -2, not `{text}`"
        )),
    }
}

/// A contrast for `--adaptive`: a number from 0 to 1.
fn parse_contrast(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(c) if (0.0..=1.0).contains(&c) => Ok(c),
        _ => Err(format!(
            "expected a contrast from 0 to 1, e.g. 0.05, not `{text}`"
        )),
    }
}
