//! `plan.json` (what aggregate, report and verify need, without the pipeline file), the run
//! markers, and the hash of the analysis the per-run parts depend on.
//!
//! A folder holds one plan: its identity is the list of planned runs (ids and configuration
//! hashes, in plan order); `plan.json`'s sha256 is what the tables' key-value metadata names
//! (`wvbi.plan_sha256`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::analysis::AnalysisOptions;
use crate::log::run::sha256_hex;
use crate::pipeline::error::PipelineError;
use crate::pipeline::layout::{Layout, RUN_TABLES};
use crate::pipeline::spec::keys::{SEED_KEY, VEHICLE_KEY, WIND_KEY};
use crate::pipeline::spec::settings::AnalysisSettings;
use crate::report::ReportSettings;
use crate::table::{self, FileContext, ParameterBlock, ParameterValue};

/// `plan.json` as read back: what aggregate and report need, without the pipeline file. The
/// runs keep their text parameters; of the typed ones only what the parameter blocks need (the
/// column types: one run per parameter and value kind; the group values: one per group).
#[derive(Clone, Debug, Deserialize)]
pub struct PlanFile {
    /// `wvbi-plan/2`.
    pub format: String,
    /// The pipeline's name.
    pub pipeline: String,
    /// The LTR thresholds of the critical wind curve.
    pub thresholds: Vec<f64>,
    /// `[analysis]`.
    pub analysis: AnalysisSettings,
    /// The limit-curve folder, relative to the run folder (`inputs/limits`).
    pub limits_dir: Option<String>,
    /// `[report]`.
    pub report: ReportSettings,
    /// The sweep axes, outermost first, values as text.
    pub axes: Vec<(String, Vec<String>)>,
    /// The runs in plan order.
    pub runs: PlanRuns,
    /// The wind management plan's anemometer and wind profile (`[analysis.wind_management]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind_management: Option<crate::pipeline::spec::wind_management::WindManagementPlan>,
    /// What the results stand on (`spec::uncertainty`): the `inputs` table's rows.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<crate::pipeline::spec::uncertainty::DeclaredInput>,
    /// The sampling design (`spec::design`), its defaults written out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<crate::pipeline::spec::design::RawDesign>,
    /// The critical wind's root search (`spec::search`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critical_search: Option<crate::pipeline::spec::search::RawSearch>,
    /// The operator's year (`spec::year`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub year: Option<crate::pipeline::spec::year::YearPlan>,
    /// The model the runs are (`[model]`; absent: wvbi's defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<crate::report::ModelSpec>,
    /// The replication ladder's rungs (`spec::ladder`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ladder: Vec<crate::report::LadderRung>,
}

/// One run of `plan.json` (its `typed_parameters` are summarised in [`PlanRuns`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanFileRun {
    /// Plan index.
    pub index: usize,
    /// Run id.
    pub run_id: String,
    /// Run seed (decimal).
    pub seed: String,
    /// sha256 of the run's `run.toml`.
    pub config_sha256: String,
    /// Parameters as text.
    pub parameters: BTreeMap<String, String>,
}

/// The runs of `plan.json`, in plan order (a slice of [`PlanFileRun`]), with what the parameter
/// blocks need of their typed parameters.
#[derive(Clone, Debug, Default)]
pub struct PlanRuns {
    runs: Vec<PlanFileRun>,
    /// (run id, typed parameters) of the first run with each (parameter, value kind).
    type_witnesses: Vec<(String, BTreeMap<String, ParameterValue>)>,
    /// Per group (`group_json`), its typed parameters but the two speeds and the seed.
    groups: BTreeMap<String, BTreeMap<String, ParameterValue>>,
}

impl std::ops::Deref for PlanRuns {
    type Target = [PlanFileRun];
    fn deref(&self) -> &[PlanFileRun] {
        &self.runs
    }
}

impl PlanRuns {
    /// Each group (`group_json`) with its typed parameters but the two speeds and the seed.
    pub fn groups(&self) -> impl Iterator<Item = (&str, &BTreeMap<String, ParameterValue>)> {
        self.groups.iter().map(|(g, t)| (g.as_str(), t))
    }
}

impl<'a> IntoIterator for &'a PlanRuns {
    type Item = &'a PlanFileRun;
    type IntoIter = std::slice::Iter<'a, PlanFileRun>;
    fn into_iter(self) -> Self::IntoIter {
        self.runs.iter()
    }
}

/// A run as `plan.json` has it (written by `plan_json`, read here: one schema).
#[derive(Serialize, Deserialize)]
pub(super) struct RawRun {
    pub(super) index: usize,
    pub(super) run_id: String,
    pub(super) seed: String,
    pub(super) config_sha256: String,
    pub(super) parameters: BTreeMap<String, String>,
    pub(super) typed_parameters: BTreeMap<String, ParameterValue>,
}

impl<'de> Deserialize<'de> for PlanRuns {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<PlanRuns, D::Error> {
        struct Runs;
        impl<'de> serde::de::Visitor<'de> for Runs {
            type Value = PlanRuns;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a list of runs")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<PlanRuns, A::Error> {
                let mut out = PlanRuns::default();
                let mut kinds = std::collections::HashSet::new();
                while let Some(raw) = seq.next_element::<RawRun>()? {
                    let run = PlanFileRun {
                        index: raw.index,
                        run_id: raw.run_id,
                        seed: raw.seed,
                        config_sha256: raw.config_sha256,
                        parameters: raw.parameters,
                    };
                    let mut new_kind = false;
                    for (k, v) in &raw.typed_parameters {
                        new_kind |= kinds.insert((k.clone(), std::mem::discriminant(v)));
                    }
                    let group: BTreeMap<String, ParameterValue> = raw
                        .typed_parameters
                        .iter()
                        .filter(|(k, _)| ![WIND_KEY, VEHICLE_KEY, SEED_KEY].contains(&k.as_str()))
                        .map(|(k, v)| (k.clone(), v.clone()))
                        .collect();
                    out.groups.insert(run.group_json(), group);
                    if new_kind {
                        out.type_witnesses
                            .push((run.run_id.clone(), raw.typed_parameters));
                    }
                    out.runs.push(run);
                }
                Ok(out)
            }
        }
        d.deserialize_seq(Runs)
    }
}

/// Reads `DIR/plan.json` as `T` (whose format tag `format` gives), checks the tag, and returns
/// it with the sha256 of the file's bytes.
fn read_checked<T: serde::de::DeserializeOwned>(
    layout: &Layout,
    format: impl Fn(&T) -> &String,
) -> Result<(T, String), PipelineError> {
    let path = layout.plan();
    let text = std::fs::read_to_string(&path).map_err(|e| PipelineError::Output {
        dir: layout.dir.clone(),
        message: format!(
            "no readable plan.json ({e}): not a wvbi run folder (run `wvbi run` first)"
        ),
    })?;
    let value: T = serde_json::from_str(&text).map_err(|e| PipelineError::Output {
        dir: layout.dir.clone(),
        message: format!("plan.json: {e}"),
    })?;
    let tag = format(&value);
    if tag != PLAN_FORMAT {
        return Err(PipelineError::Output {
            dir: layout.dir.clone(),
            message: format!("plan.json has format `{tag}`, this program reads `{PLAN_FORMAT}`"),
        });
    }
    Ok((value, sha256_hex(text.as_bytes())))
}

/// The format tag of `plan.json`.
pub const PLAN_FORMAT: &str = "wvbi-plan/2";

impl PlanFile {
    /// Reads `DIR/plan.json`.
    pub fn read(layout: &Layout) -> Result<PlanFile, PipelineError> {
        PlanFile::read_with_sha256(layout).map(|(p, _)| p)
    }

    /// Reads `DIR/plan.json` and the sha256 of its bytes.
    pub fn read_with_sha256(layout: &Layout) -> Result<(PlanFile, String), PipelineError> {
        read_checked(layout, |p: &PlanFile| &p.format)
    }

    /// The pipeline's name in `DIR/plan.json` and the sha256 of its bytes, without the runs
    /// (the manifest's header: a plan of 10^5 runs is 80 MB of text, its runs 50 MB more).
    pub fn read_head(layout: &Layout) -> Result<(String, String), PipelineError> {
        #[derive(Deserialize)]
        struct Head {
            format: String,
            pipeline: String,
        }
        let (head, sha) = read_checked(layout, |h: &Head| &h.format)?;
        Ok((head.pipeline, sha))
    }

    /// The analysis options of the plan in the folder `dir` (the limit curves are its copies).
    pub fn analysis_options(&self, dir: &Path) -> AnalysisOptions {
        let limits = self.limits_dir.as_deref().map(|l| dir.join(l));
        analysis_options(&self.analysis, dir, limits.as_deref())
    }

    /// A short name for messages: `` `quick` (8 runs, plan sha256 0123456789ab) ``.
    pub fn describe(&self, sha256: &str) -> String {
        describe(&self.pipeline, self.runs.len(), sha256)
    }

    /// The columns of the per-run tables' parameter block (by `run_id`), with the rows of a few
    /// runs only (the type witnesses): what the sweep tables' schema needs; the per-run parts
    /// carry the values.
    pub fn run_parameter_block(&self) -> Result<ParameterBlock, PipelineError> {
        Ok(ParameterBlock::new(
            "run_id",
            self.runs.type_witnesses.iter().cloned(),
        )?)
    }

    /// The parameter block of `critical_wind` (by `group_json`): the solver and the other sweep
    /// keys of each group.
    pub fn group_parameter_block(&self) -> Result<ParameterBlock, PipelineError> {
        Ok(ParameterBlock::new(
            "group_json",
            self.runs.groups.iter().map(|(g, t)| (g.clone(), t.clone())),
        )?)
    }

    /// What every table file of the folder carries: the parameter block and the provenance.
    pub fn file_context(&self, sha256: &str, parameters: ParameterBlock) -> FileContext {
        FileContext {
            parameters,
            provenance: provenance(&self.pipeline, sha256),
        }
    }
}

impl PlanFileRun {
    /// The run's group in the critical wind curve: its parameters other than the two speeds and
    /// the seed, a JSON object of strings.
    pub fn group_json(&self) -> String {
        let group: BTreeMap<&String, &String> = self
            .parameters
            .iter()
            .filter(|(k, _)| ![WIND_KEY, VEHICLE_KEY, SEED_KEY].contains(&k.as_str()))
            .collect();
        serde_json::to_string(&group).expect("strings serialise")
    }
}

/// The provenance every table file of a folder carries: the pipeline and the plan's sha256.
pub fn provenance(pipeline: &str, plan_sha256: &str) -> BTreeMap<String, String> {
    [
        ("wvbi.pipeline".to_string(), pipeline.to_string()),
        ("wvbi.plan_sha256".to_string(), plan_sha256.to_string()),
    ]
    .into_iter()
    .collect()
}

/// A plan's short name for messages: `` `quick` (8 runs, plan sha256 0123456789ab) ``.
pub fn describe(pipeline: &str, runs: usize, sha256: &str) -> String {
    format!(
        "`{pipeline}` ({runs} runs, plan sha256 {})",
        &sha256[..sha256.len().min(12)]
    )
}

/// The analysis options of `[analysis]` in the run folder `dir` (`analysis.modes.targets` is
/// its copy, relative to it).
pub fn analysis_options(
    a: &AnalysisSettings,
    dir: &Path,
    limits_dir: Option<&Path>,
) -> AnalysisOptions {
    AnalysisOptions {
        vertical_f0_hz: a.vertical_f0_hz,
        irwin_multipliers: a.irwin_multipliers.clone(),
        spectra: a.spectra,
        spectrum_max_hz: a.spectrum_max_hz,
        welch_segment_s: a.welch_segment_s,
        band_range_hz: (a.band_range_hz[0], a.band_range_hz[1]),
        limits_dir: limits_dir.map(Path::to_path_buf),
        max_rate_hz: a.max_rate_hz,
        safety: a.safety.criterion(),
        modes: crate::analysis::ModesOptions {
            count: a.modes.count,
            targets: a.modes.targets.as_ref().map(|t| dir.join(t)),
            min_mac: a.modes.min_mac,
        },
    }
}

/// The hash of what the per-run parts depend on besides the log: the analysis options (the
/// limit curves and the mode targets by content, not by path: a folder moved elsewhere keeps
/// its parts) and the program version.
pub fn analysis_sha256(o: &AnalysisOptions) -> String {
    let curves = crate::pipeline::spec::inputs::limit_curve_texts(o.limits_dir.as_deref())
        .map(|c| format!("{c:?}"))
        .unwrap_or_else(|e| e);
    let targets =
        o.modes.targets.as_ref().map(|t| {
            std::fs::read_to_string(t).unwrap_or_else(|e| format!("{}: {e}", t.display()))
        });
    let mut o = AnalysisOptions {
        limits_dir: None,
        ..o.clone()
    };
    o.modes.targets = None;
    sha256_hex(format!("{o:?}\n{curves}\n{targets:?}\n{}", crate::PROGRAM_VERSION).as_bytes())
}

/// A run's completion marker (`parts/_done/<run_id>.json`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Marker {
    /// The run id.
    pub run_id: String,
    /// sha256 of the run's `run.toml`.
    pub config_sha256: String,
    /// [`analysis_sha256`] of the analysis that wrote the parts.
    pub analysis_sha256: String,
    /// `ok` or `failed`.
    pub status: String,
    /// The log's size, bytes (none for a run without a log, or whose log was not kept).
    pub log_bytes: Option<u64>,
    /// Whether the log was kept (`[output] keep_logs`; absent in older markers: kept).
    #[serde(default = "kept_by_default")]
    pub log_kept: bool,
    /// The error of a failed run.
    pub error: Option<String>,
}

fn kept_by_default() -> bool {
    true
}

impl Marker {
    /// Reads a run's marker when it says the run is complete for this configuration and
    /// analysis: the parts all there, the log of the recorded size.
    pub fn complete(
        layout: &Layout,
        run_id: &str,
        config_sha256: &str,
        analysis_sha256: &str,
    ) -> Option<Marker> {
        let text = std::fs::read_to_string(layout.marker(run_id)).ok()?;
        let m: Marker = serde_json::from_str(&text).ok()?;
        if m.run_id != run_id
            || m.config_sha256 != config_sha256
            || m.analysis_sha256 != analysis_sha256
        {
            return None;
        }
        if !RUN_TABLES
            .iter()
            .all(|t| table::is_readable(&layout.part(t, run_id)))
        {
            return None;
        }
        if let Some(bytes) = m.log_bytes {
            let len = std::fs::metadata(layout.log(run_id)).ok()?.len();
            if len != bytes {
                return None;
            }
        }
        Some(m)
    }
}
