//! The pipeline file (`pipelines/*.toml`, documented field by field in `pipelines/README.md`):
//! a raw serde form with `deny_unknown_fields` (errors located by `config::SourceFile`), `--set`
//! overrides applied to the TOML document before validation, then the validated [`Pipeline`].
//!
//! The `[wind]`, `[road]` and `[simulation]` tables are `simulate::{WindSettings, RoadSettings,
//! SimulationSettings}`, the same types a run's `run.toml` has, so a field path means the same
//! thing in both (`road.spectrum.class`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::SourceFile;
use crate::config::uncertainty::RawUncertainty;
use crate::pipeline::error::PipelineError;
use crate::pipeline::layout::{INPUT_LIMITS_DIR, INPUT_MODE_TARGETS, input_path};
use crate::pipeline::spec::design::{Design, RawDesign};
use crate::pipeline::spec::fields::{Fields, Override, field_error};
use crate::pipeline::spec::file_values::InputFile;
use crate::pipeline::spec::fleet::{FLEET_KEY, FleetVehicle, LANE_KEY};
use crate::pipeline::spec::inputs::limit_curve_texts;
use crate::pipeline::spec::inputs::{Base, embed, shown_path};
use crate::pipeline::spec::keys::{Axis, SEED_KEY, VEHICLE_KEY, WIND_KEY, section_table};
use crate::pipeline::spec::ladder::RawLadder;
use crate::pipeline::spec::search::RawSearch;
use crate::pipeline::spec::settings::{AnalysisSettings, BaselineSettings, OutputSettings};
use crate::pipeline::spec::sweep_axes::SweepAxes;
use crate::pipeline::spec::uncertainty::DeclaredInput;
use crate::pipeline::spec::wind_management::WindManagementPlan;
use crate::pipeline::spec::year::{INPUT_CLIMATE, INPUT_TRAFFIC, YearContext, YearError, YearPlan};
use crate::report::ReportSettings;
use crate::report::{LadderRung, ModelSpec};
use crate::simulate::{EmbeddedFile, RoadSettings, SimulationSettings, WindSettings};

/// The default pipeline (`wvbi run` without a file).
pub const QUICK_PIPELINE: &str = include_str!("../../../pipelines/quick.toml");
/// The name the embedded default is reported under.
pub const QUICK_PIPELINE_NAME: &str = "<embedded pipelines/quick.toml>";

/// The raw pipeline file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawPipeline {
    name: String,
    #[serde(default)]
    description: String,
    bridge: String,
    /// The accelerometers of every run: the bridge file's `[deck] sensors`, replaced.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sensors: Option<toml::Value>,
    /// One file, or the fleet (`crate::pipeline::spec::fleet`).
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
    #[serde(default, skip_serializing_if = "RawUncertainty::is_empty")]
    uncertainty: RawUncertainty,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    design: Option<RawDesign>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    critical_search: Option<RawSearch>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    year: Option<crate::pipeline::spec::year::RawYear>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    model: Option<ModelSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ladder: Option<RawLadder>,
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
    /// What the results stand on: every declared, calibrated or swept input
    /// ([`crate::pipeline::spec::uncertainty`]), the run folder's `inputs` table.
    pub declared_inputs: Vec<DeclaredInput>,
    /// The sampling design over the declared inputs (`[design]`), whose points are the axis
    /// `design_point`.
    pub design: Option<Design>,
    /// The root search of every configuration's critical wind (`[critical_search]`).
    pub critical_search: Option<RawSearch>,
    /// The operator's year (`[year]`): the climate, the traffic and how they meet the study.
    pub year: Option<crate::pipeline::spec::year::YearPlan>,
    /// The model the runs are (`[model]`; wvbi's defaults when it states none).
    pub model: Option<ModelSpec>,
    /// The replication ladder's rungs (`[ladder]`, rung 0 the base model; empty without it),
    /// whose runs are the axis `ladder_rung`.
    pub ladder: Vec<LadderRung>,
}

impl Pipeline {
    /// Reads a pipeline file with overrides.
    pub fn read(path: &Path, overrides: &[Override]) -> Result<Pipeline, PipelineError> {
        let src = SourceFile::read(path)?;
        Pipeline::from_source(&src, base_of(path), overrides)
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
        let mut raw = parse_raw(src, overrides)?;
        let f = Fields { src, overrides };
        check_name(&raw.name, &f)?;
        let Inputs {
            bridge,
            bridge_shown,
            vehicles,
            fleet_axis,
        } = read_inputs(&mut raw, &base, &f)?;
        let Sweep {
            wind,
            road,
            simulation,
            axes,
            thresholds,
        } = sweep(&mut raw, &bridge, &bridge_shown, &vehicles, fleet_axis, &f)?;
        let mut axes = axes;
        if let Some(m) = &raw.model {
            m.check().map_err(|(field, m)| f.at(&field, m))?;
        }
        let ladder = match &raw.ladder {
            None => Vec::new(),
            Some(l) => {
                let ctx = LadderContext {
                    sweep: &raw.sweep,
                    tables: [&wind, &road, &simulation],
                    files: &sweep_files(&bridge, &bridge_shown, &vehicles),
                    f: &f,
                };
                let (rungs, axis) =
                    ladder_axis(l, raw.model.clone().unwrap_or_default(), &axes, &ctx)?;
                axes.insert(0, axis);
                rungs
            }
        };
        let mut declared_inputs = declared_inputs(
            &raw.uncertainty,
            (&bridge, &bridge_shown),
            &vehicles,
            [&wind, &road, &simulation],
            &axes,
            &f,
        )?;
        let model = raw.model.clone().unwrap_or_default();
        let design = (raw.design.as_ref())
            .map(|d| design_axis(d, (raw.seed, &model), &mut declared_inputs, &mut axes, &f))
            .transpose()?;
        let seed_from = seed_from(raw.seed_from.as_ref(), &axes, &f)?;
        if let Some(s) = &raw.critical_search {
            crate::pipeline::spec::search::check(s).map_err(|(field, m)| f.at(&field, m))?;
        }
        check_analysis(&raw.analysis, &f)?;
        let a = &raw.analysis;
        let wind_management = a
            .wind_management
            .as_ref()
            .map(|w| {
                crate::pipeline::spec::wind_management::resolve(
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
        let mut inputs = folder_inputs(&bridge, &vehicles, limits_dir.as_deref(), &f)?;
        raw.analysis.limits_dir = Some(INPUT_LIMITS_DIR.to_string());
        if let Some(t) = &raw.analysis.modes.targets {
            let targets = crate::pipeline::spec::inputs::mode_targets(&base, t)
                .map_err(|m| f.at("analysis.modes.targets", m))?;
            inputs.push((INPUT_MODE_TARGETS.to_string(), targets.text));
            raw.analysis.modes.targets = Some(INPUT_MODE_TARGETS.to_string());
        }
        let seed = raw.seed;
        let year = year_plan(
            &mut raw,
            &base,
            &mut inputs,
            &YearContext {
                bridge: &bridge,
                vehicles: &vehicles,
                axes: &axes,
                simulation: &simulation,
                wind: &wind,
                seed,
            },
            &f,
        )?;
        let effective_toml = toml::to_string(&raw).expect("a pipeline serialises (plain data)");
        let mut analysis = raw.analysis;
        analysis.safety.zone = crate::pipeline::spec::safety::resolve(
            &analysis.safety,
            &bridge,
            &crate::pipeline::spec::safety::log_rates_hz(&simulation, &axes),
            &crate::pipeline::spec::safety::vehicle_speeds_kmh(&axes),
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
            declared_inputs,
            design,
            critical_search: raw.critical_search,
            year,
            model: raw.model,
            ladder,
        })
    }

    /// The output folder when `--out` is not given.
    pub fn default_out_dir(&self) -> PathBuf {
        match &self.output.dir {
            Some(d) => PathBuf::from(d),
            None => PathBuf::from("out").join(&self.name),
        }
    }

    /// A `[year]` from its own file (`wvbi year DIR --settings FILE`; paths relative to the
    /// file) resolved against this pipeline: errors name the file, line and field.
    pub fn year_from_file(&self, path: &Path) -> Result<YearPlan, PipelineError> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct YearDoc {
            year: crate::pipeline::spec::year::RawYear,
        }
        let src = SourceFile::read(path)?;
        let doc: YearDoc = src.parse()?;
        let ctx = YearContext {
            bridge: &self.bridge,
            vehicles: &self.vehicles,
            axes: &self.axes,
            simulation: &self.simulation,
            wind: &self.wind,
            seed: self.seed,
        };
        let at = |field: &str, m: String| PipelineError::Config(src.error_at(field, m));
        Ok(read_year(&doc.year, &base_of(path), &ctx, &at)?.0)
    }

    /// The number of runs the sweep has.
    pub fn run_count(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }
}

/// The study's inputs (`spec::uncertainty`): the files' and the pipeline's declarations.
fn declared_inputs(
    declared: &RawUncertainty,
    (bridge, bridge_shown): (&EmbeddedFile, &str),
    vehicles: &[FleetVehicle],
    [wind, road, simulation]: [&toml::Table; 3],
    axes: &[Axis],
    f: &Fields<'_>,
) -> Result<Vec<DeclaredInput>, PipelineError> {
    use crate::pipeline::spec::uncertainty::{DataFile, ResolveError, Settings, resolve};
    let bridge = DataFile {
        kind: InputFile::Bridge,
        shown: bridge_shown,
        file: &bridge.file,
        text: &bridge.text,
    };
    let vehicles: Vec<DataFile<'_>> = vehicles
        .iter()
        .map(|v| DataFile {
            kind: InputFile::Vehicle,
            shown: &v.shown,
            file: &v.file.file,
            text: &v.file.text,
        })
        .collect();
    let settings = Settings {
        tables: [("wind", wind), ("road", road), ("simulation", simulation)],
    };
    resolve(&bridge, &vehicles, &settings, &declared.inputs, axes).map_err(|e| match e {
        ResolveError::File(e) => PipelineError::Config(e),
        ResolveError::Pipeline { field, message } => f.at(&field, message),
    })
}

/// `[design]` resolved over the declared inputs, its axis put before the seed's (the other
/// axes outermost), its inputs marked swept; its measures checked against the tables.
fn design_axis(
    raw: &RawDesign,
    (pipeline_seed, model): (u64, &ModelSpec),
    declared: &mut [DeclaredInput],
    axes: &mut Vec<Axis>,
    f: &Fields<'_>,
) -> Result<Design, PipelineError> {
    let mut raw = raw.clone();
    for (i, m) in raw.measures.iter_mut().enumerate() {
        claim_measure(m, model, &format!("design.measure[{i}]"), f)?;
    }
    let design = crate::pipeline::spec::design::resolve(&raw, pipeline_seed, declared, axes)
        .map_err(|(field, m)| f.at(&field, m))?;
    let tables = crate::table::all_tables();
    for (i, m) in design.spec.measures.iter().enumerate() {
        for (name, measure) in [
            ("measure", Some(m.measure())),
            ("reference", m.reference.as_ref()),
        ] {
            if let Some(measure) = measure {
                crate::table::measure::check_measure(
                    f.src,
                    &tables,
                    &format!("design.measure[{i}].{name}"),
                    measure,
                )?;
            }
        }
    }
    for d in declared.iter_mut() {
        if design.inputs.iter().any(|i| i.key == d.key) {
            d.swept = true;
        }
    }
    let at = axes
        .iter()
        .position(|a| a.key == SEED_KEY)
        .expect("the seed axis is always there");
    axes.insert(at, design.axis());
    Ok(design)
}

/// A design measure's `claim`: the claim's measure and reference (its criterion the model's
/// where it names `model`), or the measure as given; exactly one of the two.
fn claim_measure(
    m: &mut crate::pipeline::spec::design::NamedMeasure,
    model: &ModelSpec,
    at: &str,
    f: &Fields<'_>,
) -> Result<(), PipelineError> {
    let Some(id) = &m.claim else {
        if m.measure.is_none() {
            return Err(f.at(at, "expected `measure` or `claim`".into()));
        }
        return Ok(());
    };
    if m.measure.is_some() || m.reference.is_some() {
        return Err(f.at(
            &format!("{at}.claim"),
            format!("`{id}` with a `measure` or `reference`: a claim brings its own; give one"),
        ));
    }
    let claims = crate::report::comparison::shipped_claims()?;
    let Some(c) = claims.claim.iter().find(|c| &c.id == id) else {
        let ids: Vec<&str> = claims.claim.iter().map(|c| c.id.as_str()).collect();
        return Err(f.at(
            &format!("{at}.claim"),
            format!(
                "`{id}` is not a claim of {}: expected one of {}",
                crate::report::comparison::SHIPPED_CLAIMS_PATH,
                ids.join(", ")
            ),
        ));
    };
    m.measure = Some(c.judged(&c.measure, &model.criterion));
    m.reference = c.reference.as_ref().map(|r| c.judged(r, &model.criterion));
    Ok(())
}

/// Finite and positive.
fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// The raw pipeline: the file, with the `--set` overrides applied to its document before
/// validation (an error in an overridden field names the `--set`).
fn parse_raw(src: &SourceFile, overrides: &[Override]) -> Result<RawPipeline, PipelineError> {
    if overrides.is_empty() {
        return Ok(src.parse()?);
    }
    let mut doc: toml::Table = src.parse()?;
    for o in overrides {
        o.apply(&mut doc)?;
    }
    let value = toml::Value::Table(doc);
    serde_path_to_error::deserialize(value).map_err(|e| {
        let field = e.path().to_string();
        let field = if field == "." { String::new() } else { field };
        field_error(src, overrides, &field, e.inner().message().trim())
    })
}

/// The pipeline's name: it names the default output folder.
fn check_name(name: &str, f: &Fields<'_>) -> Result<(), PipelineError> {
    if name.trim().is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(f.at(
            "name",
            format!(
                "`{name}`: expected a non-empty name of letters, digits, `_` and `-` (it names the default output folder)"
            ),
        ));
    }
    Ok(())
}

/// The bridge (with the path errors show) and the vehicles the pipeline names, read and
/// validated, and whether the vehicles are a fleet axis. The run configurations name the
/// inputs by their place in the run folder, whatever their place here, so that the folder's
/// own pipeline.toml plans the same runs: `raw.bridge` becomes that place. The pipeline's
/// `sensors` replace the bridge's `[deck] sensors` in the text every run embeds.
fn read_inputs(
    raw: &mut RawPipeline,
    base: &Base,
    f: &Fields<'_>,
) -> Result<Inputs, PipelineError> {
    let mut bridge = embed(base, &raw.bridge).map_err(|m| f.at("bridge", m))?;
    let bridge_shown = shown_path(base, &raw.bridge);
    if let Some(sensors) = &raw.sensors {
        use crate::pipeline::spec::file_values::{SensorsError, with_sensors};
        bridge.text = with_sensors(&bridge.text, &bridge_shown, sensors).map_err(|e| match e {
            SensorsError::Own { field, message } => f.at(&format!("sensors{field}"), message),
            SensorsError::Bridge(m) => f.at("sensors", m),
        })?;
    }
    bridge.file = input_path("bridge", &raw.bridge);
    raw.bridge = bridge.file.clone();
    let (entries, fleet_axis) =
        crate::pipeline::spec::fleet::entries(raw.vehicle.as_ref(), &mut raw.sweep)
            .map_err(|(keys, m)| f.at_keys(&keys, m))?;
    let mut vehicles = Vec::new();
    for e in &entries {
        let text = embed(base, &e.path)
            .map_err(|m| f.at_keys(&e.keys, m))?
            .text;
        vehicles.push(crate::pipeline::spec::fleet::load(
            &shown_path(base, &e.path),
            text,
            input_path("vehicle", &e.path),
        )?);
    }
    crate::pipeline::spec::fleet::check_distinct(&vehicles)
        .map_err(|m| f.at_keys(&entries[0].keys, m))?;
    Ok(Inputs {
        bridge,
        bridge_shown,
        vehicles,
        fleet_axis,
    })
}

/// The files a pipeline names, read.
struct Inputs {
    bridge: EmbeddedFile,
    /// The bridge's path as errors show it.
    bridge_shown: String,
    vehicles: Vec<FleetVehicle>,
    /// Whether the vehicles are a sweep axis (the fleet).
    fleet_axis: bool,
}

/// The settings tables (with every default) and the run axes, outermost first (other keys by
/// name, then seed, vehicle speed, wind speed), with the LTR thresholds.
struct Sweep {
    wind: toml::Table,
    road: toml::Table,
    simulation: toml::Table,
    axes: Vec<Axis>,
    thresholds: Vec<f64>,
}

/// The `[sweep]` axes checked against the settings, the bridge's lanes and the fleet.
fn sweep(
    raw: &mut RawPipeline,
    bridge: &EmbeddedFile,
    bridge_shown: &str,
    vehicles: &[FleetVehicle],
    fleet_axis: bool,
    f: &Fields<'_>,
) -> Result<Sweep, PipelineError> {
    let wind = section_table(&raw.wind);
    let road = section_table(&raw.road);
    let simulation = section_table(&raw.simulation);
    let SweepAxes {
        wind: wind_values,
        vehicle: vehicle_values,
        seed: seed_values,
        mut others,
        thresholds,
    } = crate::pipeline::spec::sweep_axes::parse(
        &raw.sweep,
        (raw.analysis.ltr_threshold, raw.baseline.no_wind),
        [&wind, &road, &simulation],
        &sweep_files(bridge, bridge_shown, vehicles),
        f,
    )?;
    crate::pipeline::spec::fleet::check_lanes(
        bridge,
        bridge_shown,
        &simulation,
        others
            .iter()
            .find(|a| a.key == LANE_KEY)
            .map(|a| a.values.as_slice()),
    )
    .map_err(|(keys, m)| f.at_keys(&keys, m))?;
    if fleet_axis {
        fleet_axis_into(raw, &mut others, vehicles);
    } else {
        raw.vehicle = Some(toml::Value::String(vehicles[0].file.file.clone()));
    }
    let mut axes = others;
    for (key, values) in [
        (SEED_KEY, seed_values),
        (VEHICLE_KEY, vehicle_values),
        (WIND_KEY, wind_values),
    ] {
        axes.push(Axis::new(key, values));
    }
    Ok(Sweep {
        wind,
        road,
        simulation,
        axes,
        thresholds,
    })
}

/// The files a `bridge.` or `vehicle.` sweep key reaches into.
fn sweep_files<'a>(
    bridge: &'a EmbeddedFile,
    bridge_shown: &'a str,
    vehicles: &'a [FleetVehicle],
) -> crate::pipeline::spec::sweep_axes::Files<'a> {
    crate::pipeline::spec::sweep_axes::Files {
        bridge: (bridge, bridge_shown),
        vehicles: vehicles
            .iter()
            .map(|v| (&v.file, v.shown.clone()))
            .collect(),
    }
}

/// What a ladder rung's key is checked against: the sweep's own rules.
struct LadderContext<'a> {
    sweep: &'a toml::Table,
    tables: [&'a toml::Table; 3],
    files: &'a crate::pipeline::spec::sweep_axes::Files<'a>,
    f: &'a Fields<'a>,
}

/// `[ladder]` resolved: each rung's key checked as a sweep axis of its two values would be.
fn ladder_axis(
    raw: &RawLadder,
    model: ModelSpec,
    axes: &[Axis],
    ctx: &LadderContext<'_>,
) -> Result<(Vec<LadderRung>, Axis), PipelineError> {
    let swept: Vec<&str> = axes.iter().flat_map(|a| a.keys()).collect();
    let check = |key: &str, [paper, wvbi]: [&toml::Value; 2]| {
        let mut sweep = toml::Table::new();
        for k in [WIND_KEY, VEHICLE_KEY] {
            if let Some(v) = ctx.sweep.get(k) {
                sweep.insert(k.into(), v.clone());
            }
        }
        sweep.insert(
            key.into(),
            toml::Value::Array(vec![paper.clone(), wvbi.clone()]),
        );
        let parsed = crate::pipeline::spec::sweep_axes::parse(
            &sweep,
            (1.0, false),
            ctx.tables,
            ctx.files,
            ctx.f,
        )
        .map_err(|e| e.to_string())?;
        match parsed.others.into_iter().find(|a| a.key == key) {
            Some(a) if a.values.len() == 2 => Ok([a.values[0].clone(), a.values[1].clone()]),
            _ => Err(format!(
                "not a key a rung can switch (a setting of [wind], [road], [simulation] or a bridge or vehicle file value; not `{WIND_KEY}`, `{VEHICLE_KEY}`, `{SEED_KEY}` or the LTR threshold)"
            )),
        }
    };
    crate::pipeline::spec::ladder::resolve(raw, &model, &swept, &check)
        .map_err(|(field, m)| ctx.f.at(&field, m))
}

/// The fleet as an axis (the vehicles' class labels, in the key order of the other axes), and
/// in the effective document as the sweep's list of the folder's copies.
fn fleet_axis_into(raw: &mut RawPipeline, others: &mut Vec<Axis>, vehicles: &[FleetVehicle]) {
    let at = others.partition_point(|a| a.key.as_str() < FLEET_KEY);
    others.insert(
        at,
        Axis::new(
            FLEET_KEY,
            vehicles
                .iter()
                .map(|v| toml::Value::String(v.class.clone()))
                .collect(),
        ),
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
}

/// The folder a file's relative paths are read from.
fn base_of(path: &Path) -> Base {
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from("."));
    Base::Dir(dir)
}

/// The climate and traffic files of `raw` read from `base` and resolved against the study; a
/// field of `[year]` is located by `at`, an error inside either file in that file.
fn read_year(
    raw: &crate::pipeline::spec::year::RawYear,
    base: &Base,
    ctx: &YearContext<'_>,
    at: &dyn Fn(&str, String) -> PipelineError,
) -> Result<(YearPlan, EmbeddedFile, EmbeddedFile), PipelineError> {
    let read = |file: &str, field: &str| {
        embed(base, file)
            .map(|e| EmbeddedFile {
                file: shown_path(base, file),
                text: e.text,
            })
            .map_err(|m| at(field, m))
    };
    let climate = read(&raw.climate, "year.climate")?;
    let traffic = read(&raw.traffic, "year.traffic")?;
    let plan =
        crate::pipeline::spec::year::resolve(raw, &climate, &traffic, ctx).map_err(
            |e| match e {
                YearError::Pipeline(field, m) => at(&field, m),
                YearError::File(c) => PipelineError::Config(c),
            },
        )?;
    Ok((plan, climate, traffic))
}

/// `[year]` resolved against the study (`spec::year`), its two files copied into the run
/// folder's inputs and the effective pipeline pointed at the copies.
fn year_plan(
    raw: &mut RawPipeline,
    base: &Base,
    inputs: &mut Vec<(String, String)>,
    ctx: &YearContext<'_>,
    f: &Fields<'_>,
) -> Result<Option<YearPlan>, PipelineError> {
    let Some(y) = raw.year.as_mut() else {
        return Ok(None);
    };
    let (plan, climate, traffic) = read_year(y, base, ctx, &|field, m| f.at(field, m))?;
    inputs.push((INPUT_CLIMATE.to_string(), climate.text));
    inputs.push((INPUT_TRAFFIC.to_string(), traffic.text));
    y.climate = INPUT_CLIMATE.to_string();
    y.traffic = INPUT_TRAFFIC.to_string();
    Ok(Some(plan))
}

/// Every input file the plan uses, by its path in a run folder and its text: the bridge, the
/// vehicles and the full set of limit curves the analysis compares with.
fn folder_inputs(
    bridge: &EmbeddedFile,
    vehicles: &[FleetVehicle],
    limits_dir: Option<&Path>,
    f: &Fields<'_>,
) -> Result<Vec<(String, String)>, PipelineError> {
    let mut inputs = vec![(bridge.file.clone(), bridge.text.clone())];
    inputs.extend(
        vehicles
            .iter()
            .map(|v| (v.file.file.clone(), v.file.text.clone())),
    );
    for (name, text) in limit_curve_texts(limits_dir).map_err(|m| f.at("analysis.limits_dir", m))? {
        inputs.push((format!("{INPUT_LIMITS_DIR}/{name}.csv"), text));
    }
    Ok(inputs)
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
    let max = crate::pipeline::spec::settings::MAX_MODE_COUNT;
    if !(1..=max).contains(&a.modes.count) {
        return Err(f.at(
            "analysis.modes.count",
            format!("{}: expected 1 to {max} modes", a.modes.count),
        ));
    }
    if !(a.modes.min_mac > 0.0 && a.modes.min_mac <= 1.0) {
        return Err(f.at(
            "analysis.modes.min_mac",
            format!("{}: expected a MAC in (0, 1]", a.modes.min_mac),
        ));
    }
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
