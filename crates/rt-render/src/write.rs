//! Writing images: PNG (8-bit, tone-mapped) or EXR (linear f32 RGB), always to a
//! temporary file in the target folder that is renamed into place, so a failed or
//! killed render never leaves a truncated image behind (see [`crate::atomic`]).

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

/// How hard the PNG encoder compresses (`rt`'s `--png-compression`); the pixels are the
/// same whichever is chosen, and so are the bytes at any thread count.
///
/// Measured by `cargo bench -p rt-cli --bench png` (tone map, filters and
/// compression of a film in memory): a 400 x 400 film like the `sphere` demo's takes
/// 4.0 ms fast, 7.0 ms balanced (3.8 ms on 2 threads) and 23.6 ms high on one thread;
/// balanced files of the 16 original demos total 463 KB (zlib level 6 gave 430 KB for
/// 1.5 times the time).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PngCompression {
    /// The png crate's fdeflate encoder, tuned for PNG, on one thread: the quickest on
    /// one core, for files 1.1 to 1.9 times larger than balanced.
    Fast,
    /// zlib level 3, bands of rows filtered and compressed on every thread.
    #[default]
    Balanced,
    /// zlib level 9 in bands on every thread: the smallest files, the slowest to write.
    High,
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
pub fn is_complete_image(path: &Path, format: OutputFormat, width: u32, height: u32) -> bool {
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
///
/// # Errors
///
/// [`WriteError::Io`] naming the missing folder.
pub fn check_folder(path: &Path) -> Result<(), WriteError> {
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

/// Encodes `film` as `format` (a PNG compressed as `compression` says, on `threads`
/// threads) and stores it at `path` atomically: the bytes go to a temporary file
/// beside it, which is renamed over `path` only when complete. The bytes written do
/// not depend on `threads`. An EXR written here holds the colour alone, with no
/// record of the scene (see [`crate::exr`] for EXR parts that have one).
///
/// # Errors
///
/// The file system's refusal, or the encoder's.
pub fn write_image(
    film: &Film,
    tonemap: &ToneMap,
    format: OutputFormat,
    compression: PngCompression,
    threads: usize,
    path: &Path,
) -> Result<(), WriteError> {
    let image = match format {
        OutputFormat::Png => Encoded::Png {
            film,
            tonemap,
            compression,
        },
        OutputFormat::Exr => Encoded::Exr(crate::exr::Part {
            info: None,
            x0: 0,
            y0: 0,
            film,
            passes: &[],
        }),
    };
    write_encoded(&image, threads, Destination::File(path))
}

/// An image ready to encode.
pub enum Encoded<'a> {
    /// A film tone-mapped to an 8-bit PNG.
    Png {
        /// The linear image.
        film: &'a Film,
        /// How it becomes 8-bit.
        tonemap: &'a ToneMap,
        /// How hard to compress it.
        compression: PngCompression,
    },
    /// A whole image or a part of one as EXR.
    Exr(crate::exr::Part<'a>),
}

/// Where an image goes.
#[derive(Clone, Copy, Debug)]
pub enum Destination<'a> {
    /// A file, written atomically.
    File(&'a Path),
    /// Standard output, written in one go once the image is encoded.
    Stdout,
}

impl Destination<'_> {
    /// The name messages give it.
    pub fn shown(&self) -> String {
        match self {
            Destination::File(path) => path.display().to_string(),
            Destination::Stdout => "standard output".to_owned(),
        }
    }
}

/// Something an encoder can write to and seek in (EXR needs to seek).
pub(crate) trait WriteSeek: Write + Seek + Send {}
impl<T: Write + Seek + Send> WriteSeek for T {}

/// Encodes `image` (PNG compression on `threads` threads) into `destination`: a file
/// through a temporary file renamed into place when complete, standard output in one
/// write once the whole image is encoded (a failed encode writes nothing). The bytes
/// do not depend on `threads`.
///
/// # Errors
///
/// The file system's refusal, or the encoder's.
pub fn write_encoded(
    image: &Encoded<'_>,
    threads: usize,
    destination: Destination<'_>,
) -> Result<(), WriteError> {
    let shown = destination.shown();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| WriteError::Encode {
            path: shown.clone(),
            message: format!("cannot start {threads} threads: {e}"),
        })?;
    let io = |source| WriteError::Io {
        path: shown.clone(),
        source,
    };
    let encode = |out: &mut dyn WriteSeek| -> Result<(), WriteError> {
        let mut out = out;
        match image {
            Encoded::Png {
                film,
                tonemap,
                compression,
            } => pool.install(|| encode_png(film, tonemap, *compression, &mut out)),
            Encoded::Exr(part) => crate::exr::encode(part, &mut out),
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
        })
    };
    match destination {
        Destination::Stdout => {
            let mut bytes = std::io::Cursor::new(Vec::new());
            encode(&mut bytes)?;
            let mut stdout = std::io::stdout().lock();
            stdout.write_all(bytes.get_ref()).map_err(io)?;
            stdout.flush().map_err(io)?;
        }
        Destination::File(path) => {
            let temp = crate::atomic::Temporary::create(folder_of(path)).map_err(io)?;
            {
                let mut writer = BufWriter::new(temp.as_file());
                encode(&mut writer)?;
                writer.flush().map_err(io)?;
            }
            temp.as_file().sync_all().map_err(io)?;
            // The temporary file is deleted on drop if `persist` fails.
            temp.persist(path).map_err(io)?;
        }
    }
    Ok(())
}

/// The bytes of the PNG file [`write_image`] writes for `film`, in memory (for
/// benchmarks and tools): the same bytes whatever `threads`.
///
/// # Errors
///
/// The encoder's message if it fails (it does not on a valid film).
pub fn png_bytes(
    film: &Film,
    tonemap: &ToneMap,
    compression: PngCompression,
    threads: usize,
) -> Result<Vec<u8>, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    pool.install(|| encode_png(film, tonemap, compression, &mut out))
        .map_err(|e| match e {
            EncodeError::Io(e) => e.to_string(),
            EncodeError::Other(message) => message,
        })?;
    Ok(out)
}

/// Why an encoder stopped: the file could not be written (a full disk is this, not
/// an encoding problem), or something else.
pub(crate) enum EncodeError {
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

/// Writes `film` as an 8-bit RGB PNG. At the zlib-style levels (balanced, high) our
/// writer (`png.rs`) encodes bands of rows on the pool; the fast level streams rows
/// through the png crate's fdeflate encoder, which is quicker on one core than the
/// bands are on two. Neither holds an image-sized buffer after a render (a long
/// render of a large image must not end in an out-of-memory abort).
fn encode_png<W: Write>(
    film: &Film,
    tonemap: &ToneMap,
    compression: PngCompression,
    out: &mut W,
) -> Result<(), EncodeError> {
    let mapping = tonemap.mapping(film);
    let pause = write_pause();
    let level = match compression {
        PngCompression::Fast => return encode_png_fast(film, &mapping, pause, out),
        PngCompression::Balanced => 3,
        PngCompression::High => 9,
    };
    crate::png::encode(film, &mapping, level, pause, out)
}

/// The fast level: rows streamed through the png crate's writer, which filters,
/// compresses and writes them in chunks as they come (filters chosen per row,
/// adaptive, as `image`'s PNG encoder does).
fn encode_png_fast<W: Write>(
    film: &Film,
    mapping: &rt_optics::Rgb8Mapping,
    pause: Option<std::time::Duration>,
    out: &mut W,
) -> Result<(), EncodeError> {
    let (w, h) = (film.width(), film.height());
    let mut encoder = png::Encoder::new(out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Adaptive);
    let mut writer = encoder.write_header()?;
    let mut stream = writer.stream_writer()?;
    let row_len = 3 * w as usize;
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
