//! Merging EXR parts of one image (tiles, regions, or a whole render) back into the
//! image, checked first: the parts must come from one image (the same scene file,
//! frame, size and settings, as their [`ImageInfo`] records say) and cover it
//! exactly once. Only then are their pixels decoded, so a wrong file costs its
//! header, not its pixels. Written by [`crate::write_encoded`], the merged image is
//! the bytes of rendering it in one go.

use crate::exr::{self, ImageInfo, PartFile};
use rt_optics::{Film, PassPixel};
use std::path::PathBuf;

/// The most parts one merge takes: as many as the tiles an image may be cut into.
pub const MAX_PARTS: usize = 65_536;

/// The most tiles or pixels one message lists before "and N more".
const LISTED: usize = 8;

/// What kind of problem stopped a merge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MergeErrorKind {
    /// More than [`MAX_PARTS`] parts, or none.
    TooMany,
    /// A part cannot be read: missing, not an EXR written by rt, damaged or cut
    /// short, or of an image too large; or the merged image has no memory.
    Unreadable,
    /// The parts do not make one image: of different images or settings, a tile
    /// missing or given twice, parts that overlap or leave pixels uncovered.
    Mismatch,
}

/// Why a merge stopped, naming the parts concerned.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct MergeError {
    /// What kind of problem it is.
    pub kind: MergeErrorKind,
    /// What is wrong, naming the files.
    pub message: String,
}

impl MergeError {
    fn new(kind: MergeErrorKind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }
}

/// The image the parts make.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    /// What the image is: the parts' record, with no tile and the largest of their
    /// sample peaks.
    pub info: ImageInfo,
    /// The whole image, its sample peak set.
    pub film: Film,
    /// Its passes, one a pixel (empty if the parts have none).
    pub passes: Vec<PassPixel>,
    /// The number of parts.
    pub parts: usize,
}

/// Reads, checks and merges the EXR parts at `paths` (in any order).
///
/// # Errors
///
/// A [`MergeError`] naming the parts concerned; nothing is decoded past the first
/// problem found in the headers.
pub fn merge_parts(paths: &[PathBuf]) -> Result<Merged, MergeError> {
    use MergeErrorKind::{Mismatch, TooMany, Unreadable};
    if paths.is_empty() || paths.len() > MAX_PARTS {
        return Err(MergeError::new(
            TooMany,
            format!(
                "{} parts given; a merge takes 1 to {MAX_PARTS}",
                paths.len()
            ),
        ));
    }
    let mut parts = Vec::with_capacity(paths.len());
    for path in paths {
        parts.push(exr::read_header(path).map_err(|e| MergeError::new(Unreadable, e.to_string()))?);
    }
    // A fixed order, so that messages and the merged record do not depend on the
    // order the files were listed in.
    parts.sort_by(|a, b| a.path.cmp(&b.path));
    let mismatch = |m: String| MergeError::new(Mismatch, m);
    check_one_image(&parts).map_err(mismatch)?;
    check_tiles(&parts).map_err(mismatch)?;
    check_cover(&parts).map_err(mismatch)?;

    let first = &parts[0].info;
    let (width, height) = (first.width, first.height);
    let no_memory = || {
        MergeError::new(
            Unreadable,
            format!("a {width}x{height} image needs more memory than the system gives"),
        )
    };
    let mut film = Film::try_new(width, height).map_err(|_| no_memory())?;
    let mut passes = Vec::new();
    if !first.passes.is_empty() {
        let n = film.pixels().len();
        passes.try_reserve_exact(n).map_err(|_| no_memory())?;
        passes.resize(n, PassPixel::default());
    }
    let mut peak: Option<f32> = None;
    for part in &parts {
        let (colour, part_passes) =
            exr::read_pixels(part).map_err(|e| MergeError::new(Unreadable, e.to_string()))?;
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
    Ok(Merged {
        info: ImageInfo {
            sample_peak: peak,
            tile: None,
            ..first.clone()
        },
        film,
        passes,
        parts: parts.len(),
    })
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
        let (a, b) = crate::share(height, k, n);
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
                let (a, b) = crate::share(height, k, n);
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
