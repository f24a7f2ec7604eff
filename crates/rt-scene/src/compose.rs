//! A scene composed of several texts: the scene file, the files it includes
//! (`include = ["materials.toml"]`, found relative to the including file) and the
//! command line's overrides (`--set camera.fov=40`). They are merged as TOML values,
//! before the typed read of `format.rs`, so that every later check sees one scene.
//!
//! Every text keeps its own place in one address space of byte offsets: the scene
//! file's text starts at 0, each further text one byte past the end of the one before.
//! The spans that serde and the build report are in that space, and [`Sources`] turns
//! them back into a file (or an argument), a line and a column. This module reads only
//! included files, each at most once, bounded by [`MAX_INCLUDE_DEPTH`],
//! [`MAX_INCLUDED_FILES`] and [`MAX_COMPOSED_BYTES`].

use crate::build::BuildError;
use crate::error::SceneError;
use crate::{ErrorKind, MAX_SCENE_BYTES, SceneSource, files};
use serde_spanned::Spanned;
use std::borrow::Cow;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeString, DeTable, DeValue};

/// How deep includes may nest: the scene file including a file that includes a file
/// is two levels.
pub const MAX_INCLUDE_DEPTH: usize = 16;

/// The most files a scene may include, at every level together (each file counts
/// once, however often it is included).
pub const MAX_INCLUDED_FILES: usize = 256;

/// The most bytes of a scene file and every file it includes together: the limit of
/// one scene file, so that a scene's parse is bounded as it is without includes.
pub const MAX_COMPOSED_BYTES: usize = MAX_SCENE_BYTES;

/// The most `--set` overrides one scene takes.
pub const MAX_OVERRIDES: usize = 256;

/// The most bytes of one `--set` override, `KEY=VALUE` whole.
pub const MAX_OVERRIDE_BYTES: usize = 4096;

/// The name under which errors in a `--set` override are reported.
pub const OVERRIDE_NAME: &str = "--set";

/// What a scene's composition can change: the overrides applied after the files are
/// merged.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// `KEY=VALUE` overrides, applied in order: `KEY` is a path such as `camera.fov`,
    /// `lights[0].color` or `materials."my.red".matte`, `VALUE` a TOML value.
    pub overrides: Vec<String>,
}

impl Options {
    /// These options with `overrides` as their overrides.
    pub fn with_overrides(mut self, overrides: Vec<String>) -> Self {
        self.overrides = overrides;
        self
    }
}

/// One text of a composed scene.
#[derive(Clone, Debug)]
struct Origin {
    /// The name errors report: a file's path, or [`OVERRIDE_NAME`].
    name: String,
    text: String,
    /// Where the text starts in the composition's address space.
    offset: usize,
    /// The folder the files this text names are found in.
    base: PathBuf,
}

/// The texts of a composed scene, each at its offset.
#[derive(Clone, Debug, Default)]
pub(crate) struct Sources {
    origins: Vec<Origin>,
}

/// The folders relative paths start from, by where in the address space the text
/// that names them lies: what the build needs of [`Sources`].
#[derive(Clone, Debug)]
pub(crate) struct Bases {
    starts: Vec<(usize, PathBuf)>,
}

impl Bases {
    /// The folder of the text at `offset`.
    pub(crate) fn at(&self, offset: usize) -> &Path {
        let i = self.starts.partition_point(|(start, _)| *start <= offset);
        self.starts
            .get(i.saturating_sub(1))
            .map_or(Path::new("."), |(_, base)| base.as_path())
    }
}

impl Sources {
    /// Adds a text after the others; returns its index.
    fn push(&mut self, name: String, text: String, base: PathBuf) -> usize {
        let offset = self
            .origins
            .last()
            .map_or(0, |o| o.offset + o.text.len() + 1);
        self.origins.push(Origin {
            name,
            text,
            offset,
            base,
        });
        self.origins.len() - 1
    }

    /// The text that `offset` lies in (the last byte of a text and the gap after it
    /// are its own, so an empty span at a file's end stays in the file).
    fn locate(&self, offset: usize) -> &Origin {
        let i = self.origins.partition_point(|o| o.offset <= offset);
        &self.origins[i.saturating_sub(1)]
    }

    /// `span` in the text it lies in.
    fn local(&self, span: Range<usize>) -> (&Origin, Range<usize>) {
        let origin = self.locate(span.start);
        let end = origin.offset + origin.text.len();
        let local = span.start - origin.offset..span.end.clamp(span.start, end) - origin.offset;
        (origin, local)
    }

    /// `file:line:column` of the byte at `offset`.
    fn place(&self, offset: usize) -> String {
        let (origin, local) = self.local(offset..offset);
        let before = origin.text.get(..local.start).unwrap_or("");
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        format!("{}:{line}:{column}", origin.name)
    }

    /// An invalid scene at `span`, shown in the text it lies in.
    fn invalid(
        &self,
        span: Range<usize>,
        message: String,
        label: String,
        help: Option<String>,
    ) -> SceneError {
        let (origin, local) = self.local(span);
        SceneError::invalid(&origin.name, &origin.text, local, message, label, help)
    }

    /// A problem the build found, shown in the text it lies in.
    pub(crate) fn build_error(&self, err: BuildError) -> SceneError {
        let origin = self.locate(err.span().start);
        err.shifted_back(origin.offset)
            .into_error(&origin.name, &origin.text)
    }

    /// A type or key error from the typed read of the merged tree.
    pub(crate) fn toml_error(&self, err: &toml::de::Error) -> SceneError {
        let (origin, local) = self.local(err.span().unwrap_or(0..0));
        SceneError::from_toml_parts(&origin.name, &origin.text, err.message(), local)
    }

    /// The folders of the texts, for the build.
    pub(crate) fn bases(&self) -> Bases {
        Bases {
            starts: self
                .origins
                .iter()
                .map(|o| (o.offset, o.base.clone()))
                .collect(),
        }
    }

    /// The scene file's name.
    fn root_name(&self) -> &str {
        self.origins.first().map_or("", |o| o.name.as_str())
    }
}

/// One step of an override's path.
#[derive(Clone, Debug)]
enum Step {
    /// A key of a table, with its span in the argument.
    Key(String, Range<usize>),
    /// An entry of an array, with its span in the argument.
    Index(usize, Range<usize>),
}

/// A `--set` override, its path parsed.
#[derive(Clone, Debug)]
struct Override {
    /// Its text's index in [`Sources`].
    origin: usize,
    path: Vec<Step>,
    /// Where the value starts in the argument.
    value_at: usize,
}

/// A scene file with every file it includes, read, and the overrides to apply: what a
/// front end that builds many frames of one scene holds (each frame is built from it
/// without reading the files again).
#[derive(Clone, Debug)]
pub struct Composition {
    sources: Sources,
    /// The files in the order they are merged: included files before the file that
    /// includes them, in the order of its `include`.
    order: Vec<usize>,
    overrides: Vec<Override>,
}

impl Composition {
    /// Reads every file `source` includes (at any depth) and checks the overrides'
    /// paths; the files' contents are checked when a frame is built.
    pub fn new(source: SceneSource, options: &Options) -> Result<Self, SceneError> {
        let mut sources = Sources::default();
        let base = match Path::new(&source.name).parent() {
            Some(p) if source.name != crate::STDIN_NAME && !p.as_os_str().is_empty() => {
                p.to_path_buf()
            }
            _ => PathBuf::from("."),
        };
        let root_id = if source.name == crate::STDIN_NAME {
            None
        } else {
            Some(identity(Path::new(&source.name)))
        };
        let total = source.text.len();
        sources.push(source.name, source.text, base);
        let mut reader = IncludeReader {
            sources,
            order: Vec::new(),
            seen: HashMap::new(),
            total,
        };
        let mut stack = Vec::new();
        if let Some(id) = &root_id {
            reader.seen.insert(id.clone(), 0);
        }
        stack.push((root_id, 0));
        reader.visit(&mut stack)?;
        let IncludeReader {
            mut sources, order, ..
        } = reader;
        if options.overrides.len() > MAX_OVERRIDES {
            return Err(SceneError::invalid_unplaced(
                OVERRIDE_NAME,
                &format!(
                    "{} overrides are more than the {MAX_OVERRIDES} a scene may take",
                    options.overrides.len()
                ),
                Some("put the values in a file and `include` it".to_owned()),
            ));
        }
        let mut overrides = Vec::with_capacity(options.overrides.len());
        for arg in &options.overrides {
            if arg.len() > MAX_OVERRIDE_BYTES {
                return Err(SceneError::invalid_unplaced(
                    OVERRIDE_NAME,
                    &format!(
                        "an override of {} bytes is longer than the {MAX_OVERRIDE_BYTES} bytes one may be",
                        arg.len()
                    ),
                    Some("put the value in a file and `include` it".to_owned()),
                ));
            }
            let (path, value_at) = parse_path(arg).map_err(|(span, message, label)| {
                SceneError::invalid(
                    OVERRIDE_NAME,
                    arg,
                    span,
                    message,
                    label,
                    Some(
                        "an override is KEY=VALUE, KEY a path such as `camera.fov` or \
                         `lights[0].color`, VALUE a TOML value such as `40`, `[1, 1, 1]` or `\"red\"`"
                            .to_owned(),
                    ),
                )
            })?;
            let origin = sources.push(OVERRIDE_NAME.to_owned(), arg.clone(), PathBuf::from("."));
            overrides.push(Override {
                origin,
                path,
                value_at,
            });
        }
        Ok(Self {
            sources,
            order,
            overrides,
        })
    }

    /// The names and texts of the scene file, the files it includes (in the order they
    /// were read) and the overrides: everything a scene depends on but the files it
    /// names (meshes, textures).
    pub fn texts(&self) -> impl Iterator<Item = (&str, &str)> {
        self.sources
            .origins
            .iter()
            .map(|o| (o.name.as_str(), o.text.as_str()))
    }

    /// The scene file's name.
    pub fn name(&self) -> &str {
        self.sources.root_name()
    }

    /// The texts' sources, for locating errors.
    pub(crate) fn sources(&self) -> &Sources {
        &self.sources
    }

    /// The merged tree: every file's table, then the overrides.
    pub(crate) fn tree(&self) -> Result<Spanned<DeTable<'_>>, SceneError> {
        let mut root = DeTable::new();
        for &i in &self.order {
            let origin = &self.sources.origins[i];
            let table = DeTable::parse(&origin.text)
                .map_err(|e| SceneError::from_toml(&origin.name, &origin.text, &e))?;
            let mut table = shift_table(table.into_inner(), origin.offset);
            table.remove("include");
            merge(&mut root, table, &self.sources)?;
        }
        let root_len = self.sources.origins.first().map_or(0, |o| o.text.len());
        let mut root = Spanned::new(0..root_len, DeValue::Table(root));
        for o in &self.overrides {
            self.apply(&mut root, o)?;
        }
        match root.into_inner() {
            DeValue::Table(table) => Ok(Spanned::new(0..root_len, table)),
            // The root is made a table above and overrides set only keys inside it.
            _ => Ok(Spanned::new(0..root_len, DeTable::new())),
        }
    }

    /// Applies one override to the tree `root`.
    fn apply<'t>(
        &'t self,
        root: &mut Spanned<DeValue<'t>>,
        o: &Override,
    ) -> Result<(), SceneError> {
        let origin = &self.sources.origins[o.origin];
        let at = |span: &Range<usize>| span.start + origin.offset..span.end + origin.offset;
        let value_text = origin.text[o.value_at..].trim_end();
        let value = DeValue::parse(value_text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let err = SceneError::from_toml_parts(
                &origin.name,
                &origin.text,
                e.message(),
                span.start + o.value_at..span.end + o.value_at,
            );
            if e.message().starts_with("string values must be quoted") {
                err.with_help(
                    "a string is written in double quotes, and the argument quoted for the \
                     shell: --set 'KEY=\"text\"'"
                        .to_owned(),
                )
            } else {
                err
            }
        })?;
        if let Some(Step::Key(key, span)) = o.path.first() {
            if key == "include" {
                return Err(self.sources.invalid(
                    at(span),
                    "`include` cannot be overridden".to_owned(),
                    "a key of the scene's files".to_owned(),
                    Some("name the files to include in the scene file".to_owned()),
                ));
            }
        }
        let mut value = Some(shift_value(value, origin.offset + o.value_at));
        let mut here = root;
        let mut shown = String::new();
        for (i, step) in o.path.iter().enumerate() {
            let last = i + 1 == o.path.len();
            let found = here.get_ref().type_str();
            match step {
                Step::Key(key, span) => {
                    let DeValue::Table(table) = here.get_mut() else {
                        return Err(self.sources.invalid(
                            at(span),
                            format!("`{shown}` is {}, not a table", a_type(found)),
                            "no key to set here".to_owned(),
                            None,
                        ));
                    };
                    let name: Spanned<DeString<'t>> =
                        Spanned::new(at(span), Cow::Owned(key.clone()));
                    if last {
                        if let Some(v) = value.take() {
                            table.insert(name, v);
                        }
                        return Ok(());
                    }
                    here = table
                        .entry(name)
                        .or_insert_with(|| Spanned::new(at(span), DeValue::Table(DeTable::new())));
                    if !shown.is_empty() {
                        shown.push('.');
                    }
                    shown.push_str(key);
                }
                Step::Index(n, span) => {
                    let DeValue::Array(array) = here.get_mut() else {
                        return Err(self.sources.invalid(
                            at(span),
                            format!("`{shown}` is {}, not an array", a_type(found)),
                            "no entry to set here".to_owned(),
                            None,
                        ));
                    };
                    let len = array.len();
                    let Some(entry) = array.get_mut(*n) else {
                        let has = match len {
                            0 => "no entries".to_owned(),
                            1 => "one entry, [0]".to_owned(),
                            _ => format!("{len} entries, [0] to [{}]", len - 1),
                        };
                        return Err(self.sources.invalid(
                            at(span),
                            format!("`{shown}` has no entry [{n}]: it has {has}"),
                            "no such entry".to_owned(),
                            Some("an override changes a value the scene has; it cannot add entries to an array".to_owned()),
                        ));
                    };
                    if last {
                        if let Some(v) = value.take() {
                            *entry = v;
                        }
                        return Ok(());
                    }
                    here = entry;
                    shown.push_str(&format!("[{n}]"));
                }
            }
        }
        Ok(())
    }
}

/// "a table", "an integer": a TOML type with its article.
fn a_type(type_str: &str) -> String {
    match type_str.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => format!("an {type_str}"),
        _ => format!("a {type_str}"),
    }
}

/// Reads included files depth first.
struct IncludeReader {
    sources: Sources,
    order: Vec<usize>,
    /// The files read so far, by identity, and their index in `sources`.
    seen: HashMap<PathBuf, usize>,
    /// The bytes read so far.
    total: usize,
}

/// What a file is, for finding it again: its canonical path where it has one.
fn identity(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

impl IncludeReader {
    /// Reads the files that the file on top of `stack` includes, and theirs, then
    /// puts the file in the merge order. `stack` holds the files being read, the
    /// scene file first (an identity of `None` is standard input). Recursive, to at
    /// most [`MAX_INCLUDE_DEPTH`] levels.
    fn visit(&mut self, stack: &mut Vec<(Option<PathBuf>, usize)>) -> Result<(), SceneError> {
        let Some(&(_, index)) = stack.last() else {
            return Ok(());
        };
        for (name, span) in self.includes(index)? {
            let origin = &self.sources.origins[index];
            // Named as the user would: `sub/a.toml`, not `./sub/a.toml`.
            let path = if origin.base == Path::new(".") {
                PathBuf::from(&name)
            } else {
                origin.base.join(&name)
            };
            let id = identity(&path);
            if let Some(from) = stack.iter().position(|(s, _)| s.as_ref() == Some(&id)) {
                let chain: Vec<String> = stack[from..]
                    .iter()
                    .map(|&(_, i)| format!("`{}`", self.sources.origins[i].name))
                    .collect();
                let first = &self.sources.origins[stack[from].1].name;
                return Err(self.sources.invalid(
                    span,
                    format!(
                        "include cycle: {} includes `{first}` again",
                        chain.join(" includes ")
                    ),
                    "included again here".to_owned(),
                    Some(format!(
                        "the cycle starts at `{first}`; a file may not include itself, directly or through others"
                    )),
                ));
            }
            if self.seen.contains_key(&id) {
                // Already read, through another file: a file is merged once.
                continue;
            }
            if stack.len() > MAX_INCLUDE_DEPTH {
                return Err(self.sources.invalid(
                    span,
                    format!("includes nest more than {MAX_INCLUDE_DEPTH} levels deep"),
                    "one level too deep".to_owned(),
                    None,
                ));
            }
            if self.seen.len() > MAX_INCLUDED_FILES {
                return Err(self.sources.invalid(
                    span,
                    format!("a scene may include at most {MAX_INCLUDED_FILES} files"),
                    "one file too many".to_owned(),
                    None,
                ));
            }
            let shown = path.display().to_string();
            let left = MAX_COMPOSED_BYTES.saturating_sub(self.total);
            let bytes = match files::read_at_most(&path, left) {
                Ok(files::Limited::Whole(bytes)) => bytes,
                Ok(files::Limited::TooLong) => {
                    return Err(self.sources.invalid(
                        span,
                        format!(
                            "with `{shown}` the scene's files pass {} together, the most a scene may read",
                            files::mib(MAX_COMPOSED_BYTES)
                        ),
                        "this file".to_owned(),
                        Some("put large meshes in mesh files (`mesh = { file = \"...\" }`), which are streamed".to_owned()),
                    ));
                }
                Err(e) => {
                    return Err(self
                        .sources
                        .invalid(
                            span,
                            format!("cannot read the included file `{shown}`: {e}"),
                            "included here".to_owned(),
                            Some("an included file is found relative to the folder of the file that includes it".to_owned()),
                        )
                        .with_kind(ErrorKind::Io));
                }
            };
            self.total += bytes.len();
            let text = String::from_utf8(bytes).map_err(|e| SceneError::not_utf8(&shown, &e))?;
            let base = match path.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            };
            let child = self.sources.push(shown, text, base);
            self.seen.insert(id.clone(), child);
            stack.push((Some(id), child));
            let visited = self.visit(stack);
            stack.pop();
            visited?;
        }
        self.order.push(index);
        Ok(())
    }

    /// The names a file's `include` gives, with their spans in the address space.
    fn includes(&self, index: usize) -> Result<Vec<(String, Range<usize>)>, SceneError> {
        let origin = &self.sources.origins[index];
        // A file that never says `include` is read once, when it is built.
        if !origin.text.contains("include") {
            return Ok(Vec::new());
        }
        let table = DeTable::parse(&origin.text)
            .map_err(|e| SceneError::from_toml(&origin.name, &origin.text, &e))?;
        let Some(value) = table.get_ref().get("include") else {
            return Ok(Vec::new());
        };
        let at = |span: Range<usize>| span.start + origin.offset..span.end + origin.offset;
        let not_names = |span: Range<usize>| {
            self.sources.invalid(
                at(span),
                "`include` takes a list of file names".to_owned(),
                "expected an array of strings".to_owned(),
                Some("include = [\"materials.toml\", \"lights.toml\"]".to_owned()),
            )
        };
        let DeValue::Array(items) = value.get_ref() else {
            return Err(not_names(value.span()));
        };
        items
            .iter()
            .map(|item| match item.get_ref() {
                DeValue::String(name) => Ok((name.to_string(), at(item.span()))),
                _ => Err(not_names(item.span())),
            })
            .collect()
    }
}

/// `value` with every span moved `by` bytes on. Recursive: a TOML value nests as
/// deep as the TOML reader allows.
fn shift_value(value: Spanned<DeValue<'_>>, by: usize) -> Spanned<DeValue<'_>> {
    if by == 0 {
        return value;
    }
    let span = value.span();
    let inner = match value.into_inner() {
        DeValue::Array(mut items) => {
            for item in items.iter_mut() {
                let taken = std::mem::replace(item, Spanned::new(0..0, DeValue::Boolean(false)));
                *item = shift_value(taken, by);
            }
            DeValue::Array(items)
        }
        DeValue::Table(table) => DeValue::Table(shift_table(table, by)),
        other => other,
    };
    Spanned::new(span.start + by..span.end + by, inner)
}

/// [`shift_value`] for a table.
fn shift_table(table: DeTable<'_>, by: usize) -> DeTable<'_> {
    if by == 0 {
        return table;
    }
    let mut out = DeTable::new();
    for (key, value) in table {
        let span = key.span();
        out.insert(
            Spanned::new(span.start + by..span.end + by, key.into_inner()),
            shift_value(value, by),
        );
    }
    out
}

/// The top-level arrays whose entries files add to one another.
const APPENDED: [&str; 2] = ["lights", "objects"];
/// The top-level tables whose keys are names, each defined in one file only.
const NAMED: [&str; 2] = ["materials", "solids"];

/// Merges the top-level table of a file into `into`, the tables merged so far:
/// `[[lights]]` and `[[objects]]` are appended, named materials and solids added,
/// and other tables merged key by key. A key given in two files is an error naming
/// both places (but `version`, which every file may give).
fn merge<'i>(
    into: &mut DeTable<'i>,
    from: DeTable<'i>,
    sources: &Sources,
) -> Result<(), SceneError> {
    for (key, value) in from {
        let name = key.get_ref().to_string();
        let Some((first, _)) = into.get_key_value(name.as_str()) else {
            into.insert(key, value);
            continue;
        };
        let first = first.span();
        let value_span = value.span();
        let Some(existing) = into.get_mut(name.as_str()) else {
            continue;
        };
        match (existing.get_mut(), value.into_inner()) {
            (DeValue::Array(items), DeValue::Array(more)) if APPENDED.contains(&name.as_str()) => {
                for item in more.iter() {
                    items.push(item.clone());
                }
            }
            (DeValue::Table(table), DeValue::Table(more)) => {
                let named = NAMED.contains(&name.as_str());
                merge_table(table, more, &name, named, sources)?;
            }
            (DeValue::Integer(old), DeValue::Integer(new)) if name == "version" => {
                // Every file may say its version; one this build does not read is kept,
                // for the build to refuse at its place.
                if old.as_str() == "1" && new.as_str() != "1" {
                    *existing = Spanned::new(value_span, DeValue::Integer(new));
                }
            }
            _ => return Err(duplicate(&name, first, key.span(), sources)),
        }
    }
    Ok(())
}

/// Merges table `from` into `into`, both at `path`; where `named`, the keys are names
/// of definitions, which are never merged. Recursive: tables nest as deep as the TOML
/// reader allows.
fn merge_table<'i>(
    into: &mut DeTable<'i>,
    from: DeTable<'i>,
    path: &str,
    named: bool,
    sources: &Sources,
) -> Result<(), SceneError> {
    for (key, value) in from {
        let full = format!("{path}.{}", crate::text::shown(key.get_ref()));
        let Some((first, _)) = into.get_key_value(key.get_ref().as_ref()) else {
            into.insert(key, value);
            continue;
        };
        let first = first.span();
        let Some(existing) = into.get_mut(key.get_ref().as_ref()) else {
            continue;
        };
        match (named, existing.get_mut(), value.into_inner()) {
            (false, DeValue::Table(table), DeValue::Table(more)) => {
                merge_table(table, more, &full, false, sources)?;
            }
            _ => return Err(duplicate(&full, first, key.span(), sources)),
        }
    }
    Ok(())
}

/// The error for `what`, first defined at `first` and again at `again`.
fn duplicate(
    what: &str,
    first: Range<usize>,
    again: Range<usize>,
    sources: &Sources,
) -> SceneError {
    let first_place = sources.place(first.start);
    let (first_file, _) = sources.local(first.clone());
    let (again_file, _) = sources.local(again.clone());
    let message = if first_file.name == again_file.name {
        format!("`{what}` is defined twice")
    } else {
        format!(
            "`{what}` is defined in both `{}` and `{}`",
            first_file.name, again_file.name
        )
    };
    sources.invalid(
        again,
        message,
        "defined again here".to_owned(),
        Some(format!(
            "first defined at {first_place}; each name and key may be given by one file only (an override, --set, may change a value)"
        )),
    )
}

/// What is wrong with an override's path: its span in the argument, the message and
/// the label.
type PathError = (Range<usize>, String, String);

/// Parses the path of `KEY=VALUE`: the steps and where the value starts, or the span,
/// message and label of what is wrong.
fn parse_path(arg: &str) -> Result<(Vec<Step>, usize), PathError> {
    let bytes = arg.as_bytes();
    let mut steps = Vec::new();
    let mut i = 0;
    let skip_spaces = |mut i: usize| {
        while i < bytes.len() && (bytes[i] == b' ' || bytes[i] == b'\t') {
            i += 1;
        }
        i
    };
    loop {
        i = skip_spaces(i);
        // A key: bare (letters, digits, `-`, `_`) or quoted.
        let start = i;
        let key = if bytes.get(i) == Some(&b'"') {
            let Some(len) = arg[i + 1..].find('"') else {
                return Err((
                    start..arg.len(),
                    "a quoted key has no closing `\"`".to_owned(),
                    "this key".to_owned(),
                ));
            };
            i += len + 2;
            arg[start + 1..i - 1].to_owned()
        } else {
            while i < bytes.len()
                && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'-' || bytes[i] == b'_')
            {
                i += 1;
            }
            if i == start {
                let (message, label) = if matches!(bytes.get(i), None | Some(b'=' | b'.' | b'[')) {
                    ("a key is missing", "expected a key such as `camera.fov`")
                } else {
                    (
                        "not a key",
                        "expected a key: letters, digits, `-` and `_`, or a quoted key",
                    )
                };
                return Err((i..i + 1, message.to_owned(), label.to_owned()));
            }
            arg[start..i].to_owned()
        };
        steps.push(Step::Key(key, start..i));
        // Array entries: `[N]`.
        while bytes.get(i) == Some(&b'[') {
            let open = i;
            let digits = arg[i + 1..].bytes().take_while(u8::is_ascii_digit).count();
            let close = i + 1 + digits;
            let n = arg[i + 1..close].parse::<usize>().ok();
            match (n, bytes.get(close)) {
                (Some(n), Some(b']')) if digits <= 9 => {
                    steps.push(Step::Index(n, open..close + 1));
                    i = close + 1;
                }
                _ => {
                    return Err((
                        open..close.max(open + 1),
                        "not an array entry".to_owned(),
                        "expected `[N]`, N a whole number from 0".to_owned(),
                    ));
                }
            }
        }
        i = skip_spaces(i);
        match bytes.get(i) {
            Some(b'.') => i += 1,
            Some(b'=') => {
                let value_at = skip_spaces(i + 1);
                if arg[value_at..].trim().is_empty() {
                    return Err((
                        i..i + 1,
                        "a value is missing after `=`".to_owned(),
                        "expected a value after this".to_owned(),
                    ));
                }
                return Ok((steps, value_at));
            }
            None => {
                return Err((
                    arg.len()..arg.len(),
                    "an override needs `=` and a value".to_owned(),
                    "expected `=VALUE` here".to_owned(),
                ));
            }
            Some(_) => {
                return Err((
                    i..i + 1,
                    "unexpected character in the key".to_owned(),
                    "expected `.`, `[` or `=`".to_owned(),
                ));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steps(arg: &str) -> Vec<String> {
        let (steps, _) = parse_path(arg).unwrap();
        steps
            .iter()
            .map(|s| match s {
                Step::Key(k, _) => k.clone(),
                Step::Index(n, _) => format!("[{n}]"),
            })
            .collect()
    }

    #[test]
    fn override_paths() {
        assert_eq!(steps("camera.fov=40"), ["camera", "fov"]);
        assert_eq!(steps("lights[0].color=[1,1,1]"), ["lights", "[0]", "color"]);
        assert_eq!(
            steps("materials.\"my.red\".matte = 1"),
            ["materials", "my.red", "matte"]
        );
        assert_eq!(steps("objects[2][1].x=1"), ["objects", "[2]", "[1]", "x"]);
        for bad in [
            "=1",
            "camera.fov",
            "camera.fov=",
            "camera..fov=1",
            "a[x]=1",
            "a b=1",
            "\"a=1",
        ] {
            assert!(parse_path(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_path("camera.fov=x").unwrap().1, 11);
    }

    #[test]
    fn offsets_are_found_in_their_text() {
        let mut sources = Sources::default();
        sources.push("a".into(), "x = 1\n".into(), PathBuf::from("."));
        sources.push("b".into(), "y = 2\nz = 3".into(), PathBuf::from("sub"));
        assert_eq!(sources.locate(0).name, "a");
        assert_eq!(sources.locate(6).name, "a");
        assert_eq!(sources.locate(7).name, "b");
        assert_eq!(sources.place(7 + 8), "b:2:3");
        assert_eq!(sources.bases().at(9), Path::new("sub"));
    }
}
