//! Atomic writes: an image goes to a temporary file beside its destination, which is
//! renamed into place only when complete, so a failed or killed write never leaves a
//! truncated image. A temporary name is short whatever the output's name (an output
//! name of 255 bytes, the most a file system allows, still works): `.rt-HOST-PID-XXXXXX.tmp`,
//! starting with a dot and ending in `.tmp`, so no tool takes it for an image. A
//! process killed mid-write (SIGKILL) leaves its file; the next write into the same
//! folder on the same host removes every such file whose process is gone.
//!
//! A program that handles signals removes the file being written with
//! [`remove_unfinished`] before it exits (the `rt` binary does on SIGINT and SIGTERM).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

/// The temporary file being written, for [`remove_unfinished`].
static WRITING: Mutex<Option<PathBuf>> = Mutex::new(None);

/// Removes the temporary file of the write under way, if there is one, and holds
/// every write off from then on: for a signal handler, before the process exits.
/// A write whose rename into place is under way finishes first (the file is then
/// complete and in place).
pub fn remove_unfinished() {
    let writing = WRITING.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(path) = writing.as_ref() {
        let _ = std::fs::remove_file(path);
    }
    // The lock is held until the process exits: no other write starts or renames.
    std::mem::forget(writing);
}

/// The temporary file for an output in `folder`, registered for
/// [`remove_unfinished`] until [`Temporary::persist`] renames it into place or it is
/// dropped (which removes it).
pub struct Temporary {
    file: Option<tempfile::NamedTempFile>,
}

impl Temporary {
    /// Creates it, after removing the stale ones of this host in `folder`.
    pub fn create(folder: &Path) -> std::io::Result<Temporary> {
        remove_stale(folder);
        let prefix = format!(".rt-{}-{}-", host(), std::process::id());
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        // Temporary files are private (0600) by default; the image should be readable
        // like any other file the user writes.
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644));
        let file = builder.tempfile_in(folder)?;
        *WRITING.lock().unwrap_or_else(PoisonError::into_inner) = Some(file.path().to_path_buf());
        Ok(Temporary { file: Some(file) })
    }

    /// The open file.
    pub fn as_file(&self) -> &std::fs::File {
        self.file
            .as_ref()
            .expect("present until persisted")
            .as_file()
    }

    /// Renames it to `path`, with the signal handler held off until it is done.
    pub fn persist(mut self, path: &Path) -> std::io::Result<()> {
        let mut writing = WRITING.lock().unwrap_or_else(PoisonError::into_inner);
        let file = self.file.take().expect("present until persisted");
        let persisted = file.persist(path).map(drop).map_err(|e| e.error);
        *writing = None;
        persisted
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if self.file.is_some() {
            *WRITING.lock().unwrap_or_else(PoisonError::into_inner) = None;
            // The file itself is removed by `NamedTempFile`'s drop.
        }
    }
}

/// This host's name as it goes into temporary names: letters, digits, `-` and `.`,
/// at most 64 of them (`unknown` where it cannot be read).
fn host() -> String {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    let name: String = name
        .trim()
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '.'))
        .take(64)
        .collect();
    if name.is_empty() {
        "unknown".to_owned()
    } else {
        name
    }
}

/// Removes the temporary files in `folder` that this host's `rt` processes left and
/// that no running process owns (a SIGKILL's). Only where processes can be looked up
/// (`/proc`); errors are ignored (another process may remove the same file).
fn remove_stale(folder: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    let ours = format!(".rt-{}-", host());
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(rest) = name.strip_prefix(&ours).filter(|_| name.ends_with(".tmp")) else {
            continue;
        };
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}
