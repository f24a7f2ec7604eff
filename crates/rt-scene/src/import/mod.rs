//! Mesh import: Wavefront OBJ (with MTL material libraries) and PLY (ASCII and binary,
//! either byte order), each optionally gzip-compressed, read into an
//! [`rt_geom::Mesh`]. This is the only place meshes are read from files; it may not
//! panic on any input, and every error names the file and, in text, the line and
//! column.
//!
//! The format follows the file name: `.obj`, `.ply`, `.obj.gz`, `.ply.gz` (any case).
//! Both formats have their own small parsers here rather than going through tobj or
//! ply-rs-bw (see the module docs of `obj` and `ply` for why): they report every
//! problem at its word, read coordinates as `f64`, and never size a buffer by a count
//! the file claims.
//!
//! What is read, in both formats:
//! - Points, in file order (mesh point `i` is the file's vertex `i`, which OBJ numbers
//!   from 1 and PLY from 0). A coordinate that is NaN or infinite is an error.
//! - Faces of three or more points, counter-clockwise seen from outside. A convex
//!   polygon becomes one face, split into a fan of triangles from its first point. A
//!   polygon that is not convex is fanned all the same, one face per triangle, as
//!   most importers do: its triangles may then overlap or face the wrong way, which
//!   makes the mesh open (see [`rt_geom::Mesh::is_closed`]). Faces with fewer than
//!   three points, repeated points or points out of range are errors, and so are
//!   faces without area unless [`ImportOptions::skip_degenerate_faces`] leaves them
//!   out.
//! - Vertex normals, kept only if every point a face uses has exactly one, non-zero
//!   normal; otherwise (no normals, some missing, an OBJ point given different normals
//!   at different corners) the mesh has none, and shading uses geometric normals.
//!   Points no face uses get `+z`, which no triangle interpolates.
//!
//! In a `.gz` file, lines and columns are those of the decompressed text.

mod obj;
mod ply;
mod stream;

use crate::SceneError;
use crate::error::Window;
use rt_geom::{Mesh, MeshBuilder, MeshError, SurfaceTag};
use rt_math::{DVec2, DVec3};
use rt_optics::Rgb;
use std::fmt;
use std::ops::Range;
use std::path::Path;
use stream::{Input, Origin};

/// The mesh formats read, chosen by file name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ (`.obj`), with materials from the MTL files it names.
    Obj,
    /// Stanford PLY (`.ply`), ASCII or binary.
    Ply,
}

impl MeshFormat {
    /// The format a file name asks for, and whether the file is gzip-compressed (the
    /// name ends in `.gz` after the format's own extension); `None` for other names.
    /// Case is ignored.
    pub fn from_name(name: &str) -> Option<(MeshFormat, bool)> {
        let lower = name.to_ascii_lowercase();
        let (stem, gzip) = match lower.strip_suffix(".gz") {
            Some(stem) => (stem, true),
            None => (lower.as_str(), false),
        };
        if stem.ends_with(".obj") {
            Some((MeshFormat::Obj, gzip))
        } else if stem.ends_with(".ply") {
            Some((MeshFormat::Ply, gzip))
        } else {
            None
        }
    }
}

/// How faces that name an OBJ material (`usemtl NAME`) are tagged. PLY files have no
/// materials: all their faces get [`ImportOptions::default_tag`].
#[derive(Clone, Copy, Default)]
pub enum MaterialTags<'a> {
    /// Every face gets the default tag; `usemtl` lines are checked but ignored.
    #[default]
    Ignore,
    /// The materials the faces use that a loaded MTL file defines are numbered in
    /// the order the file first uses them: the `i`-th entry of
    /// [`ImportedMesh::materials`] gets tag `first + i`. A scene builder passes the
    /// tag its next new material will have, then creates one material per entry from
    /// its diffuse colour. Faces with a material no MTL file defines (or no MTL file
    /// found) get the default tag.
    Numbered {
        /// The tag of the first material.
        first: SurfaceTag,
    },
    /// The caller's choice by material name, `None` for the default tag. Called once
    /// for each distinct name, in the order of first use, whether or not an MTL file
    /// defines it.
    ByName(&'a dyn Fn(&str) -> Option<SurfaceTag>),
}

impl fmt::Debug for MaterialTags<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MaterialTags::Ignore => f.write_str("Ignore"),
            MaterialTags::Numbered { first } => {
                f.debug_struct("Numbered").field("first", first).finish()
            }
            MaterialTags::ByName(_) => f.write_str("ByName(..)"),
        }
    }
}

/// How a mesh file is turned into a [`Mesh`]: which surface tags its faces get.
#[derive(Clone, Copy, Debug, Default)]
pub struct ImportOptions<'a> {
    /// The tag of faces without a material of their own (all of a PLY file's).
    pub default_tag: SurfaceTag,
    /// How OBJ materials become tags.
    pub materials: MaterialTags<'a>,
    /// Leave out faces without area (their vertices coincide or lie on one line)
    /// instead of rejecting the file. Scanned models often hold a few: the Stanford
    /// dragon has 108 among 871,414. Off by default, since in a hand-made mesh such a
    /// face is a mistake worth seeing. Faces left out are not numbered, so the mesh's
    /// face numbers no longer follow the file's.
    pub skip_degenerate_faces: bool,
    /// Build a compact mesh (`Some(true)`, see `rt_geom::MeshBuilder::compact`: about
    /// 40 instead of about 110 bytes per triangle, for somewhat lower ray throughput)
    /// or the faster layout (`Some(false)`); `None`, the default: compact from
    /// `rt_geom::mesh::COMPACT_FROM` triangles.
    pub compact: Option<bool>,
    /// Shade smoothly with normals averaged from the faces where the file gives none
    /// (see `rt_geom::MeshBuilder::smooth`).
    pub smooth: bool,
    /// The most vertices, and the most faces, a file may hold; `None`, the default:
    /// [`MAX_ELEMENTS`]. A file past it is refused where it says so (a PLY header's
    /// count, the OBJ line one past it) before its arrays are allocated: a 4.6 MB
    /// `.ply.gz` may declare, and hold, 400 million vertices.
    pub max_elements: Option<usize>,
}

/// The most vertices, and the most faces, a mesh file may hold unless
/// [`ImportOptions::max_elements`] says otherwise: 50 million (the Stanford dragon has
/// 437,645 vertices and 871,414 faces; a mesh at the limit takes 3-6 GB once built).
pub const MAX_ELEMENTS: usize = 50_000_000;

impl<'a> ImportOptions<'a> {
    /// Builds compact meshes (`true`) or the faster layout (`false`), whatever their
    /// size.
    pub fn with_compact(mut self, compact: bool) -> Self {
        self.compact = Some(compact);
        self
    }

    /// Computes vertex normals from the faces where the file has none (`true`).
    pub fn with_smooth(mut self, smooth: bool) -> Self {
        self.smooth = smooth;
        self
    }

    /// Faces without a material of their own get `tag`.
    pub fn with_default_tag(mut self, tag: SurfaceTag) -> Self {
        self.default_tag = tag;
        self
    }

    /// OBJ materials become tags as `materials` says.
    pub fn with_materials(mut self, materials: MaterialTags<'a>) -> Self {
        self.materials = materials;
        self
    }

    /// A file may hold at most `max` vertices and `max` faces (see
    /// [`ImportOptions::max_elements`]).
    pub fn with_max_elements(mut self, max: usize) -> Self {
        self.max_elements = Some(max);
        self
    }

    /// The most vertices, and faces, a file may hold.
    pub(crate) fn element_limit(&self) -> usize {
        self.max_elements.unwrap_or(MAX_ELEMENTS)
    }

    /// Faces without area are left out (`true`) or rejected (`false`, the default).
    pub fn with_skip_degenerate_faces(mut self, skip: bool) -> Self {
        self.skip_degenerate_faces = skip;
        self
    }
}

/// A mesh read from a file, with the OBJ materials its faces were tagged with.
#[derive(Debug)]
pub struct ImportedMesh {
    /// The mesh, built and checked.
    pub mesh: Mesh,
    /// The materials that gave faces a tag of their own (none for PLY files, or with
    /// [`MaterialTags::Ignore`]), in the order the file first uses them.
    pub materials: Vec<ImportedMaterial>,
    /// How many faces without area were left out (see
    /// [`ImportOptions::skip_degenerate_faces`]).
    pub skipped_faces: usize,
}

/// An OBJ material that faces of an [`ImportedMesh`] are tagged with.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedMaterial {
    /// The name `usemtl` gives.
    pub name: String,
    /// The tag its faces carry.
    pub tag: SurfaceTag,
    /// Its diffuse colour (`Kd`, each component in `0..=1`), if a loaded MTL file
    /// gives one.
    pub diffuse: Option<Rgb>,
    /// Its diffuse image (`map_Kd`), decoded, if the MTL file names one: to be placed
    /// by the mesh's texture coordinates.
    pub diffuse_map: Option<rt_optics::texture::Texels>,
}

/// Reads the mesh file at `path` (its format from its name, see [`MeshFormat`]). An
/// OBJ file's `mtllib` files are found relative to its folder; one that does not
/// exist is skipped (its materials' faces get the default tag), one that exists but
/// is malformed is an error. Errors name the file as `path` displays.
pub fn load_mesh(path: &Path, options: &ImportOptions) -> Result<ImportedMesh, SceneError> {
    let name = path.display().to_string();
    import(Origin::File(path), &name, path.parent(), options)
}

/// Reads a mesh held in memory; `name` is the file name errors report, and also
/// chooses the format (see [`MeshFormat`]). An OBJ file's `mtllib` files are looked
/// up in `folder`, and shown in errors as if beside `name`; with no folder no other
/// file is read, and faces are tagged by their `usemtl` names alone (which only
/// [`MaterialTags::ByName`] can turn into tags).
///
/// ```
/// use rt_scene::{ImportOptions, parse_mesh};
///
/// let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
/// let imported = parse_mesh(obj, "triangle.obj", None, &ImportOptions::default()).unwrap();
/// assert_eq!(imported.mesh.triangle_count(), 1);
///
/// let broken = b"v 0 0 0\nv 1 0 0\nf 1 2 3\n";
/// let err = parse_mesh(broken, "broken.obj", None, &ImportOptions::default()).unwrap_err();
/// assert_eq!(
///     err.one_line(),
///     "broken.obj:3:7: face uses vertex 3, but the file has only 2 vertices"
/// );
/// ```
pub fn parse_mesh(
    data: &[u8],
    name: &str,
    folder: Option<&Path>,
    options: &ImportOptions,
) -> Result<ImportedMesh, SceneError> {
    import(Origin::Memory(data), name, folder, options)
}

fn import(
    origin: Origin<'_>,
    name: &str,
    folder: Option<&Path>,
    options: &ImportOptions,
) -> Result<ImportedMesh, SceneError> {
    // A file of no known format is not read at all.
    let Some((format, gzip)) = MeshFormat::from_name(name) else {
        return Err(unknown_format(name));
    };
    // Only a regular file is streamed: an error reads it again, which a pipe or a
    // device could not give (or would block on). Anything else is read whole first.
    let whole;
    let origin = match origin {
        Origin::File(path) if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) => {
            let limit = crate::files::MAX_PIPED_MESH_BYTES;
            whole = match crate::files::read_at_most(path, limit) {
                Ok(crate::files::Limited::Whole(bytes)) => bytes,
                Ok(crate::files::Limited::TooLong) => {
                    return Err(SceneError::invalid_unplaced(
                        name,
                        &format!(
                            "a mesh read from a pipe or a device may be at most {}, and this one is longer",
                            crate::files::mib(limit)
                        ),
                        Some("save the mesh as a regular file, which is streamed and may be of any size".to_owned()),
                    ));
                }
                Err(e) => return Err(SceneError::file_io("mesh file", name, &e)),
            };
            Origin::Memory(&whole)
        }
        origin => origin,
    };
    let input = Input::open(origin, gzip, name)?;
    let file = Source { name, folder };
    match format {
        MeshFormat::Obj => obj::import(input, &file, options),
        MeshFormat::Ply => ply::import(input, &file, options),
    }
}

fn unknown_format(name: &str) -> SceneError {
    SceneError::invalid_unplaced(
        name,
        "unknown mesh format",
        Some(
            "mesh files are `.obj` or `.ply`, optionally gzip-compressed as `.obj.gz` or \
             `.ply.gz`"
                .to_owned(),
        ),
    )
}

/// The first two bytes of every gzip member (RFC 1952, section 2.3.1).
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// The error for a file whose name ends in `.gz` but whose data is not gzip.
fn not_gzip(name: &str) -> SceneError {
    SceneError::invalid_unplaced(
        name,
        "the file is not gzip-compressed, but its name ends in `.gz`",
        Some("remove the `.gz` from its name, or compress it with gzip".to_owned()),
    )
}

/// The error for a gzip-compressed file whose name does not end in `.gz`.
fn gzip_unnamed(name: &str) -> SceneError {
    let ext = match MeshFormat::from_name(name) {
        Some((MeshFormat::Obj, _)) => ".obj.gz",
        _ => ".ply.gz",
    };
    SceneError::invalid_unplaced(
        name,
        "the file is gzip-compressed, but its name does not end in `.gz`",
        Some(format!("rename it to end in `{ext}`, or decompress it")),
    )
}

/// What to reserve for the decompressed bytes of a gzip file of `compressed` bytes
/// whose last four bytes are `trailer`: the last member's size modulo 2^32 (RFC 1952,
/// ISIZE), for the usual one-member file the exact output size. The claim is only a
/// hint, and is capped at 64 times the compressed size, so a false one reserves
/// little (and untouched reserved memory is not resident anyway); 0 without a trailer.
fn gzip_size_hint(trailer: Option<[u8; 4]>, compressed: usize) -> usize {
    trailer
        .map_or(0, |b| u32::from_le_bytes(b) as usize)
        .min(compressed.saturating_mul(64))
}

/// The problem of a file with more `what` ("vertices", "faces") than `limit`, at
/// `span` (the count that says so, or the element one past the limit).
fn too_many_elements(span: Range<usize>, what: &str, limit: usize) -> Problem {
    Problem::at(
        span,
        format!(
            "the file holds more than {} {what}, the most a mesh file may hold",
            crate::text::grouped(limit as u64)
        ),
        "past the limit",
    )
    .with_help(
        "raise the limit with `[limits] mesh-elements = N` in the scene (or \
         `ImportOptions::with_max_elements`)",
    )
}

/// The error for a failed read of gzip-compressed file `name`: a stream that is
/// truncated or corrupt is an invalid file (the decoder says so as an unexpected end
/// or as invalid input); anything else could not be read.
fn gzip_read_error(e: &std::io::Error, name: &str) -> SceneError {
    let message = match e.kind() {
        std::io::ErrorKind::UnexpectedEof => "the gzip data is truncated".to_owned(),
        std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => {
            format!("the gzip data is corrupt: {e}")
        }
        _ => return SceneError::file_io("mesh file", name, e),
    };
    SceneError::invalid_unplaced(name, &message, None)
}

/// The file being read: its name in errors, and the folder its OBJ material
/// libraries are found in.
pub(crate) struct Source<'a> {
    name: &'a str,
    folder: Option<&'a Path>,
}

/// A problem found in a mesh file, before it is tied to the file's name and text.
#[derive(Debug)]
pub(crate) enum Problem {
    /// At a byte range of the file's text.
    At {
        span: Range<usize>,
        message: String,
        label: String,
        help: Option<String>,
    },
    /// At a face of the file's text (see [`FaceSites::problem`]): at the word at byte
    /// `at` that starts the face, and the face's `count` corner words after it on its
    /// line; at corner `corner` of them, or at the whole face without one. Placed when
    /// the text is at hand.
    AtFace {
        at: usize,
        count: usize,
        corner: Option<usize>,
        message: String,
        label: String,
        help: Option<String>,
    },
    /// Not in text (binary data, or the file as a whole); the message says where.
    Unplaced {
        message: String,
        help: Option<String>,
    },
    /// A line of a text file is not UTF-8: the first bad byte and its offset.
    NotText { at: usize, byte: u8 },
    /// The file could not be read to its end.
    Read(std::io::Error),
    /// A finished error, about another file (an OBJ file's material library).
    Done(SceneError),
}

impl Problem {
    fn at(span: Range<usize>, message: impl Into<String>, label: impl Into<String>) -> Self {
        Problem::At {
            span,
            message: message.into(),
            label: label.into(),
            help: None,
        }
    }

    fn unplaced(message: impl Into<String>) -> Self {
        Problem::Unplaced {
            message: message.into(),
            help: None,
        }
    }

    fn with_help(mut self, text: impl Into<String>) -> Self {
        match &mut self {
            Problem::At { help, .. }
            | Problem::AtFace { help, .. }
            | Problem::Unplaced { help, .. } => *help = Some(text.into()),
            Problem::NotText { .. } | Problem::Read(_) | Problem::Done(_) => {}
        }
        self
    }

    /// The error about file `name`, shown in `window`, a part of its text around the
    /// problem (or a binary PLY file's header). `help` is said of a line that is not
    /// UTF-8.
    fn into_error(self, name: &str, window: &Window<'_>, help: &str) -> SceneError {
        match self {
            Problem::At {
                span,
                message,
                label,
                help,
            } => SceneError::in_window(name, window, span, message, label, help),
            Problem::AtFace {
                at,
                count,
                corner,
                message,
                label,
                help,
            } => {
                let span = face_span(window, at, count, corner);
                SceneError::in_window(name, window, span, message, label, help)
            }
            Problem::Unplaced { message, help } => {
                SceneError::invalid_unplaced(name, &message, help)
            }
            Problem::NotText { at, byte } => {
                not_utf8(at, byte, help).into_error(name, window, help)
            }
            Problem::Read(e) => SceneError::file_io("mesh file", name, &e),
            Problem::Done(err) => err,
        }
    }

    /// The byte offset the problem is at, if it is placed in the text.
    fn offset(&self) -> Option<usize> {
        match self {
            Problem::At { span, .. } => Some(span.start),
            Problem::AtFace { at, .. } | Problem::NotText { at, .. } => Some(*at),
            _ => None,
        }
    }
}

/// The byte range (in the file) of a face shown in `window` (see
/// [`Problem::AtFace`]): its corner `corner`, or the face from its first word to its
/// last corner; the first word if the line has fewer words (or `at` is not in the
/// window).
fn face_span(window: &Window<'_>, at: usize, count: usize, corner: Option<usize>) -> Range<usize> {
    let text = window.text;
    let Some(rest) = at.checked_sub(window.offset).and_then(|a| text.get(a..)) else {
        return at..at;
    };
    let line_end = rest.find('\n').map_or(rest.len(), |i| i);
    let mut ws = words(&rest[..line_end], at);
    let head = ws.next().map_or(at..at, |(a, w)| span_of(a, w));
    let span = match corner {
        Some(k) => ws.nth(k).map(|(a, w)| span_of(a, w)),
        None => Some(head.start..ws.take(count).last().map_or(head.end, |(a, w)| a + w.len())),
    };
    span.unwrap_or(head)
}

/// The file's text, or an error at its first byte that is not UTF-8.
fn into_text(data: Vec<u8>, name: &str, help: &str) -> Result<String, SceneError> {
    String::from_utf8(data).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let byte = e.as_bytes()[at];
        let snippet = stream::Snippet::around(e.as_bytes(), at);
        not_utf8(at, byte, help).into_error(name, &snippet.window(), help)
    })
}

fn not_utf8(at: usize, byte: u8, help: &str) -> Problem {
    Problem::at(
        at..at + '\u{fffd}'.len_utf8(),
        "the file is not UTF-8 text",
        format!("byte {byte:#04x} (at byte {at}) is not UTF-8"),
    )
    .with_help(help)
}

/// The lines of `text` with the byte offset each starts at, without their line
/// break (`\n` or `\r\n`).
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut start = 0;
    text.split_inclusive('\n').map(move |line| {
        let at = start;
        start += line.len();
        let line = line.strip_suffix('\n').unwrap_or(line);
        (at, line.strip_suffix('\r').unwrap_or(line))
    })
}

/// The words of `line` (separated by ASCII whitespace), each with its byte offset in
/// the file, given that `line` starts at offset `base`.
fn words(line: &str, base: usize) -> Words<'_> {
    Words { line, pos: 0, base }
}

/// The iterator [`words`] returns.
#[derive(Clone)]
struct Words<'a> {
    line: &'a str,
    pos: usize,
    base: usize,
}

impl<'a> Iterator for Words<'a> {
    type Item = (usize, &'a str);

    fn next(&mut self) -> Option<(usize, &'a str)> {
        let bytes = self.line.as_bytes();
        // ASCII whitespace is never inside a multi-byte character, so slicing at it
        // stays on character boundaries.
        while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if self.pos == bytes.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < bytes.len() && !bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        Some((self.base + start, &self.line[start..self.pos]))
    }
}

/// The byte range of a word at `at`.
fn span_of(at: usize, word: &str) -> Range<usize> {
    at..at + word.len()
}

/// Points and faces read from a file, before they go into a [`MeshBuilder`].
pub(crate) struct Collected {
    points: Vec<DVec3>,
    /// One per point, zero where a point has none; `None` if the file has none.
    normals: Option<Vec<DVec3>>,
    /// Texture coordinates, one per face corner (parallel to `corners`), if every
    /// corner has them.
    uvs: Option<Vec<DVec2>>,
    /// The faces' point indices, one face after another.
    corners: Corners,
    /// Per face, where its corners end in `corners`.
    faces: Vec<u32>,
    /// Per face, its own tag, if any; empty if no face has one (PLY files).
    face_tags: Vec<Option<SurfaceTag>>,
    /// Where each face is in the file.
    sites: FaceSites,
    /// The number the file gives its first point (OBJ 1, PLY 0), for messages.
    first_point: usize,
    /// What to say about point numbers when one is out of range.
    numbering_help: &'static str,
}

/// The faces' point indices, one face after another, as read: 4 bytes each (a
/// quarter of a large mesh's import peak were they `usize`). An index too large for
/// `u32` is out of range for any mesh; it is kept as `u32::MAX`, and the first such
/// index exactly, which is the one an error reports (the first bad face ends the
/// import, and a face's first out-of-range corner is the one reported).
#[derive(Default)]
pub(crate) struct Corners {
    list: Vec<u32>,
    first_huge: Option<(usize, usize)>,
}

impl Corners {
    pub(crate) fn with_capacity(n: usize) -> Self {
        Corners {
            list: Vec::with_capacity(n),
            first_huge: None,
        }
    }

    pub(crate) fn push(&mut self, index: usize) {
        match u32::try_from(index) {
            Ok(i) if i != u32::MAX => self.list.push(i),
            _ => {
                if self.first_huge.is_none() {
                    self.first_huge = Some((self.list.len(), index));
                }
                self.list.push(u32::MAX);
            }
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.list.len()
    }

    /// Corner `k`'s point index.
    pub(crate) fn get(&self, k: usize) -> usize {
        match (self.list[k], self.first_huge) {
            (u32::MAX, Some((at, index))) if at == k => index,
            (u32::MAX, _) => usize::MAX,
            (i, _) => i as usize,
        }
    }

    fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.list.len()).map(|k| self.get(k))
    }

    fn shrink_to_fit(&mut self) {
        self.list.shrink_to_fit();
    }
}

/// Where a file's faces are, to point at one of them or one of its corners.
pub(crate) enum FaceSites {
    /// In text: each face at a word (OBJ's `f`, an ASCII PLY list's count) at byte
    /// `starts[i]`, followed, on the same line, by one word per corner.
    Text { starts: Vec<usize> },
    /// In a binary PLY file: each face's corner count at byte `starts[i]`,
    /// `count_size` bytes long, then `item_size` bytes per corner.
    Binary {
        starts: Vec<usize>,
        count_size: usize,
        item_size: usize,
    },
}

impl FaceSites {
    /// A problem with face `face` (counting from 0 in file order), at its corner
    /// `corner` or, without one, the face as a whole.
    /// `count` is the face's number of corners.
    fn problem(
        &self,
        face: usize,
        count: usize,
        corner: Option<usize>,
        message: String,
        label: String,
    ) -> Problem {
        match self {
            FaceSites::Text { starts } => Problem::AtFace {
                at: starts[face],
                count,
                corner,
                message,
                label,
                help: None,
            },
            FaceSites::Binary {
                starts,
                count_size,
                item_size,
            } => {
                let at = match corner {
                    Some(k) => starts[face] + count_size + k * item_size,
                    None => starts[face],
                };
                // "face 3 (byte 212): uses vertex 7, ...", not "face 3 ...: face uses".
                let message = message.strip_prefix("face ").unwrap_or(&message);
                Problem::unplaced(format!("face {face} (byte {at}): {message}"))
            }
        }
    }
}

/// A mesh read from a file but not yet built, so that the parsed arrays can be freed
/// before the BVH is built (they would otherwise add some 40 bytes per triangle to
/// the peak memory of an import).
pub(crate) struct Pending {
    builder: MeshBuilder,
    materials: Vec<ImportedMaterial>,
    skipped_faces: usize,
}

impl Pending {
    /// Builds the mesh; errors (only whole-mesh ones remain) name file `name`.
    pub(crate) fn finish(self, name: &str) -> Result<ImportedMesh, SceneError> {
        let mesh = self.builder.build().map_err(|e| {
            let problem = match e {
                MeshError::TooLarge => too_large(),
                MeshError::Empty => Problem::unplaced("every face of the file has no area"),
                e => Problem::unplaced(e.to_string()),
            };
            problem.into_error(name, &Window::whole(""), "")
        })?;
        Ok(ImportedMesh {
            mesh,
            materials: self.materials,
            skipped_faces: self.skipped_faces,
        })
    }
}

/// Where face corners end, as stored: a file with more corners than `u32` counts is
/// too large.
fn corner_end(corners: &Corners) -> Result<u32, Problem> {
    u32::try_from(corners.len()).map_err(|_| too_large())
}

fn too_large() -> Problem {
    Problem::unplaced("the mesh has more vertices or triangles than 32-bit indices can number")
}

/// Puts the points and faces into a [`MeshBuilder`], every face with its own tag or
/// `default_tag`, checking each face.
fn fill(
    c: Collected,
    materials: Vec<ImportedMaterial>,
    options: &ImportOptions,
) -> Result<Pending, Problem> {
    let mut c = c;
    // The parsed arrays grew by doubling; give back the slack before the builder's
    // arrays are allocated beside them (large blocks shrink in place).
    c.corners.shrink_to_fit();
    c.faces.shrink_to_fit();
    c.face_tags.shrink_to_fit();
    let normals = c.normals.take().and_then(|n| usable_normals(n, &c.corners));
    let mut builder = MeshBuilder::new().with_tag(options.default_tag);
    if let Some(compact) = options.compact {
        builder = builder.with_compact(compact);
    }
    if options.smooth {
        builder = builder.smooth();
    }
    builder.reserve(c.points.len(), 0);
    // The parsed points are consumed, so they are freed before the faces go in.
    for (i, p) in std::mem::take(&mut c.points).into_iter().enumerate() {
        let added = match &normals {
            Some(n) => builder.add_point_with_normal(i, p, n[i]),
            None => builder.add_point(i, p),
        };
        // The formats check coordinates and normals as they read them, so only the
        // size limit is left to fail here.
        added.map_err(|e| match e {
            MeshError::TooLarge => too_large(),
            e => Problem::unplaced(e.to_string()),
        })?;
    }
    // Exactly what a mesh of triangles needs (polygons add more as they come),
    // reserved once the parsed points are freed.
    builder.reserve(0, c.faces.len());
    let number = |index: usize| index + c.first_point;
    let mut start = 0;
    let mut skipped = 0;
    let mut face_points = Vec::new();
    for (face, &end) in c.faces.iter().enumerate() {
        let tag = c.face_tags.get(face).copied().flatten();
        let end = end as usize;
        face_points.clear();
        face_points.extend((start..end).map(|k| c.corners.get(k)));
        let points = &face_points[..];
        let uvs = c.uvs.as_ref().and_then(|uvs| uvs.get(start..end));
        start = end;
        let added = match uvs {
            Some(uvs) => builder.add_face_with_uvs(points, uvs, tag),
            None => builder.add_face(points, tag),
        };
        let err = match added {
            Ok(_) => continue,
            Err(MeshError::DegenerateFace { .. }) if options.skip_degenerate_faces => {
                skipped += 1;
                continue;
            }
            Err(MeshError::NonConvexFace { .. }) => {
                match fan(
                    &mut builder,
                    points,
                    uvs,
                    tag,
                    options.skip_degenerate_faces,
                ) {
                    Ok(()) => continue,
                    Err(MeshError::TooLarge) => return Err(too_large()),
                    // A fan triangle of points already checked can only lack area.
                    Err(_) => {
                        let message = "face is not convex, and one of the triangles it fans \
                                       into has no area";
                        return Err(c
                            .sites
                            .problem(
                                face,
                                points.len(),
                                None,
                                message.to_owned(),
                                "non-convex face".to_owned(),
                            )
                            .with_help("split it into convex polygons or triangles"));
                    }
                }
            }
            Err(e) => e,
        };
        let problem = match err {
            MeshError::TooFewPoints { count, .. } => c.sites.problem(
                face,
                count,
                None,
                format!("a face needs at least 3 vertices, this one has {count}"),
                format!("{count} vert{}", if count == 1 { "ex" } else { "ices" }),
            ),
            MeshError::IndexOutOfRange {
                index, point_count, ..
            } => {
                let k = points.iter().position(|&p| p >= point_count);
                c.sites
                    .problem(
                        face,
                        points.len(),
                        k,
                        format!(
                            "face uses vertex {}, but the file has only {point_count} vert{}",
                            number(index),
                            if point_count == 1 { "ex" } else { "ices" }
                        ),
                        "no such vertex".to_owned(),
                    )
                    .with_help(c.numbering_help)
            }
            MeshError::RepeatedIndex { index, .. } => {
                let k = points
                    .iter()
                    .enumerate()
                    .filter(|&(_, &p)| p == index)
                    .nth(1)
                    .map(|(k, _)| k);
                c.sites.problem(
                    face,
                    points.len(),
                    k,
                    format!("face uses vertex {} twice", number(index)),
                    "used again here".to_owned(),
                )
            }
            MeshError::DegenerateFace { .. } => c
                .sites
                .problem(
                    face,
                    points.len(),
                    None,
                    "face has no area: its vertices coincide or lie on one line".to_owned(),
                    "zero-area face".to_owned(),
                )
                .with_help("remove the face, or fix its vertices"),
            MeshError::TooLarge => too_large(),
            e => c.sites.problem(
                face,
                points.len(),
                None,
                e.to_string(),
                "this face".to_owned(),
            ),
        };
        return Err(problem);
    }
    Ok(Pending {
        builder,
        materials,
        skipped_faces: skipped,
    })
}

/// Adds a polygon as a fan of triangles from its first point, each its own face;
/// triangles without area are left out if `skip_degenerate`.
fn fan(
    builder: &mut MeshBuilder,
    points: &[usize],
    uvs: Option<&[DVec2]>,
    tag: Option<SurfaceTag>,
    skip_degenerate: bool,
) -> Result<(), MeshError> {
    for k in 1..points.len() - 1 {
        let triangle = [points[0], points[k], points[k + 1]];
        let added = match uvs {
            Some(uv) => builder.add_face_with_uvs(&triangle, &[uv[0], uv[k], uv[k + 1]], tag),
            None => builder.add_face(&triangle, tag),
        };
        match added {
            Ok(_) => {}
            Err(MeshError::DegenerateFace { .. }) if skip_degenerate => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// The normals to give the builder (zero meaning none): `None` unless every point a
/// face uses has one; points no face uses get `+z`. Indices out of range are left
/// for the builder to report.
fn usable_normals(mut normals: Vec<DVec3>, corners: &Corners) -> Option<Vec<DVec3>> {
    let used = corners
        .iter()
        .all(|p| normals.get(p).is_none_or(|n| *n != DVec3::ZERO));
    if !used {
        return None;
    }
    for n in &mut normals {
        if *n == DVec3::ZERO {
            *n = DVec3::Z;
        }
    }
    Some(normals)
}

/// `word`, cut to a length fit for a message.
fn shorten(word: &str) -> String {
    const MAX: usize = 24;
    if word.chars().count() <= MAX {
        word.to_owned()
    } else {
        let cut: String = word.chars().take(MAX).collect();
        format!("{cut}…")
    }
}
