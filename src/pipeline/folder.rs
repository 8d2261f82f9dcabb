//! The run folder as an archive: one folder, one plan ([`check_plan`]); the folder's copies of
//! every input the plan uses ([`write_inputs`]); the manifest of every file with its size and
//! sha256 ([`write_manifest`]), which `wvbi verify DIR` checks.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::PipelineError;
use super::layout::{Layout, RUN_TABLES};
use super::plan::SweepPlan;
use super::plan_file::{PlanFile, describe};
use crate::log::run::sha256_hex;

/// Where a run folder keeps its copy of the limit curves (every curve the analysis uses).
pub const INPUT_LIMITS_DIR: &str = "inputs/limits";

/// The path a run folder keeps an input under: `inputs/<kind>/<file name>`.
pub(crate) fn input_path(kind: &str, file: &str) -> String {
    let name = Path::new(file)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| format!("{kind}.toml"));
    format!("inputs/{kind}/{name}")
}

/// The text of every limit curve the analysis uses: a file of `dir` where it has one of that
/// name, else the embedded curve.
pub fn limit_curve_texts(dir: Option<&Path>) -> Result<Vec<(&'static str, String)>, String> {
    if let Some(d) = dir
        && !d.is_dir()
    {
        return Err(format!("{}: not a folder", d.display()));
    }
    crate::analysis::limits::EMBEDDED
        .iter()
        .map(|(name, embedded)| {
            let own = dir.map(|d| d.join(format!("{name}.csv")));
            match own.filter(|p| p.exists()) {
                Some(p) => std::fs::read_to_string(&p)
                    .map(|t| (*name, t))
                    .map_err(|e| format!("cannot read {}: {e}", p.display())),
                None => Ok((*name, embedded.to_string())),
            }
        })
        .collect()
}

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

fn io(path: &Path) -> impl Fn(std::io::Error) -> PipelineError + '_ {
    move |source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Refuses a run into a folder that holds another plan (other runs: the old `plan.json`'s ids
/// and configuration hashes against the new plan's, in order), naming both plans and the
/// way out; with `replace`, removes the old plan's files first (the logs, parts and markers of
/// its runs the new plan does not have, the sweep tables, the report and the manifest) and
/// says so in the returned note. Resume (the same runs) passes.
pub fn check_plan(
    layout: &Layout,
    new: &SweepPlan,
    new_sha256: &str,
    replace: bool,
) -> Result<Option<String>, PipelineError> {
    if !layout.plan().exists() {
        return Ok(None);
    }
    let same_runs =
        |old: &PlanFile| {
            old.runs.len() == new.len()
                && old.runs.iter().enumerate().all(|(i, r)| {
                    r.run_id == new.run_id(i) && r.config_sha256 == new.config_sha256(i)
                })
        };
    let (old, removed) = match PlanFile::read_with_sha256(layout) {
        Ok((plan, _)) if same_runs(&plan) => return Ok(None),
        Ok((plan, sha)) => (plan.describe(&sha), Some(plan)),
        Err(e) => (format!("an unreadable plan ({e})"), None),
    };
    let new_name = describe(&new.pipeline().name, new.len(), new_sha256);
    if !replace {
        return Err(PipelineError::OtherPlan {
            dir: layout.dir.clone(),
            old,
            new: new_name,
        });
    }
    let keep: BTreeSet<String> = (0..new.len()).map(|i| new.run_id(i)).collect();
    let mut n = 0;
    if let Some(old_plan) = &removed {
        for r in old_plan.runs.iter().filter(|r| !keep.contains(&r.run_id)) {
            remove(&layout.log(&r.run_id))?;
            remove(&layout.marker(&r.run_id))?;
            for t in RUN_TABLES {
                let part = layout.part(t, &r.run_id);
                remove(&part)?;
                if let Some(dir) = part.parent() {
                    let _ = std::fs::remove_dir(dir);
                }
            }
            n += 1;
        }
    } else {
        // No readable plan: nothing says which files are whose; every run's files go.
        for d in [layout.logs(), layout.parts()] {
            remove_tree(&d)?;
        }
    }
    for d in [layout.tables(), layout.report()] {
        remove_tree(&d)?;
    }
    remove(&layout.manifest())?;
    Ok(Some(format!(
        "--replace: removed the files of {old} ({n} runs not in this plan; the runs both plans have are kept)"
    )))
}

fn remove(path: &Path) -> Result<(), PipelineError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io(path)(e)),
        _ => Ok(()),
    }
}

fn remove_tree(path: &Path) -> Result<(), PipelineError> {
    match std::fs::remove_dir_all(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io(path)(e)),
        _ => Ok(()),
    }
}

/// Writes the folder's copies of the plan's inputs (`inputs/...`), each unless already there
/// with the same bytes.
pub fn write_inputs(layout: &Layout, inputs: &[(String, String)]) -> Result<(), PipelineError> {
    for (rel, text) in inputs {
        let path = layout.dir.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        super::stages::write_if_changed(&path, text.as_bytes())?;
    }
    Ok(())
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

/// The size and sha256 of a file.
pub fn file_entry(dir: &Path, rel: &str) -> Result<ManifestEntry, PipelineError> {
    let path = dir.join(rel);
    let bytes = std::fs::read(&path).map_err(io(&path))?;
    Ok(ManifestEntry {
        path: rel.to_string(),
        bytes: bytes.len() as u64,
        sha256: sha256_hex(&bytes),
    })
}

/// Writes `DIR/manifest.json` (deterministic: the same files give the same bytes); returns its
/// path.
pub fn write_manifest(layout: &Layout) -> Result<PathBuf, PipelineError> {
    let (plan, plan_sha256) = PlanFile::read_with_sha256(layout)?;
    let files = folder_files(&layout.dir)?
        .iter()
        .map(|rel| file_entry(&layout.dir, rel))
        .collect::<Result<Vec<_>, _>>()?;
    let manifest = Manifest {
        format: MANIFEST_FORMAT.into(),
        pipeline: plan.pipeline,
        plan_sha256,
        program_version: crate::PROGRAM_VERSION.into(),
        files,
    };
    let path = layout.manifest();
    let text = serde_json::to_string_pretty(&manifest).expect("a manifest serialises");
    super::stages::write_if_changed(&path, text.as_bytes())?;
    Ok(path)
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
