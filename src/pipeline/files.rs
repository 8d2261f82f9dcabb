//! The pipeline's file writes: atomic for the process ([`write_unsynced`]: markers and parts),
//! atomic and durable unless unchanged ([`write_if_changed`]: shards write the same plan
//! concurrently), and removals that take a missing file as removed.

use std::path::{Path, PathBuf};

use crate::pipeline::error::PipelineError;

pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> PipelineError + '_ {
    move |source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    }
}

pub(crate) fn remove(path: &Path) -> Result<(), PipelineError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io(path)(e)),
        _ => Ok(()),
    }
}

pub(crate) fn remove_tree(path: &Path) -> Result<(), PipelineError> {
    match std::fs::remove_dir_all(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io(path)(e)),
        _ => Ok(()),
    }
}

/// Writes a small file atomically for the process (temporary, then rename) without syncing it:
/// a torn marker after a machine crash does not parse and its run is redone.
pub(crate) fn write_unsynced(path: &Path, bytes: &[u8]) -> Result<(), PipelineError> {
    let io = |source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(path.parent().expect("a file in a folder")).map_err(io)?;
    let mut tmp = path.as_os_str().to_os_string();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Writes `bytes` to `path` atomically unless the file already has them (shards write the same
/// plan concurrently).
pub(crate) fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<(), PipelineError> {
    if std::fs::read(path).ok().as_deref() == Some(bytes) {
        return Ok(());
    }
    crate::config::write_atomic(path, bytes).map_err(|source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    })
}
