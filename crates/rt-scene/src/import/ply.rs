//! Stanford PLY meshes, ASCII or binary in either byte order: the header read line by
//! line, the data element by element, every problem reported at its line and column
//! (in the header and in ASCII data) or at its element and byte offset (in binary
//! data). Reads the file as the importer's stream (ASCII data line by line, so the
//! text is never held whole; binary data is read into memory after the header); may
//! not panic on any input, nor allocate by a count the header claims.
//!
//! This is an own parser rather than ply-rs-bw (which the workspace also has),
//! because ply-rs-bw's errors give a line number at most, inside text that quotes its
//! grammar's debug output, and no byte offset or element index in binary data; and it
//! stores every vertex and face as a map from property name to value, a heap
//! allocation each. PLY's header is a handful of line kinds; the tests check this
//! parser against ply-rs-bw on the same files.
//!
//! Read: the `vertex` element's `x`, `y`, `z` (any numeric type) and, if all three are
//! there, `nx`, `ny`, `nz`, and texture coordinates `u`, `v` (or `s`, `t`,
//! `texture_u`, `texture_v`, `texture_s`, `texture_t`; the first pair found); the
//! `face` element's list `vertex_indices` (or
//! `vertex_index`) of integers of any width. Every other element and property is
//! checked against its declared type and skipped. Elements may come in any order;
//! elements and vertices are numbered from 0, as PLY does.
//!
//! In ASCII data each element is one line (blank lines are skipped), and values must
//! fit their declared types. Bytes after the last element of binary data are ignored.

use super::stream::MAX_HEADER;
use super::stream::{Input, Lines};
use super::{
    Collected, Corners, FaceSites, ImportOptions, ImportedMesh, Pending, Problem, Source, Words,
    corner_end, fill, lines, not_utf8, shorten, span_of, words,
};
use crate::SceneError;
use rt_math::{DVec2, DVec3};
use std::io::BufRead;
use std::ops::Range;

const TEXT_HELP: &str = "an ASCII PLY file is text; its data holds numbers only";
const NUMBERING_HELP: &str = "PLY numbers vertices from 0 in file order";
const TYPE_NAMES: &str = "char, uchar, short, ushort, int, uint, float, double (or int8, uint8, \
                          int16, uint16, int32, uint32, float32, float64)";

pub(super) fn import(
    mut input: Input<'_>,
    file: &Source,
    options: &ImportOptions,
) -> Result<ImportedMesh, SceneError> {
    let name = file.name;
    // The header, up to and including its `end_header` line (or all of a file that has
    // none), checked to start with `ply` once its first line is in.
    let mut data = Vec::new();
    let mut header_len = None;
    loop {
        let start = data.len();
        if start > MAX_HEADER {
            let problem = Problem::at(
                0..3,
                format!(
                    "the header is longer than {} MiB with no `end_header` line",
                    MAX_HEADER >> 20
                ),
                "the header that starts here",
            )
            .with_help(
                "a PLY header is a few lines of elements and properties, ended by `end_header`",
            );
            let text = String::from_utf8_lossy(&data[..data.len().min(4096)]).into_owned();
            return Err(input.fail_in(problem, &text));
        }
        let read = std::io::Read::take(input.reader(), (MAX_HEADER + 1 - start) as u64)
            .read_until(b'\n', &mut data);
        let n = read.map_err(|e| input.fail_in(Problem::Read(e), ""))?;
        if start == 0 {
            check_magic(&data, &input)?;
        }
        if n == 0 {
            break;
        }
        if data[start..].trim_ascii() == b"end_header" {
            header_len = Some(data.len());
            break;
        }
    }
    let Some(header_len) = header_len else {
        let valid = match std::str::from_utf8(&data) {
            Ok(all) => all,
            Err(e) => std::str::from_utf8(&data[..e.valid_up_to()]).unwrap_or_default(),
        };
        let problem = Problem::at(
            0..3,
            "the header has no `end_header` line",
            "the header that starts here never ends",
        )
        .with_help(
            "a PLY header ends with a line `end_header`, after the element and property lines",
        );
        return Err(input.fail_in(problem, valid));
    };
    let header_text = match std::str::from_utf8(&data[..header_len]) {
        Ok(text) => text.to_owned(),
        Err(e) => {
            let at = e.valid_up_to();
            let text = String::from_utf8_lossy(&data[..header_len]).into_owned();
            let problem = not_utf8(at, data[at], "a PLY header is ASCII text");
            return Err(input.fail_in(problem, &text));
        }
    };
    let header = match parse_header(&header_text, options.element_limit()) {
        Ok(header) => header,
        Err(problem) => return Err(input.fail_in(problem, &header_text)),
    };
    let layout = match layout(&header) {
        Ok(layout) => layout,
        Err(problem) => return Err(input.fail_in(problem, &header_text)),
    };
    match header.encoding {
        Encoding::Ascii => {
            let body_len = input.size_hint().saturating_sub(header_len);
            let read = {
                let mut body = Ascii {
                    lines: input.lines(header_len),
                    at: 0,
                    pos: 0,
                    line: 0..0,
                };
                read_body(&mut body, &header, &layout, body_len).and_then(|read| {
                    body.rest()?;
                    let sites = FaceSites::Text { starts: Vec::new() };
                    finish(read, &header, &layout, sites, options)
                })
            };
            let pending = read.map_err(|problem| input.fail(problem, TEXT_HELP))?;
            pending.finish(name)
        }
        Encoding::Binary { big_endian } => {
            if let Err(problem) = input.read_rest(&mut data) {
                return Err(input.fail_in(problem, &header_text));
            }
            let mut body = Binary {
                data: &data,
                pos: header_len,
                record: header_len,
                big_endian,
            };
            let (count_size, item_size) =
                match header.elements[layout.face].properties[layout.list].kind {
                    Kind::List { count, item } => (count.size(), item.size()),
                    Kind::Scalar(_) => (0, 0),
                };
            let read =
                read_body(&mut body, &header, &layout, data.len() - header_len).and_then(|read| {
                    finish(
                        read,
                        &header,
                        &layout,
                        FaceSites::Binary {
                            starts: Vec::new(),
                            count_size,
                            item_size,
                        },
                        options,
                    )
                });
            let pending = read.map_err(|problem| input.fail_in(problem, &header_text))?;
            drop(data);
            pending.finish(name)
        }
    }
}

/// Checks the file, whose first line (at least) is `data`, starts with the line
/// `ply`.
fn check_magic(data: &[u8], input: &Input<'_>) -> Result<(), SceneError> {
    let end = data.iter().position(|&b| b == b'\n').unwrap_or(data.len());
    let first = &data[..end];
    if first.trim_ascii_end() == b"ply" {
        return Ok(());
    }
    let help = "a PLY file starts with a line `ply`, then `format ascii 1.0` (or \
                `binary_little_endian 1.0`, `binary_big_endian 1.0`)";
    if data.is_empty() {
        let problem = Problem::unplaced("the file is empty").with_help(help);
        return Err(input.fail_in(problem, ""));
    }
    let problem = match std::str::from_utf8(first) {
        Ok(line) if line.len() <= 200 => Problem::at(
            0..line.trim_ascii_end().len(),
            "not a PLY file: the first line must be `ply`",
            "expected `ply`",
        ),
        _ => Problem::unplaced("not a PLY file: the first line must be `ply`"),
    };
    let text = std::str::from_utf8(first).unwrap_or_default().to_owned();
    Err(input.fail_in(problem.with_help(help), &text))
}

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "char",
            Scalar::U8 => "uchar",
            Scalar::I16 => "short",
            Scalar::U16 => "ushort",
            Scalar::I32 => "int",
            Scalar::U32 => "uint",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        }
    }

    /// Bytes in binary data.
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// The range of an integer type, `None` for floating point.
    fn integer_range(self) -> Option<(i64, i64)> {
        Some(match self {
            Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
            Scalar::U8 => (0, u8::MAX.into()),
            Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
            Scalar::U16 => (0, u16::MAX.into()),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0, u32::MAX.into()),
            Scalar::F32 | Scalar::F64 => return None,
        })
    }
}

/// A property's type.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
    /// Its header line.
    span: Range<usize>,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
    /// Its header line.
    span: Range<usize>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

#[derive(Debug)]
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// The `end_header` line.
    end: Range<usize>,
}

/// The header line `line` (at `at`), from its first word to its last.
fn line_span(line: &str, at: usize) -> Range<usize> {
    let start = line.len() - line.trim_ascii_start().len();
    at + start..at + line.trim_ascii_end().len().max(start)
}

fn parse_header(text: &str, limit: usize) -> Result<Header, Problem> {
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    // The first line is `ply`, checked before.
    for (at, line) in lines(text).skip(1) {
        let span = line_span(line, at);
        let mut ws = words(line, at);
        let Some((kw_at, keyword)) = ws.next() else {
            continue;
        };
        let kw = span_of(kw_at, keyword);
        match keyword {
            "comment" | "obj_info" => continue,
            "end_header" => {
                extra(&mut ws, "`end_header`")?;
                let Some(encoding) = encoding else {
                    return Err(Problem::at(
                        span,
                        "the header has no `format` line",
                        "header ends here",
                    )
                    .with_help(
                        "the line after `ply` is `format ascii 1.0`, `format \
                         binary_little_endian 1.0` or `format binary_big_endian 1.0`",
                    ));
                };
                return Ok(Header {
                    encoding,
                    elements,
                    end: span,
                });
            }
            "format" => {
                if encoding.is_some() {
                    return Err(Problem::at(
                        span,
                        "a second `format` line",
                        "format given again",
                    ));
                }
                let (e_at, e) = ws.next().unwrap_or((kw.end, ""));
                encoding = Some(match e {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Binary { big_endian: false },
                    "binary_big_endian" => Encoding::Binary { big_endian: true },
                    _ => {
                        return Err(Problem::at(
                            if e.is_empty() { kw } else { span_of(e_at, e) },
                            "unknown PLY format",
                            "expected ascii, binary_little_endian or binary_big_endian",
                        ));
                    }
                });
                match ws.next() {
                    Some((_, "1.0" | "1")) => {}
                    Some((v_at, v)) => {
                        return Err(Problem::at(
                            span_of(v_at, v),
                            format!("unsupported PLY version `{v}`"),
                            "expected 1.0",
                        ));
                    }
                    None => {
                        return Err(Problem::at(
                            span,
                            "the `format` line has no version",
                            "expected a version, 1.0, at the end",
                        ));
                    }
                }
                extra(&mut ws, "a `format` line")?;
            }
            "element" => {
                let Some((n_at, name)) = ws.next() else {
                    return Err(Problem::at(
                        span,
                        "an element needs a name and a count",
                        "expected `element NAME COUNT`",
                    ));
                };
                let Some((c_at, count)) = ws.next() else {
                    return Err(Problem::at(
                        span,
                        format!("element `{name}` needs a count"),
                        "expected `element NAME COUNT`",
                    ));
                };
                let count_span = span_of(c_at, count);
                let count: usize = count.parse().map_err(|_| {
                    Problem::at(
                        count_span.clone(),
                        format!("`{count}` is not an element count"),
                        "expected a whole number",
                    )
                })?;
                extra(&mut ws, "an `element` line")?;
                if count > limit && matches!(name, "vertex" | "face") {
                    let what = if name == "vertex" {
                        "vertices"
                    } else {
                        "faces"
                    };
                    return Err(super::too_many_elements(count_span, what, limit));
                }
                if let Some(first) = elements.iter().find(|e| e.name == name) {
                    let (line, _) = line_col(text, first.span.start);
                    return Err(Problem::at(
                        span_of(n_at, name),
                        format!("a second `{name}` element"),
                        format!("`{name}` is declared on line {line} already"),
                    ));
                }
                elements.push(Element {
                    name: name.to_owned(),
                    count,
                    properties: Vec::new(),
                    span,
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(Problem::at(
                        span,
                        "a property before any element",
                        "not in an element",
                    )
                    .with_help("properties follow the `element` line they belong to"));
                };
                let kind = match ws.next() {
                    Some((l_at, "list")) => {
                        let count =
                            scalar(ws.next(), span_of(l_at, "list"), "a list's count type")?;
                        if count.integer_range().is_none() {
                            return Err(Problem::at(
                                span.clone(),
                                "a list's count must have an integer type",
                                format!("`{}` counts", count.name()),
                            ));
                        }
                        let item = scalar(ws.next(), span_of(l_at, "list"), "a list's item type")?;
                        Kind::List { count, item }
                    }
                    Some((t_at, t)) => {
                        Kind::Scalar(scalar(Some((t_at, t)), kw.clone(), "a property type")?)
                    }
                    None => {
                        return Err(Problem::at(
                            span,
                            "a property needs a type and a name",
                            "expected `property TYPE NAME`",
                        ));
                    }
                };
                let Some((n_at, name)) = ws.next() else {
                    return Err(Problem::at(
                        span,
                        "a property needs a name",
                        "expected `property TYPE NAME`",
                    ));
                };
                extra(&mut ws, "a `property` line")?;
                if element.properties.iter().any(|p| p.name == name) {
                    return Err(Problem::at(
                        span_of(n_at, name),
                        format!("element `{}` has two properties `{name}`", element.name),
                        "declared again",
                    ));
                }
                element.properties.push(Property {
                    name: name.to_owned(),
                    kind,
                    span,
                });
            }
            other => {
                return Err(Problem::at(
                    kw,
                    format!("unknown PLY header line `{}`", shorten(other)),
                    "not a header keyword",
                )
                .with_help(
                    "a PLY header has format, element, property, comment, obj_info and \
                     end_header lines",
                ));
            }
        }
    }
    // `header_end` found the `end_header` line, which ends the text.
    Err(Problem::unplaced("the header has no `end_header` line"))
}

/// An error at the first word left on a header line.
fn extra(ws: &mut Words<'_>, what: &str) -> Result<(), Problem> {
    match ws.next() {
        None => Ok(()),
        Some((a, w)) => Err(Problem::at(
            span_of(a, w),
            format!("unexpected `{}` at the end of {what}", shorten(w)),
            "not expected here",
        )),
    }
}

/// A scalar type named by a header word (`missing` is where to point without one).
fn scalar(
    word: Option<(usize, &str)>,
    missing: Range<usize>,
    what: &str,
) -> Result<Scalar, Problem> {
    let Some((at, name)) = word else {
        return Err(Problem::at(
            missing,
            format!("{what} is missing"),
            "expected a type after this",
        ));
    };
    Scalar::from_name(name).ok_or_else(|| {
        Problem::at(
            span_of(at, name),
            format!("unknown PLY type `{}`", shorten(name)),
            "not a PLY type",
        )
        .with_help(format!("the types are {TYPE_NAMES}"))
    })
}

/// The 1-based line and column of byte offset `at` of `text`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    (line, at - before.rfind('\n').map_or(0, |i| i + 1) + 1)
}

/// Which elements and properties hold the mesh.
struct Layout {
    vertex: usize,
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    /// The texture coordinates' properties.
    uv: Option<[usize; 2]>,
    face: usize,
    list: usize,
}

/// The pairs of vertex properties that PLY writers use for texture coordinates, in
/// the order they are looked for.
const UV_NAMES: [[&str; 2]; 4] = [
    ["u", "v"],
    ["s", "t"],
    ["texture_u", "texture_v"],
    ["texture_s", "texture_t"],
];

fn layout(header: &Header) -> Result<Layout, Problem> {
    for e in &header.elements {
        if e.count > 0 && e.properties.is_empty() {
            return Err(Problem::at(
                e.span.clone(),
                format!("element `{}` has no properties", e.name),
                format!("{} elements with nothing in them", e.count),
            ));
        }
    }
    let find = |name: &str| header.elements.iter().position(|e| e.name == name);
    let Some(vertex) = find("vertex") else {
        return Err(Problem::at(
            header.end.clone(),
            "the header declares no `vertex` element",
            "header ends here",
        )
        .with_help("a mesh's points are the element `vertex` with properties x, y and z"));
    };
    let Some(face) = find("face") else {
        let help = if find("tristrips").is_some() {
            "triangle strips (`tristrips`) are not read: convert the mesh to faces"
        } else {
            "a PLY file without faces is a point cloud; a mesh has an element `face` \
             with a property `list uchar int vertex_indices`"
        };
        return Err(Problem::at(
            header.end.clone(),
            "the header declares no `face` element",
            "header ends here",
        )
        .with_help(help));
    };
    let v = &header.elements[vertex];
    let coordinate = |name: &str| -> Result<Option<usize>, Problem> {
        let Some(i) = v.properties.iter().position(|p| p.name == name) else {
            return Ok(None);
        };
        match v.properties[i].kind {
            Kind::Scalar(_) => Ok(Some(i)),
            Kind::List { .. } => Err(Problem::at(
                v.properties[i].span.clone(),
                format!("vertex property `{name}` is a list"),
                "expected a number, such as `property float x`",
            )),
        }
    };
    let mut xyz = [0; 3];
    for (slot, name) in xyz.iter_mut().zip(["x", "y", "z"]) {
        *slot = coordinate(name)?.ok_or_else(|| {
            Problem::at(
                v.span.clone(),
                format!("the vertex element has no `{name}` property"),
                format!("no `{name}`"),
            )
            .with_help("a vertex needs the properties x, y and z")
        })?;
    }
    let normal = match [coordinate("nx")?, coordinate("ny")?, coordinate("nz")?] {
        [Some(a), Some(b), Some(c)] => Some([a, b, c]),
        [None, None, None] => None,
        found => {
            let missing = ["nx", "ny", "nz"]
                .iter()
                .zip(found)
                .filter(|(_, f)| f.is_none())
                .map(|(n, _)| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(" and ");
            return Err(Problem::at(
                v.span.clone(),
                format!("the vertex element has some normal properties but not {missing}"),
                "incomplete normals",
            )
            .with_help("vertex normals are the three properties nx, ny and nz, or none"));
        }
    };
    let mut uv = None;
    for [a, b] in UV_NAMES {
        match [coordinate(a)?, coordinate(b)?] {
            [Some(i), Some(j)] => {
                uv = Some([i, j]);
                break;
            }
            [None, None] => {}
            [found, _] => {
                let (has, missing) = if found.is_some() { (a, b) } else { (b, a) };
                return Err(Problem::at(
                    v.span.clone(),
                    format!("the vertex element has the property `{has}` but not `{missing}`"),
                    "incomplete texture coordinates",
                )
                .with_help("texture coordinates are two properties: u and v, s and t, texture_u and texture_v, or texture_s and texture_t"));
            }
        }
    }
    let f = &header.elements[face];
    let Some(list) = f
        .properties
        .iter()
        .position(|p| p.name == "vertex_indices")
        .or_else(|| f.properties.iter().position(|p| p.name == "vertex_index"))
    else {
        return Err(Problem::at(
            f.span.clone(),
            "the face element has no `vertex_indices` property",
            "no vertex indices",
        )
        .with_help("a face's vertices are a property `list uchar int vertex_indices`"));
    };
    let p = &f.properties[list];
    match p.kind {
        Kind::List { item, .. } if item.integer_range().is_some() => {}
        Kind::List { item, .. } => {
            return Err(Problem::at(
                p.span.clone(),
                format!("face property `{}` holds `{}` values", p.name, item.name()),
                "expected an integer type",
            )
            .with_help("vertex indices are integers, such as `list uchar int vertex_indices`"));
        }
        Kind::Scalar(_) => {
            return Err(Problem::at(
                p.span.clone(),
                format!("face property `{}` is not a list", p.name),
                "expected a list",
            )
            .with_help("a face's vertices are a property `list uchar int vertex_indices`"));
        }
    }
    Ok(Layout {
        vertex,
        xyz,
        normal,
        uv,
        face,
        list,
    })
}

/// A value read from the data.
#[derive(Clone, Copy, Debug)]
enum Number {
    Int(i64),
    Float(f64),
}

impl Number {
    fn as_f64(self) -> f64 {
        match self {
            // PLY integers have at most 32 bits, which f64 holds exactly.
            Number::Int(i) => i as f64,
            Number::Float(x) => x,
        }
    }
}

/// Where a value is: its byte offset and length.
#[derive(Clone, Copy, Debug)]
struct Site {
    at: usize,
    len: usize,
}

/// The data of a PLY file, read value by value.
trait Data {
    /// Starts record `index` of element `e`.
    fn start(&mut self, e: &Element, index: usize) -> Result<(), Problem>;
    /// The next value, of type `ty`, for property `p` of record `index` of `e`.
    fn value(
        &mut self,
        ty: Scalar,
        e: &Element,
        index: usize,
        p: &Property,
    ) -> Result<(Number, Site), Problem>;
    /// Checks that a list of `count` items of type `ty` can follow.
    fn list(
        &mut self,
        count: usize,
        ty: Scalar,
        e: &Element,
        index: usize,
        p: &Property,
        site: Site,
    ) -> Result<(), Problem>;
    /// Ends record `index` of `e`.
    fn finish(&mut self, e: &Element, index: usize) -> Result<(), Problem>;
    /// A problem with a value: what (`subject`) is wrong (`complaint`), in record
    /// `index` of `e`.
    fn problem(
        &self,
        site: Site,
        e: &Element,
        index: usize,
        subject: String,
        complaint: &str,
        label: String,
    ) -> Problem;
}

/// The file ends inside record `index` of `e`.
/// In binary data, `at` is where the record starts and where the data ends.
fn truncated(e: &Element, index: usize, at: Option<(usize, usize)>) -> Problem {
    let message = match at {
        Some((start, end)) if start == end => format!(
            "the header declares {} `{}` elements, but the data ends before {} {index} (byte {start})",
            e.count, e.name, e.name
        ),
        Some((start, _)) => format!(
            "the header declares {} `{}` elements, but the data ends inside {} {index}, which \
             starts at byte {start}",
            e.count, e.name, e.name
        ),
        None => format!(
            "the header declares {} `{}` elements, but the data ends after {index} of them",
            e.count, e.name
        ),
    };
    Problem::at(
        e.span.clone(),
        message,
        format!("declares {} `{}` elements", e.count, e.name),
    )
}

/// ASCII data: one element a line.
struct Ascii<'r> {
    lines: Lines<'r>,
    /// The byte offset of the current line in the file.
    at: usize,
    /// Where the next word of the current line starts in it.
    pos: usize,
    /// The current line's span in the file (see [`line_span`]).
    line: Range<usize>,
}

impl Ascii<'_> {
    /// Checks nothing but blank lines follows the last element.
    fn rest(&mut self) -> Result<(), Problem> {
        while let Some((at, line)) = self.lines.next_line()? {
            if !line.trim_ascii().is_empty() {
                return Err(Problem::at(
                    line_span(line, at),
                    "the data goes on after the last element the header declares",
                    "more data",
                )
                .with_help("an element count in the header may be too small"));
            }
        }
        Ok(())
    }
}

/// The next word of `line` (which starts at byte `base` of the file) from `*pos` on,
/// with its offset in the file; moves `*pos` past it.
fn next_word<'l>(line: &'l str, pos: &mut usize, base: usize) -> Option<(usize, &'l str)> {
    let mut ws = Words {
        line,
        pos: *pos,
        base,
    };
    let word = ws.next();
    *pos = ws.pos;
    word
}

impl Data for Ascii<'_> {
    fn start(&mut self, e: &Element, index: usize) -> Result<(), Problem> {
        while let Some((at, line)) = self.lines.next_line()? {
            if !line.trim_ascii().is_empty() {
                self.line = line_span(line, at);
                self.at = at;
                self.pos = 0;
                return Ok(());
            }
        }
        Err(truncated(e, index, None))
    }

    fn value(
        &mut self,
        ty: Scalar,
        e: &Element,
        index: usize,
        p: &Property,
    ) -> Result<(Number, Site), Problem> {
        let Some((at, word)) = next_word(self.lines.current(), &mut self.pos, self.at) else {
            return Err(Problem::at(
                self.line.clone(),
                format!("{} {index} ends before its property `{}`", e.name, p.name),
                format!(
                    "expected a `{}` value for `{}` after these",
                    ty.name(),
                    p.name
                ),
            ));
        };
        let site = Site {
            at,
            len: word.len(),
        };
        let bad = |expected: String| {
            Problem::at(
                span_of(at, word),
                format!(
                    "expected {expected} for `{}`, found `{}`",
                    p.name,
                    shorten(word)
                ),
                format!("`{}` of {} {index}", p.name, e.name),
            )
        };
        let number = match ty.integer_range() {
            Some((lo, hi)) => {
                let n: i64 = word
                    .parse()
                    .map_err(|_| bad(format!("an integer (`{}`)", ty.name())))?;
                if !(lo..=hi).contains(&n) {
                    return Err(Problem::at(
                        span_of(at, word),
                        format!("{n} does not fit `{}`, the type of `{}`", ty.name(), p.name),
                        format!("expected {lo} to {hi}"),
                    ));
                }
                Number::Int(n)
            }
            None => Number::Float(word.parse().map_err(|_| bad("a number".to_owned()))?),
        };
        Ok((number, site))
    }

    fn list(
        &mut self,
        _: usize,
        _: Scalar,
        _: &Element,
        _: usize,
        _: &Property,
        _: Site,
    ) -> Result<(), Problem> {
        // Each item is a word of the line, read (and checked) as it comes.
        Ok(())
    }

    fn finish(&mut self, e: &Element, index: usize) -> Result<(), Problem> {
        match next_word(self.lines.current(), &mut self.pos, self.at) {
            None => Ok(()),
            Some((at, word)) => Err(Problem::at(
                span_of(at, word),
                format!(
                    "{} {index} has more values than the header declares",
                    e.name
                ),
                "extra value",
            )
            .with_help("each element is one line holding its properties in header order")),
        }
    }

    fn problem(
        &self,
        site: Site,
        e: &Element,
        index: usize,
        subject: String,
        complaint: &str,
        label: String,
    ) -> Problem {
        let message = format!("{subject} of {} {index} {complaint}", e.name);
        Problem::at(site.at..site.at + site.len, message, label)
    }
}

/// Binary data in either byte order.
struct Binary<'d> {
    /// The whole file; data starts at the first `pos`.
    data: &'d [u8],
    pos: usize,
    /// Where the current record starts.
    record: usize,
    big_endian: bool,
}

impl Binary<'_> {
    fn bytes<const N: usize>(&self, at: usize) -> [u8; N] {
        let mut out = [0; N];
        out.copy_from_slice(&self.data[at..at + N]);
        out
    }
}

impl Data for Binary<'_> {
    fn start(&mut self, _: &Element, _: usize) -> Result<(), Problem> {
        self.record = self.pos;
        Ok(())
    }

    fn value(
        &mut self,
        ty: Scalar,
        e: &Element,
        index: usize,
        _: &Property,
    ) -> Result<(Number, Site), Problem> {
        let at = self.pos;
        let size = ty.size();
        if self.data.len() - at < size {
            return Err(truncated(e, index, Some((self.record, self.data.len()))));
        }
        self.pos += size;
        let be = self.big_endian;
        macro_rules! read {
            ($t:ty, $n:literal) => {{
                let b = self.bytes::<$n>(at);
                if be {
                    <$t>::from_be_bytes(b)
                } else {
                    <$t>::from_le_bytes(b)
                }
            }};
        }
        let number = match ty {
            Scalar::I8 => Number::Int(i64::from(self.data[at] as i8)),
            Scalar::U8 => Number::Int(i64::from(self.data[at])),
            Scalar::I16 => Number::Int(read!(i16, 2).into()),
            Scalar::U16 => Number::Int(read!(u16, 2).into()),
            Scalar::I32 => Number::Int(read!(i32, 4).into()),
            Scalar::U32 => Number::Int(read!(u32, 4).into()),
            Scalar::F32 => Number::Float(read!(f32, 4).into()),
            Scalar::F64 => Number::Float(read!(f64, 8)),
        };
        Ok((number, Site { at, len: size }))
    }

    fn list(
        &mut self,
        count: usize,
        ty: Scalar,
        e: &Element,
        index: usize,
        p: &Property,
        site: Site,
    ) -> Result<(), Problem> {
        let left = self.data.len() - self.pos;
        if count.checked_mul(ty.size()).is_none_or(|n| n > left) {
            return Err(self.problem(
                site,
                e,
                index,
                format!("list `{}`", p.name),
                &format!("claims {count} values, more than the {left} bytes left can hold"),
                String::new(),
            ));
        }
        Ok(())
    }

    fn finish(&mut self, _: &Element, _: usize) -> Result<(), Problem> {
        Ok(())
    }

    fn problem(
        &self,
        site: Site,
        e: &Element,
        index: usize,
        subject: String,
        complaint: &str,
        _: String,
    ) -> Problem {
        Problem::unplaced(format!(
            "{} {index} (byte {}): {subject} {complaint}",
            e.name, site.at
        ))
    }
}

/// The mesh's parts as read.
struct Read {
    points: Vec<DVec3>,
    normals: Option<Vec<DVec3>>,
    /// Per vertex, its texture coordinates, if the vertices have them.
    uvs: Option<Vec<DVec2>>,
    corners: Corners,
    faces: Vec<u32>,
    /// Where each face's list starts.
    starts: Vec<usize>,
}

/// Reads the body, `body_len` bytes.
fn read_body(
    data: &mut impl Data,
    header: &Header,
    layout: &Layout,
    body_len: usize,
) -> Result<Read, Problem> {
    // Reserve what the header declares, so the arrays do not grow by doubling (which
    // at its worst holds three times an array's size), but never more than the body
    // could hold: every record and every list item takes at least two bytes of text
    // or, in a valid binary file, of data (a vertex three or more, a face four or more).
    let room = body_len / 2;
    let vertices = header.elements[layout.vertex].count.min(room);
    let faces = header.elements[layout.face].count.min(room);
    let mut read = Read {
        points: Vec::with_capacity(vertices),
        normals: layout.normal.map(|_| Vec::with_capacity(vertices)),
        uvs: layout.uv.map(|_| Vec::with_capacity(vertices)),
        corners: Corners::with_capacity(faces.saturating_mul(3).min(room)),
        faces: Vec::with_capacity(faces),
        starts: Vec::with_capacity(faces),
    };
    for (ei, e) in header.elements.iter().enumerate() {
        let is_vertex = ei == layout.vertex;
        // Every record takes at least one byte or line, so the loop ends with the data
        // however large the count.
        for index in 0..e.count {
            data.start(e, index)?;
            let mut xyz = [0.0; 3];
            let mut n = [0.0; 3];
            let mut uv = [0.0; 2];
            for (pi, p) in e.properties.iter().enumerate() {
                match p.kind {
                    Kind::Scalar(ty) => {
                        let (value, site) = data.value(ty, e, index, p)?;
                        if !is_vertex {
                            continue;
                        }
                        let axis = layout.xyz.iter().position(|&i| i == pi);
                        let normal_axis = layout
                            .normal
                            .and_then(|ns| ns.iter().position(|&i| i == pi));
                        let uv_axis = layout.uv.and_then(|uv| uv.iter().position(|&i| i == pi));
                        if axis.is_none() && normal_axis.is_none() && uv_axis.is_none() {
                            continue;
                        }
                        let x = value.as_f64();
                        if !x.is_finite() {
                            return Err(data.problem(
                                site,
                                e,
                                index,
                                format!("`{}`", p.name),
                                &format!("is {x}, not a finite number"),
                                "expected a finite number".to_owned(),
                            ));
                        }
                        if let Some(a) = axis {
                            xyz[a] = x;
                        }
                        if let Some(a) = normal_axis {
                            n[a] = x;
                        }
                        if let Some(a) = uv_axis {
                            uv[a] = x;
                        }
                    }
                    Kind::List { count, item } => {
                        let (value, site) = data.value(count, e, index, p)?;
                        let len = match value {
                            Number::Int(c) => usize::try_from(c).ok(),
                            Number::Float(_) => None,
                        };
                        let Some(len) = len else {
                            return Err(data.problem(
                                site,
                                e,
                                index,
                                format!("list `{}`", p.name),
                                "has a negative length",
                                "expected a count of 0 or more".to_owned(),
                            ));
                        };
                        data.list(len, item, e, index, p, site)?;
                        let is_face = ei == layout.face && pi == layout.list;
                        if is_face {
                            read.starts.push(site.at);
                        }
                        for _ in 0..len {
                            let (value, site) = data.value(item, e, index, p)?;
                            if !is_face {
                                continue;
                            }
                            match value {
                                Number::Int(i) if i >= 0 => {
                                    read.corners.push(usize::try_from(i).unwrap_or(usize::MAX));
                                }
                                _ => {
                                    return Err(data
                                        .problem(
                                            site,
                                            e,
                                            index,
                                            format!("vertex index {}", value.as_f64()),
                                            "is negative",
                                            "expected 0 or more".to_owned(),
                                        )
                                        .with_help(NUMBERING_HELP));
                                }
                            }
                        }
                        if is_face {
                            read.faces.push(corner_end(&read.corners)?);
                        }
                    }
                }
            }
            data.finish(e, index)?;
            if is_vertex {
                read.points.push(DVec3::from_array(xyz));
                if let Some(normals) = &mut read.normals {
                    normals.push(DVec3::from_array(n));
                }
                if let Some(uvs) = &mut read.uvs {
                    uvs.push(DVec2::from_array(uv));
                }
            }
        }
    }
    Ok(read)
}

fn finish(
    read: Read,
    header: &Header,
    layout: &Layout,
    mut sites: FaceSites,
    options: &ImportOptions,
) -> Result<Pending, Problem> {
    if read.faces.is_empty() {
        let face = &header.elements[layout.face];
        return Err(Problem::at(
            face.span.clone(),
            "the file has no faces",
            "no faces declared",
        ));
    }
    match &mut sites {
        FaceSites::Text { starts, .. } | FaceSites::Binary { starts, .. } => *starts = read.starts,
    }
    // Per corner, as the builder takes them; an index out of range is the builder's
    // to report.
    let uvs = read.uvs.map(|uvs| {
        read.corners
            .iter()
            .map(|p| uvs.get(p).copied().unwrap_or_default())
            .collect()
    });
    let collected = Collected {
        points: read.points,
        normals: read.normals,
        uvs,
        corners: read.corners,
        faces: read.faces,
        face_tags: Vec::new(),
        sites,
        first_point: 0,
        numbering_help: NUMBERING_HELP,
    };
    fill(collected, Vec::new(), options)
}
