//! A mesh file read as a stream: the bytes of the file (decompressed on the fly if it
//! is gzip-compressed) through a buffer, and text line by line, so an import never
//! holds the whole file, compressed or not. For the 871,414-triangle Stanford dragon,
//! an ASCII PLY file of 34 MB (8 MB compressed), that is 48 bytes a triangle not held
//! while the file is parsed; the import's peak is then in the BVH build.
//!
//! Only an error needs the text again, for its snippet (and to place a face's
//! problem at its word): [`Input::fail`] streams the file again up to a few KiB past
//! the problem and keeps only those around it, so the error of a gigabyte file (or
//! of a gzip bomb) costs kilobytes. (So only regular files are streamed; the importer
//! reads a pipe or a device whole first.) The problem reported is the first in the
//! file's order: a bad statement before a corrupt stretch of gzip data is reported,
//! and the data past it is never decompressed. A line longer than [`MAX_LINE`] bytes,
//! and a PLY header longer than [`MAX_HEADER`], are refused (a stream of NULs has no
//! line breaks to stop at).

use super::{GZIP_MAGIC, Problem, gzip_size_hint};
use crate::SceneError;
use crate::error::Window;
use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::Path;

/// The size of the read buffers (of the file, and of its decompressed bytes).
const BUFFER: usize = 1 << 14;

/// Where a mesh file's bytes are.
#[derive(Clone, Copy)]
pub(crate) enum Origin<'a> {
    /// In a file.
    File(&'a Path),
    /// In memory.
    Memory(&'a [u8]),
}

/// A mesh file opened for reading: its bytes as a stream, and what is needed to read
/// them again for an error.
pub(crate) struct Input<'a> {
    origin: Origin<'a>,
    gzip: bool,
    /// The name errors give the file.
    pub(crate) name: &'a str,
    reader: Box<dyn BufRead + 'a>,
    /// An estimate of the (decompressed) size in bytes, to reserve by: the exact size
    /// of a plain file; for a gzip file its trailer's claim, at most 64 times the
    /// compressed size (a lying trailer reserves little, a true one saves the doubling
    /// growth of the arrays read).
    size_hint: usize,
}

impl<'a> Input<'a> {
    /// Opens the bytes at `origin`, to be decompressed if `gzip` (as the file name
    /// says); a file whose first bytes disagree with its name is an error.
    pub(crate) fn open(origin: Origin<'a>, gzip: bool, name: &'a str) -> Result<Self, SceneError> {
        let io_error = |e: std::io::Error| SceneError::file_io("mesh file", name, &e);
        let (mut raw, size): (Box<dyn BufRead + 'a>, usize) = match origin {
            Origin::File(path) => {
                let mut file = File::open(path).map_err(io_error)?;
                let size = file.metadata().map_or(0, |m| m.len());
                let size = usize::try_from(size).unwrap_or(usize::MAX);
                let size = if gzip {
                    gzip_size_hint(gzip_trailer(&mut file, size), size)
                } else {
                    size
                };
                (Box::new(BufReader::with_capacity(BUFFER, file)), size)
            }
            Origin::Memory(data) => {
                let size = if gzip {
                    gzip_size_hint(data.last_chunk::<4>().copied(), data.len())
                } else {
                    data.len()
                };
                (Box::new(data), size)
            }
        };
        let head = raw.fill_buf().map_err(io_error)?;
        let compressed = head.starts_with(&GZIP_MAGIC);
        if gzip && !compressed {
            return Err(super::not_gzip(name));
        }
        if !gzip && compressed {
            return Err(super::gzip_unnamed(name));
        }
        let reader: Box<dyn BufRead + 'a> = if gzip {
            // All members, as `gzip -d` does.
            Box::new(BufReader::with_capacity(
                BUFFER,
                flate2::bufread::MultiGzDecoder::new(raw),
            ))
        } else {
            raw
        };
        Ok(Input {
            origin,
            gzip,
            name,
            reader,
            size_hint: size,
        })
    }

    /// The estimated size of the (decompressed) bytes; see [`Input::size_hint`].
    pub(crate) fn size_hint(&self) -> usize {
        self.size_hint
    }

    /// The stream of (decompressed) bytes.
    pub(crate) fn reader(&mut self) -> &mut (dyn BufRead + 'a) {
        &mut *self.reader
    }

    /// The rest of the bytes, appended to `out`.
    pub(crate) fn read_rest(&mut self, out: &mut Vec<u8>) -> Result<(), Problem> {
        self.reader
            .read_to_end(out)
            .map(|_| ())
            .map_err(Problem::Read)
    }

    /// The text from here on, line by line; `at` is the byte offset reached so far.
    pub(crate) fn lines(&mut self, at: usize) -> Lines<'_> {
        Lines {
            reader: &mut *self.reader,
            line: String::new(),
            next: at,
        }
    }

    /// The error for `problem`, found in a file of text, shown in the file's text
    /// around it, which is read again (streamed, up to a little past the problem) for
    /// it. `help` is what to say of a line that is not UTF-8.
    pub(crate) fn fail(&self, problem: Problem, help: &str) -> SceneError {
        let problem = match self.finished(problem) {
            Ok(err) => return err,
            Err(problem) => problem,
        };
        let Some(at) = problem.offset() else {
            return problem.into_error(self.name, &Window::whole(""), help);
        };
        match self.read_around(at) {
            Ok(snippet) => problem.into_error(self.name, &snippet.window(), help),
            Err(err) => err,
        }
    }

    /// The error for `problem`, found in a PLY file's header or binary data: shown in
    /// `text` (the header, at most [`MAX_HEADER`] bytes).
    pub(crate) fn fail_in(&self, problem: Problem, text: &str) -> SceneError {
        let problem = match self.finished(problem) {
            Ok(err) => return err,
            Err(problem) => problem,
        };
        problem.into_error(self.name, &Window::whole(text), "")
    }

    /// The error for a problem that needs no text: a gzip stream found truncated or
    /// corrupt (by the decoder, on the way), or an error already made.
    fn finished(&self, problem: Problem) -> Result<SceneError, Problem> {
        match problem {
            Problem::Read(e) if self.gzip => Ok(super::gzip_read_error(&e, self.name)),
            Problem::Done(err) => Ok(err),
            problem => Err(problem),
        }
    }

    /// The file's text around byte `at`, read again from the start.
    fn read_around(&self, at: usize) -> Result<Snippet, SceneError> {
        let io_error = |e: std::io::Error| SceneError::file_io("mesh file", self.name, &e);
        let raw: Box<dyn Read + '_> = match self.origin {
            Origin::File(path) => Box::new(File::open(path).map_err(io_error)?),
            Origin::Memory(data) => Box::new(data),
        };
        let mut reader: Box<dyn Read + '_> = if self.gzip {
            Box::new(flate2::read::MultiGzDecoder::new(raw))
        } else {
            raw
        };
        let start = at.saturating_sub(SNIPPET_BYTES);
        let mut skipped = Skipped::default();
        let mut buf = vec![0u8; BUFFER];
        let mut left = start;
        while left > 0 {
            let n = reader
                .read(&mut buf[..left.min(BUFFER)])
                .map_err(io_error)?;
            if n == 0 {
                break;
            }
            skipped.count(&buf[..n]);
            left -= n;
        }
        let mut bytes = Vec::with_capacity(2 * SNIPPET_BYTES);
        reader
            .take((at - start + SNIPPET_BYTES) as u64)
            .read_to_end(&mut bytes)
            .map_err(io_error)?;
        Ok(Snippet::of(&bytes, start - left, skipped))
    }
}

/// The bytes of text shown around a problem, each side (the excerpt shows a few
/// lines of them).
const SNIPPET_BYTES: usize = 8 << 10;

/// The most bytes of a PLY header.
pub(crate) const MAX_HEADER: usize = 1 << 20;

/// The most bytes of one line of a text mesh or material file.
pub(crate) const MAX_LINE: usize = 1 << 20;

/// What is known of the text before a snippet: its lines and the characters of the
/// last one.
#[derive(Clone, Copy, Default)]
struct Skipped {
    lines: usize,
    column: usize,
}

impl Skipped {
    fn count(&mut self, bytes: &[u8]) {
        for &b in bytes {
            if b == b'\n' {
                self.lines += 1;
                self.column = 0;
            } else if b & 0xc0 != 0x80 {
                self.column += 1; // a character starts here
            }
        }
    }
}

/// Some text of a file, around a problem, for its error.
pub(crate) struct Snippet {
    text: String,
    offset: usize,
    skipped: Skipped,
}

impl Snippet {
    /// The text of `bytes` around byte `at`.
    pub(crate) fn around(bytes: &[u8], at: usize) -> Snippet {
        let at = at.min(bytes.len());
        let start = at.saturating_sub(SNIPPET_BYTES);
        let end = (at + SNIPPET_BYTES).min(bytes.len());
        let mut skipped = Skipped::default();
        skipped.count(&bytes[..start]);
        Snippet::of(&bytes[start..end], start, skipped)
    }

    /// The snippet of `bytes`, which start at byte `offset` of the file, after
    /// `skipped`. A character cut at the start is left out; bytes that are not UTF-8
    /// become U+FFFD (only at or past the problem: the text before it was read).
    fn of(bytes: &[u8], offset: usize, mut skipped: Skipped) -> Snippet {
        let lead = bytes
            .iter()
            .take_while(|&&b| b & 0xc0 == 0x80)
            .count()
            .min(3);
        if lead > 0 {
            skipped.column += 1;
        }
        Snippet {
            text: String::from_utf8_lossy(&bytes[lead..]).into_owned(),
            offset: offset + lead,
            skipped,
        }
    }

    /// The snippet as an error's window.
    pub(crate) fn window(&self) -> Window<'_> {
        Window {
            text: &self.text,
            offset: self.offset,
            line: self.skipped.lines,
            column: self.skipped.column,
        }
    }
}

/// The last four bytes of `file` of `size` bytes (a gzip file's trailer size, see
/// [`gzip_size_hint`]), leaving the file at its start; `None` if they cannot be read.
fn gzip_trailer(file: &mut File, size: usize) -> Option<[u8; 4]> {
    let mut trailer = [0u8; 4];
    let read =
        size >= 4 && file.seek(SeekFrom::End(-4)).is_ok() && file.read_exact(&mut trailer).is_ok();
    let rewound = file.seek(SeekFrom::Start(0)).is_ok();
    (read && rewound).then_some(trailer)
}

/// Text read line by line from a stream, each line's bytes checked to be UTF-8.
pub(crate) struct Lines<'r> {
    reader: &'r mut dyn BufRead,
    /// The current line, without its line break.
    line: String,
    /// The byte offset of the next line.
    next: usize,
}

impl Lines<'_> {
    /// The next line without its line break (`\n` or `\r\n`), with the byte offset it
    /// starts at; `None` at the end of the text. A line that is not UTF-8 is
    /// [`Problem::NotText`]; one longer than [`MAX_LINE`] bytes is refused.
    pub(crate) fn next_line(&mut self) -> Result<Option<(usize, &str)>, Problem> {
        let mut bytes = std::mem::take(&mut self.line).into_bytes();
        bytes.clear();
        let n = Read::take(&mut *self.reader, MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut bytes)
            .map_err(Problem::Read)?;
        if n == 0 {
            return Ok(None);
        }
        let at = self.next;
        self.next += n;
        if bytes.last() == Some(&b'\n') {
            bytes.pop();
            if bytes.last() == Some(&b'\r') {
                bytes.pop();
            }
        } else if n > MAX_LINE {
            return Err(Problem::At {
                span: at..at + 1,
                message: format!(
                    "this line is longer than {} MiB, the most a line of a mesh or material file may hold",
                    MAX_LINE >> 20
                ),
                label: "the line that starts here".to_owned(),
                help: Some(
                    "a text mesh file holds one short statement a line; is this a binary file?"
                        .to_owned(),
                ),
            });
        }
        self.line = String::from_utf8(bytes).map_err(|e| {
            let valid = e.utf8_error().valid_up_to();
            Problem::NotText {
                at: at + valid,
                byte: e.as_bytes()[valid],
            }
        })?;
        Ok(Some((at, &self.line)))
    }

    /// The line [`Lines::next_line`] gave last (empty before the first).
    pub(crate) fn current(&self) -> &str {
        &self.line
    }
}
