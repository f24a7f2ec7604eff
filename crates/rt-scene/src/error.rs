//! Scene-file errors: what went wrong, where (file, line, column, snippet), and what
//! was expected.

use crate::text::escaped;
use miette::{Diagnostic, MietteError, MietteSpanContents, SourceCode, SourceSpan, SpanContents};
use std::ops::Range;
use std::path::Path;

/// Which kind of failure a [`SceneError`] is; front ends map it to an exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The file (or one it refers to) could not be read.
    Io,
    /// The file was read but is not a valid scene.
    Invalid,
    /// The scene is valid but has no such frame: one past its `[animation] frames`,
    /// or past the most frames an animation may have. A front end's usage error.
    NoSuchFrame,
}

/// A scene file that could not be read or is not a valid scene.
///
/// Boxed, so that `Result<_, SceneError>` stays one pointer wide on the happy path.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[error(transparent)]
#[diagnostic(transparent)]
pub struct SceneError(Box<Details>);

/// What a [`SceneError`] holds.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{message}")]
struct Details {
    kind: ErrorKind,
    file: String,
    message: String,
    #[source_code]
    source_code: Excerpt,
    #[label("{label}")]
    span: Option<SourceSpan>,
    label: String,
    #[help]
    help: Option<String>,
    location: Option<(usize, usize)>,
    /// The error in a file this one refers to (a mesh), shown after this one.
    #[related]
    related: Vec<SceneError>,
}

impl SceneError {
    /// A file that could not be read.
    pub(crate) fn io(file: &str, err: &std::io::Error) -> Self {
        Self::unplaced(
            ErrorKind::Io,
            file,
            format!("cannot read scene file `{file}`: {err}"),
            None,
        )
    }

    /// A scene file longer than `limit` bytes.
    pub(crate) fn too_long(file: &str, limit: usize) -> Self {
        Self::unplaced(
            ErrorKind::Invalid,
            file,
            format!(
                "{file}: the scene file is larger than {}, the most a scene file may be",
                crate::files::mib(limit)
            ),
            Some(
                "put large meshes in mesh files (`mesh = { file = \"...\" }`), which are streamed"
                    .to_owned(),
            ),
        )
    }

    /// An error of kind `kind` about `file` with no place in its text.
    fn unplaced(kind: ErrorKind, file: &str, message: String, help: Option<String>) -> Self {
        Self(Box::new(Details {
            kind,
            file: file.to_owned(),
            message: escaped(&message).into_owned(),
            source_code: Excerpt::empty(file),
            span: None,
            label: String::new(),
            help,
            location: None,
            related: Vec::new(),
        }))
    }

    /// An invalid scene, with the byte range of the offending text.
    pub(crate) fn invalid(
        file: &str,
        src: &str,
        span: Range<usize>,
        message: String,
        label: String,
        help: Option<String>,
    ) -> Self {
        Self::in_window(file, &Window::whole(src), span, message, label, help)
    }

    /// An invalid file, at `span` (of the whole file's bytes), shown in `window`, a
    /// part of the text around it.
    pub(crate) fn in_window(
        file: &str,
        window: &Window<'_>,
        span: Range<usize>,
        message: String,
        label: String,
        help: Option<String>,
    ) -> Self {
        let (source_code, span, location) = Excerpt::of(file, window, span);
        Self(Box::new(Details {
            kind: ErrorKind::Invalid,
            file: file.to_owned(),
            message: escaped(&message).into_owned(),
            source_code,
            location: Some(location),
            related: Vec::new(),
            span: Some(span.into()),
            label: escaped(&label).into_owned(),
            help: help.map(|h| escaped(&h).into_owned()),
        }))
    }

    /// An error at `span` of the scene file, caused by `inner`, an error in a file the
    /// scene refers to there (a mesh). It takes `inner`'s kind, so a missing mesh file
    /// is an IO error, and shows `inner` after its own snippet.
    pub(crate) fn referring(file: &str, src: &str, span: Range<usize>, inner: SceneError) -> Self {
        let kind = inner.kind();
        let message = match kind {
            ErrorKind::Io => format!("cannot read the mesh file named here: {}", inner.0.message),
            // A mesh file has no frames; were one asked of it, it would be as invalid.
            ErrorKind::Invalid | ErrorKind::NoSuchFrame => {
                format!("the mesh file named here is invalid: {}", inner.one_line())
            }
        };
        // The repository's large models are not in git.
        let help = (kind == ErrorKind::Io
            && Path::new(inner.file())
                .components()
                .any(|c| c.as_os_str() == "models"))
        .then(|| {
            "a model of the repository's scenes? they are not in git: \
             `cargo xtask fetch-models` downloads them into models/"
                .to_owned()
        });
        let mut err = Self::invalid(file, src, span, message, "this file".to_owned(), help);
        err.0.kind = kind;
        // A file that cannot be read has nothing to show beyond the message, which
        // already says why: it is reported once. An invalid one shows its own excerpt.
        if kind != ErrorKind::Io {
            err.0.related.push(inner);
        }
        err
    }

    /// A file the scene needs (`what`: "mesh file", "material library") that could not
    /// be read.
    pub(crate) fn file_io(what: &str, file: &str, err: &std::io::Error) -> Self {
        Self::unplaced(
            ErrorKind::Io,
            file,
            format!("cannot read {what} `{file}`: {err}"),
            None,
        )
    }

    /// An invalid file with no place in text (binary data, or the file as a whole).
    /// The message starts with the file name, since there is no line and column to
    /// carry it.
    pub(crate) fn invalid_unplaced(file: &str, message: &str, help: Option<String>) -> Self {
        Self::unplaced(ErrorKind::Invalid, file, format!("{file}: {message}"), help)
    }

    /// A frame the scene does not have was asked for; `message` says which and why
    /// ([`crate::frame_problem`]).
    pub(crate) fn no_such_frame(file: &str, message: &str) -> Self {
        Self::unplaced(
            ErrorKind::NoSuchFrame,
            file,
            format!("{file}: {message}"),
            None,
        )
    }

    /// A scene file that is not UTF-8 text, shown at its first byte that is not
    /// (in the text decoded as far as it goes, the bad byte as U+FFFD).
    pub(crate) fn not_utf8(file: &str, err: &std::string::FromUtf8Error) -> Self {
        let at = err.utf8_error().valid_up_to();
        let byte = err.as_bytes()[at];
        let text = String::from_utf8_lossy(err.as_bytes()).into_owned();
        Self::invalid(
            file,
            &text,
            at..at + '\u{fffd}'.len_utf8(),
            "the file is not UTF-8 text".to_owned(),
            format!("byte {byte:#04x} (at byte {at}) is not UTF-8"),
            Some("a scene file is TOML, which is UTF-8 text".to_owned()),
        )
    }

    /// A TOML syntax or type error from the deserializer.
    pub(crate) fn from_toml(file: &str, src: &str, err: &toml::de::Error) -> Self {
        Self::from_toml_parts(file, src, err.message(), err.span().unwrap_or(0..0))
    }

    /// A TOML syntax or type error, given by its message and its span in `src`.
    pub(crate) fn from_toml_parts(
        file: &str,
        src: &str,
        message: &str,
        span: Range<usize>,
    ) -> Self {
        let text = message.trim_end();
        // serde's "invalid type: string \"a\", expected f64" reads best with the
        // expectation as the label under the snippet, both in a TOML file's words.
        let (what, expected) = match text.split_once(", expected ") {
            Some((what, expected)) => (what, Some(expected)),
            None => (text, None),
        };
        let at = |r: std::ops::Range<usize>| src.get(r).unwrap_or("");
        let value = at(span.clone()).trim();
        let before = at(0..span.start).trim_end();
        // A key with nothing after its `=`: the parser asks for quotes.
        if what == "string values must be quoted" && value.is_empty() && before.ends_with('=') {
            return Self::invalid(
                file,
                src,
                span,
                "a value is missing after `=`".to_owned(),
                "expected a value here".to_owned(),
                None,
            );
        }
        // A date-time reaches serde as a table of one private key.
        let is_date_time = value.len() >= 10
            && value.as_bytes()[..4].iter().all(u8::is_ascii_digit)
            && value.as_bytes()[4] == b'-';
        let what = if what == "invalid type: map" && is_date_time {
            "invalid type: a date-time"
        } else if what.starts_with("invalid length")
            && expected.is_some_and(|e| e.starts_with("struct "))
        {
            // An array where a table belongs (`sphere = []`).
            "invalid type: sequence"
        } else {
            what
        };
        let (message, label) = match (what.strip_prefix("invalid type: integer "), expected) {
            // toml reads integers beyond i64 as i128, which no field accepts.
            (Some(found), Some(_)) if found.ends_with(" as i128") => (
                format!(
                    "integer {} is too large",
                    found.trim_end_matches(" as i128")
                ),
                "expected an integer that fits in 64 bits".to_owned(),
            ),
            (_, Some(expected)) => (
                toml_message(what),
                format!("expected {}", toml_expected(expected)),
            ),
            (_, None) if what.starts_with("missing field") => {
                (toml_message(what), "in this table".to_owned())
            }
            (_, None) => (toml_message(what), "here".to_owned()),
        };
        let mut label = label;
        let help = if what.starts_with("unknown field") || what.starts_with("unknown variant") {
            did_you_mean(what, expected.unwrap_or(""))
        } else if what == "invalid type: map" && expected == Some("a string") {
            let hint = name_hint(src, span.start);
            if hint.is_some() {
                label = "expected a name, in quotes".to_owned();
            }
            hint
        } else {
            None
        };
        Self::invalid(file, src, span, message, label, help)
    }

    /// The same error with `help` as its help.
    pub(crate) fn with_help(mut self, help: String) -> Self {
        self.0.help = Some(escaped(&help).into_owned());
        self
    }

    /// The same error as one of kind `kind` (an image file that cannot be read,
    /// shown where the scene names it, is an IO error).
    pub(crate) fn with_kind(mut self, kind: ErrorKind) -> Self {
        self.0.kind = kind;
        self
    }

    /// Which kind of failure this is.
    pub fn kind(&self) -> ErrorKind {
        self.0.kind
    }

    /// The file the error is about.
    pub fn file(&self) -> &str {
        &self.0.file
    }

    /// The 1-based line and column of the offending text, if the error has a place.
    pub fn line_column(&self) -> Option<(usize, usize)> {
        self.0.location
    }

    /// One line, `file:line:column: message`, for logs and plain terminals.
    pub fn one_line(&self) -> String {
        let d = &self.0;
        match d.location {
            Some((line, col)) => format!("{}:{line}:{col}: {}", d.file, d.message),
            None => d.message.clone(),
        }
    }
}

/// Names other renderers give keys of rt's (POV-Ray's camera `location`, `look_at`
/// and `angle`, pbrt's `LookAt` from and to, Blender's lamps, the ACES tone curve,
/// POV-Ray's `sky_sphere`, `area_light` and `looks_like`, the environment maps of
/// pbrt and Blender), and rt's key or value for each.
const FOREIGN_KEYS: [(&str, &str); 16] = [
    ("location", "eye"),
    ("look_at", "target"),
    ("look-at", "target"),
    ("lookat", "target"),
    ("angle", "fov"),
    ("from", "eye"),
    ("to", "target"),
    ("lamps", "lights"),
    ("aces", "filmic"),
    ("area_light", "area"),
    ("looks_like", "visible"),
    ("sky_sphere", "sky"),
    ("sky-sphere", "sky"),
    ("skysphere", "sky"),
    ("environment", "sky"),
    ("envmap", "sky"),
];

/// The words between backticks in `text`, in order.
fn quoted(text: &str) -> impl Iterator<Item = &str> {
    text.split('`').skip(1).step_by(2)
}

/// "did you mean ...?" for an unknown key or value (`what`: serde's "unknown field
/// `x`"), among the keys or values `expected` lists, if one is near or is rt's name
/// for what another renderer calls `x`.
fn did_you_mean(what: &str, expected: &str) -> Option<String> {
    let found = quoted(what).next()?;
    let known: Vec<&str> = quoted(expected).collect();
    let foreign = FOREIGN_KEYS
        .iter()
        .find(|(theirs, ours)| *theirs == found && known.contains(ours));
    if let Some((theirs, ours)) = foreign {
        return Some(format!(
            "did you mean `{ours}`? (rt's name for what other renderers call `{theirs}`)"
        ));
    }
    let near = crate::build::closest_name(found, known.iter().copied())?;
    Some(format!("did you mean `{}`?", crate::text::shown(near)))
}

/// How far back [`name_hint`] looks for the key a value belongs to.
const HINT_LOOKBACK: usize = 4096;

/// The help for a table written where a name belongs (`material = { matte = ... }`,
/// `difference = [{ cube = ... }]`), found by the key before the table at `at`.
fn name_hint(src: &str, at: usize) -> Option<String> {
    let mut start = at.saturating_sub(HINT_LOOKBACK).min(src.len());
    while !src.is_char_boundary(start) {
        start -= 1;
    }
    let before = src.get(start..at)?;
    // Back over whole values inside an array, to the `=` of the key it belongs to.
    let mut depth = 0usize;
    let mut eq = None;
    for (i, c) in before.char_indices().rev() {
        match c {
            '}' | ']' => depth += 1,
            '{' => depth = depth.saturating_sub(1),
            '[' if depth == 0 => {}
            '[' => depth -= 1,
            '=' if depth == 0 => {
                eq = Some(i);
                break;
            }
            _ => {}
        }
    }
    let key = before[..eq?]
        .trim_end()
        .rsplit(|c: char| !(c.is_alphanumeric() || c == '-' || c == '_'))
        .next()?;
    match key {
        "material" => Some(
            "`material` takes the name of a material: define it as a table \
             `[materials.NAME]` and write `material = \"NAME\"` here"
                .to_owned(),
        ),
        "solid" | "complement" | "union" | "intersection" | "difference" | "group" => {
            Some(format!(
                "`{key}` takes names of solids, not solids written in place: define each as \
                 a table `[solids.NAME]` and write its name here in quotes"
            ))
        }
        _ => None,
    }
}

/// serde's description of a problem in the words of a TOML file: keys, tables,
/// arrays and values rather than fields, maps, sequences and variants.
fn toml_message(what: &str) -> String {
    if let Some(found) = what.strip_prefix("invalid type: ") {
        let found = match found {
            "sequence" => "an array",
            "map" => "a table",
            other => other,
        };
        return format!(
            "wrong type: found {}",
            found.replacen("floating point", "float", 1)
        );
    }
    if let Some(found) = what.strip_prefix("invalid value: ") {
        return format!(
            "invalid value: {}",
            found.replacen("floating point", "float", 1)
        );
    }
    if let Some(n) = what.strip_prefix("invalid length ") {
        return format!("wrong number of values: found {n}");
    }
    for (serde, toml) in [
        ("unknown field", "unknown key"),
        ("missing field", "missing key"),
        ("unknown variant", "unknown value"),
    ] {
        if let Some(rest) = what.strip_prefix(serde) {
            return format!("{toml}{rest}");
        }
    }
    what.to_owned()
}

/// serde's expectation (a Rust type, for plain fields) in the words of a TOML file.
fn toml_expected(expected: &str) -> &str {
    match expected {
        "f64" => "a number",
        "i64" => "an integer",
        "a sequence" => "an array",
        "a map" => "a table",
        e if e.starts_with("struct ") => "a table",
        e => e,
    }
}

/// A part of a file's text that an error is shown in: whole lines (the first may
/// start inside a line), with where it lies in the file.
pub(crate) struct Window<'t> {
    /// The text.
    pub text: &'t str,
    /// The byte offset of `text` in the file.
    pub offset: usize,
    /// The 0-based line of the file that `text` starts on.
    pub line: usize,
    /// The characters of that line before `text` starts.
    pub column: usize,
}

impl<'t> Window<'t> {
    /// All of `text`.
    pub(crate) fn whole(text: &'t str) -> Self {
        Window {
            text,
            offset: 0,
            line: 0,
            column: 0,
        }
    }
}

/// The lines shown before and after the one an error is on.
const CONTEXT_LINES: usize = 2;
/// The most characters of a line an excerpt shows: of the error's line, a window
/// around the error; of the others, their start.
const LINE_CHARS: usize = 160;
/// Of an error's line too long to show whole, the characters shown before the error
/// when the error lies beyond the first [`LINE_CHARS`] less [`AFTER_CHARS`].
const BEFORE_CHARS: usize = 60;
/// The characters an excerpt shows from the error on, at least.
const AFTER_CHARS: usize = 80;

/// The text an error is shown in: a few lines around it, each at most [`LINE_CHARS`]
/// characters long (a cut is marked `…`), control characters shown as their Unicode
/// pictures (`␀`, `␛`), so that a 20 MB line or a gigabyte file prints as a few
/// lines and a file's bytes never reach the terminal raw. Line numbers are the file's.
#[derive(Debug)]
struct Excerpt {
    name: String,
    text: String,
    /// The file's 0-based line that `text` starts on.
    line: usize,
    /// The 0-based line of `text` the error is on, and the error's 0-based column
    /// in the file's line (which the header reports).
    error_line: usize,
    column: usize,
}

impl Excerpt {
    fn empty(name: &str) -> Self {
        Excerpt {
            name: name.to_owned(),
            text: String::new(),
            line: 0,
            error_line: 0,
            column: 0,
        }
    }

    /// The excerpt of `window` around `span` (byte offsets in the file), the span in
    /// the excerpt's text, and the 1-based line and column (in characters) of the
    /// span's start.
    fn of(
        name: &str,
        window: &Window<'_>,
        span: Range<usize>,
    ) -> (Self, Range<usize>, (usize, usize)) {
        let text = window.text;
        let rel = |at: usize| at.saturating_sub(window.offset);
        let span = clamp_span(text, rel(span.start)..rel(span.end));
        let line_start = text[..span.start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[span.start..]
            .find('\n')
            .map_or(text.len(), |i| span.start + i);
        let before = &text[..line_start];
        let line = window.line + before.matches('\n').count();
        // The characters of the file's line before the window, if it starts in it.
        let outside = if line_start == 0 { window.column } else { 0 };
        let column = outside + text[line_start..span.start].chars().count();
        let mut above: Vec<&str> = before
            .strip_suffix('\n')
            .map_or(Vec::new(), |b| b.rsplit('\n').take(CONTEXT_LINES).collect());
        above.reverse();
        let below: Vec<&str> = text.get(line_end + 1..).map_or(Vec::new(), |rest| {
            rest.lines().take(CONTEXT_LINES).collect()
        });
        let mut out = String::new();
        for l in &above {
            push_shown(&mut out, l);
            out.push('\n');
        }
        // The error's line, from a little before the span.
        let error_line = &text[line_start..line_end];
        let in_line = span.start - line_start;
        let error_column = error_line[..in_line].chars().count();
        let fits = error_line.len() <= LINE_CHARS || error_line.chars().count() <= LINE_CHARS;
        let skip = if fits || error_column + AFTER_CHARS <= LINE_CHARS {
            0
        } else {
            error_column - BEFORE_CHARS
        };
        let from = error_line
            .char_indices()
            .nth(skip)
            .map_or(error_line.len(), |(i, _)| i);
        if skip + outside > 0 {
            out.push('…');
        }
        let span_start = out.len() + shown_len(&error_line[from..in_line]);
        let shown_end = push_shown(&mut out, &error_line[from..]);
        let span_end = span.end.clamp(span.start, line_end) - line_start;
        let span_end = span_start + shown_len(&error_line[in_line..span_end]);
        // A span cut with its line takes the `…` in.
        let span_end = if span_end > shown_end {
            out.len()
        } else {
            span_end
        };
        for l in &below {
            out.push('\n');
            push_shown(&mut out, l);
        }
        let excerpt = Excerpt {
            name: name.to_owned(),
            text: out,
            line: line - above.len(),
            error_line: above.len(),
            column,
        };
        (excerpt, span_start..span_end, (line + 1, column + 1))
    }
}

/// A character as an excerpt shows it: control characters (but tabs) as their Unicode
/// pictures (U+2400 on; DEL as U+2421), other hidden ones (see `text.rs`) as `�`.
fn shown_char(c: char) -> char {
    match c {
        '\t' => c,
        '\u{0}'..='\u{1f}' => char::from_u32(0x2400 + u32::from(c)).unwrap_or('�'),
        '\u{7f}' => '\u{2421}',
        c if crate::text::hidden(c) => '�',
        c => c,
    }
}

/// The bytes `s` takes once shown.
fn shown_len(s: &str) -> usize {
    s.chars().map(|c| shown_char(c).len_utf8()).sum()
}

/// Appends `s` (without a final `\r`) as shown, cut after [`LINE_CHARS`] characters
/// with `…`; returns the length of `out` before any `…`.
fn push_shown(out: &mut String, s: &str) -> usize {
    for (n, c) in s.trim_end_matches('\r').chars().enumerate() {
        if n == LINE_CHARS {
            let end = out.len();
            out.push('…');
            return end;
        }
        out.push(shown_char(c));
    }
    out.len()
}

impl SourceCode for Excerpt {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        before: usize,
        after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let inner = self.text.read_span(span, before, after)?;
        // The header's place (the span read with no context) is the file's column.
        let column = if before == 0 && after == 0 && inner.line() == self.error_line {
            self.column
        } else {
            inner.column()
        };
        let contents = MietteSpanContents::new_named(
            self.name.clone(),
            inner.data(),
            *inner.span(),
            inner.line() + self.line,
            column,
            inner.line_count(),
        );
        Ok(Box::new(contents))
    }
}

/// Keeps a span inside the text and on character boundaries.
fn clamp_span(src: &str, span: Range<usize>) -> Range<usize> {
    let fix = |mut i: usize| {
        i = i.min(src.len());
        while !src.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let start = fix(span.start);
    start..fix(span.end).max(start)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_file_that_is_not_utf8_is_shown_at_its_bad_byte() {
        let dir = tempfile::tempdir().expect("temporary folder");
        let path = dir.path().join("latin1.toml");
        std::fs::write(&path, b"version = 1\n# caf\xe9\n").expect("writes the file");
        let err = crate::load(&path).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Invalid);
        assert_eq!(err.line_column(), Some((2, 6)));
        assert!(
            err.one_line().ends_with(":2:6: the file is not UTF-8 text"),
            "{}",
            err.one_line()
        );
    }

    #[test]
    fn line_and_column_count_from_one() {
        let src = "a = 1\nbé = 2\n";
        let at = |at: usize| {
            SceneError::invalid("f", src, at..at, String::new(), String::new(), None).line_column()
        };
        assert_eq!(at(0), Some((1, 1)));
        assert_eq!(at(6), Some((2, 1)));
        assert_eq!(at(9), Some((2, 3)));
        assert_eq!(clamp_span(src, 8..100), 7..src.len());
    }

    #[test]
    fn serde_wording_becomes_toml_wording() {
        assert_eq!(
            toml_message("invalid type: sequence"),
            "wrong type: found an array"
        );
        assert_eq!(
            toml_message("invalid type: floating point `1.5`"),
            "wrong type: found float `1.5`"
        );
        assert_eq!(
            toml_message("unknown field `raduis`"),
            "unknown key `raduis`"
        );
        assert_eq!(toml_expected("struct SphereDef"), "a table");
        assert_eq!(toml_expected("f64"), "a number");
    }
}
