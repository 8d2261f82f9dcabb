//! `DIR/manifest.json`: every file of a run folder with its size and sha256 ([`write_manifest`]),
//! which `wvbi verify DIR` checks; streamed, hashed on every core, and the logs prehashed while
//! the aggregate and the report run ([`Prehashed`]).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

use crate::log::run::sha256_hex_streamed;
use crate::pipeline::error::PipelineError;
use crate::pipeline::files::io;
use crate::pipeline::folder::plan_file::PlanFile;
use crate::pipeline::layout::Layout;

/// The format tag of `manifest.json`.
pub const MANIFEST_FORMAT: &str = "wvbi-manifest/1";

/// `DIR/manifest.json`: every file of the folder (but the manifest itself, the lock files and
/// temporaries), sorted by path, with its size and sha256.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    /// `wvbi-manifest/1`.
    pub format: String,
    /// The pipeline's name.
    pub pipeline: String,
    /// sha256 of `plan.json`.
    pub plan_sha256: String,
    /// The program that wrote the manifest.
    pub program_version: String,
    /// The files.
    pub files: Vec<ManifestEntry>,
}

/// One file of the manifest.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ManifestEntry {
    /// Its path relative to the folder, `/`-separated.
    pub path: String,
    /// Its size, bytes.
    pub bytes: u64,
    /// sha256 of its content (hex).
    pub sha256: String,
}

/// Whether a folder entry is left out of the manifest: the manifest itself, lock files,
/// temporaries.
fn unlisted(rel: &str) -> bool {
    let name = rel.rsplit('/').next().unwrap_or(rel);
    rel == "manifest.json"
        || (name.starts_with(".wvbi") && name.ends_with(".lock"))
        || name.ends_with(".tmp")
}

/// Every file of a folder the manifest lists, relative, `/`-separated, sorted.
pub fn folder_files(dir: &Path) -> Result<Vec<String>, PipelineError> {
    fn walk(dir: &Path, prefix: &str, out: &mut Vec<String>) -> Result<(), PipelineError> {
        for entry in std::fs::read_dir(dir).map_err(io(dir))? {
            let entry = entry.map_err(io(dir))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let rel = if prefix.is_empty() {
                name
            } else {
                format!("{prefix}/{name}")
            };
            let kind = entry.file_type().map_err(io(&entry.path()))?;
            if kind.is_dir() {
                walk(&entry.path(), &rel, out)?;
            } else if !unlisted(&rel) {
                out.push(rel);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, "", &mut out)?;
    out.sort();
    Ok(out)
}

/// Manifest entries of files hashed ahead of [`write_manifest_with`] (a sweep's logs, while its
/// aggregate and report run on the other core), each with the size and modification time the
/// file had before it was read: the manifest takes an entry only while both are unchanged, and
/// hashes the file again otherwise.
#[derive(Debug, Default)]
pub struct Prehashed {
    entries: HashMap<String, (ManifestEntry, SystemTime)>,
}

impl Prehashed {
    /// The listed files under `DIR/<sub>/`, hashed one at a time on the calling thread until
    /// `stop` is set (the stages it overlaps failed: no manifest will be written); a file that
    /// cannot be read is left to the manifest (which reports it).
    pub fn files_under(layout: &Layout, sub: &str, stop: &AtomicBool) -> Prehashed {
        let dir = &layout.dir;
        let Ok(rels) = folder_files(&dir.join(sub)) else {
            return Prehashed::default();
        };
        let entries = rels
            .into_iter()
            .take_while(|_| !stop.load(Ordering::Relaxed))
            .filter_map(|name| {
                let rel = format!("{sub}/{name}");
                let hashed = hashed_entry(dir, &rel).ok()?;
                Some((rel, hashed))
            })
            .collect();
        Prehashed { entries }
    }

    /// The entry of `rel` when the file still has the size and modification time it was
    /// hashed with.
    fn entry(&self, dir: &Path, rel: &str) -> Option<ManifestEntry> {
        let (entry, modified) = self.entries.get(rel)?;
        let now = std::fs::metadata(dir.join(rel)).ok()?;
        (now.len() == entry.bytes && now.modified().ok()? == *modified).then(|| entry.clone())
    }
}

/// The size and sha256 of a file (read a block at a time).
pub fn file_entry(dir: &Path, rel: &str) -> Result<ManifestEntry, PipelineError> {
    hashed_entry(dir, rel).map(|(entry, _)| entry)
}

/// [`file_entry`], with the file's modification time before it was read.
fn hashed_entry(dir: &Path, rel: &str) -> Result<(ManifestEntry, SystemTime), PipelineError> {
    let path = dir.join(rel);
    let file = std::fs::File::open(&path).map_err(io(&path))?;
    let modified = file
        .metadata()
        .and_then(|m| m.modified())
        .map_err(io(&path))?;
    let (sha256, bytes) = sha256_hex_streamed(file).map_err(io(&path))?;
    let entry = ManifestEntry {
        path: rel.to_string(),
        bytes,
        sha256,
    };
    Ok((entry, modified))
}

/// Writes `DIR/manifest.json` (deterministic: the same files give the same bytes, and a
/// manifest that already holds them is left untouched); returns its path.
///
/// The manifest is streamed: one file is read and hashed at a time and its entry written, so a
/// folder of 10^5 runs (about 10^6 files, a manifest of 150 MB) is listed in the memory of
/// its file names. The bytes are those of `serde_json::to_string_pretty(&Manifest)`.
pub fn write_manifest(layout: &Layout) -> Result<PathBuf, PipelineError> {
    write_manifest_with(layout, &Prehashed::default())
}

/// [`write_manifest`], taking the entries of `pre` that are still current (the same bytes).
pub fn write_manifest_with(layout: &Layout, pre: &Prehashed) -> Result<PathBuf, PipelineError> {
    let (pipeline, plan_sha256) = PlanFile::read_head(layout)?;
    write_manifest_of(layout, &pipeline, &plan_sha256, pre)
}

/// [`write_manifest_with`] for a plan whose pipeline name and `plan.json` sha256 the caller
/// holds (a sweep, an opened [`RunFolder`](crate::pipeline::folder::RunFolder)).
pub fn write_manifest_of(
    layout: &Layout,
    pipeline: &str,
    plan_sha256: &str,
    pre: &Prehashed,
) -> Result<PathBuf, PipelineError> {
    let rels = folder_files(&layout.dir)?;
    let failed = std::cell::RefCell::new(None);
    let manifest = StreamedManifest {
        format: MANIFEST_FORMAT,
        pipeline,
        plan_sha256,
        program_version: crate::PROGRAM_VERSION,
        files: StreamedEntries {
            dir: &layout.dir,
            rels: &rels,
            pre,
            failed: &failed,
        },
    };
    let path = layout.manifest();
    let written = crate::config::write_atomic_streamed(&path, true, |w| {
        serde_json::to_writer_pretty(w, &manifest).map_err(std::io::Error::from)
    });
    if let Some(e) = failed.into_inner() {
        return Err(e);
    }
    written.map_err(io(&path))?;
    Ok(path)
}

/// [`Manifest`] with its entries made while it is written (the same field names, so the same
/// JSON).
#[derive(Serialize)]
struct StreamedManifest<'a> {
    format: &'a str,
    pipeline: &'a str,
    plan_sha256: &'a str,
    program_version: &'a str,
    files: StreamedEntries<'a>,
}

/// Files hashed together by [`write_manifest`].
const MANIFEST_BATCH: usize = 64;

/// The files of a [`StreamedManifest`]: each read and hashed as it is serialised; the first
/// failure is kept in `failed` (serde's error carries only text).
struct StreamedEntries<'a> {
    dir: &'a Path,
    rels: &'a [String],
    pre: &'a Prehashed,
    failed: &'a std::cell::RefCell<Option<PipelineError>>,
}

impl Serialize for StreamedEntries<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use rayon::prelude::*;
        use serde::ser::{Error, SerializeSeq};
        let mut seq = serializer.serialize_seq(Some(self.rels.len()))?;
        // A batch of files hashed on every core, then written in order: the memory of a batch
        // of read blocks, the entries as one at a time.
        for batch in self.rels.chunks(MANIFEST_BATCH) {
            let entries: Vec<_> = batch
                .par_iter()
                .map(|rel| match self.pre.entry(self.dir, rel) {
                    Some(entry) => Ok(entry),
                    None => file_entry(self.dir, rel),
                })
                .collect();
            for entry in entries {
                match entry {
                    Ok(entry) => seq.serialize_element(&entry)?,
                    Err(e) => {
                        let message = e.to_string();
                        *self.failed.borrow_mut() = Some(e);
                        return Err(S::Error::custom(message));
                    }
                }
            }
        }
        seq.end()
    }
}

/// Reads `DIR/manifest.json`.
pub fn read_manifest(layout: &Layout) -> Result<Manifest, String> {
    let path = layout.manifest();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!("no readable manifest.json ({e}): the folder was not finished by `wvbi run`")
    })?;
    let m: Manifest = serde_json::from_str(&text).map_err(|e| format!("manifest.json: {e}"))?;
    if m.format != MANIFEST_FORMAT {
        return Err(format!(
            "manifest.json has format `{}`, this program reads `{MANIFEST_FORMAT}`",
            m.format
        ));
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::MetadataExt;

    /// sha256 of `abc` (FIPS 180-2, appendix B.1) and of the empty string.
    const SHA256_ABC: &str = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
    const SHA256_EMPTY: &str = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";

    /// A folder with a plan, two files of known hashes, a lock file and a temporary.
    fn folder() -> (tempfile::TempDir, Layout, String) {
        let dir = tempfile::tempdir().unwrap();
        let plan = format!(
            r#"{{"format": "{}", "pipeline": "demo", "runs": []}}"#,
            crate::pipeline::folder::plan_file::PLAN_FORMAT
        );
        std::fs::write(dir.path().join("plan.json"), &plan).unwrap();
        std::fs::create_dir_all(dir.path().join("parts/r1")).unwrap();
        std::fs::write(dir.path().join("parts/r1/a.txt"), "abc").unwrap();
        std::fs::write(dir.path().join("empty"), "").unwrap();
        std::fs::write(dir.path().join(".wvbi.lock"), "x").unwrap();
        std::fs::write(dir.path().join("parts/half.tmp"), "x").unwrap();
        let layout = Layout::new(dir.path());
        (dir, layout, plan)
    }

    #[test]
    fn the_streamed_manifest_is_the_pretty_json_of_every_listed_file() {
        let (_dir, layout, plan) = folder();
        let path = write_manifest(&layout).unwrap();
        let entry = |path: &str, bytes: usize, sha256: &str| ManifestEntry {
            path: path.into(),
            bytes: bytes as u64,
            sha256: sha256.into(),
        };
        let expected = Manifest {
            format: MANIFEST_FORMAT.into(),
            pipeline: "demo".into(),
            plan_sha256: crate::log::run::sha256_hex(plan.as_bytes()),
            program_version: crate::PROGRAM_VERSION.into(),
            files: vec![
                entry("empty", 0, SHA256_EMPTY),
                entry("parts/r1/a.txt", 3, SHA256_ABC),
                file_entry(&layout.dir, "plan.json").unwrap(),
            ],
        };
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, serde_json::to_string_pretty(&expected).unwrap());
        assert_eq!(read_manifest(&layout).unwrap(), expected);
    }

    #[test]
    fn prehashed_entries_are_taken_while_size_and_time_are_unchanged() {
        let (dir, layout, _) = folder();
        let plain = std::fs::read(write_manifest(&layout).unwrap()).unwrap();
        let pre = Prehashed::files_under(&layout, "parts", &AtomicBool::new(false));
        assert_eq!(pre.entries.len(), 1, "the temporary is not listed");
        let stopped = Prehashed::files_under(&layout, "parts", &AtomicBool::new(true));
        assert!(
            stopped.entries.is_empty(),
            "a stopped prehash reads no file"
        );
        let with = |pre: &Prehashed| std::fs::read(write_manifest_with(&layout, pre).unwrap());
        assert_eq!(with(&pre).unwrap(), plain);
        // The same size and modification time: the entry hashed before stands (the folder's
        // lock keeps other writers out while a sweep's manifest is made).
        let file = dir.path().join("parts/r1/a.txt");
        let hashed_at = std::fs::metadata(&file).unwrap().modified().unwrap();
        let rewrite = |text: &str, at: SystemTime| {
            std::fs::write(&file, text).unwrap();
            let f = std::fs::File::options().write(true).open(&file).unwrap();
            f.set_modified(at).unwrap();
        };
        rewrite("xyz", hashed_at);
        assert_eq!(with(&pre).unwrap(), plain, "the prehashed entry is taken");
        // A new time or a new size: hashed again, as without prehashed entries.
        rewrite("xyz", hashed_at + std::time::Duration::from_secs(1));
        let fresh = std::fs::read(write_manifest(&layout).unwrap()).unwrap();
        assert_ne!(fresh, plain);
        assert_eq!(with(&pre).unwrap(), fresh);
        rewrite("abcd", hashed_at);
        let fresh = std::fs::read(write_manifest(&layout).unwrap()).unwrap();
        assert_eq!(with(&pre).unwrap(), fresh);
    }

    #[test]
    fn an_unchanged_manifest_is_left_in_place_and_a_changed_one_replaced() {
        let (dir, layout, _) = folder();
        let first = write_manifest(&layout).unwrap();
        let inode = std::fs::metadata(&first).unwrap().ino();
        write_manifest(&layout).unwrap();
        assert_eq!(std::fs::metadata(&first).unwrap().ino(), inode);
        std::fs::write(dir.path().join("empty"), "abc").unwrap();
        write_manifest(&layout).unwrap();
        assert_ne!(std::fs::metadata(&first).unwrap().ino(), inode);
        let m = read_manifest(&layout).unwrap();
        assert_eq!(m.files[0].sha256, SHA256_ABC);
    }

    #[test]
    fn a_file_that_cannot_be_read_fails_the_manifest_and_keeps_the_old_one() {
        let (dir, layout, _) = folder();
        let path = write_manifest(&layout).unwrap();
        let before = std::fs::read(&path).unwrap();
        std::os::unix::fs::symlink(dir.path().join("gone"), dir.path().join("parts/link")).unwrap();
        let err = write_manifest(&layout).unwrap_err().to_string();
        assert!(err.contains("parts/link"), "{err}");
        assert_eq!(std::fs::read(&path).unwrap(), before);
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
}
