//! Scene-file errors: what went wrong, where (file, line, column, snippet), and what
//! was expected.

use miette::{Diagnostic, NamedSource, SourceSpan};
use std::ops::Range;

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
    source_code: NamedSource<String>,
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

    /// An error of kind `kind` about `file` with no place in its text.
    fn unplaced(kind: ErrorKind, file: &str, message: String, help: Option<String>) -> Self {
        Self(Box::new(Details {
            kind,
            file: file.to_owned(),
            message,
            source_code: NamedSource::new(file, String::new()),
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
        let span = clamp_span(src, span);
        Self(Box::new(Details {
            kind: ErrorKind::Invalid,
            file: file.to_owned(),
            message,
            source_code: NamedSource::new(file, src.to_owned()).with_language("toml"),
            location: Some(line_column(src, span.start)),
            related: Vec::new(),
            span: Some(span.into()),
            label,
            help,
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
        let mut err = Self::invalid(file, src, span, message, "this file".to_owned(), None);
        err.0.kind = kind;
        err.0.related.push(inner);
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

    /// An invalid mesh or material file, with the byte range of the offending text.
    /// Takes the text by value: a mesh file can be large, and the importer has no
    /// further use for it.
    pub(crate) fn invalid_text(
        file: &str,
        src: String,
        span: Range<usize>,
        message: String,
        label: String,
        help: Option<String>,
    ) -> Self {
        let span = clamp_span(&src, span);
        Self(Box::new(Details {
            kind: ErrorKind::Invalid,
            file: file.to_owned(),
            message,
            location: Some(line_column(&src, span.start)),
            related: Vec::new(),
            source_code: NamedSource::new(file, src),
            span: Some(span.into()),
            label,
            help,
        }))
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
        let text = err.message().trim_end();
        // serde's "invalid type: string \"a\", expected f64" reads best with the
        // expectation as the label under the snippet, both in a TOML file's words.
        let (what, expected) = match text.split_once(", expected ") {
            Some((what, expected)) => (what, Some(expected)),
            None => (text, None),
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
        Self::invalid(file, src, err.span().unwrap_or(0..0), message, label, None)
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

/// The 1-based line and column (in characters) of byte offset `at`.
fn line_column(src: &str, at: usize) -> (usize, usize) {
    let before = &src[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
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
        assert_eq!(line_column(src, 0), (1, 1));
        assert_eq!(line_column(src, 6), (2, 1));
        assert_eq!(line_column(src, 9), (2, 3));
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
