//! Wavefront OBJ meshes and the MTL material libraries they name: read line by line,
//! every problem reported at its line and column. Reads the mesh file as the
//! importer's stream of lines, never holding its whole text, and material libraries
//! whole; may not panic on any input.
//!
//! This is an own small parser rather than tobj (which the workspace also has),
//! because tobj reports a bare error kind without a line or column
//! (`LoadError::FaceParseError`), reads coordinates as `f32` (`f64` needs a feature
//! this workspace does not enable), and re-indexes vertices per object and material,
//! losing the file's own numbering that messages should use. The face-vertex subset
//! of OBJ that describes polygon meshes is small; the tests check this parser against
//! tobj on the same files.
//!
//! Read: `v x y z [w] [r g b]` (a homogeneous `w` divides; vertex colours are
//! skipped), `vt u [v [w]]` (texture coordinates; `v` defaults to 0, `w` is
//! skipped), `vn`, `f` with corners `v`, `v/vt`, `v//vn` or `v/vt/vn` (numbered from 1;
//! negative numbers count back from the latest), `usemtl`, `mtllib`. A mesh gets
//! texture coordinates if every face corner names one (they are per corner, so a
//! seam needs no split points); otherwise they are read past. Skipped: `o`, `g`, `s`, and the other
//! statements of the OBJ specification (free-form curves and surfaces, lines, points,
//! display and rendering attributes). Any other statement is an error: a mistyped `v`
//! skipped in silence would shift every later vertex number. `#` starts a comment
//! anywhere on a line; line continuation with `\` is not supported.
//!
//! From MTL files: `newmtl`, the diffuse colour `Kd r g b` (or `Kd r`, meaning
//! grey; each component in `0..=1`) and the diffuse image `map_Kd FILE` (PNG or
//! JPEG, relative to the MTL file's folder, decoded once however many materials name
//! it; skipped if it does not exist, like a missing library, an error if it exists
//! but cannot be decoded; options such as `-s` are an error, not silently dropped). `Ka`, `Ks`, `Ke`,
//! `Tf`, `Ns`, `Ni`, `d`, `Tr` and `illum` are checked and skipped; other texture
//! maps and statements are skipped.
//! Of two materials with one name, the first read wins.

use super::stream::{Input, Lines};
use super::{
    Collected, Corners, FaceSites, ImportOptions, ImportedMaterial, ImportedMesh, MaterialTags,
    Pending, Problem, Source, Words, fill, into_text, lines, shorten, span_of, words,
};
use crate::SceneError;
use crate::error::Window;
use rt_geom::SurfaceTag;
use rt_math::{DVec2, DVec3};
use rt_optics::Rgb;
use rt_optics::texture::Texels;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

const TEXT_HELP: &str = "OBJ files are text; save this one as UTF-8 (or ASCII)";
const MTL_TEXT_HELP: &str = "MTL files are text; save this one as UTF-8 (or ASCII)";
const CORNER_HELP: &str = "a face corner is `v`, `v/vt`, `v//vn` or `v/vt/vn`, each a \
                           number from 1 or a negative number counting back";
/// A face corner without a normal or a texture coordinate, in
/// [`Obj::corner_normals`] and [`Obj::corner_texcoords`].
const NO_INDEX: u32 = u32::MAX;

const NUMBERING_HELP: &str =
    "OBJ numbers vertices from 1 in file order; negative numbers count back from the latest";

/// Statements of the OBJ specification that say nothing about a polygon mesh's
/// shape, skipped without a word.
const SKIPPED: &[&str] = &[
    "vp",
    "o",
    "g",
    "s",
    "mg",
    "l",
    "p",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "bevel",
    "c_interp",
    "d_interp",
    "lod",
    "usemap",
    "maplib",
    "shadow_obj",
    "trace_obj",
    "ctech",
    "stech",
    "call",
    "csh",
];

pub(super) fn import(
    mut input: Input<'_>,
    file: &Source,
    options: &ImportOptions,
) -> Result<ImportedMesh, SceneError> {
    let read = read(&mut input.lines(0), file, options);
    match read {
        Ok(pending) => pending.finish(file.name),
        Err(problem) => Err(input.fail(problem, TEXT_HELP)),
    }
}

fn read(lines: &mut Lines<'_>, file: &Source, options: &ImportOptions) -> Result<Pending, Problem> {
    let obj = parse(lines, options.element_limit())?;
    let library = load_libraries(&obj.libraries, file)?;
    let (tags, materials) = assign_tags(&obj.materials, &library, options)?;
    if obj.faces.is_empty() {
        return Err(Problem::unplaced("the file has no faces")
            .with_help("an OBJ mesh's faces are `f` lines, such as `f 1 2 3`"));
    }
    let sites = FaceSites::Text {
        starts: obj.face_starts,
    };
    let normals = point_normals(
        &obj.faces,
        &obj.corners,
        &obj.corner_normals,
        &obj.normals,
        obj.points.len(),
        &sites,
    )?;
    let faces = obj.faces.iter().map(|f| f.end).collect();
    // Per face only if some face has a tag of its own.
    let tag_of = |f: &Face| tags.get(f.material as usize).copied().flatten();
    let face_tags = if obj.faces.iter().any(|f| tag_of(f).is_some()) {
        obj.faces.iter().map(tag_of).collect()
    } else {
        Vec::new()
    };
    let uvs = corner_uvs(&obj.faces, &obj.corner_texcoords, &obj.texcoords, &sites)?;
    let collected = Collected {
        points: obj.points,
        normals,
        uvs,
        corners: obj.corners,
        faces,
        face_tags,
        sites,
        first_point: 1,
        numbering_help: NUMBERING_HELP,
    };
    fill(collected, materials, options)
}

/// An `f` line, read.
struct Face {
    /// Where its corners end in [`Obj::corners`].
    end: u32,
    /// The material in force (an index into [`Obj::materials`]), or [`NO_MATERIAL`].
    material: u32,
}

/// A face before any `usemtl`, in [`Face::material`].
const NO_MATERIAL: u32 = u32::MAX;

/// What an OBJ file holds, with faces' vertex numbers made 0-based.
///
/// Per corner, only what every file has is kept from the start (the point index, 4
/// bytes); normal and texture-coordinate numbers from the first corner that has one.
#[derive(Default)]
struct Obj {
    points: Vec<DVec3>,
    /// The `vn` lines, zero where a normal is zero.
    normals: Vec<DVec3>,
    /// The `vt` lines' `(u, v)`.
    texcoords: Vec<DVec2>,
    corners: Corners,
    /// Per corner, its normal or [`NO_INDEX`]; empty until the first corner that has
    /// one, and shorter than `corners` if the last have none.
    corner_normals: Vec<u32>,
    /// Per corner, its texture coordinate or [`NO_INDEX`], as `corner_normals`.
    corner_texcoords: Vec<u32>,
    faces: Vec<Face>,
    /// The byte offset of each face's `f`.
    face_starts: Vec<usize>,
    /// The materials `usemtl` names, in order of first use.
    materials: Vec<String>,
    /// The files `mtllib` names, with where they are named.
    libraries: Vec<(Range<usize>, String)>,
}

/// Records that corner number `corner` refers to `index` in `list` (a per-corner list
/// of [`Obj`], kept from the first corner that has one, the corners before marked as
/// without).
fn push_reference(list: &mut Vec<u32>, corner: usize, index: usize) {
    list.resize(corner, NO_INDEX);
    // Beyond u32 is out of range for any file that fits in memory.
    list.push(u32::try_from(index).unwrap_or(NO_INDEX - 1));
}

fn parse(lines: &mut Lines<'_>, limit: usize) -> Result<Obj, Problem> {
    let mut obj = Obj::default();
    let mut material_ids: HashMap<String, u32> = HashMap::new();
    let mut current = NO_MATERIAL;
    while let Some((at, line)) = lines.next_line()? {
        let line = line.find('#').map_or(line, |i| &line[..i]);
        let mut ws = words(line, at);
        let Some((kw_at, keyword)) = ws.next() else {
            continue;
        };
        let kw = span_of(kw_at, keyword);
        match keyword {
            "v" if obj.points.len() == limit => {
                return Err(super::too_many_elements(kw, "vertices", limit));
            }
            "f" if obj.faces.len() == limit => {
                return Err(super::too_many_elements(kw, "faces", limit));
            }
            "v" => obj.points.push(vertex(ws, kw)?),
            "vn" => {
                let (n, spans) = numbers::<3>(ws, kw.clone(), "a normal", "nx, ny and nz")?;
                if spans.len() < 3 {
                    return Err(too_few(kw, &spans, "a normal", "nx, ny and nz"));
                }
                obj.normals.push(DVec3::from_array(n));
            }
            "f" => {
                let counts = [obj.points.len(), obj.texcoords.len(), obj.normals.len()];
                for (a, w) in ws {
                    let (point, texcoord, normal) = corner(w, a, counts)?;
                    let k = obj.corners.len();
                    obj.corners.push(point);
                    if let Some(n) = normal {
                        push_reference(&mut obj.corner_normals, k, n);
                    }
                    if let Some(t) = texcoord {
                        push_reference(&mut obj.corner_texcoords, k, t);
                    }
                }
                obj.faces.push(Face {
                    end: super::corner_end(&obj.corners)?,
                    material: current,
                });
                obj.face_starts.push(kw_at);
            }
            "vt" => {
                let (n, spans) = numbers::<3>(
                    ws,
                    kw.clone(),
                    "a texture coordinate",
                    "u, and optionally v and w",
                )?;
                if spans.is_empty() {
                    return Err(Problem::at(
                        kw,
                        "a texture coordinate needs at least 1 number, this one has none",
                        "expected u, and optionally v and w",
                    ));
                }
                obj.texcoords.push(DVec2::new(n[0], n[1]));
            }
            "usemtl" => {
                let Some((name, _)) = rest(line, at, kw.end) else {
                    return Err(Problem::at(kw, "`usemtl` needs a material name", "no name"));
                };
                current = match material_ids.get(name) {
                    Some(&id) => id,
                    None => {
                        let id = u32::try_from(obj.materials.len())
                            .ok()
                            .filter(|&id| id != NO_MATERIAL)
                            .ok_or_else(|| {
                                Problem::unplaced(
                                    "the file names more materials than can be numbered",
                                )
                            })?;
                        material_ids.insert(name.to_owned(), id);
                        obj.materials.push(name.to_owned());
                        id
                    }
                };
            }
            "mtllib" => {
                let before = obj.libraries.len();
                obj.libraries
                    .extend(ws.map(|(a, w)| (span_of(a, w), w.to_owned())));
                if obj.libraries.len() == before {
                    return Err(Problem::at(
                        kw,
                        "`mtllib` needs a file name",
                        "no file name",
                    ));
                }
            }
            k if SKIPPED.contains(&k) => {}
            other => {
                return Err(Problem::at(
                    kw,
                    format!("unknown OBJ statement `{}`", shorten(other)),
                    "not an OBJ statement",
                )
                .with_help(
                    "meshes are read from v, vn, f, usemtl and mtllib lines; vt, o, g, s and \
                     OBJ's curves, surfaces, lines and points are skipped",
                ));
            }
        }
    }
    Ok(obj)
}

/// `v x y z [w] [r g b]`.
fn vertex(ws: Words<'_>, kw: Range<usize>) -> Result<DVec3, Problem> {
    let (n, spans) = numbers::<7>(ws, kw.clone(), "a vertex", "x, y and z")?;
    let (p, w) = match spans.len() {
        3 | 6 => (DVec3::new(n[0], n[1], n[2]), None),
        4 | 7 => (DVec3::new(n[0], n[1], n[2]), Some((n[3], spans[3].clone()))),
        5 => {
            return Err(Problem::at(
                statement(&kw, &spans),
                "a vertex has 3, 4, 6 or 7 numbers, not 5",
                "5 numbers",
            )
            .with_help(
                "a vertex is `v x y z`, `v x y z w`, `v x y z r g b` or `v x y z w r g b`",
            ));
        }
        _ => return Err(too_few(kw, &spans, "a vertex", "x, y and z")),
    };
    match w {
        None => Ok(p),
        Some((0.0, span)) => Err(Problem::at(
            span,
            "a vertex's weight `w` cannot be 0",
            "x, y and z are divided by w",
        )),
        Some((w, span)) => {
            let p = p / w;
            if p.is_finite() {
                Ok(p)
            } else {
                Err(Problem::at(
                    span,
                    "dividing by the weight `w` takes the vertex beyond finite numbers",
                    "this weight",
                ))
            }
        }
    }
}

/// Up to `N` finite numbers from `ws`, and the span of each one read.
fn numbers<'w, const N: usize>(
    ws: impl Iterator<Item = (usize, &'w str)>,
    kw: Range<usize>,
    what: &str,
    expected: &str,
) -> Result<([f64; N], Spans<N>), Problem> {
    let mut out = [0.0; N];
    let mut spans = Spans {
        spans: std::array::from_fn(|_| 0..0),
        len: 0,
    };
    for (a, w) in ws {
        let span = span_of(a, w);
        if spans.len == N {
            return Err(Problem::at(
                kw.start..span.end,
                format!("too many numbers for {what}"),
                format!("{what} has at most {N}"),
            ));
        }
        out[spans.len] = number(w, span.clone(), expected)?;
        spans.spans[spans.len] = span;
        spans.len += 1;
    }
    Ok((out, spans))
}

/// The spans of up to `N` words, kept without a heap allocation: a mesh can have
/// millions of `v` lines.
struct Spans<const N: usize> {
    spans: [Range<usize>; N],
    len: usize,
}

impl<const N: usize> std::ops::Deref for Spans<N> {
    type Target = [Range<usize>];

    fn deref(&self) -> &[Range<usize>] {
        &self.spans[..self.len]
    }
}

/// A finite number.
fn number(word: &str, span: Range<usize>, expected: &str) -> Result<f64, Problem> {
    match word.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(Problem::at(
            span,
            format!("`{}` is not a finite number", shorten(word)),
            "expected a finite number",
        )),
        Err(_) => Err(Problem::at(
            span,
            format!("expected a number, found `{}`", shorten(word)),
            format!("expected {expected}"),
        )),
    }
}

/// The span from a statement's keyword to its last word.
fn statement(kw: &Range<usize>, spans: &[Range<usize>]) -> Range<usize> {
    kw.start..spans.last().map_or(kw.end, |s| s.end)
}

fn too_few(kw: Range<usize>, spans: &[Range<usize>], what: &str, expected: &str) -> Problem {
    let n = spans.len();
    Problem::at(
        statement(&kw, spans),
        format!("{what} needs 3 numbers, this one has {n}",),
        format!("expected {expected}"),
    )
}

/// One face corner, `v`, `v/vt`, `v//vn` or `v/vt/vn`: the point, the texture
/// coordinate and the normal (0-based). `counts` are the vertices, texture coordinates and normals so far.
fn corner(
    word: &str,
    at: usize,
    counts: [usize; 3],
) -> Result<(usize, Option<usize>, Option<usize>), Problem> {
    let whole = span_of(at, word);
    let mut parts = word.split('/');
    let v = parts.next().unwrap_or("");
    let vt = parts.next();
    let vn = parts.next();
    if parts.next().is_some() {
        return Err(Problem::at(
            whole,
            format!(
                "a face corner has at most three numbers, found `{}`",
                shorten(word)
            ),
            "expected v, v/vt, v//vn or v/vt/vn",
        )
        .with_help(CORNER_HELP));
    }
    let part_span = |offset: usize, s: &str| {
        if s.is_empty() {
            whole.clone()
        } else {
            at + offset..at + offset + s.len()
        }
    };
    let point = reference(v, part_span(0, v), counts[0], "vertex")?;
    let vt_offset = v.len() + 1;
    let texcoord = match (vt, vn) {
        (Some(""), None) => {
            return Err(Problem::at(
                whole,
                format!(
                    "expected a texture coordinate after `/` in `{}`",
                    shorten(word)
                ),
                "nothing after `/`",
            )
            .with_help(CORNER_HELP));
        }
        (Some(vt), _) if !vt.is_empty() => Some(reference(
            vt,
            part_span(vt_offset, vt),
            counts[1],
            "texture coordinate",
        )?),
        _ => None,
    };
    let normal = match (vt, vn) {
        (Some(vt), Some(vn)) => {
            let offset = vt_offset + vt.len() + 1;
            Some(reference(vn, part_span(offset, vn), counts[2], "normal")?)
        }
        _ => None,
    };
    Ok((point, texcoord, normal))
}

/// A vertex, texture coordinate or normal number as a face gives it, 0-based;
/// `so_far` is how many there are before this line (for negative numbers).
fn reference(s: &str, span: Range<usize>, so_far: usize, what: &str) -> Result<usize, Problem> {
    let n: i64 = s.parse().map_err(|e: std::num::ParseIntError| {
        use std::num::IntErrorKind::{NegOverflow, PosOverflow};
        let message = match e.kind() {
            PosOverflow | NegOverflow => format!("{what} number `{}` is too large", shorten(s)),
            _ if s.is_empty() => format!("expected a {what} number"),
            _ => format!("expected a {what} number, found `{}`", shorten(s)),
        };
        Problem::at(span.clone(), message, format!("expected a {what} number"))
            .with_help(CORNER_HELP)
    })?;
    let too_far = || {
        Problem::at(
            span.clone(),
            format!(
                "{what} {n} counts back {} but only {so_far} {} come before this line",
                n.unsigned_abs(),
                if so_far == 1 {
                    what.to_owned()
                } else {
                    plural(what)
                }
            ),
            "counts back too far",
        )
        .with_help(CORNER_HELP)
    };
    match n {
        // A number this large is out of range; the mesh builder says so, at its corner.
        1.. => Ok(usize::try_from(n - 1).unwrap_or(usize::MAX)),
        0 => Err(Problem::at(
            span.clone(),
            format!("OBJ numbers {} from 1; there is no {what} 0", plural(what)),
            "expected 1 or more, or a negative number",
        )
        .with_help(CORNER_HELP)),
        _ => usize::try_from(n.unsigned_abs())
            .ok()
            .and_then(|back| so_far.checked_sub(back))
            .ok_or_else(too_far),
    }
}

/// "vertices", "normals", "texture coordinates".
fn plural(what: &str) -> String {
    match what {
        "vertex" => "vertices".to_owned(),
        other => format!("{other}s"),
    }
}

/// The rest of a line after offset `from` (an absolute offset), trimmed: a name that
/// may hold spaces. `None` if empty.
fn rest(line: &str, line_at: usize, from: usize) -> Option<(&str, Range<usize>)> {
    let tail = &line[from - line_at..];
    let name = tail.trim();
    if name.is_empty() {
        return None;
    }
    let start = from + (tail.len() - tail.trim_start().len());
    Some((name, start..start + name.len()))
}

/// The per-point normals the corners give: `None` if a corner has none, or a point
/// is given two different ones. Checks every normal number is in range.
fn point_normals(
    faces: &[Face],
    corners: &Corners,
    corner_normals: &[u32],
    normals: &[DVec3],
    point_count: usize,
    sites: &FaceSites,
) -> Result<Option<Vec<DVec3>>, Problem> {
    let mut usable = !normals.is_empty();
    let mut per_point = vec![DVec3::ZERO; if usable { point_count } else { 0 }];
    let mut start = 0;
    for (face, f) in faces.iter().enumerate() {
        let end = f.end as usize;
        for k in start..end {
            match corner_normals.get(k).copied().unwrap_or(NO_INDEX) {
                NO_INDEX => usable = false,
                n if n as usize >= normals.len() => {
                    let corner = (face, end - start, k - start);
                    let (what, count) = ("normal", normals.len());
                    return Err(no_such(sites, corner, what, "vn", n as usize, count));
                }
                n if usable => {
                    let v = normals[n as usize];
                    match per_point.get_mut(corners.get(k)) {
                        // Out of range: the builder reports the point.
                        None => {}
                        Some(_) if v == DVec3::ZERO => usable = false,
                        Some(slot) if *slot == DVec3::ZERO => *slot = v,
                        Some(slot) => usable &= *slot == v,
                    }
                }
                _ => {}
            }
        }
        start = end;
    }
    Ok(usable.then_some(per_point))
}

/// The texture coordinates of every face corner, in order, if every corner names
/// one; checks every one named is in the file.
fn corner_uvs(
    faces: &[Face],
    corner_texcoords: &[u32],
    texcoords: &[DVec2],
    sites: &FaceSites,
) -> Result<Option<Vec<DVec2>>, Problem> {
    let mut start = 0;
    let mut complete = !corner_texcoords.is_empty();
    for (face, f) in faces.iter().enumerate() {
        let end = f.end as usize;
        for k in start..end {
            match corner_texcoords.get(k) {
                None | Some(&NO_INDEX) => complete = false,
                Some(&t) if t as usize >= texcoords.len() => {
                    let corner = (face, end - start, k - start);
                    let (what, count) = ("texture coordinate", texcoords.len());
                    return Err(no_such(sites, corner, what, "vt", t as usize, count));
                }
                Some(_) => {}
            }
        }
        start = end;
    }
    Ok(complete.then(|| {
        corner_texcoords
            .iter()
            .map(|&t| texcoords[t as usize])
            .collect()
    }))
}

/// The error for a face corner `(face, corners in the face, corner)` that names
/// `what` number `index` (0-based) of a file with only `count` (`keyword` lines).
fn no_such(
    sites: &FaceSites,
    (face, corners, corner): (usize, usize, usize),
    what: &str,
    keyword: &str,
    index: usize,
    count: usize,
) -> Problem {
    sites
        .problem(
            face,
            corners,
            Some(corner),
            format!(
                "face uses {what} {}, but the file has only {count} {what}{}",
                index.saturating_add(1),
                if count == 1 { "" } else { "s" }
            ),
            format!("no such {what}"),
        )
        .with_help(format!(
            "OBJ numbers {what}s (`{keyword}` lines) from 1 in file order; negative numbers \
             count back from the latest"
        ))
}

/// Reads the material libraries, in order; the first definition of a name wins.
fn load_libraries(
    libraries: &[(Range<usize>, String)],
    file: &Source,
) -> Result<HashMap<String, LibraryMaterial>, Problem> {
    let mut found = HashMap::new();
    // Images by path, each decoded once however many materials use it.
    let mut images: HashMap<PathBuf, Texels> = HashMap::new();
    let Some(folder) = file.folder else {
        return Ok(found);
    };
    for (_, lib) in libraries {
        let shown = Path::new(file.name)
            .parent()
            .map_or_else(|| PathBuf::from(lib), |p| p.join(lib))
            .display()
            .to_string();
        let data = match crate::files::read_at_most(&folder.join(lib), crate::files::MAX_MTL_BYTES)
        {
            Ok(crate::files::Limited::Whole(data)) => data,
            Ok(crate::files::Limited::TooLong) => {
                return Err(Problem::Done(SceneError::invalid_unplaced(
                    &shown,
                    &format!(
                        "a material library may be at most {}, and this one is longer",
                        crate::files::mib(crate::files::MAX_MTL_BYTES)
                    ),
                    None,
                )));
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => {
                return Err(Problem::Done(SceneError::file_io(
                    "material library",
                    &shown,
                    &e,
                )));
            }
        };
        let text = into_text(data, &shown, MTL_TEXT_HELP).map_err(Problem::Done)?;
        let materials = match parse_mtl(&text) {
            Ok(m) => m,
            Err(problem) => {
                return Err(Problem::Done(problem.into_error(
                    &shown,
                    &Window::whole(&text),
                    MTL_TEXT_HELP,
                )));
            }
        };
        // `map_Kd` files are relative to the library's folder.
        let lib_path = folder.join(lib);
        let lib_folder = lib_path.parent().unwrap_or(folder);
        let shown_folder = Path::new(&shown).parent().map(Path::to_path_buf);
        for entry in materials {
            if found.contains_key(&entry.name) {
                continue;
            }
            let diffuse_map = match &entry.diffuse_map {
                None => None,
                // An image that is not there is skipped, as a missing library is
                // (scanned and downloaded models often lack theirs): the material
                // keeps its colour.
                Some((image, _)) if !lib_folder.join(image).exists() => None,
                Some((image, span)) => {
                    let path = lib_folder.join(image);
                    let texels = match images.get(&path) {
                        Some(texels) => texels.clone(),
                        None => {
                            let image_shown = shown_folder
                                .as_ref()
                                .map_or_else(|| PathBuf::from(image), |f| f.join(image));
                            let texels =
                                crate::texels::decode(&path, &image_shown.display().to_string())
                                    .map_err(|e| {
                                        let (message, kind) = match e {
                                            crate::texels::ImageError::Io(m) => {
                                                (m, crate::ErrorKind::Io)
                                            }
                                            crate::texels::ImageError::Invalid(m) => {
                                                (m, crate::ErrorKind::Invalid)
                                            }
                                        };
                                        Problem::Done(
                                            Problem::at(span.clone(), message, "this image file")
                                                .into_error(
                                                    &shown,
                                                    &Window::whole(&text),
                                                    MTL_TEXT_HELP,
                                                )
                                                .with_kind(kind),
                                        )
                                    })?;
                            images.insert(path, texels.clone());
                            texels
                        }
                    };
                    Some(texels)
                }
            };
            found.insert(
                entry.name,
                LibraryMaterial {
                    diffuse: entry.diffuse,
                    diffuse_map,
                },
            );
        }
    }
    Ok(found)
}

/// The tag of each material `usemtl` names (by index), and the materials that got one.
fn assign_tags(
    names: &[String],
    library: &HashMap<String, LibraryMaterial>,
    options: &ImportOptions,
) -> Result<(Vec<Option<SurfaceTag>>, Vec<ImportedMaterial>), Problem> {
    let mut materials = Vec::new();
    let mut tags = Vec::with_capacity(names.len());
    for name in names {
        let defined = library.get(name);
        let tag = match options.materials {
            MaterialTags::Ignore => None,
            MaterialTags::Numbered { first } => match defined {
                None => None,
                Some(_) => Some(
                    u32::try_from(materials.len())
                        .ok()
                        .and_then(|i| first.checked_add(i))
                        .ok_or_else(|| {
                            Problem::unplaced("the file uses more materials than tags can number")
                        })?,
                ),
            },
            MaterialTags::ByName(tag_of) => tag_of(name),
        };
        if let Some(tag) = tag {
            materials.push(ImportedMaterial {
                name: name.to_owned(),
                tag,
                diffuse: defined.and_then(|m| m.diffuse),
                diffuse_map: defined.and_then(|m| m.diffuse_map.clone()),
            });
        }
        tags.push(tag);
    }
    Ok((tags, materials))
}

/// A material of an MTL file as read: its diffuse colour and image, the image's file
/// name with where it is written.
struct MtlEntry {
    name: String,
    diffuse: Option<Rgb>,
    diffuse_map: Option<(String, Range<usize>)>,
}

/// What a material library gives a material: its diffuse colour and image.
#[derive(Clone, Default)]
struct LibraryMaterial {
    diffuse: Option<Rgb>,
    diffuse_map: Option<Texels>,
}

/// The materials of an MTL file and their diffuse colours, in file order.
fn parse_mtl(text: &str) -> Result<Vec<MtlEntry>, Problem> {
    let mut out: Vec<MtlEntry> = Vec::new();
    for (at, line) in lines(text) {
        let line = line.find('#').map_or(line, |i| &line[..i]);
        let mut ws = words(line, at);
        let Some((kw_at, keyword)) = ws.next() else {
            continue;
        };
        let kw = span_of(kw_at, keyword);
        if keyword == "newmtl" {
            let Some((name, _)) = rest(line, at, kw.end) else {
                return Err(Problem::at(kw, "`newmtl` needs a material name", "no name"));
            };
            out.push(MtlEntry {
                name: name.to_owned(),
                diffuse: None,
                diffuse_map: None,
            });
            continue;
        }
        let Some(entry) = out.last_mut() else {
            return Err(Problem::at(
                kw,
                format!("`{}` comes before any `newmtl`", shorten(keyword)),
                "not inside a material",
            )
            .with_help("each material starts with a line `newmtl NAME`"));
        };
        match keyword {
            "Kd" => entry.diffuse = Some(colour(ws, kw, true)?),
            "map_Kd" => {
                if let Some((a, w)) = ws.clone().find(|(_, w)| w.starts_with('-')) {
                    return Err(Problem::at(
                        span_of(a, w),
                        format!("`map_Kd` option `{}` is not read", shorten(w)),
                        "an option",
                    )
                    .with_help("give `map_Kd` the image's file name alone"));
                }
                let Some((file, span)) = rest(line, at, kw.end) else {
                    return Err(Problem::at(
                        kw,
                        "`map_Kd` needs an image file name",
                        "no file",
                    ));
                };
                entry.diffuse_map = Some((file.to_owned(), span));
            }
            "Ka" | "Ks" | "Ke" | "Tf" => {
                colour(ws, kw, false)?;
            }
            "Ns" | "Ni" | "Tr" | "d" | "sharpness" => {
                let mut ws = ws.peekable();
                // `d -halo 0.5`: dissolve that depends on the viewing angle.
                if keyword == "d" && ws.peek().is_some_and(|(_, w)| *w == "-halo") {
                    ws.next();
                }
                let (_, spans) = numbers::<1>(ws, kw.clone(), &format!("`{keyword}`"), "a number")
                    .map_err(|p| p.with_help(format!("`{keyword}` takes one number")))?;
                if spans.is_empty() {
                    return Err(Problem::at(
                        kw,
                        format!("`{keyword}` needs a number"),
                        "no number",
                    ));
                }
            }
            "illum" => {
                let model = ws.next();
                let extra = ws.next();
                match (model, extra) {
                    (Some((_, w)), None) if w.parse::<u8>().is_ok_and(|m| m <= 10) => {}
                    (Some((a, w)), None) => {
                        return Err(Problem::at(
                            span_of(a, w),
                            format!("`{}` is not an illumination model", shorten(w)),
                            "expected a whole number from 0 to 10",
                        ));
                    }
                    (_, Some((a, w))) => {
                        return Err(Problem::at(
                            span_of(a, w),
                            "`illum` takes one number",
                            "extra",
                        ));
                    }
                    (None, _) => {
                        return Err(Problem::at(kw, "`illum` needs a number", "no number"));
                    }
                }
            }
            // Texture maps, physically based extensions and the rest: not used here.
            _ => {}
        }
    }
    Ok(out)
}

/// `r g b`, or `r` alone for grey (each finite; within `0..=1` if `unit`). Spectral
/// and CIE XYZ forms are skipped, except for the diffuse colour, which must be RGB.
fn colour(ws: Words<'_>, kw: Range<usize>, unit: bool) -> Result<Rgb, Problem> {
    let mut first = ws.clone();
    if let Some((a, w @ ("spectral" | "xyz"))) = first.next() {
        if unit {
            return Err(Problem::at(
                span_of(a, w),
                format!("only RGB diffuse colours are supported, not `{w}`"),
                "expected r g b",
            ));
        }
        return Ok(Rgb::ZERO);
    }
    let (c, spans) = numbers::<3>(ws, kw.clone(), "a colour", "r g b")?;
    let rgb = match spans.len() {
        1 => Rgb::splat(c[0]),
        3 => Rgb::from_array(c),
        n => {
            return Err(Problem::at(
                statement(&kw, &spans),
                format!("a colour has 1 or 3 numbers, this one has {n}"),
                "expected r g b",
            ));
        }
    };
    if unit {
        if let Some((x, span)) = c
            .iter()
            .zip(spans.iter())
            .find(|(x, _)| !(0.0..=1.0).contains(*x))
        {
            return Err(Problem::at(
                span.clone(),
                format!("diffuse colour component {x} is out of range"),
                "expected 0 to 1",
            )
            .with_help("a surface reflects at most all the light that reaches it"));
        }
    }
    Ok(rgb)
}
