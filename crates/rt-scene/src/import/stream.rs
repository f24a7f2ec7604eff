//! A mesh file read as a stream: the bytes of the file (decompressed on the fly if it
//! is gzip-compressed) through a buffer, and text line by line, so an import never
//! holds the whole file, compressed or not. For the 871,414-triangle Stanford dragon,
//! an ASCII PLY file of 34 MB (8 MB compressed), that is 48 bytes a triangle not held
//! while the file is parsed; the import's peak is then in the BVH build.
//!
//! Only an error needs the whole text, for its snippet (and to place a face's problem
//! at its word): [`Input::fail`] reads the file again. (So only regular files are
//! streamed; the importer reads a pipe or a device whole first.) It reports what a reader that
//! first unpacked and checked the whole file would: a gzip stream that is truncated or
//! corrupt, then a byte that is not UTF-8, before any problem found in the text.

use super::{GZIP_MAGIC, Problem, gunzip, gzip_size_hint, into_text};
use crate::SceneError;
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

    /// The whole file's (decompressed) bytes, read again: for an error.
    fn read_again(&self) -> Result<Vec<u8>, SceneError> {
        let data = match self.origin {
            Origin::File(path) => {
                std::fs::read(path).map_err(|e| SceneError::file_io("mesh file", self.name, &e))?
            }
            Origin::Memory(data) => data.to_vec(),
        };
        if self.gzip {
            gunzip(&data, self.name)
        } else {
            Ok(data)
        }
    }

    /// The error for `problem`, found in a file of text, shown in the file's text,
    /// which is read again for it (see the module docs for what comes first).
    /// `help` is what to say if the file turns out not to be UTF-8.
    pub(crate) fn fail(&self, problem: Problem, help: &str) -> SceneError {
        if let Problem::Done(err) = problem {
            return err;
        }
        let data = match self.read_again() {
            Ok(data) => data,
            Err(err) => return err,
        };
        match into_text(data, self.name, help) {
            // A `Problem::Read` (the first read failed where the second did not) is
            // reported as it is.
            Ok(text) => problem.into_error(self.name, text),
            Err(err) => err,
        }
    }

    /// The error for `problem`, found in a PLY file's header or binary data: shown in
    /// `text` (the header), unless the gzip stream the file is turns out truncated or
    /// corrupt (only a gzip file is read again).
    pub(crate) fn fail_in(&self, problem: Problem, text: String) -> SceneError {
        if let Problem::Done(err) = problem {
            return err;
        }
        if self.gzip {
            if let Err(err) = self.read_again() {
                return err;
            }
        }
        problem.into_error(self.name, text)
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
    /// [`Problem::NotText`].
    pub(crate) fn next_line(&mut self) -> Result<Option<(usize, &str)>, Problem> {
        let mut bytes = std::mem::take(&mut self.line).into_bytes();
        bytes.clear();
        let n = self
            .reader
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
        }
        self.line = String::from_utf8(bytes).map_err(|_| Problem::NotText)?;
        Ok(Some((at, &self.line)))
    }

    /// The line [`Lines::next_line`] gave last (empty before the first).
    pub(crate) fn current(&self) -> &str {
        &self.line
    }
}
