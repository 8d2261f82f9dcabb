//! A finished run folder, opened once: its layout, its plan (`plan.json` read back with its
//! sha256), the analysis its parts were written under, which runs are complete (the markers,
//! read once when first asked) and the manifest. The aggregate, the report and verify take a
//! [`RunFolder`] and pass it down instead of reopening the folder by path at each step.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::analysis::AnalysisOptions;
use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::manifest::{Manifest, Prehashed, read_manifest, write_manifest_of};
use crate::pipeline::folder::plan_file::{Marker, PlanFile, analysis_sha256};
use crate::pipeline::layout::Layout;
use crate::table::{FileContext, ParameterBlock};

/// A run folder with its plan read.
#[derive(Debug)]
pub struct RunFolder {
    layout: Layout,
    plan: PlanFile,
    plan_sha256: String,
    analysis: AnalysisOptions,
    analysis_sha256: String,
    completion: OnceLock<Completion>,
}

/// Which planned runs are complete for the folder's plan and analysis (their marker matches
/// and their parts and log are there), as plan indices in plan order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Completion {
    /// The complete runs.
    pub complete: Vec<usize>,
    /// The others.
    pub missing: Vec<usize>,
}

impl RunFolder {
    /// Opens the run folder `dir`: reads its `plan.json` (an error when it has none, or one
    /// of another format).
    pub fn open(dir: &Path) -> Result<RunFolder, PipelineError> {
        let layout = Layout::new(dir);
        let (plan, plan_sha256) = PlanFile::read_with_sha256(&layout)?;
        let analysis = plan.analysis_options(dir);
        let analysis_sha256 = analysis_sha256(&analysis);
        Ok(RunFolder {
            layout,
            plan,
            plan_sha256,
            analysis,
            analysis_sha256,
            completion: OnceLock::new(),
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.layout.dir
    }

    /// Its paths.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Its plan.
    pub fn plan(&self) -> &PlanFile {
        &self.plan
    }

    /// The sha256 of its `plan.json`.
    pub fn plan_sha256(&self) -> &str {
        &self.plan_sha256
    }

    /// The analysis options of its plan (the limit curves are the folder's copies).
    pub fn analysis_options(&self) -> &AnalysisOptions {
        &self.analysis
    }

    /// Which runs are complete: every planned run's marker, read on the first call.
    pub fn completion(&self) -> &Completion {
        self.completion.get_or_init(|| {
            let mut c = Completion::default();
            for (i, r) in self.plan.runs.iter().enumerate() {
                let done = Marker::complete(
                    &self.layout,
                    &r.run_id,
                    &r.config_sha256,
                    &self.analysis_sha256,
                );
                if done.is_some() {
                    c.complete.push(i);
                } else {
                    c.missing.push(i);
                }
            }
            c
        })
    }

    /// What a table file of the folder carries: `parameters` and the plan's provenance.
    pub fn file_context(&self, parameters: ParameterBlock) -> FileContext {
        self.plan.file_context(&self.plan_sha256, parameters)
    }

    /// Writes the folder's manifest, taking the entries of `pre` that are still current.
    pub fn write_manifest(&self, pre: &Prehashed) -> Result<PathBuf, PipelineError> {
        write_manifest_of(&self.layout, &self.plan.pipeline, &self.plan_sha256, pre)
    }

    /// The folder's `manifest.json`, or why it cannot be read.
    pub fn manifest(&self) -> Result<Manifest, String> {
        read_manifest(&self.layout)
    }
}
