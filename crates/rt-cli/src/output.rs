//! Writing images: PNG (8-bit, tone-mapped) or EXR (linear f32 RGB), always to a
//! temporary file in the target folder that is renamed into place, so a failed or
//! killed render never leaves a truncated image behind (see `interrupt.rs` for
//! signals and the temporary files a SIGKILL leaves).

use rt_optics::{Film, ToneMap};
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

/// The image formats `rt` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// 8-bit sRGB (or normalised) PNG.
    Png,
    /// OpenEXR, linear f32 RGB, lossless.
    Exr,
}

impl OutputFormat {
    /// The format a file name's extension asks for (case-insensitive).
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(Self::Png),
            "exr" => Some(Self::Exr),
            _ => None,
        }
    }
}

/// How hard the PNG encoder compresses (`--png-compression`); the pixels are the
/// same whichever is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum PngCompression {
    /// The png crate's fdeflate encoder, tuned for PNG: the quickest to write (the
    /// `sphere` scene's whole run, a 400 x 400 image, takes 137 million instructions
    /// instead of 225 million), for files 1.2 to 1.8 times larger.
    Fast,
    /// zlib-style compression at a middle level (the `image` crate's default).
    #[default]
    Balanced,
    /// The smallest files, and the slowest to write.
    High,
}

impl PngCompression {
    fn level(self) -> png::Compression {
        match self {
            PngCompression::Fast => png::Compression::Fast,
            PngCompression::Balanced => png::Compression::Balanced,
            PngCompression::High => png::Compression::High,
        }
    }
}

/// Why an image could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The file system refused.
    #[error("cannot write `{path}`: {source}")]
    Io {
        /// The file being written.
        path: String,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The encoder failed.
    #[error("cannot encode `{path}`: {message}")]
    Encode {
        /// The file being written.
        path: String,
        /// The encoder's message.
        message: String,
    },
}

/// The folder an output file goes into ("." for a bare file name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// True if `path` holds a complete `width` x `height` image of `format`: it exists,
/// has that size, and its decoder reads it to the end (writes are atomic, so a
/// partial file can only come from elsewhere).
pub(crate) fn is_complete_image(
    path: &Path,
    format: OutputFormat,
    width: u32,
    height: u32,
) -> bool {
    if !path.is_file() {
        return false;
    }
    match format {
        OutputFormat::Png => {
            image::open(path).is_ok_and(|img| img.width() == width && img.height() == height)
        }
        OutputFormat::Exr => exr::prelude::read_first_rgba_layer_from_file(
            path,
            |_, _| (),
            |(), _, _: (f32, f32, f32, f32)| {},
        )
        .is_ok_and(|img| {
            let size = img.layer_data.size;
            size.width() == width as usize && size.height() == height as usize
        }),
    }
}

/// Fails early, before rendering, if the output's folder is missing.
pub(crate) fn check_folder(path: &Path) -> Result<(), WriteError> {
    let folder = folder_of(path);
    if folder.is_dir() {
        Ok(())
    } else {
        Err(WriteError::Io {
            path: path.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("the folder `{}` does not exist", folder.display()),
            ),
        })
    }
}

/// Encodes `film` as `format` (a PNG compressed as `compression` says) and stores it
/// at `path` atomically: the bytes go to a temporary file beside it, which is renamed
/// over `path` only when complete.
pub fn write_image(
    film: &Film,
    tonemap: &ToneMap,
    format: OutputFormat,
    compression: PngCompression,
    path: &Path,
) -> Result<(), WriteError> {
    let shown = path.display().to_string();
    let io = |source| WriteError::Io {
        path: shown.clone(),
        source,
    };
    let temp = crate::interrupt::Temporary::create(folder_of(path)).map_err(io)?;
    {
        let mut writer = BufWriter::new(temp.as_file());
        match format {
            OutputFormat::Png => encode_png(film, tonemap, compression, &mut writer),
            OutputFormat::Exr => encode_exr(film, &mut writer),
        }
        .map_err(|e| match e {
            EncodeError::Io(source) => WriteError::Io {
                path: shown.clone(),
                source,
            },
            EncodeError::Other(message) => WriteError::Encode {
                path: shown.clone(),
                message,
            },
        })?;
        writer.flush().map_err(io)?;
    }
    temp.as_file().sync_all().map_err(io)?;
    // The temporary file is deleted on drop if `persist` fails.
    temp.persist(path).map_err(io)?;
    Ok(())
}

/// Why an encoder stopped: the file could not be written (a full disk is this, not
/// an encoding problem), or something else.
enum EncodeError {
    Io(std::io::Error),
    Other(String),
}

impl From<png::EncodingError> for EncodeError {
    fn from(e: png::EncodingError) -> Self {
        match e {
            png::EncodingError::IoError(e) => EncodeError::Io(e),
            e => EncodeError::Other(e.to_string()),
        }
    }
}

impl From<std::io::Error> for EncodeError {
    fn from(e: std::io::Error) -> Self {
        EncodeError::Io(e)
    }
}

impl From<exr::error::Error> for EncodeError {
    fn from(e: exr::error::Error) -> Self {
        match e {
            exr::error::Error::Io(e) => EncodeError::Io(e),
            e => EncodeError::Other(e.to_string()),
        }
    }
}

/// Writes `film` as an 8-bit RGB PNG a row at a time, so no image-sized buffer is
/// allocated after a render (a long render of a large image must not end in an
/// out-of-memory abort): the png crate's stream writer filters, compresses and writes
/// the data in chunks as the rows come. Filters are chosen per row (adaptive, as
/// `image`'s PNG encoder does).
fn encode_png<W: Write>(
    film: &Film,
    tonemap: &ToneMap,
    compression: PngCompression,
    out: &mut W,
) -> Result<(), EncodeError> {
    let (w, h) = (film.width(), film.height());
    let mut encoder = png::Encoder::new(out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(compression.level());
    encoder.set_filter(png::Filter::Adaptive);
    let mut writer = encoder.write_header()?;
    let mut stream = writer.stream_writer()?;
    let mapping = tonemap.mapping(film);
    let row_len = 3 * w as usize;
    let pause = write_pause();
    let mut row = Vec::new();
    row.try_reserve_exact(row_len)
        .map_err(|_| EncodeError::Other(format!("no memory for a row of {row_len} bytes")))?;
    row.resize(row_len, 0);
    for y in 0..h {
        mapping.row(film, y, &mut row);
        stream.write_all(&row)?;
        if let Some(pause) = pause {
            stream.flush()?;
            std::thread::sleep(pause);
        }
    }
    stream.finish()?;
    Ok(writer.finish()?)
}

/// For the tests of interrupts during a write: `RT_TEST_WRITE_PAUSE_MS` makes the
/// PNG writer pause that long after each row (so a signal can be sent while the
/// temporary file is half written). Not for use otherwise.
fn write_pause() -> Option<std::time::Duration> {
    let ms: u64 = std::env::var("RT_TEST_WRITE_PAUSE_MS").ok()?.parse().ok()?;
    Some(std::time::Duration::from_millis(ms.min(10_000)))
}

fn encode_exr<W: Write + Seek>(film: &Film, out: &mut W) -> Result<(), EncodeError> {
    use exr::prelude::*;
    let (w, h) = (film.width() as usize, film.height() as usize);
    let pixels = film.pixels();
    let channels = SpecificChannels::rgb(|pos: Vec2<usize>| {
        let [r, g, b] = pixels[pos.y() * w + pos.x()];
        (r, g, b)
    });
    let layer = Layer::new(
        (w, h),
        LayerAttributes::named("rgb"),
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    Ok(Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(out)?)
}
