//! The pipeline file (`pipelines/*.toml`, documented field by field in `pipelines/README.md`):
//! a raw serde form with `deny_unknown_fields` (errors located by `config::SourceFile`), `--set`
//! overrides applied to the TOML document before validation, then the validated [`Pipeline`].
//!
//! The `[wind]`, `[road]` and `[simulation]` tables are `simulate::{WindSettings, RoadSettings,
//! SimulationSettings}`, the same types a run's `run.toml` has, so a field path means the same
//! thing in both (`road.spectrum.class`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::PipelineError;
use super::fleet::{FLEET_KEY, FleetVehicle, LANE_KEY};
use super::folder::{INPUT_LIMITS_DIR, input_path, limit_curve_texts};
pub use super::settings::{AnalysisSettings, BaselineSettings, KeepLogs, OutputSettings};
use super::sweep_axes::SweepAxes;
use super::wind_management::WindManagementPlan;
use crate::config::{ConfigError, SourceFile};
pub use crate::report::{LtrRun, ReportSettings};
use crate::simulate::{EmbeddedFile, RoadSettings, SimulationSettings, WindSettings};

/// The default pipeline (`wvbi run` without a file).
pub const QUICK_PIPELINE: &str = include_str!("../../pipelines/quick.toml");
/// The name the embedded default is reported under.
pub const QUICK_PIPELINE_NAME: &str = "<embedded pipelines/quick.toml>";

/// Data files the binary carries, by the path a pipeline in `pipelines/` names them: the embedded
/// default pipeline finds its bridge and vehicle without the repository.
const EMBEDDED_DATA: [(&str, &str); 2] = [
    (
        "../data/bridges/wild_bridge.toml",
        include_str!("../../data/bridges/wild_bridge.toml"),
    ),
    (
        "../data/vehicles/high_sided_truck.toml",
        include_str!("../../data/vehicles/high_sided_truck.toml"),
    ),
];

/// The sweep keys with a meaning of their own (everything else is a dotted path into `[wind]`,
/// `[road]` or `[simulation]`, or `analysis.ltr_threshold`).
pub const WIND_KEY: &str = "basic_wind_speed_mps";
/// Vehicle speed axis.
pub const VEHICLE_KEY: &str = "vehicle_speed_kmh";
/// Seed axis (replicates: the run seed derives from it).
pub const SEED_KEY: &str = "seed";
/// The LTR threshold axis (multiplies the critical wind curve, not the runs).
pub const THRESHOLD_KEY: &str = "analysis.ltr_threshold";

/// The raw pipeline file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawPipeline {
    name: String,
    #[serde(default)]
    description: String,
    bridge: String,
    /// One file, or the fleet (`super::fleet`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    vehicle: Option<toml::Value>,
    seed: u64,
    #[serde(default)]
    seed_from: Option<toml::Value>,
    sweep: toml::Table,
    #[serde(default)]
    baseline: BaselineSettings,
    #[serde(default)]
    wind: WindSettings,
    #[serde(default)]
    road: RoadSettings,
    #[serde(default)]
    simulation: SimulationSettings,
    #[serde(default)]
    analysis: AnalysisSettings,
    #[serde(default)]
    report: ReportSettings,
    #[serde(default)]
    output: OutputSettings,
}

/// One sweep axis: a key and its values, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// `basic_wind_speed_mps`, `vehicle_speed_kmh`, `seed`, or a dotted settings path.
    pub key: String,
    /// The values (floats for the two speeds, non-negative integers for `seed`).
    pub values: Vec<toml::Value>,
}

/// A validated pipeline.
#[derive(Clone, Debug)]
pub struct Pipeline {
    /// Its name.
    pub name: String,
    /// One line on what it is.
    pub description: String,
    /// Where it came from (a path or the embedded name).
    pub source: PathBuf,
    /// The sweep seed.
    pub seed: u64,
    /// The sweep keys a run's seed derives from (with the sweep seed).
    pub seed_from: Vec<String>,
    /// The bridge file, embedded.
    pub bridge: EmbeddedFile,
    /// The vehicle files, embedded: one, or the fleet of the `vehicle` axis (in its order).
    pub vehicles: Vec<FleetVehicle>,
    /// The run axes, outermost first (other keys by name, then seed, vehicle speed, wind speed);
    /// the wind axis includes 0 when `baseline.no_wind`.
    pub axes: Vec<Axis>,
    /// The LTR thresholds of the critical wind curve.
    pub thresholds: Vec<f64>,
    /// `[baseline]`.
    pub baseline: BaselineSettings,
    /// `[wind]` as a TOML table (with every default), to which the sweep values are applied.
    pub wind: toml::Table,
    /// `[road]`, likewise.
    pub road: toml::Table,
    /// `[simulation]`, likewise.
    pub simulation: toml::Table,
    /// `[analysis]`.
    pub analysis: AnalysisSettings,
    /// The limit-curve folder, resolved against the pipeline file's folder.
    pub limits_dir: Option<PathBuf>,
    /// The wind management plan's resolved anemometer and wind profile.
    pub wind_management: Option<WindManagementPlan>,
    /// `[report]`.
    pub report: ReportSettings,
    /// `[output]`.
    pub output: OutputSettings,
    /// The effective document (after `--set`) as canonical TOML, for the output folder: it
    /// names the folder's copies of the inputs ([`Pipeline::inputs`]), so that the folder
    /// reruns wherever it is.
    pub effective_toml: String,
    /// Every input file the plan uses, by its path in a run folder (`inputs/...`) and text: the
    /// bridge, the vehicle and the full set of limit curves the analysis compares with.
    pub inputs: Vec<(String, String)>,
}

/// A `--set key=value` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The argument as given.
    pub arg: String,
    /// The key path (literal keys: `sweep."road.spectrum.class"` is two keys).
    pub keys: Vec<String>,
    /// The value.
    pub value: toml::Value,
}

impl Override {
    /// Parses `key=value`: the key in TOML key syntax (dotted, quoted parts allowed), the value
    /// a TOML value, or else taken as a string (`--set simulation.solver=direct`).
    pub fn parse(arg: &str) -> Result<Override, PipelineError> {
        let bad = |message: String| PipelineError::Override {
            arg: arg.to_string(),
            message,
        };
        let Some((key, value)) = arg.split_once('=') else {
            return Err(bad("expected KEY=VALUE".into()));
        };
        let (key, value) = (key.trim(), value.trim());
        if key.is_empty() {
            return Err(bad("the key is empty".into()));
        }
        let doc: toml::Table = match toml::from_str(&format!("{key} = {value}\n")) {
            Ok(t) => t,
            Err(_) => {
                let quoted = toml::Value::String(value.to_string()).to_string();
                toml::from_str(&format!("{key} = {quoted}\n")).map_err(|e| {
                    bad(format!(
                        "the key is not a TOML key path: {}",
                        e.message().trim()
                    ))
                })?
            }
        };
        // Unwrap the nested tables of the dotted key down to the value.
        let mut keys = Vec::new();
        let mut table = &doc;
        loop {
            let (k, v) = table.iter().next().expect("one key was parsed");
            keys.push(k.clone());
            match v {
                toml::Value::Table(t) if keys.len() < key_depth(key) => table = t,
                v => {
                    return Ok(Override {
                        arg: arg.to_string(),
                        keys,
                        value: v.clone(),
                    });
                }
            }
        }
    }

    fn apply(&self, doc: &mut toml::Table) -> Result<(), PipelineError> {
        let mut table = doc;
        for (i, k) in self.keys.iter().enumerate() {
            if i + 1 == self.keys.len() {
                table.insert(k.clone(), self.value.clone());
                return Ok(());
            }
            let entry = table
                .entry(k.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            table = match entry {
                toml::Value::Table(t) => t,
                other => {
                    return Err(PipelineError::Override {
                        arg: self.arg.clone(),
                        message: format!(
                            "`{}` is a {}, not a table",
                            self.keys[..=i].join("."),
                            other.type_str()
                        ),
                    });
                }
            };
        }
        Ok(())
    }

    /// Whether a field path (`simulation.solver`, `sweep`) lies under this override.
    fn covers(&self, field: &str) -> bool {
        let joined = self.keys.join(".");
        field == joined
            || field.starts_with(&format!("{joined}."))
            || field.starts_with(&format!("{joined}["))
            || joined.starts_with(&format!("{field}."))
    }
}

/// The number of keys of a TOML key path (dots outside quotes + 1).
fn key_depth(key: &str) -> usize {
    let mut depth = 1;
    let mut quote: Option<char> = None;
    for c in key.chars() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '.') => depth += 1,
            _ => {}
        }
    }
    depth
}

/// Where the bridge and vehicle files are looked for.
#[derive(Clone, Debug)]
enum Base {
    /// A pipeline file on disk: paths relative to its folder.
    Dir(PathBuf),
    /// The embedded default: the embedded data files.
    Embedded,
}

impl Pipeline {
    /// Reads a pipeline file with overrides.
    pub fn read(path: &Path, overrides: &[Override]) -> Result<Pipeline, PipelineError> {
        let src = SourceFile::read(path)?;
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or_else(|| PathBuf::from("."));
        Pipeline::from_source(&src, Base::Dir(dir), overrides)
    }

    /// The embedded default pipeline (`pipelines/quick.toml`) with overrides.
    pub fn quick(overrides: &[Override]) -> Result<Pipeline, PipelineError> {
        let src = SourceFile::from_text(QUICK_PIPELINE_NAME, QUICK_PIPELINE);
        Pipeline::from_source(&src, Base::Embedded, overrides)
    }

    /// A pipeline from text, with paths relative to `dir` (tests, tools).
    pub fn from_text(
        name: &str,
        text: &str,
        dir: &Path,
        overrides: &[Override],
    ) -> Result<Pipeline, PipelineError> {
        let src = SourceFile::from_text(name, text);
        Pipeline::from_source(&src, Base::Dir(dir.to_path_buf()), overrides)
    }

    fn from_source(
        src: &SourceFile,
        base: Base,
        overrides: &[Override],
    ) -> Result<Pipeline, PipelineError> {
        let raw: RawPipeline = if overrides.is_empty() {
            src.parse()?
        } else {
            let mut doc: toml::Table = src.parse()?;
            for o in overrides {
                o.apply(&mut doc)?;
            }
            let value = toml::Value::Table(doc);
            serde_path_to_error::deserialize(value).map_err(|e| {
                let field = e.path().to_string();
                let field = if field == "." { String::new() } else { field };
                field_error(src, overrides, &field, e.inner().message().trim())
            })?
        };
        let f = Fields { src, overrides };
        if raw.name.trim().is_empty()
            || !raw
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(f.at(
                "name",
                format!(
                    "`{}`: expected a non-empty name of letters, digits, `_` and `-` (it names the default output folder)",
                    raw.name
                ),
            ));
        }
        // The run configurations name the inputs by their place in the run folder, whatever
        // their place here, so that the folder's own pipeline.toml plans the same runs.
        let mut raw = raw;
        let mut bridge = embed(&base, &raw.bridge).map_err(|m| f.at("bridge", m))?;
        let bridge_shown = shown_path(&base, &raw.bridge);
        bridge.file = input_path("bridge", &raw.bridge);
        raw.bridge = bridge.file.clone();
        let (entries, fleet_axis) = super::fleet::entries(raw.vehicle.as_ref(), &mut raw.sweep)
            .map_err(|(keys, m)| f.at_keys(&keys, m))?;
        let mut vehicles = Vec::new();
        for e in &entries {
            let text = embed(&base, &e.path)
                .map_err(|m| f.at_keys(&e.keys, m))?
                .text;
            vehicles.push(super::fleet::load(
                &shown_path(&base, &e.path),
                text,
                input_path("vehicle", &e.path),
            )?);
        }
        super::fleet::check_distinct(&vehicles).map_err(|m| f.at_keys(&entries[0].keys, m))?;
        let wind = section_table(&raw.wind);
        let road = section_table(&raw.road);
        let simulation = section_table(&raw.simulation);

        let SweepAxes {
            wind: wind_values,
            vehicle: vehicle_values,
            seed: seed_values,
            mut others,
            thresholds,
        } = super::sweep_axes::parse(
            &raw.sweep,
            (raw.analysis.ltr_threshold, raw.baseline.no_wind),
            [&wind, &road, &simulation],
            &f,
        )?;
        super::fleet::check_lanes(
            &bridge,
            &bridge_shown,
            &simulation,
            others
                .iter()
                .find(|a| a.key == LANE_KEY)
                .map(|a| a.values.as_slice()),
        )
        .map_err(|(keys, m)| f.at_keys(&keys, m))?;
        if fleet_axis {
            let at = others.partition_point(|a| a.key.as_str() < FLEET_KEY);
            others.insert(
                at,
                Axis {
                    key: FLEET_KEY.into(),
                    values: vehicles
                        .iter()
                        .map(|v| toml::Value::String(v.class.clone()))
                        .collect(),
                },
            );
            raw.vehicle = None;
            raw.sweep.insert(
                FLEET_KEY.into(),
                toml::Value::Array(
                    vehicles
                        .iter()
                        .map(|v| toml::Value::String(v.file.file.clone()))
                        .collect(),
                ),
            );
        } else {
            raw.vehicle = Some(toml::Value::String(vehicles[0].file.file.clone()));
        }
        let mut axes = others;
        axes.push(Axis {
            key: SEED_KEY.into(),
            values: seed_values,
        });
        axes.push(Axis {
            key: VEHICLE_KEY.into(),
            values: vehicle_values,
        });
        axes.push(Axis {
            key: WIND_KEY.into(),
            values: wind_values,
        });

        let seed_from = seed_from(raw.seed_from.as_ref(), &axes, &f)?;
        check_analysis(&raw.analysis, &f)?;
        let a = &raw.analysis;
        let wind_management = a
            .wind_management
            .as_ref()
            .map(|w| {
                super::wind_management::resolve(
                    w,
                    &bridge,
                    &axes,
                    &vehicles,
                    &wind,
                    &a.irwin_multipliers,
                )
            })
            .transpose()
            .map_err(|(field, m)| f.at(&field, m))?;
        let limits_dir = a.limits_dir.as_ref().map(|d| match &base {
            Base::Dir(dir) => dir.join(d),
            Base::Embedded => PathBuf::from(d),
        });
        check_report(&raw.report, &f)?;
        let mut inputs = vec![(bridge.file.clone(), bridge.text.clone())];
        inputs.extend(
            vehicles
                .iter()
                .map(|v| (v.file.file.clone(), v.file.text.clone())),
        );
        for (name, text) in
            limit_curve_texts(limits_dir.as_deref()).map_err(|m| f.at("analysis.limits_dir", m))?
        {
            inputs.push((format!("{INPUT_LIMITS_DIR}/{name}.csv"), text));
        }
        raw.analysis.limits_dir = Some(INPUT_LIMITS_DIR.to_string());
        let effective_toml = toml::to_string(&raw).expect("a pipeline serialises (plain data)");
        let mut analysis = raw.analysis;
        analysis.safety.zone = super::safety::resolve(
            &analysis.safety,
            &bridge,
            &super::safety::log_rates_hz(&simulation, &axes),
            &super::safety::vehicle_speeds_kmh(&axes),
        )
        .map_err(|(field, m)| f.at(field, m))?;
        Ok(Pipeline {
            name: raw.name,
            description: raw.description,
            source: src.path.clone(),
            seed: raw.seed,
            seed_from,
            bridge,
            vehicles,
            axes,
            thresholds,
            baseline: raw.baseline,
            wind,
            road,
            simulation,
            analysis,
            limits_dir,
            wind_management,
            report: raw.report,
            output: raw.output,
            effective_toml,
            inputs,
        })
    }

    /// The output folder when `--out` is not given.
    pub fn default_out_dir(&self) -> PathBuf {
        match &self.output.dir {
            Some(d) => PathBuf::from(d),
            None => PathBuf::from("out").join(&self.name),
        }
    }

    /// The number of runs the sweep has.
    pub fn run_count(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }
}

/// Where the fields of a pipeline come from, for its errors: the file, and the `--set`
/// overrides that may have written a field.
pub(super) struct Fields<'a> {
    src: &'a SourceFile,
    overrides: &'a [Override],
}

impl Fields<'_> {
    /// An error in `field` (a dotted path).
    pub fn at(&self, field: &str, message: String) -> PipelineError {
        field_error(self.src, self.overrides, field, &message)
    }

    /// An error in the field of `keys` (keys that may hold dots, quoted in the message).
    pub fn at_keys(&self, keys: &[&str], message: String) -> PipelineError {
        let field = keys.join(".");
        if self.overrides.iter().any(|o| o.covers(&field)) {
            return field_error(self.src, self.overrides, &field, &message);
        }
        PipelineError::Config(ConfigError::Field {
            path: self.src.path.clone(),
            location: self.src.locate_keys(keys),
            field: if keys.len() > 1 {
                format!("{}.\"{}\"", keys[0], keys[1..].join("\".\""))
            } else {
                field
            },
            message,
        })
    }
}

/// Finite and positive.
fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// `seed_from`: which sweep keys a run's seed derives from (the seed axis by default, `"all"`, or
/// a list of the sweep's keys, sorted and deduplicated).
fn seed_from(
    value: Option<&toml::Value>,
    axes: &[Axis],
    f: &Fields<'_>,
) -> Result<Vec<String>, PipelineError> {
    let keys = match value {
        None => vec![SEED_KEY.to_string()],
        Some(toml::Value::String(s)) if s == "all" => axes.iter().map(|a| a.key.clone()).collect(),
        Some(toml::Value::Array(list)) => {
            let mut keys = Vec::new();
            for v in list {
                let Some(k) = v.as_str().filter(|k| axes.iter().any(|a| a.key == *k)) else {
                    return Err(f.at(
                        "seed_from",
                        format!(
                            "{v}: expected a sweep key ({})",
                            axes.iter()
                                .map(|a| format!("`{}`", a.key))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ));
                };
                keys.push(k.to_string());
            }
            keys.sort();
            keys.dedup();
            keys
        }
        Some(v) => {
            return Err(f.at(
                "seed_from",
                format!("{v}: expected \"all\" or a list of sweep keys"),
            ));
        }
    };
    Ok(keys)
}

/// The `[analysis]` settings that must be positive, in range or consistent.
fn check_analysis(a: &AnalysisSettings, f: &Fields<'_>) -> Result<(), PipelineError> {
    if let Some(f0) = a.vertical_f0_hz
        && !positive(f0)
    {
        return Err(f.at(
            "analysis.vertical_f0_hz",
            format!("{f0}: expected a positive frequency"),
        ));
    }
    if let Some(r) = a.max_rate_hz
        && !positive(r)
    {
        return Err(f.at(
            "analysis.max_rate_hz",
            format!("{r}: expected a positive rate"),
        ));
    }
    if a.irwin_multipliers.is_empty() || !a.irwin_multipliers.iter().all(|m| positive(*m)) {
        return Err(f.at(
            "analysis.irwin_multipliers",
            "expected a non-empty list of positive multipliers".into(),
        ));
    }
    if !(positive(a.spectrum_max_hz) && positive(a.welch_segment_s)) {
        return Err(f.at(
            "analysis",
            "spectrum_max_hz and welch_segment_s must be positive".into(),
        ));
    }
    let [lo, hi] = a.band_range_hz;
    if !(positive(lo) && hi.is_finite() && hi > lo) {
        return Err(f.at(
            "analysis.band_range_hz",
            format!("[{lo}, {hi}]: expected 0 < from < to"),
        ));
    }
    if !positive(a.ltr_threshold) {
        return Err(f.at(
            "analysis.ltr_threshold",
            format!("{}: expected a positive threshold", a.ltr_threshold),
        ));
    }
    if !(a.critical_quantile > 0.0 && a.critical_quantile < 1.0) {
        return Err(f.at(
            "analysis.critical_quantile",
            format!("{}: expected a level in (0, 1)", a.critical_quantile),
        ));
    }
    a.safety.check().map_err(|(field, m)| f.at(field, m))?;
    Ok(())
}

/// The `[report]` settings.
fn check_report(report: &ReportSettings, f: &Fields<'_>) -> Result<(), PipelineError> {
    for format in &report.formats {
        if format != "png" && format != "svg" {
            return Err(f.at(
                "report.formats",
                format!("`{format}`: expected `png` or `svg`"),
            ));
        }
    }
    if !positive(report.vehicle_speed_kmh) {
        return Err(f.at(
            "report.vehicle_speed_kmh",
            "expected a positive speed".into(),
        ));
    }
    Ok(())
}

/// A field error in the pipeline: attributed to the `--set` that wrote the field, else located
/// in the file.
fn field_error(
    src: &SourceFile,
    overrides: &[Override],
    field: &str,
    message: &str,
) -> PipelineError {
    if let Some(o) = overrides.iter().rev().find(|o| o.covers(field)) {
        return PipelineError::Config(ConfigError::Field {
            path: PathBuf::from(format!("--set {}", o.arg)),
            location: None,
            field: field.to_string(),
            message: message.to_string(),
        });
    }
    // An unknown field is located at its key when it can be found.
    if let Some(name) = message
        .strip_prefix("unknown field `")
        .and_then(|r| r.split('`').next())
    {
        let full = if field.is_empty() {
            name.to_string()
        } else {
            format!("{field}.{name}")
        };
        if let Some(loc) = src.locate(&full) {
            return PipelineError::Config(ConfigError::Field {
                path: src.path.clone(),
                location: Some(loc),
                field: field.to_string(),
                message: message.to_string(),
            });
        }
    }
    PipelineError::Config(src.error_at(field, message))
}

/// The path of a named input as errors show it.
fn shown_path(base: &Base, file: &str) -> String {
    match base {
        Base::Dir(dir) => dir.join(file).display().to_string(),
        Base::Embedded => file.to_string(),
    }
}

fn embed(base: &Base, file: &str) -> Result<EmbeddedFile, String> {
    let text = match base {
        Base::Dir(dir) => {
            let path = dir.join(file);
            std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        }
        Base::Embedded => EMBEDDED_DATA
            .iter()
            .find(|(name, _)| *name == file)
            .map(|(_, text)| text.to_string())
            .ok_or_else(|| {
                format!(
                    "`{file}`: the embedded pipeline can only name the embedded files ({}); write the pipeline to a file to use others",
                    EMBEDDED_DATA
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?,
    };
    Ok(EmbeddedFile {
        file: file.to_string(),
        text,
    })
}

fn section_table<T: Serialize>(settings: &T) -> toml::Table {
    match toml::Value::try_from(settings).expect("settings serialise (plain data)") {
        toml::Value::Table(t) => t,
        _ => unreachable!("a settings struct serialises to a table"),
    }
}

/// Validates a settings table after a sweep value was applied.
pub(crate) fn check_section(section: &str, table: toml::Table) -> Result<(), String> {
    let value = toml::Value::Table(table);
    let describe = |e: serde_path_to_error::Error<toml::de::Error>| {
        let p = e.path().to_string();
        format!(
            "{section}{}: {}",
            if p == "." {
                String::new()
            } else {
                format!(".{p}")
            },
            e.inner().message().trim()
        )
    };
    match section {
        "wind" => serde_path_to_error::deserialize::<_, WindSettings>(value)
            .map(|_| ())
            .map_err(describe),
        "road" => serde_path_to_error::deserialize::<_, RoadSettings>(value)
            .map(|_| ())
            .map_err(describe),
        "simulation" => serde_path_to_error::deserialize::<_, SimulationSettings>(value)
            .map(|_| ())
            .map_err(describe),
        other => Err(format!("no section `{other}`")),
    }
}

/// Sets `a.b.c` in a table, creating the intermediate tables.
pub(crate) fn set_dotted(
    table: &mut toml::Table,
    path: &str,
    value: toml::Value,
) -> Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    let mut t = table;
    for (i, p) in parts.iter().enumerate() {
        if p.is_empty() {
            return Err(format!("`{path}` has an empty key"));
        }
        if i + 1 == parts.len() {
            t.insert(p.to_string(), value);
            return Ok(());
        }
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(inner) => inner,
            other => {
                return Err(format!(
                    "`{}` is a {}, not a table",
                    parts[..=i].join("."),
                    other.type_str()
                ));
            }
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn override_keys_and_values() {
        let o = Override::parse("simulation.solver=direct").unwrap();
        assert_eq!(o.keys, ["simulation", "solver"]);
        assert_eq!(o.value, toml::Value::String("direct".into()));
        let o = Override::parse("sweep.\"road.spectrum.class\"=[\"A\", \"B\"]").unwrap();
        assert_eq!(o.keys, ["sweep", "road.spectrum.class"]);
        assert!(matches!(o.value, toml::Value::Array(ref a) if a.len() == 2));
        let o = Override::parse("sweep.seed={ from = 1, to = 3, step = 1 }").unwrap();
        assert_eq!(o.keys, ["sweep", "seed"]);
        assert!(o.value.is_table());
        assert!(Override::parse("novalue").is_err());
    }
}
