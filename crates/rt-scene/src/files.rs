//! Reading whole files with a limit: a scene file, a material library, a mesh from a
//! pipe or a device. `/dev/zero` named as any of them is refused once past the
//! limit instead of being read until memory runs out.

use std::io::Read;
use std::path::Path;

/// The most bytes of a scene file: scene files describe; large meshes belong in mesh
/// files (which are streamed, not read whole). The TOML reader takes up to about 75
/// bytes of memory per byte of a file of numbers, so this bounds a scene's parse
/// near 600 MB.
pub const MAX_SCENE_BYTES: usize = 8 << 20;

/// The most bytes of an OBJ material library.
pub const MAX_MTL_BYTES: usize = 16 << 20;

/// The most bytes of a mesh read whole from something that is not a regular file (a
/// pipe or a device, which cannot be read twice; regular files are streamed).
pub const MAX_PIPED_MESH_BYTES: usize = 256 << 20;

/// What reading at most a limit gave.
pub(crate) enum Limited {
    /// The whole file.
    Whole(Vec<u8>),
    /// The file is longer than the limit.
    TooLong,
}

/// The bytes of the file at `path`, if there are at most `limit`.
pub(crate) fn read_at_most(path: &Path, limit: usize) -> std::io::Result<Limited> {
    let file = std::fs::File::open(path)?;
    let hint = file.metadata().map_or(0, |m| m.len());
    let mut bytes = Vec::with_capacity(usize::try_from(hint).unwrap_or(0).min(limit) + 1);
    file.take(limit as u64 + 1).read_to_end(&mut bytes)?;
    Ok(if bytes.len() > limit {
        Limited::TooLong
    } else {
        Limited::Whole(bytes)
    })
}

/// The bytes `reader` gives until its end, if there are at most `limit`.
pub(crate) fn read_stream_at_most(reader: impl Read, limit: usize) -> std::io::Result<Limited> {
    let mut bytes = Vec::new();
    reader.take(limit as u64 + 1).read_to_end(&mut bytes)?;
    Ok(if bytes.len() > limit {
        Limited::TooLong
    } else {
        Limited::Whole(bytes)
    })
}

/// `bytes` as "8 MiB".
pub(crate) fn mib(bytes: usize) -> String {
    format!("{} MiB", bytes >> 20)
}
