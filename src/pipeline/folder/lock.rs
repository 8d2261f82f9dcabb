//! The output folder's lock: one `wvbi run` (per shard) at a time.
//!
//! An advisory `flock` on `DIR/.wvbi.lock` (or `.wvbi-shard-K-of-N.lock`), through
//! `std::fs::File::try_lock`: the kernel releases it when the process ends however it ends
//! (kill -9 included), so a lock left by a dead process is never in the way. The file holds the
//! holder's pid, host and start time, for the refusal message; when the lock is held but that
//! pid is not running on this host (a file system that does not propagate locks between hosts
//! would show this), the message says so.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::pipeline::error::PipelineError;

/// A held lock; released on drop.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

fn pid_running(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

impl DirLock {
    /// Takes the lock at `path` (creating the folder), or says who holds it.
    pub fn acquire(path: &Path) -> Result<DirLock, PipelineError> {
        let io = |source| PipelineError::Io {
            path: path.to_path_buf(),
            source,
        };
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(io)?;
        }
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim().to_string();
                let pid = holder
                    .split_whitespace()
                    .find_map(|w| w.strip_prefix("pid="))
                    .and_then(|p| p.parse::<u32>().ok());
                let same_host = holder.contains(&format!("host={}", host()));
                let stale = matches!(pid, Some(p) if same_host && !pid_running(p));
                return Err(PipelineError::Locked {
                    dir: path.parent().unwrap_or(Path::new(".")).to_path_buf(),
                    holder: if holder.is_empty() {
                        "another process".into()
                    } else if stale {
                        format!(
                            "{holder}; that pid is not running here: the lock is held through the file system by another host or process"
                        )
                    } else {
                        holder
                    },
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
        }
        let started = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        let text = format!(
            "pid={} host={} started_unix_s={started}\n",
            std::process::id(),
            host()
        );
        file.set_len(0).map_err(io)?;
        file.rewind().map_err(io)?;
        file.write_all(text.as_bytes()).map_err(io)?;
        file.flush().map_err(io)?;
        Ok(DirLock {
            file,
            path: path.to_path_buf(),
        })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = self.file.unlock();
    }
}
