//! Scene-file diagnostics as a user sees them: every broken scene in
//! `tests/bad-scenes/` must be rejected with a place (line and column), and its
//! rendered report (snippet, underline, label, help) is snapshotted. Every example in
//! `scenes/` must load.
//!
//! To add a case, drop a small `.toml` file into `tests/bad-scenes/` whose first line is
//! a `#` comment saying what is wrong, then run
//! `INSTA_UPDATE=always cargo test -p tests --test all` and read the new
//! `tests/tests/snapshots/diagnostics__<name>.snap` before committing it.

use miette::{GraphicalReportHandler, GraphicalTheme};
use rt_scene::ErrorKind;
use std::path::{Path, PathBuf};

/// The repository root (the `tests` package lives one folder below it).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests package is inside the repository")
        .to_path_buf()
}

/// The `.toml` files in `folder` (relative to the repository root), sorted by name.
fn toml_files(folder: &str) -> Vec<PathBuf> {
    let dir = repo_root().join(folder);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|entry| entry.expect("readable folder entry").path())
        .filter(|p| p.extension().is_some_and(|ext| ext == "toml"))
        .collect();
    files.sort();
    files
}

/// `path` relative to the repository root, with `/` separators, so that what is
/// rendered does not depend on where the repository is checked out.
fn relative_name(path: &Path) -> String {
    let rel = path
        .strip_prefix(repo_root())
        .expect("the file is inside the repository");
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// The report a terminal without colour shows, at a fixed width, then the one-line
/// form.
fn render(err: &rt_scene::SceneError) -> String {
    let mut out = String::new();
    GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
        .with_width(100)
        .render_report(&mut out, err)
        .expect("rendering into a String cannot fail");
    format!("{}\n{}\n", out.trim_end(), err.one_line())
}

#[test]
fn bad_scenes_are_rejected_with_a_located_diagnostic() {
    let files = toml_files("tests/bad-scenes");
    assert!(
        files.len() >= 14,
        "expected at least 14 bad scenes, found {}",
        files.len()
    );
    for path in &files {
        let name = relative_name(path);
        let src = std::fs::read_to_string(path).expect("readable bad scene");
        let what = src
            .lines()
            .next()
            .and_then(|l| l.strip_prefix('#'))
            .map(str::trim)
            .unwrap_or_else(|| {
                panic!("{name}: the first line must be a `#` comment saying what is wrong")
            });

        // `load` is what the command line calls; it must agree with `parse`, which is
        // given the relative name so the snapshot is independent of the checkout path.
        let loaded = rt_scene::load(path)
            .err()
            .unwrap_or_else(|| panic!("{name}: loaded without error"));
        let err = rt_scene::parse(&src, &name)
            .err()
            .unwrap_or_else(|| panic!("{name}: parsed without error"));
        assert_eq!(err.kind(), ErrorKind::Invalid, "{name}: {}", err.one_line());
        assert_eq!(loaded.kind(), err.kind(), "{name}");
        assert!(
            err.line_column().is_some(),
            "{name}: no line and column: {}",
            err.one_line()
        );
        assert_eq!(loaded.line_column(), err.line_column(), "{name}");
        assert_eq!(loaded.to_string(), err.to_string(), "{name}");

        let stem = path
            .file_stem()
            .expect("file name")
            .to_string_lossy()
            .into_owned();
        insta::with_settings!({ description => what, omit_expression => true }, {
            insta::assert_snapshot!(stem, render(&err));
        });
    }
}

#[test]
fn example_scenes_load() {
    let files = toml_files("scenes");
    assert!(!files.is_empty(), "no example scenes found");
    // Scenes of the large models need `cargo xtask fetch-models` first; without the
    // models, the only acceptable failure is the IO error of the missing file.
    let fetched = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models/dragon_vrip.ply.gz")
        .is_file();
    for path in &files {
        if let Ok(loaded) = rt_scene::load(path) {
            // The examples are meant as they are: none is warned of.
            assert!(
                loaded.warnings.is_empty(),
                "{}: {:?}",
                relative_name(path),
                loaded.warnings
            );
        }
        if let Err(err) = rt_scene::load(path) {
            let needs_models =
                std::fs::read_to_string(path).is_ok_and(|t| t.contains("../models/"));
            if !fetched && needs_models && err.kind() == rt_scene::ErrorKind::Io {
                eprintln!("{} skipped: its model is not fetched", relative_name(path));
                continue;
            }
            let mut report = String::new();
            GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
                .render_report(&mut report, &err)
                .expect("rendering into a String cannot fail");
            panic!("{} does not load:\n{report}", relative_name(path));
        }
    }
}
