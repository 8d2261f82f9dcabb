//! `wvbi verify DIR`: a whole run folder checked file by file.
//!
//! - `manifest`: every file `manifest.json` lists has its size and sha256, and every file of
//!   the folder is listed (but the lock files and temporaries);
//! - `log`: every planned run's log has the sha256 its `runs` row records (a failed run without
//!   a log passes when its row says so);
//! - `table`: every sweep table is the same bytes as the sweep tables rebuilt from the parts
//!   (aggregate into a temporary folder);
//! - `resimulate` (optional): every log is the same bytes as a fresh run of its embedded
//!   configuration (`verify::verify_log`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use serde::Serialize;

use crate::log::run::sha256_hex;
use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::RunFolder;
use crate::pipeline::folder::manifest::{file_entry, folder_files};
use crate::pipeline::layout::{Layout, RUN_TABLES};
use crate::pipeline::verify::log::{Verdict, verify_log};
use crate::table::{self, CriticalWindRow, RunRow, Table};

/// One check of one file.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FileCheck {
    /// The file, relative to the folder.
    pub path: String,
    /// `manifest`, `log`, `table` or `resimulate`.
    pub check: &'static str,
    /// Whether it passed.
    pub ok: bool,
    /// What was found.
    pub detail: String,
}

/// What to check beyond the files themselves.
#[derive(Clone, Copy, Debug, Default)]
pub struct FolderOptions {
    /// Re-simulate every log and compare the bytes.
    pub resimulate: bool,
    /// Worker threads for the re-simulation.
    pub jobs: usize,
}

fn check(path: &str, name: &'static str, ok: bool, detail: String) -> FileCheck {
    FileCheck {
        path: path.to_string(),
        check: name,
        ok,
        detail,
    }
}

/// Checks a run folder; every problem is a failed [`FileCheck`], not an error (an error is a
/// folder that is no run folder at all).
pub fn verify_folder(dir: &Path, o: &FolderOptions) -> Result<Vec<FileCheck>, PipelineError> {
    let folder = RunFolder::open(dir)?;
    let mut out = manifest_checks(&folder)?;
    out.extend(log_checks(&folder)?);
    out.extend(table_checks(&folder)?);
    if o.resimulate {
        out.extend(resimulate_checks(&folder, o.jobs)?);
    }
    Ok(out)
}

fn manifest_checks(folder: &RunFolder) -> Result<Vec<FileCheck>, PipelineError> {
    let layout = folder.layout();
    let manifest = match folder.manifest() {
        Ok(m) => m,
        Err(e) => return Ok(vec![check("manifest.json", "manifest", false, e)]),
    };
    let mut out = Vec::new();
    let listed: BTreeSet<&str> = manifest.files.iter().map(|f| f.path.as_str()).collect();
    for f in &manifest.files {
        let c = match file_entry(&layout.dir, &f.path) {
            Err(e) => check(&f.path, "manifest", false, format!("missing ({e})")),
            Ok(now) if now.bytes != f.bytes => check(
                &f.path,
                "manifest",
                false,
                format!("{} bytes, the manifest says {}", now.bytes, f.bytes),
            ),
            Ok(now) if now.sha256 != f.sha256 => check(
                &f.path,
                "manifest",
                false,
                format!("sha256 {}, the manifest says {}", now.sha256, f.sha256),
            ),
            Ok(_) => check(&f.path, "manifest", true, "size and sha256 match".into()),
        };
        out.push(c);
    }
    for rel in folder_files(&layout.dir)? {
        if !listed.contains(rel.as_str()) {
            out.push(check(&rel, "manifest", false, "not in the manifest".into()));
        }
    }
    Ok(out)
}

fn log_checks(folder: &RunFolder) -> Result<Vec<FileCheck>, PipelineError> {
    let (layout, plan) = (folder.layout(), folder.plan());
    let mut rows: BTreeMap<String, RunRow> = BTreeMap::new();
    for r in &plan.runs {
        let part = layout.part("runs", &r.run_id);
        if let Ok(found) = table::read_rows::<RunRow>(&part) {
            rows.extend(found.into_iter().map(|row| (row.run_id.clone(), row)));
        }
    }
    let mut out = Vec::new();
    for r in &plan.runs {
        let rel = Layout::log_record(&r.run_id);
        let path = layout.log(&r.run_id);
        let c = match (rows.get(&r.run_id), std::fs::read(&path)) {
            (None, _) => check(
                &rel,
                "log",
                false,
                "the run has no `runs` row (not analysed)".into(),
            ),
            (Some(row), Err(_)) if row.log_sha256.is_none() => check(
                &rel,
                "log",
                row.status != "ok",
                format!("no log; the run is `{}`", row.status),
            ),
            (Some(_), Err(e)) => check(&rel, "log", false, format!("missing ({e})")),
            (Some(row), Ok(bytes)) => {
                let sha = sha256_hex(&bytes);
                match &row.log_sha256 {
                    Some(want) if *want == sha => {
                        check(&rel, "log", true, "sha256 matches its runs row".into())
                    }
                    Some(want) => check(
                        &rel,
                        "log",
                        false,
                        format!("sha256 {sha}, its runs row records {want}"),
                    ),
                    None => check(&rel, "log", false, "its runs row records no sha256".into()),
                }
            }
        };
        out.push(c);
    }
    Ok(out)
}

fn table_checks(folder: &RunFolder) -> Result<Vec<FileCheck>, PipelineError> {
    let layout = folder.layout();
    let scratch = std::env::temp_dir().join(format!(
        "wvbi-verify-{}-{}",
        std::process::id(),
        sha256_hex(layout.dir.display().to_string().as_bytes())
            .get(..12)
            .unwrap_or("x")
    ));
    let _ = std::fs::remove_dir_all(&scratch);
    let rebuilt = crate::pipeline::tables::aggregate::aggregate_into(
        folder,
        &scratch,
        false,
        &crate::progress::NoProgress,
    );
    let names: Vec<&str> = RUN_TABLES
        .iter()
        .copied()
        .chain([CriticalWindRow::NAME])
        .collect();
    let mut out = Vec::new();
    for name in names {
        let rel = format!("tables/{name}.parquet");
        let c = match &rebuilt {
            Err(e) => check(
                &rel,
                "table",
                false,
                format!("cannot rebuild from the parts: {e}"),
            ),
            Ok(_) => match (
                std::fs::read(layout.dir.join(&rel)),
                std::fs::read(scratch.join(format!("{name}.parquet"))),
            ) {
                (Err(e), _) => check(&rel, "table", false, format!("missing ({e})")),
                (_, Err(e)) => check(&rel, "table", false, format!("not rebuilt ({e})")),
                (Ok(a), Ok(b)) if a == b => check(
                    &rel,
                    "table",
                    true,
                    "the same bytes as rebuilt from the parts".into(),
                ),
                (Ok(a), Ok(b)) => check(
                    &rel,
                    "table",
                    false,
                    format!(
                        "differs from the table rebuilt from the parts ({} vs {} bytes)",
                        a.len(),
                        b.len()
                    ),
                ),
            },
        };
        out.push(c);
    }
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(out)
}

fn resimulate_checks(folder: &RunFolder, jobs: usize) -> Result<Vec<FileCheck>, PipelineError> {
    let (layout, plan) = (folder.layout(), folder.plan());
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| PipelineError::Plan(format!("cannot start {jobs} worker threads: {e}")))?;
    let logs: Vec<String> = plan
        .runs
        .iter()
        .map(|r| r.run_id.clone())
        .filter(|id| layout.log(id).exists())
        .collect();
    Ok(pool.install(|| {
        logs.par_iter()
            .map(|id| {
                let rel = Layout::log_record(id);
                match verify_log(&layout.log(id)) {
                    Ok(Verdict::Identical { bytes }) => check(
                        &rel,
                        "resimulate",
                        true,
                        format!("identical to a fresh run ({bytes} bytes)"),
                    ),
                    Ok(Verdict::Differs(d)) => check(
                        &rel,
                        "resimulate",
                        false,
                        format!("differs from a fresh run: {d}"),
                    ),
                    Ok(Verdict::OlderVersion {
                        log_version,
                        writer,
                    }) => check(
                        &rel,
                        "resimulate",
                        false,
                        Verdict::older_version_text(log_version, &writer),
                    ),
                    Err(e) => check(&rel, "resimulate", false, e.to_string()),
                }
            })
            .collect()
    }))
}
