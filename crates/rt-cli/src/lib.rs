//! The `rt` command line: render a scene file to PNG or EXR on every core, or check it.
//!
//! IO lives here (and in rt-scene's reader): the render itself is rt-optics, run over
//! tiles in parallel with rayon. Images are bit-identical for any thread count
//! because every pixel depends on its coordinates alone and tiles are put back in a
//! fixed order.
#![forbid(unsafe_code)]

mod args;
mod farm;
mod interrupt;
mod merge;
mod progress;
mod stats;

pub use args::{
    Cli, Command, CompatArg, FormatArg, FrameRange, MAX_TASKS, MergeArgs, PassArg, Region,
    RenderArgs, SceneArgs, TaskSplit, ToneMapArg,
};

use miette::Report;
use rt_optics::{Compat, ImageSettings, Tile, ToneMap};
use rt_render::exr;
use rt_render::{Destination, Encoded, OutputFormat};
use rt_scene::{ErrorKind, LoadedScene};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Exit code: the scene file is not a valid scene.
pub const EXIT_INVALID_SCENE: u8 = 3;
/// Exit code: a file could not be read or written, or the render failed.
pub const EXIT_IO: u8 = 4;
/// Exit code: the command line is wrong (also what clap uses).
pub const EXIT_USAGE: u8 = 2;

/// Runs a parsed command line and returns the process exit code.
pub fn run(cli: Cli) -> ExitCode {
    interrupt::install();
    let result = match cli.command {
        Command::Render(args) => render(&args),
        Command::Check { scene, scene_args } => check(&scene, &scene_args),
        Command::Completions { shell } => {
            let mut command = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "rt", &mut std::io::stdout());
            Ok(())
        }
        Command::Man { subcommand } => man(subcommand.as_deref()),
        Command::Merge(args) => merge::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(code) => code,
    }
}

/// `rt man [SUBCOMMAND]`: the manual page, from the same definitions as `--help`.
fn man(subcommand: Option<&str>) -> Result<(), ExitCode> {
    let command = <Cli as clap::CommandFactory>::command();
    let page = match subcommand {
        None => command,
        Some(name) => command
            .get_subcommands()
            .find(|c| c.get_name() == name)
            .cloned()
            .map(|c| c.name(format!("rt-{name}")))
            .ok_or_else(|| usage(format!("rt has no subcommand `{name}`")))?,
    };
    let mut out = Vec::new();
    clap_mangen::Man::new(page)
        .render(&mut out)
        .and_then(|()| std::io::Write::write_all(&mut std::io::stdout(), &out))
        .map_err(|e| {
            eprintln!("error: cannot write the manual page: {e}");
            ExitCode::from(EXIT_IO)
        })
}

/// `rt check`.
fn check(scene: &Path, scene_args: &SceneArgs) -> Result<(), ExitCode> {
    let composition = compose(scene, scene_args)?;
    let loaded = composition.frame(0).map_err(scene_error)?;
    report_warnings(&loaded.warnings, scene_args, false)?;
    eprintln!("{}: ok", composition.name());
    Ok(())
}

// --- Scene composition and warnings (issue 20, items 4 and 5) ---------------------

/// Reads the scene file at `scene` and every file it includes, with the command
/// line's overrides.
fn compose(scene: &Path, scene_args: &SceneArgs) -> Result<rt_scene::Composition, ExitCode> {
    let source = rt_scene::read_source(scene).map_err(scene_error)?;
    let options = rt_scene::Options::default().with_overrides(scene_args.set.clone());
    rt_scene::Composition::new(source, &options).map_err(scene_error)
}

/// The hash of everything a scene's text depends on, for the EXR record: the scene
/// file's bytes alone when it includes nothing and nothing is overridden (as before
/// `include` and `--set`), else every text, each after its length.
fn composition_hash(composition: &rt_scene::Composition) -> u64 {
    let texts: Vec<(&str, &str)> = composition.texts().collect();
    match texts[..] {
        [(_, text)] => exr::fnv1a64(text.as_bytes()),
        _ => {
            let mut bytes = Vec::new();
            for (name, text) in texts {
                for part in [name, text] {
                    bytes.extend_from_slice(&(part.len() as u64).to_le_bytes());
                    bytes.extend_from_slice(part.as_bytes());
                }
            }
            exr::fnv1a64(&bytes)
        }
    }
}

/// The warnings of the command line itself about a render of `loaded` with `args`.
fn render_warnings(
    loaded: &LoadedScene,
    args: &RenderArgs,
    format: OutputFormat,
) -> Vec<rt_scene::Warning> {
    use rt_scene::{Warning, WarningKind};
    let mut out = Vec::new();
    if args.frames.is_some() && !loaded.animated {
        out.push(Warning::new(
            WarningKind::NoAnimation,
            format!(
                "--frames: {} has no `animate` steps, so every frame is the same image",
                args.scene.display()
            ),
        ));
    }
    if format == OutputFormat::Exr {
        for (flag, given) in [
            ("--tonemap", args.tonemap.is_some()),
            ("--exposure", args.exposure.is_some()),
        ] {
            if given {
                out.push(Warning::new(
                    WarningKind::IgnoredFlag,
                    format!(
                        "{flag} is ignored: an EXR holds linear values (tone-map them with `rt merge` to a .png, or render to .png)"
                    ),
                ));
            }
        }
    }
    out
}

/// Prints `warnings`, one line each (unless `quiet`); with `--deny-warnings` they
/// are errors, and the exit code is 3.
fn report_warnings(
    warnings: &[rt_scene::Warning],
    scene_args: &SceneArgs,
    quiet: bool,
) -> Result<(), ExitCode> {
    if scene_args.deny_warnings && !warnings.is_empty() {
        for w in warnings {
            eprintln!("error: {w} (a warning, made an error by --deny-warnings)");
        }
        return Err(ExitCode::from(EXIT_INVALID_SCENE));
    }
    if !quiet {
        for w in warnings {
            eprintln!("warning: {w}");
        }
    }
    Ok(())
}

/// Whether errors are shown boxed, with the excerpt underlined: only on a terminal
/// that is not `TERM=dumb` (logs, pipes and editors get the one-line form).
fn fancy_errors() -> bool {
    std::io::stderr().is_terminal()
        && std::env::var_os("TERM").is_some_and(|term| !term.is_empty() && term != "dumb")
}

// --- end of scene composition and warnings ----------------------------------------

/// Prints `message` as a usage error and gives its exit code.
pub(crate) fn usage(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(EXIT_USAGE)
}

/// The format and destination of `output` (`-`: standard output, whose format
/// `format` must give; else the name's extension, which `format` may not contradict).
pub(crate) fn output_format(
    output: &Path,
    format: Option<FormatArg>,
) -> Result<(OutputFormat, bool), ExitCode> {
    let asked = format.map(|f| match f {
        FormatArg::Png => OutputFormat::Png,
        FormatArg::Exr => OutputFormat::Exr,
    });
    if output.as_os_str() == "-" {
        return asked.map(|f| (f, true)).ok_or_else(|| {
            usage("with `-o -` (standard output), say the format with --format png or --format exr")
        });
    }
    match (OutputFormat::from_path(output), asked) {
        (Some(named), Some(asked)) if named != asked => Err(usage(format!(
            "--format {} contradicts the output name `{}`",
            if asked == OutputFormat::Png {
                "png"
            } else {
                "exr"
            },
            output.display()
        ))),
        (Some(named), _) => Ok((named, false)),
        (None, Some(asked)) => Ok((asked, false)),
        (None, None) => Err(usage(format!(
            "cannot tell the image format of `{}`: the output must end in .png or .exr (or give --format)",
            output.display()
        ))),
    }
}

/// One `rt render`: the scene's text, read once for every frame, and what to write.
struct Job<'a> {
    args: &'a RenderArgs,
    composition: rt_scene::Composition,
    scene_hash: u64,
    /// Whether the warnings have been reported (with the first frame built).
    warned: std::cell::Cell<bool>,
    format: OutputFormat,
    passes: Vec<rt_render::Pass>,
}

fn render(args: &RenderArgs) -> Result<(), ExitCode> {
    let (format, stdout) = output_format(&args.output, args.format)?;
    if format == OutputFormat::Png && !args.passes.is_empty() {
        return Err(usage(
            "--passes adds EXR layers: the output must be an EXR (.exr or --format exr)",
        ));
    }
    if format == OutputFormat::Png && args.tile.is_some() {
        return Err(usage(
            "a tile is written as an EXR part for `rt merge` (which applies the tone map \
             to the whole image): name the output .exr",
        ));
    }
    if stdout && args.frames.is_some() {
        return Err(usage(
            "--frames writes one file a frame: `-o -` (standard output) takes one image",
        ));
    }
    let composition = compose(&args.scene, &args.scene_args)?;
    let mut passes: Vec<rt_render::Pass> = args.passes.iter().map(|&p| p.into()).collect();
    passes.sort_unstable();
    passes.dedup();
    let job = Job {
        args,
        scene_hash: composition_hash(&composition),
        composition,
        warned: std::cell::Cell::new(false),
        format,
        passes,
    };
    let env = |name: &str| std::env::var(name).ok();
    let Some(range) = args.frames else {
        let tile = match args.tile {
            Some(split) => {
                let (k, from) = farm::task_index(split, env).map_err(usage)?;
                Some((k, split.count, from))
            }
            None => None,
        };
        let path = match (tile, FramePattern::new(&args.output)) {
            (Some((k, ..)), Some(pattern)) => pattern.path(k),
            _ => args.output.clone(),
        };
        let destination = if stdout {
            Destination::Stdout
        } else {
            Destination::File(&path)
        };
        return render_frame(&job, 0, destination, tile, None);
    };
    let Some(pattern) = FramePattern::new(&args.output) else {
        return Err(usage(
            "with --frames, the output name needs a run of `#` where the frame number goes, e.g. out/frame####.png",
        ));
    };
    let (k, n) = match args.chunk {
        Some(split) => (farm::task_index(split, env).map_err(usage)?.0, split.count),
        None => (0, 1),
    };
    let count = farm::chunk_frames(range, k, n).count() as u64;
    let progress = !args.quiet && std::io::stderr().is_terminal();
    let bar = progress::bar(0, progress);
    let start = Instant::now();
    for (done, frame) in farm::chunk_frames(range, k, n).enumerate() {
        let path = pattern.path(frame);
        let frames = FrameProgress {
            bar: &bar,
            done: done as u64,
            count,
        };
        render_frame(&job, frame, Destination::File(&path), None, Some(frames))?;
    }
    bar.finish_and_clear();
    if !args.quiet {
        let secs = start.elapsed().as_secs_f64();
        let chunk = args
            .chunk
            .map_or_else(String::new, |_| format!(" (chunk {k} of {n})"));
        eprintln!(
            "rendered {count} frame{}{chunk} in {secs:.3} s ({:.3} s a frame)",
            if count == 1 { "" } else { "s" },
            secs / count.max(1) as f64
        );
    }
    Ok(())
}

/// Where a frame stands in a range of frames: the range's one progress bar, the
/// frames before it and their number.
#[derive(Clone, Copy)]
struct FrameProgress<'a> {
    bar: &'a indicatif::ProgressBar,
    done: u64,
    count: u64,
}

impl FrameProgress<'_> {
    /// Sizes the bar for frames of `rows` rows and names this frame on it.
    fn start(&self, frame: u32, rows: u32) {
        self.bar.set_length(self.count * u64::from(rows));
        self.bar.set_position(self.done * u64::from(rows));
        self.bar.set_message(format!(
            " frame {frame} ({} of {})",
            self.done + 1,
            self.count
        ));
    }
}

/// Renders frame `frame` of the job's scene (the tile `tile`, as `(K, N, the
/// variable K came from)`, if given) and writes it to `destination`. `frames` says
/// where it stands in a range of frames, if it is one of them.
fn render_frame(
    job: &Job<'_>,
    frame: u32,
    destination: Destination<'_>,
    tile: Option<(u32, u32, Option<&str>)>,
    frames: Option<FrameProgress<'_>>,
) -> Result<(), ExitCode> {
    let args = job.args;
    let format = job.format;
    let loaded = job.composition.frame(frame).map_err(scene_error)?;
    // The whole range is checked with its first frame, so that a range that runs past
    // the scene's end renders nothing (`parse_frame` rejects a frame past it).
    if let Some(problem) = args
        .frames
        .and_then(|range| rt_scene::frame_problem(range.final_frame(), loaded.frames))
    {
        return Err(usage(problem));
    }
    if !job.warned.replace(true) {
        let mut warnings = loaded.warnings.clone();
        warnings.extend(render_warnings(&loaded, args, format));
        report_warnings(&warnings, &args.scene_args, args.quiet)?;
    }
    if let Destination::File(path) = destination {
        if let Err(err) = rt_render::check_folder(path) {
            eprintln!("error: {err}");
            return Err(ExitCode::from(EXIT_IO));
        }
    }
    let (image, tonemap) = settings(&loaded, args);
    let whole = Tile {
        x: 0,
        y: 0,
        width: image.width,
        height: image.height,
    };
    let region = match (tile, args.region) {
        (Some((k, n, _)), _) => {
            if n > image.height {
                return Err(usage(format!(
                    "cannot cut the image's {} rows into {n} tiles: use at most {} tiles",
                    image.height, image.height
                )));
            }
            let (a, b) = rt_render::share(u64::from(image.height), k, n);
            Tile {
                x: 0,
                y: a as u32,
                width: image.width,
                height: (b - a) as u32,
            }
        }
        (None, Some(r)) => {
            if r.x1 > image.width || r.y1 > image.height {
                return Err(usage(format!(
                    "the region {},{},{},{} reaches past the {}x{} image",
                    r.x0, r.y0, r.x1, r.y1, image.width, image.height
                )));
            }
            Tile {
                x: r.x0,
                y: r.y0,
                width: r.x1 - r.x0,
                height: r.y1 - r.y0,
            }
        }
        (None, None) => whole,
    };
    if region != whole
        && format == OutputFormat::Png
        && !matches!(tonemap, ToneMap::Srgb { .. } | ToneMap::Filmic { .. })
    {
        return Err(usage(
            "the `normalize` tone map divides by the whole image's largest value, which a \
             region does not know: render the region to .exr and `rt merge` the parts, or \
             use --tonemap srgb",
        ));
    }
    // A frame already written whole, at this size, is kept (`--resume`); one of
    // another size, or cut short by something other than rt, is rendered again.
    if let (true, Destination::File(path)) = (args.resume, destination) {
        if rt_render::is_complete_image(path, format, image.width, image.height) {
            let line = format!("frame {frame}: {} is complete, skipped", path.display());
            if let Some(progress) = frames {
                progress.start(frame, region.height);
                progress.bar.inc(u64::from(region.height));
            }
            print_line(args.quiet, frames.map(|f| f.bar), &line);
            return Ok(());
        }
    }
    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
        std::num::NonZero::get,
    );
    let renderer = loaded.renderer(image);
    let own_bar;
    let bar = match frames {
        Some(progress) => {
            progress.start(frame, region.height);
            progress.bar
        }
        None => {
            let show = !args.quiet && std::io::stderr().is_terminal();
            own_bar = progress::bar(u64::from(region.height), show);
            &own_bar
        }
    };

    let start = Instant::now();
    let rendered = rt_render::render_region(
        &renderer,
        region,
        !job.passes.is_empty(),
        threads,
        &progress::Rows(bar),
    )
    .map_err(|err| {
        eprintln!("error: {err}");
        ExitCode::from(EXIT_IO)
    })?;
    if frames.is_none() {
        bar.finish_and_clear();
    }
    let elapsed = start.elapsed();
    let info = exr::ImageInfo {
        width: image.width,
        height: image.height,
        scene_name: job.composition.name().to_owned(),
        scene_hash: job.scene_hash,
        frame,
        aa: image.aa,
        adaptive: image.adaptive.filter(|_| image.aa > 1),
        compat: image.compat,
        tonemap,
        passes: job.passes.clone(),
        sample_peak: rendered.film.sample_peak(),
        tile: tile.map(|(k, n, _)| (k, n)),
    };
    let encoded = match format {
        OutputFormat::Png => Encoded::Png {
            film: &rendered.film,
            tonemap: &tonemap,
            compression: args.png_compression.into(),
        },
        OutputFormat::Exr => Encoded::Exr(exr::Part {
            info: Some(&info),
            x0: region.x,
            y0: region.y,
            film: &rendered.film,
            passes: &rendered.passes,
        }),
    };
    rt_render::write_encoded(&encoded, threads, destination).map_err(|err| {
        eprintln!("error: {err}");
        ExitCode::from(EXIT_IO)
    })?;
    let part = match tile {
        Some((k, n, from)) => format!(
            ", tile {k} of {n} (rows {} to {}{})",
            region.y,
            region.y + region.height - 1,
            from.map_or_else(String::new, |name| format!(", index from {name}"))
        ),
        None if region != whole => format!(
            ", region {},{},{},{}",
            region.x,
            region.y,
            region.x + region.width,
            region.y + region.height
        ),
        None => String::new(),
    };
    let line = stats::summary(
        &destination.shown(),
        &renderer,
        rendered.samples,
        threads,
        elapsed,
    ) + &part;
    print_line(args.quiet, frames.map(|f| f.bar), &line);
    Ok(())
}

/// Prints a line of the summary on stderr (above the bar, where one is drawn),
/// unless `quiet`.
fn print_line(quiet: bool, bar: Option<&indicatif::ProgressBar>, line: &str) {
    if quiet {
        return;
    }
    match bar {
        Some(bar) if !bar.is_hidden() => bar.println(line),
        _ => eprintln!("{line}"),
    }
}

/// An output name with a run of `#` that a frame number replaces.
struct FramePattern {
    before: String,
    width: usize,
    after: String,
}

impl FramePattern {
    /// The pattern in `path`'s last run of `#`, if it has one.
    fn new(path: &Path) -> Option<Self> {
        let text = path.to_str()?;
        let end = text.rfind('#')? + 1;
        let start = text[..end].trim_end_matches('#').len();
        Some(Self {
            before: text[..start].to_owned(),
            width: end - start,
            after: text[end..].to_owned(),
        })
    }

    fn path(&self, frame: u32) -> PathBuf {
        PathBuf::from(format!(
            "{}{frame:0width$}{}",
            self.before,
            self.after,
            width = self.width
        ))
    }
}

/// The scene's image settings with the command line's overrides.
fn settings(loaded: &LoadedScene, args: &RenderArgs) -> (ImageSettings, ToneMap) {
    let adaptive = if args.no_adaptive {
        None
    } else {
        args.adaptive.or(loaded.image.adaptive)
    };
    let compat = match args.compat {
        Some(CompatArg::Rt) => Compat::Rt,
        Some(CompatArg::Original) => Compat::Original,
        None => loaded.image.compat,
    };
    let image = ImageSettings {
        width: args.width.unwrap_or(loaded.image.width),
        height: args.height.unwrap_or(loaded.image.height),
        aa: args.aa.unwrap_or(loaded.image.aa),
        adaptive,
        compat,
    };
    let exposure = args.exposure.unwrap_or(match loaded.tonemap {
        ToneMap::Srgb { exposure } | ToneMap::Filmic { exposure } => exposure,
        ToneMap::Normalize | ToneMap::OriginalNormalize => 0.0,
    });
    // `normalize` is the original's own under its image formation, rt's otherwise.
    let normalize = match compat {
        Compat::Original => ToneMap::OriginalNormalize,
        Compat::Rt => ToneMap::Normalize,
    };
    let tonemap = match args.tonemap {
        Some(ToneMapArg::Normalize) => normalize,
        Some(ToneMapArg::Srgb) => ToneMap::Srgb { exposure },
        Some(ToneMapArg::Filmic) => ToneMap::Filmic { exposure },
        None => match loaded.tonemap {
            ToneMap::Srgb { .. } => ToneMap::Srgb { exposure },
            ToneMap::Filmic { .. } => ToneMap::Filmic { exposure },
            ToneMap::Normalize | ToneMap::OriginalNormalize => normalize,
        },
    };
    (image, tonemap)
}

fn scene_error(err: rt_scene::SceneError) -> ExitCode {
    let code = match err.kind() {
        ErrorKind::Io => EXIT_IO,
        ErrorKind::Invalid => EXIT_INVALID_SCENE,
        ErrorKind::NoSuchFrame => {
            // A frame number the scene does not have is the command line's mistake.
            eprintln!("error: {}", err.one_line());
            return ExitCode::from(EXIT_USAGE);
        }
    };
    if fancy_errors() {
        eprintln!("{:?}", Report::new(err));
    } else {
        eprintln!("{}", err.one_line());
        if let Some(help) = miette::Diagnostic::help(&err) {
            eprintln!("help: {help}");
        }
    }
    ExitCode::from(code)
}
