//! The run folder as an archive: one folder, one plan ([`check_plan`]); the folder's copies of
//! every input the plan uses ([`write_inputs`]); the manifest of every file with its size and
//! sha256 ([`write_manifest`]), which `wvbi verify DIR` checks.

pub mod lock;
pub mod manifest;
pub mod plan_file;
pub mod plan_json;
mod run_folder;

pub use run_folder::{Completion, RunFolder};

use std::collections::BTreeSet;
use std::path::PathBuf;

use crate::pipeline::error::PipelineError;
use crate::pipeline::files::{io, remove, remove_tree};
use crate::pipeline::folder::plan_file::{PlanFile, describe};
use crate::pipeline::layout::{Layout, RUN_TABLES};
use crate::pipeline::plan::SweepPlan;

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

/// Writes the folder's copies of the plan's inputs (`inputs/...`), each unless already there
/// with the same bytes.
pub fn write_inputs(layout: &Layout, inputs: &[(String, String)]) -> Result<(), PipelineError> {
    for (rel, text) in inputs {
        let path = layout.dir.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        crate::pipeline::files::write_if_changed(&path, text.as_bytes())?;
    }
    Ok(())
}

/// The log paths of every run of a plan, in plan order (for tools).
pub fn log_paths(layout: &Layout, plan: &PlanFile) -> Vec<PathBuf> {
    plan.runs.iter().map(|r| layout.log(&r.run_id)).collect()
}
