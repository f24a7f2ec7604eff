//! Our PNG writer for zlib-style compression levels: the image is cut into bands of
//! rows, and each band is tone-mapped, filtered and deflated on the pool, so that
//! writing a PNG keeps up with a render on every core instead of running on one
//! after it. The bytes depend only on the image and the level, never on the number
//! of threads (bands are cut by the row size alone). Writes what it is given; the
//! temporary file and its renaming are `output.rs`'s.
//!
//! # The format, and why bands may be deflated apart
//!
//! A PNG (ISO/IEC 15948, W3C "Portable Network Graphics Specification", 2nd edition,
//! 2003) is a signature, an `IHDR` chunk, the image data as one zlib stream (RFC 1950)
//! split over any number of `IDAT` chunks, and `IEND`; each chunk carries a CRC-32 of
//! its type and data. The zlib stream's data is the rows, each prefixed by its filter
//! type. A DEFLATE stream (RFC 1951) is a sequence of blocks, only the last marked
//! final; a sync flush ends a block and pads to a byte boundary with an empty stored
//! block, so raw DEFLATE streams of consecutive bands, each ended by a sync flush but
//! the last (ended by a final block), concatenate into one valid stream, as pigz does
//! (Adler, pigz, 2007). The zlib trailer is the Adler-32 of all the data, assembled
//! from the bands' checksums by zlib's `adler32_combine` rule.
//!
//! Filters are chosen per row by the specification's heuristic (the least sum of
//! absolute values of the filtered bytes taken as signed), as libpng and the png
//! crate do; a band re-maps the row above its first to filter against it.

use crate::write::EncodeError;
use flate2::{Compress, Compression, FlushCompress, Status};
use rayon::prelude::*;
use rt_optics::{Film, Rgb8Mapping};
use std::io::Write;

/// The raw bytes a band holds at most (one row if a row is larger): large beside
/// DEFLATE's 32 KiB window, so cutting the stream costs little, and small enough that
/// a 640 x 480 image has a band for each of several threads.
const BAND_BYTES: usize = 96 * 1024;

/// Bands encoded at a time: the memory the writer holds is about this many bands,
/// raw, filtered and compressed, whatever the image's size.
const BANDS_AT_ONCE: usize = 32;

/// The PNG file signature.
const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// Adler-32's modulus (RFC 1950).
const ADLER_BASE: u32 = 65_521;

/// One band's part of the zlib stream: its DEFLATE bytes, and the Adler-32 and length
/// of its filtered data.
struct Band {
    deflated: Vec<u8>,
    adler: u32,
    len: usize,
    rows: u32,
}

/// Writes `film`, tone-mapped by `mapping`, as an 8-bit RGB PNG compressed at zlib
/// `level` (1-9), its bands encoded on the current rayon pool. With `pause` (tests
/// of interrupted writes only), the file is flushed after each band and the writer
/// sleeps that long for each of its rows.
pub(crate) fn encode<W: Write>(
    film: &Film,
    mapping: &Rgb8Mapping,
    level: u32,
    pause: Option<std::time::Duration>,
    out: &mut W,
) -> Result<(), EncodeError> {
    let (width, height) = (film.width(), film.height());
    let row_len = 3 * width as usize;
    out.write_all(&SIGNATURE)?;
    let mut header = Vec::with_capacity(13);
    header.extend_from_slice(&width.to_be_bytes());
    header.extend_from_slice(&height.to_be_bytes());
    // 8 bits a sample, colour type 2 (RGB), deflate, adaptive filters, no interlace.
    header.extend_from_slice(&[8, 2, 0, 0, 0]);
    write_chunk(out, b"IHDR", &header)?;
    let rows_per_band = (BAND_BYTES / (row_len + 1)).max(1) as u32;
    let band_count = height.div_ceil(rows_per_band);
    let mut adler = 1u32;
    let mut first = true;
    for group in (0..band_count).collect::<Vec<_>>().chunks(BANDS_AT_ONCE) {
        let bands: Vec<Band> = group
            .par_iter()
            .map(|&b| {
                let y0 = b * rows_per_band;
                let y1 = (y0 + rows_per_band).min(height);
                encode_band(film, mapping, y0..y1, level, b + 1 == band_count)
            })
            .collect::<Result<_, _>>()?;
        for band in bands {
            adler = adler32_combine(adler, band.adler, band.len);
            let mut data = band.deflated;
            if first {
                data.splice(0..0, zlib_header(level));
                first = false;
            }
            write_chunk(out, b"IDAT", &data)?;
            if let Some(pause) = pause {
                out.flush()?;
                std::thread::sleep(pause * band.rows);
            }
        }
    }
    // The stream's end: the Adler-32 of all the data (an image of no rows has none).
    if first {
        let mut data = zlib_header(level).to_vec();
        data.extend_from_slice(&deflate(&[], level, true)?);
        write_chunk(out, b"IDAT", &data)?;
    }
    write_chunk(out, b"IDAT", &adler.to_be_bytes())?;
    write_chunk(out, b"IEND", &[])?;
    Ok(())
}

/// Tone-maps, filters and deflates rows `rows` (the last band of the image if
/// `last`).
fn encode_band(
    film: &Film,
    mapping: &Rgb8Mapping,
    rows: std::ops::Range<u32>,
    level: u32,
    last: bool,
) -> Result<Band, EncodeError> {
    let row_len = 3 * film.width() as usize;
    let mut above = vec![0u8; row_len];
    if rows.start > 0 {
        mapping.row(film, rows.start - 1, &mut above);
    }
    let mut row = vec![0u8; row_len];
    let count = rows.end - rows.start;
    let mut filtered = Vec::with_capacity(count as usize * (row_len + 1));
    for y in rows {
        mapping.row(film, y, &mut row);
        filter_row(&row, &above, &mut filtered);
        std::mem::swap(&mut row, &mut above);
    }
    Ok(Band {
        deflated: deflate(&filtered, level, last)?,
        adler: adler32(&filtered),
        len: filtered.len(),
        rows: count,
    })
}

/// Appends `row` filtered against `above` (both 3 bytes a pixel): the filter type
/// byte, then the bytes of the filter whose output has the least sum of absolute
/// values as signed bytes. The filters are tried in the order up, sub, average,
/// Paeth (the first of equal sums wins), and a sum of zero (a row like the one above
/// it, as in a plain background) ends the search.
fn filter_row(row: &[u8], above: &[u8], out: &mut Vec<u8>) {
    const ORDER: [u8; 4] = [2, 1, 3, 4];
    let start = out.len() + 1;
    out.resize(start + row.len(), 0);
    let mut best = (u64::MAX, ORDER[0]);
    let mut last = ORDER[0];
    for kind in ORDER {
        apply_filter(kind, row, above, &mut out[start..]);
        last = kind;
        let cost: u64 = out[start..]
            .iter()
            .map(|&b| u64::from((b as i8).unsigned_abs()))
            .sum();
        if cost < best.0 {
            best = (cost, kind);
            if cost == 0 {
                break;
            }
        }
    }
    if best.1 != last {
        apply_filter(best.1, row, above, &mut out[start..]);
    }
    out[start - 1] = best.1;
}

/// Filter `kind` (0 none, 1 sub, 2 up, 3 average, 4 Paeth) of `row` against `above`,
/// into `out`, for 3 bytes a pixel (the specification's section 9). Each filter is
/// its own loop over whole slices, which the compiler vectorises.
fn apply_filter(kind: u8, row: &[u8], above: &[u8], out: &mut [u8]) {
    const BPP: usize = 3;
    let n = row.len();
    let lead = n.min(BPP);
    // The first pixel has no left neighbour: `a = c = 0`.
    let (out_lead, out_rest) = out.split_at_mut(lead);
    let (row_lead, above_lead) = (&row[..lead], &above[..lead]);
    let left = &row[..n - lead];
    let (up, up_left) = (&above[lead..], &above[..n - lead]);
    let rest = &row[lead..];
    match kind {
        0 => out.copy_from_slice(row),
        1 => {
            out_lead.copy_from_slice(row_lead);
            for ((o, &x), &a) in out_rest.iter_mut().zip(rest).zip(left) {
                *o = x.wrapping_sub(a);
            }
        }
        2 => {
            for ((o, &x), &b) in out.iter_mut().zip(row).zip(above) {
                *o = x.wrapping_sub(b);
            }
        }
        3 => {
            for ((o, &x), &b) in out_lead.iter_mut().zip(row_lead).zip(above_lead) {
                *o = x.wrapping_sub(b / 2);
            }
            for (((o, &x), &a), &b) in out_rest.iter_mut().zip(rest).zip(left).zip(up) {
                *o = x.wrapping_sub(average(a, b));
            }
        }
        _ => {
            for ((o, &x), &b) in out_lead.iter_mut().zip(row_lead).zip(above_lead) {
                *o = x.wrapping_sub(b);
            }
            let neighbours = left.iter().zip(up).zip(up_left);
            for ((o, &x), ((&a, &b), &c)) in out_rest.iter_mut().zip(rest).zip(neighbours) {
                *o = x.wrapping_sub(paeth(a, b, c));
            }
        }
    }
}

/// The average filter's predictor, `(a + b) / 2` without widening.
#[inline(always)]
fn average(a: u8, b: u8) -> u8 {
    (a & b) + ((a ^ b) >> 1)
}

/// The Paeth predictor: of left, above and upper left, the one nearest `a + b - c`
/// (ties in that order).
#[inline(always)]
fn paeth(a: u8, b: u8, c: u8) -> u8 {
    // |p - a|, |p - b| and |p - c| for p = a + b - c, without branches.
    let (a16, b16, c16) = (i16::from(a), i16::from(b), i16::from(c));
    let pa = (b16 - c16).abs();
    let pb = (a16 - c16).abs();
    let pc = (a16 + b16 - 2 * c16).abs();
    if pa <= pb && pa <= pc {
        a
    } else if pb <= pc {
        b
    } else {
        c
    }
}

/// `data` as raw DEFLATE at `level`, ended by a final block if `last`, else by a sync
/// flush (so that the next band's stream may follow it).
fn deflate(data: &[u8], level: u32, last: bool) -> Result<Vec<u8>, EncodeError> {
    let mut c = Compress::new(Compression::new(level), false);
    let mut out = Vec::with_capacity(data.len() / 2 + 64);
    let flush = if last {
        FlushCompress::Finish
    } else {
        FlushCompress::Sync
    };
    loop {
        if out.len() == out.capacity() {
            out.reserve(out.capacity().max(64));
        }
        let read = usize::try_from(c.total_in())
            .unwrap_or(data.len())
            .min(data.len());
        let status = c
            .compress_vec(&data[read..], &mut out, flush)
            .map_err(|e| EncodeError::Other(format!("deflate: {e}")))?;
        let all_read = c.total_in() == data.len() as u64;
        match status {
            Status::StreamEnd => return Ok(out),
            // A flush is complete when all input is in and room for output is left.
            Status::Ok | Status::BufError if !last && all_read && out.len() < out.capacity() => {
                return Ok(out);
            }
            Status::Ok | Status::BufError => {}
        }
    }
}

/// The two-byte zlib header (RFC 1950) for DEFLATE with a 32 KiB window, its level
/// field set for `level`.
fn zlib_header(level: u32) -> [u8; 2] {
    let cmf = 0x78u8;
    let flevel: u8 = match level {
        0 | 1 => 0,
        2..=5 => 1,
        6 => 2,
        _ => 3,
    };
    let flg = flevel << 6;
    let check = 31 - ((u16::from(cmf) * 256 + u16::from(flg)) % 31) as u8;
    [cmf, flg + check % 31]
}

/// The Adler-32 checksum of `data` (RFC 1950, section 8.2).
fn adler32(data: &[u8]) -> u32 {
    // 5552 bytes is the most whose sums cannot overflow 32 bits before the modulus.
    let (mut a, mut b) = (1u32, 0u32);
    for run in data.chunks(5552) {
        for &x in run {
            a += u32::from(x);
            b += a;
        }
        a %= ADLER_BASE;
        b %= ADLER_BASE;
    }
    b << 16 | a
}

/// The Adler-32 of two runs of data laid end to end, from each run's checksum and
/// the second's length (zlib's `adler32_combine`, adler32.c, Mark Adler).
fn adler32_combine(first: u32, second: u32, second_len: usize) -> u32 {
    let rem = (second_len % ADLER_BASE as usize) as u32;
    let a1 = first & 0xffff;
    let b1 = first >> 16;
    let (a2, b2) = (second & 0xffff, second >> 16);
    let a = (a1 + a2 + ADLER_BASE - 1) % ADLER_BASE;
    let b = (u64::from(rem) * u64::from(a1) % u64::from(ADLER_BASE)) as u32;
    let b = (b + b1 + b2 + ADLER_BASE - rem) % ADLER_BASE;
    b << 16 | a
}

/// Writes one chunk: its length, type, data and CRC-32 (of type and data).
fn write_chunk<W: Write>(out: &mut W, kind: &[u8; 4], data: &[u8]) -> Result<(), EncodeError> {
    let len = u32::try_from(data.len())
        .map_err(|_| EncodeError::Other(format!("a PNG chunk of {} bytes", data.len())))?;
    let mut crc = crc32fast::Hasher::new();
    crc.update(kind);
    crc.update(data);
    out.write_all(&len.to_be_bytes())?;
    out.write_all(kind)?;
    out.write_all(data)?;
    out.write_all(&crc.finalize().to_be_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adler_checksums_combine_as_if_computed_whole() {
        let data: Vec<u8> = (0..200_000u32).map(|i| (i * 7919 % 251) as u8).collect();
        assert_eq!(adler32(b"Wikipedia"), 0x11e6_0398);
        for cut in [0, 1, 5551, 5552, 65_521, 65_522, 131_042, 199_999, 200_000] {
            let (x, y) = data.split_at(cut);
            assert_eq!(
                adler32_combine(adler32(x), adler32(y), y.len()),
                adler32(&data),
                "cut at {cut}"
            );
        }
    }

    #[test]
    fn zlib_headers_pass_their_check() {
        for level in 0..=9 {
            let [cmf, flg] = zlib_header(level);
            assert_eq!((u16::from(cmf) * 256 + u16::from(flg)) % 31, 0, "{level}");
        }
        assert_eq!(zlib_header(6), [0x78, 0x9c]);
        assert_eq!(zlib_header(9), [0x78, 0xda]);
    }

    #[test]
    fn filters_invert_as_the_specification_says() {
        let row: Vec<u8> = (0..30u8).map(|i| i.wrapping_mul(37)).collect();
        let above: Vec<u8> = (0..30u8)
            .map(|i| i.wrapping_mul(91).wrapping_add(5))
            .collect();
        let mut out = vec![0; 30];
        for kind in 0..5 {
            apply_filter(kind, &row, &above, &mut out);
            // Undo it as a decoder does, left to right.
            let mut back = vec![0u8; 30];
            for i in 0..30 {
                let a = if i >= 3 { back[i - 3] } else { 0 };
                let (b, c) = (above[i], if i >= 3 { above[i - 3] } else { 0 });
                let pred = match kind {
                    0 => 0,
                    1 => a,
                    2 => b,
                    3 => ((u16::from(a) + u16::from(b)) / 2) as u8,
                    _ => paeth(a, b, c),
                };
                back[i] = out[i].wrapping_add(pred);
            }
            assert_eq!(back, row, "filter {kind}");
        }
    }
}
