//! The pipeline file (`pipelines/*.toml`, documented field by field in `pipelines/README.md`):
//! a raw serde form with `deny_unknown_fields` (errors located by `config::SourceFile`), `--set`
//! overrides applied to the TOML document before validation, then the validated [`Pipeline`].
//!
//! The `[wind]`, `[road]` and `[simulation]` tables are `simulate::{WindSettings, RoadSettings,
//! SimulationSettings}`, the same types a run's `run.toml` has, so a field path means the same
//! thing in both (`road.spectrum.class`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::PipelineError;
use super::fleet::{FLEET_KEY, FleetVehicle, LANE_KEY};
use super::folder::{INPUT_LIMITS_DIR, input_path, limit_curve_texts};
use super::wind_management::{WindManagementPlan, WindManagementSettings};
use crate::analysis::SafetySettings;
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

/// `[baseline]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BaselineSettings {
    /// Add the no-wind runs (basic wind speed 0) for every other combination of the sweep.
    #[serde(default = "yes")]
    pub no_wind: bool,
}

impl Default for BaselineSettings {
    fn default() -> Self {
        BaselineSettings { no_wind: true }
    }
}

fn yes() -> bool {
    true
}

/// `[analysis]`: what the analyze and aggregate stages compute (the same for every run).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSettings {
    /// Fundamental vertical frequency of the deck, Hz: the vertical peak limit 0.5 sqrt(f0).
    pub vertical_f0_hz: Option<f64>,
    /// Multiples of the ISO 2631-2 base curve compared with the control-point bands (Irwin).
    #[serde(default = "one_list")]
    pub irwin_multipliers: Vec<f64>,
    /// Write the `spectra` table.
    #[serde(default = "yes")]
    pub spectra: bool,
    /// Highest frequency in `spectra`, Hz.
    #[serde(default = "default_spectrum_max_hz")]
    pub spectrum_max_hz: f64,
    /// Welch segment length, s.
    #[serde(default = "default_welch_segment_s")]
    pub welch_segment_s: f64,
    /// Third-octave bands analysed, [from, to] Hz.
    #[serde(default = "default_band_range_hz")]
    pub band_range_hz: [f64; 2],
    /// A folder of limit curves (`<name>.csv`) replacing the embedded ones, relative to the
    /// pipeline file.
    pub limits_dir: Option<String>,
    /// Decimate signals logged faster than this, Hz, before the metrics.
    pub max_rate_hz: Option<f64>,
    /// The LTR threshold of the critical wind curve (paper: 1.0, the verge of overturning).
    #[serde(default = "one")]
    pub ltr_threshold: f64,
    /// The low quantile of the critical wind speed over seeds (0.05: the 5 % quantile).
    #[serde(default = "default_quantile")]
    pub critical_quantile: f64,
    /// `[analysis.safety]`: the stated overturning criterion (defaults and sources in
    /// `data/safety/criterion.toml`); after validation its zone is a range of x.
    #[serde(default)]
    pub safety: SafetySettings,
    /// `[analysis.wind_management]`: the wind management plan (`super::wind_management`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind_management: Option<WindManagementSettings>,
}

fn one() -> f64 {
    1.0
}
fn one_list() -> Vec<f64> {
    vec![1.0]
}
fn default_spectrum_max_hz() -> f64 {
    30.0
}
fn default_welch_segment_s() -> f64 {
    4.0
}
fn default_band_range_hz() -> [f64; 2] {
    [0.5, 80.0]
}
fn default_quantile() -> f64 {
    0.05
}

impl Default for AnalysisSettings {
    fn default() -> Self {
        AnalysisSettings {
            vertical_f0_hz: None,
            irwin_multipliers: one_list(),
            spectra: true,
            spectrum_max_hz: default_spectrum_max_hz(),
            welch_segment_s: default_welch_segment_s(),
            band_range_hz: default_band_range_hz(),
            limits_dir: None,
            max_rate_hz: None,
            ltr_threshold: one(),
            critical_quantile: default_quantile(),
            safety: SafetySettings::default(),
            wind_management: None,
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// The output folder when `--out` is not given, relative to the current directory
    /// (default `out/<name>`).
    pub dir: Option<String>,
    /// Which run logs stay in `DIR/logs/` once their run is analysed (default all).
    #[serde(default)]
    pub keep_logs: KeepLogs,
}

/// `[output] keep_logs`: the log retention of a sweep. A run is reproducible from its
/// configuration (`plan.json`, the log's `run.toml`), so a dropped log can be simulated again.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum KeepLogs {
    /// Keep every log.
    #[default]
    All,
    /// Keep the logs of runs that are not `ok` (failed or partial), for a post-mortem.
    Failed,
    /// Keep none: the tables are the result; a log is simulated again when it is needed.
    None,
}

impl KeepLogs {
    /// Whether the log of a run with this `runs` status is kept.
    pub fn keeps(self, status: &str) -> bool {
        match self {
            KeepLogs::All => true,
            KeepLogs::Failed => status != "ok",
            KeepLogs::None => false,
        }
    }
}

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
        let at = |field: &str, message: String| field_error(src, overrides, field, &message);
        let at_keys = |keys: &[&str], message: String| {
            let field = keys.join(".");
            if overrides.iter().any(|o| o.covers(&field)) {
                return field_error(src, overrides, &field, &message);
            }
            PipelineError::Config(ConfigError::Field {
                path: src.path.clone(),
                location: src.locate_keys(keys),
                field: if keys.len() > 1 {
                    format!("{}.\"{}\"", keys[0], keys[1..].join("\".\""))
                } else {
                    field
                },
                message,
            })
        };
        if raw.name.trim().is_empty()
            || !raw
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(at(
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
        let mut bridge = embed(&base, &raw.bridge).map_err(|m| at("bridge", m))?;
        let bridge_shown = shown_path(&base, &raw.bridge);
        bridge.file = input_path("bridge", &raw.bridge);
        raw.bridge = bridge.file.clone();
        let (entries, fleet_axis) = super::fleet::entries(raw.vehicle.as_ref(), &mut raw.sweep)
            .map_err(|(keys, m)| at_keys(&keys, m))?;
        let mut vehicles = Vec::new();
        for e in &entries {
            let text = embed(&base, &e.path).map_err(|m| at_keys(&e.keys, m))?.text;
            vehicles.push(super::fleet::load(
                &shown_path(&base, &e.path),
                text,
                input_path("vehicle", &e.path),
            )?);
        }
        super::fleet::check_distinct(&vehicles).map_err(|m| at_keys(&entries[0].keys, m))?;
        let wind = section_table(&raw.wind);
        let road = section_table(&raw.road);
        let simulation = section_table(&raw.simulation);

        // The axes.
        let mut special: BTreeMap<&str, Vec<toml::Value>> = BTreeMap::new();
        let mut others: Vec<Axis> = Vec::new();
        let mut thresholds = vec![raw.analysis.ltr_threshold];
        for (key, value) in &raw.sweep {
            let keys = ["sweep", key.as_str()];
            let values = axis_values(value).map_err(|m| at_keys(&keys, m))?;
            if values.is_empty() {
                return Err(at_keys(&keys, "the axis has no values".into()));
            }
            match key.as_str() {
                WIND_KEY | VEHICLE_KEY => {
                    let mut floats = Vec::new();
                    for v in &values {
                        let x = number(v).ok_or_else(|| {
                            at_keys(&keys, format!("value {v}: expected a number"))
                        })?;
                        let ok = if key == WIND_KEY { x >= 0.0 } else { x > 0.0 };
                        if !x.is_finite() || !ok {
                            return Err(at_keys(
                                &keys,
                                format!(
                                    "value {x}: expected a finite speed {}",
                                    if key == WIND_KEY { ">= 0" } else { "> 0" }
                                ),
                            ));
                        }
                        floats.push(toml::Value::Float(x));
                    }
                    special.insert(
                        if key == WIND_KEY {
                            WIND_KEY
                        } else {
                            VEHICLE_KEY
                        },
                        floats,
                    );
                }
                SEED_KEY => {
                    for v in &values {
                        if !matches!(v, toml::Value::Integer(i) if *i >= 0) {
                            return Err(at_keys(
                                &keys,
                                format!("value {v}: expected a non-negative integer"),
                            ));
                        }
                    }
                    special.insert(SEED_KEY, values);
                }
                THRESHOLD_KEY => {
                    thresholds.clear();
                    for v in &values {
                        match number(v) {
                            Some(x) if x.is_finite() && x > 0.0 => thresholds.push(x),
                            _ => {
                                return Err(at_keys(
                                    &keys,
                                    format!("value {v}: expected a positive LTR threshold"),
                                ));
                            }
                        }
                    }
                }
                _ => {
                    let (section, rest) = key.split_once('.').unwrap_or((key.as_str(), ""));
                    let table = match section {
                        "wind" => &wind,
                        "road" => &road,
                        "simulation" => &simulation,
                        "analysis" => {
                            return Err(at_keys(
                                &keys,
                                "analysis settings apply to every run; only `analysis.ltr_threshold` can be swept (it multiplies the critical wind curve, not the runs)".into(),
                            ));
                        }
                        _ => {
                            return Err(at_keys(
                                &keys,
                                format!(
                                    "unknown sweep key `{key}`: expected `{WIND_KEY}`, `{VEHICLE_KEY}`, `{SEED_KEY}`, `{THRESHOLD_KEY}`, `{FLEET_KEY}` (the fleet) or a dotted path into [wind], [road] or [simulation] (e.g. `road.spectrum.class`)"
                                ),
                            ));
                        }
                    };
                    if rest.is_empty() {
                        return Err(at_keys(
                            &keys,
                            format!("`{key}` is a whole table: sweep one of its fields"),
                        ));
                    }
                    // Every value must make a valid table.
                    for v in &values {
                        let mut t = table.clone();
                        set_dotted(&mut t, rest, v.clone())
                            .and_then(|()| check_section(section, t))
                            .map_err(|m| at_keys(&keys, format!("value {v}: {m}")))?;
                    }
                    others.push(Axis {
                        key: key.clone(),
                        values,
                    });
                }
            }
        }
        for required in [WIND_KEY, VEHICLE_KEY] {
            if !special.contains_key(required) {
                return Err(at(
                    "sweep",
                    format!("the sweep needs a `{required}` axis (a list or {{ from, to, step }})"),
                ));
            }
        }
        let mut wind_values = special.remove(WIND_KEY).expect("checked");
        if raw.baseline.no_wind && !wind_values.iter().any(|v| number(v) == Some(0.0)) {
            wind_values.insert(0, toml::Value::Float(0.0));
        }
        check_unique(&wind_values).map_err(|m| at_keys(&["sweep", WIND_KEY], m))?;
        let vehicle_values = special.remove(VEHICLE_KEY).expect("checked");
        check_unique(&vehicle_values).map_err(|m| at_keys(&["sweep", VEHICLE_KEY], m))?;
        let seed_values = special
            .remove(SEED_KEY)
            .unwrap_or_else(|| vec![toml::Value::Integer(0)]);
        check_unique(&seed_values).map_err(|m| at_keys(&["sweep", SEED_KEY], m))?;
        for a in &others {
            check_unique(&a.values).map_err(|m| at_keys(&["sweep", &a.key], m))?;
        }
        super::fleet::check_lanes(
            &bridge,
            &bridge_shown,
            &simulation,
            others
                .iter()
                .find(|a| a.key == LANE_KEY)
                .map(|a| a.values.as_slice()),
        )
        .map_err(|(keys, m)| at_keys(&keys, m))?;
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

        let seed_from = match &raw.seed_from {
            None => vec![SEED_KEY.to_string()],
            Some(toml::Value::String(s)) if s == "all" => {
                axes.iter().map(|a| a.key.clone()).collect()
            }
            Some(toml::Value::Array(list)) => {
                let mut keys = Vec::new();
                for v in list {
                    let Some(k) = v.as_str().filter(|k| axes.iter().any(|a| a.key == *k)) else {
                        return Err(at(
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
                return Err(at(
                    "seed_from",
                    format!("{v}: expected \"all\" or a list of sweep keys"),
                ));
            }
        };

        let a = &raw.analysis;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if let Some(f0) = a.vertical_f0_hz
            && !positive(f0)
        {
            return Err(at(
                "analysis.vertical_f0_hz",
                format!("{f0}: expected a positive frequency"),
            ));
        }
        if let Some(r) = a.max_rate_hz
            && !positive(r)
        {
            return Err(at(
                "analysis.max_rate_hz",
                format!("{r}: expected a positive rate"),
            ));
        }
        if a.irwin_multipliers.is_empty() || !a.irwin_multipliers.iter().all(|m| positive(*m)) {
            return Err(at(
                "analysis.irwin_multipliers",
                "expected a non-empty list of positive multipliers".into(),
            ));
        }
        if !(positive(a.spectrum_max_hz) && positive(a.welch_segment_s)) {
            return Err(at(
                "analysis",
                "spectrum_max_hz and welch_segment_s must be positive".into(),
            ));
        }
        let [lo, hi] = a.band_range_hz;
        if !(positive(lo) && hi.is_finite() && hi > lo) {
            return Err(at(
                "analysis.band_range_hz",
                format!("[{lo}, {hi}]: expected 0 < from < to"),
            ));
        }
        if !positive(a.ltr_threshold) {
            return Err(at(
                "analysis.ltr_threshold",
                format!("{}: expected a positive threshold", a.ltr_threshold),
            ));
        }
        if !(a.critical_quantile > 0.0 && a.critical_quantile < 1.0) {
            return Err(at(
                "analysis.critical_quantile",
                format!("{}: expected a level in (0, 1)", a.critical_quantile),
            ));
        }
        a.safety.check().map_err(|(field, m)| at(field, m))?;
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
            .map_err(|(field, m)| at(&field, m))?;
        let limits_dir = a.limits_dir.as_ref().map(|d| match &base {
            Base::Dir(dir) => dir.join(d),
            Base::Embedded => PathBuf::from(d),
        });
        for f in &raw.report.formats {
            if f != "png" && f != "svg" {
                return Err(at(
                    "report.formats",
                    format!("`{f}`: expected `png` or `svg`"),
                ));
            }
        }
        if !positive(raw.report.vehicle_speed_kmh) {
            return Err(at(
                "report.vehicle_speed_kmh",
                "expected a positive speed".into(),
            ));
        }
        let mut inputs = vec![(bridge.file.clone(), bridge.text.clone())];
        inputs.extend(
            vehicles
                .iter()
                .map(|v| (v.file.file.clone(), v.file.text.clone())),
        );
        for (name, text) in
            limit_curve_texts(limits_dir.as_deref()).map_err(|m| at("analysis.limits_dir", m))?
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
        .map_err(|(field, m)| at(field, m))?;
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

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Rounds a generated range value to 1e-9 so that `0.1 * 3` reads `0.3`.
fn tidy(x: f64) -> f64 {
    let r = (x * 1e9).round() / 1e9;
    if r == 0.0 { 0.0 } else { r }
}

/// An axis: a list, or `{ from, to, step }` (inclusive; integers when all three are).
fn axis_values(value: &toml::Value) -> Result<Vec<toml::Value>, String> {
    match value {
        toml::Value::Array(list) => Ok(list.clone()),
        toml::Value::Table(t) => {
            for k in t.keys() {
                if !["from", "to", "step"].contains(&k.as_str()) {
                    return Err(format!(
                        "unknown range field `{k}`: expected `from`, `to`, `step`"
                    ));
                }
            }
            let get = |k: &str| {
                t.get(k)
                    .ok_or_else(|| format!("a range needs `{k}`"))
                    .and_then(|v| {
                        number(v).ok_or_else(|| format!("`{k}` = {v}: expected a number"))
                    })
            };
            let (from, to, step) = (get("from")?, get("to")?, get("step")?);
            if !(from.is_finite() && to.is_finite() && step.is_finite() && step > 0.0 && to >= from)
            {
                return Err(format!(
                    "range from {from} to {to} step {step}: expected finite numbers, step > 0, to >= from"
                ));
            }
            let n = ((to - from) / step + 1e-9).floor() as usize;
            if n > 1_000_000 {
                return Err(format!(
                    "range from {from} to {to} step {step}: {n} values is too many"
                ));
            }
            let integers = ["from", "to", "step"]
                .iter()
                .all(|k| matches!(t.get(*k), Some(toml::Value::Integer(_))));
            Ok((0..=n)
                .map(|i| {
                    let x = from + i as f64 * step;
                    if integers {
                        toml::Value::Integer(x.round() as i64)
                    } else {
                        toml::Value::Float(tidy(x))
                    }
                })
                .collect())
        }
        v => Err(format!(
            "{v}: expected a list of values or a range {{ from, to, step }}"
        )),
    }
}

fn check_unique(values: &[toml::Value]) -> Result<(), String> {
    for (i, v) in values.iter().enumerate() {
        if values[..i].iter().any(|w| same_value(v, w)) {
            return Err(format!("value {v} appears twice"));
        }
    }
    Ok(())
}

fn same_value(a: &toml::Value, b: &toml::Value) -> bool {
    match (number(a), number(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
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

    #[test]
    fn ranges_are_inclusive_and_tidy() {
        let v =
            axis_values(
                &toml::from_str::<toml::Table>("r = { from = 0.1, to = 0.3, step = 0.1 }").unwrap()
                    ["r"],
            )
            .unwrap();
        assert_eq!(
            v,
            vec![
                toml::Value::Float(0.1),
                toml::Value::Float(0.2),
                toml::Value::Float(0.3)
            ]
        );
        let v =
            axis_values(
                &toml::from_str::<toml::Table>("r = { from = 5.0, to = 30.0, step = 0.5 }")
                    .unwrap()["r"],
            )
            .unwrap();
        assert_eq!(v.len(), 51);
        let v = axis_values(
            &toml::from_str::<toml::Table>("r = { from = 60, to = 120, step = 10 }").unwrap()["r"],
        )
        .unwrap();
        assert_eq!(v.len(), 7);
        assert_eq!(v[6], toml::Value::Integer(120));
    }
}
