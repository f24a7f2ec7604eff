//! Interrupts and temporary files. On SIGINT or SIGTERM the temporary file being
//! written (if any) is removed and `rt` exits with 128 plus the signal's number (130,
//! 143), as a shell reports a process the signal ended. A SIGKILL cannot be caught:
//! its temporary file stays, named `.rt-HOST-PID-XXXXXX.tmp`, and the next `rt` that
//! writes into the same folder on the same host removes every such file whose
//! process is gone. A temporary name is short whatever the output's name (an
//! output name of 255 bytes, the most a file system allows, still works), starts with
//! a dot and ends in `.tmp`, so no tool takes it for an image.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

/// The temporary file being written, for the signal handler to remove.
static WRITING: Mutex<Option<PathBuf>> = Mutex::new(None);

/// Starts the thread that waits for SIGINT and SIGTERM. Without it (if the signals
/// cannot be watched) they end the process as by default.
pub(crate) fn install() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            // Holding the lock, no rename into place is under way (see `persist`).
            let writing = WRITING.lock().unwrap_or_else(PoisonError::into_inner);
            if let Some(path) = writing.as_ref() {
                let _ = std::fs::remove_file(path);
            }
            std::process::exit(128 + signal);
        }
    });
}

/// The temporary file for an output in `folder`, registered for removal on an
/// interrupt until [`persist`] renames it into place or it is dropped.
pub(crate) struct Temporary {
    file: Option<tempfile::NamedTempFile>,
}

impl Temporary {
    /// Creates it, after removing the stale ones of this host in `folder`.
    pub(crate) fn create(folder: &Path) -> std::io::Result<Temporary> {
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
    pub(crate) fn as_file(&self) -> &std::fs::File {
        self.file
            .as_ref()
            .expect("present until persisted")
            .as_file()
    }

    /// Renames it to `path`, with the signal handler held off until it is done.
    pub(crate) fn persist(mut self, path: &Path) -> std::io::Result<()> {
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
