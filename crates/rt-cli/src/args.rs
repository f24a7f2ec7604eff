//! The command line, as clap reads it.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::num::NonZero;
use std::path::PathBuf;

const EXIT_CODES: &str = "\
Exit codes:
  0  success
  2  usage error (bad arguments, unknown output format, a frame the scene does not have)
  3  invalid scene file (the message names file, line and column), an invalid
     --set override, or a warning with --deny-warnings
  4  a file could not be read or written, or the render failed (e.g. an image of
     more than 16384 x 16384 pixels)
  130, 143  interrupted by SIGINT or SIGTERM (the image being written is removed)
Every limit a scene or a file can reach is listed in docs/limits.md.";

/// `rt --version`: the crate's version and the commit it was built from (`unknown`
/// outside a git checkout).
const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (", env!("RT_COMMIT"), ")");

/// Renders Whitted-style ray-traced images from scene files.
#[derive(Debug, Parser)]
#[command(name = "rt", version = VERSION, about, after_help = EXIT_CODES)]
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
        /// The scene file (TOML); `-` reads it from standard input.
        scene: PathBuf,
        /// Overrides and warnings (see `SceneArgs`).
        #[command(flatten)]
        scene_args: SceneArgs,
    },
    /// Print a shell's completion script for rt, e.g. `rt completions bash >
    /// ~/.local/share/bash-completion/completions/rt`.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print rt's manual page (roff), e.g. `rt man > rt.1; man ./rt.1`
    /// (`cargo xtask man` writes it and one page per subcommand).
    #[command(hide = true)]
    Man {
        /// A subcommand's page (`rt-render.1`) instead of rt's own.
        subcommand: Option<String>,
    },
    /// Merge EXR parts rendered with --tile or --region (in any order, on any
    /// machines) into the whole image: the same bytes as rendering it in one go.
    #[command(after_help = MERGE_EXIT_CODES)]
    Merge(MergeArgs),
}

const MERGE_EXIT_CODES: &str = "\
Exit codes:
  0  success
  2  usage error
  3  the parts do not make one image: of different images or settings, a tile
     missing or given twice, parts that overlap or leave pixels uncovered
  4  a part cannot be read (missing, not an EXR written by rt, truncated), or the
     output cannot be written
Nothing is written unless the merge succeeds.";

/// Arguments of `rt merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The parts: EXR files written by `rt render --tile` or `--region` (or whole
    /// EXR renders), in any order.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The image to write (.png or .exr; `-` for standard output with --format).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The output format, where the name does not say it (needed with `-o -`).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Tone mapping for PNG output (default: the one the parts were rendered with).
    #[arg(long, value_enum)]
    pub tonemap: Option<ToneMapArg>,
    /// Exposure in stops for `srgb` and `filmic` (default: the parts').
    #[arg(long, allow_negative_numbers = true, value_parser = parse_exposure)]
    pub exposure: Option<f64>,
    /// How hard to compress PNG output; the pixels are the same.
    #[arg(long, value_enum, default_value_t)]
    pub png_compression: PngCompressionArg,
    /// Threads for compressing the output (default: all available cores).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_threads)]
    pub threads: Option<NonZero<usize>>,
    /// Print nothing but errors.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Image formats selectable on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// 8-bit tone-mapped PNG.
    Png,
    /// Linear f32 OpenEXR.
    Exr,
}

/// How hard to compress PNG output (`rt_render::PngCompression`); the pixels are
/// the same whichever is chosen, and so are the bytes at any thread count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum PngCompressionArg {
    /// fdeflate on one thread: the quickest on one core, files 1.1 to 1.9 times
    /// larger than balanced.
    Fast,
    /// zlib level 3, bands of rows filtered and compressed on every thread.
    #[default]
    Balanced,
    /// zlib level 9 in bands on every thread: the smallest files, the slowest.
    High,
}

impl From<PngCompressionArg> for rt_render::PngCompression {
    fn from(arg: PngCompressionArg) -> Self {
        match arg {
            PngCompressionArg::Fast => Self::Fast,
            PngCompressionArg::Balanced => Self::Balanced,
            PngCompressionArg::High => Self::High,
        }
    }
}

impl From<PassArg> for rt_render::Pass {
    fn from(arg: PassArg) -> Self {
        match arg {
            PassArg::Albedo => Self::Albedo,
            PassArg::Normal => Self::Normal,
            PassArg::Depth => Self::Depth,
            PassArg::Id => Self::Id,
        }
    }
}

/// Passes (extra EXR layers) selectable with `--passes`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, ValueEnum)]
pub enum PassArg {
    /// First-hit albedo: channels `albedo.R`, `albedo.G`, `albedo.B`.
    Albedo,
    /// First-hit shading normal in world space: `N.X`, `N.Y`, `N.Z`.
    Normal,
    /// Camera distance to the first hit: `Z` (+inf where nothing is hit).
    Depth,
    /// 1 + the number of the `[[objects]]` entry hit first (in file order), 0 for
    /// none: `id` (32-bit unsigned).
    Id,
}

/// A task index and a task count, `K/N`: K from 0 to N - 1, or `auto` for the index
/// a farm gives the task in its environment (see `crate::farm`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskSplit {
    /// The index, `None` for `auto`.
    pub index: Option<u32>,
    /// The number of tasks, at least 1.
    pub count: u32,
}

/// The most tiles an image or chunks a frame range may be cut into.
pub const MAX_TASKS: u32 = 65_536;

/// `K/N` or `auto/N`.
fn parse_split(text: &str) -> Result<TaskSplit, String> {
    let Some((k, n)) = text.split_once('/') else {
        return Err(format!(
            "expected K/N (task K of N, K from 0) or auto/N, not `{text}`"
        ));
    };
    let count = match n.trim().parse::<u32>() {
        Ok(n) if (1..=MAX_TASKS).contains(&n) => n,
        _ => {
            return Err(format!(
                "expected a task count N from 1 to {MAX_TASKS} after the `/`, not `{n}`"
            ));
        }
    };
    let index = if k.trim() == "auto" {
        None
    } else {
        match k.trim().parse::<u32>() {
            Ok(k) if k < count => Some(k),
            Ok(k) => {
                return Err(format!(
                    "task {k} of {count} does not exist: tasks are numbered 0 to {}",
                    count - 1
                ));
            }
            Err(_) => {
                return Err(format!(
                    "expected a task index (a whole number from 0) or `auto` before the `/`, not `{k}`"
                ));
            }
        }
    };
    Ok(TaskSplit { index, count })
}

/// A rectangle of pixels `X0,Y0,X1,Y1`: columns X0 to X1 - 1, rows Y0 to Y1 - 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    /// Left column.
    pub x0: u32,
    /// Top row.
    pub y0: u32,
    /// One past the right column.
    pub x1: u32,
    /// One past the bottom row.
    pub y1: u32,
}

/// `X0,Y0,X1,Y1`.
fn parse_region(text: &str) -> Result<Region, String> {
    let numbers: Vec<_> = text.split(',').map(|s| s.trim().parse::<u32>()).collect();
    match numbers[..] {
        [Ok(x0), Ok(y0), Ok(x1), Ok(y1)] if x0 < x1 && y0 < y1 => Ok(Region { x0, y0, x1, y1 }),
        [Ok(_), Ok(_), Ok(_), Ok(_)] => Err(format!(
            "the region `{text}` is empty: it needs X0 < X1 and Y0 < Y1"
        )),
        _ => Err(format!(
            "expected a region X0,Y0,X1,Y1 in pixels (four whole numbers, the corner past the last pixel last), not `{text}`"
        )),
    }
}

/// Arguments of `rt render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene file (TOML); `-` reads it from standard input (the files it names
    /// are then found from the current folder).
    pub scene: PathBuf,
    /// The image to write; its extension (.png or .exr) picks the format. `-` writes
    /// it to standard output (with --format).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The output format, where the name does not say it (needed with `-o -`).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Render tile K of N of the image (rows cut into N bands as even as can be),
    /// as a linear EXR part with its data window in the whole image, for `rt merge`.
    /// K may be `auto`: the task index a farm sets (RT_TASK_INDEX,
    /// SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, or PARALLEL_SEQ - 1, the first
    /// set). A run of `#` in the output name becomes the tile number.
    #[arg(long, value_name = "K/N", value_parser = parse_split, conflicts_with_all = ["region", "frames"])]
    pub tile: Option<TaskSplit>,
    /// Render only the pixels X0..X1-1 by Y0..Y1-1: as an EXR part for `rt merge`,
    /// or a PNG crop (with the `srgb` tone map, which maps each pixel alone).
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_region, conflicts_with = "frames")]
    pub region: Option<Region>,
    /// With --frames: render chunk K of N of the range's frames (N runs of frames
    /// as even as can be, in order). K may be `auto`, as for --tile.
    #[arg(long, value_name = "K/N", value_parser = parse_split, requires = "frames")]
    pub chunk: Option<TaskSplit>,
    /// Extra EXR layers: any of albedo, normal, depth, id, separated by commas.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub passes: Vec<PassArg>,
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
    /// Exposure in stops for `srgb` and `filmic` tone mapping (default: the scene's).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_exposure)]
    pub exposure: Option<f64>,
    /// Whose rules form the image (default: the scene's `[image] compat`): `rt`, or
    /// `original` for the original program's sample positions, recursion, repair of
    /// ambiguous samples and `normalize`.
    #[arg(long, value_enum)]
    pub compat: Option<CompatArg>,
    /// How hard to compress PNG output; the pixels are the same.
    #[arg(long, value_enum, default_value_t)]
    pub png_compression: PngCompressionArg,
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
    /// Overrides and warnings (see `SceneArgs`).
    #[command(flatten)]
    pub scene_args: SceneArgs,
}

// --- Scene composition and warnings (issue 20, items 4 and 5) ---------------------

/// The arguments `rt render` and `rt check` share about the scene: overrides of its
/// values, and what warnings do.
#[derive(Clone, Debug, Default, PartialEq, Eq, Args)]
pub struct SceneArgs {
    /// Override a value of the scene: KEY=VALUE, KEY a path such as `camera.fov`,
    /// `lights[0].color` or `materials.red.matte`, VALUE a TOML value (`40`,
    /// `[1, 1, 1]`, `"red"`). Repeatable; applied in order, after included files are
    /// merged.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Make warnings errors: exit 3 instead of rendering.
    #[arg(long)]
    pub deny_warnings: bool,
}

// --- end of scene composition and warnings ----------------------------------------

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
    fn task_splits() {
        assert_eq!(
            parse_split("3/16"),
            Ok(TaskSplit {
                index: Some(3),
                count: 16
            })
        );
        assert_eq!(
            parse_split("auto/4"),
            Ok(TaskSplit {
                index: None,
                count: 4
            })
        );
        for bad in ["16/16", "0/0", "1", "a/2", "1/65537", "-1/4", "2/x"] {
            assert!(parse_split(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn regions() {
        assert_eq!(
            parse_region("1, 2,30,40"),
            Ok(Region {
                x0: 1,
                y0: 2,
                x1: 30,
                y1: 40
            })
        );
        for bad in ["1,2,1,3", "0,0,5", "0,0,5,5,5", "a,0,1,1", "4,4,2,2"] {
            assert!(parse_region(bad).is_err(), "{bad}");
        }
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
    /// Exposure, then a filmic curve (Narkowicz's ACES fit) that rolls bright values
    /// off to white instead of clipping, then the sRGB curve.
    Filmic,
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
