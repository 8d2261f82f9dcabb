//! `[year]`: the operator's year (issue 29): a site's wind climate and traffic turned into hours
//! of restriction and expected overturnings a year at aggregate (`tables::year`), from the
//! study's fragility curves and, with a wind management plan, its restriction lines. Checked
//! here against the sweep and the fleet; `plan.json` keeps the resolved [`YearPlan`] (the climate
//! and traffic tables themselves, the bridge's lanes, the fleet's classes).

use serde::{Deserialize, Serialize};

use crate::climate::{ClimateFile, RawClimate, Traffic, TrafficFile};
use crate::pipeline::spec::fleet::FleetVehicle;
use crate::pipeline::spec::keys::{Axis, VEHICLE_KEY};
use crate::simulate::EmbeddedFile;

/// The folder's copies of the two files.
pub const INPUT_CLIMATE: &str = "inputs/climate.toml";
/// The folder's copy of the traffic file.
pub const INPUT_TRAFFIC: &str = "inputs/traffic.toml";

/// How a sector's wind is carried to the simulated skews.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SkewRule {
    /// The fragility of the simulated skew nearest to the sector's angle to the deck, after the
    /// deck's mirror symmetries (a wind from the +y side is the mirror of one from -y on the
    /// mirrored lane; a wind with a head component the mirror of one with a tail component in
    /// the other direction of travel); ties go to the skew nearer the normal.
    #[default]
    NearestSimulated,
    /// The screening rule: the normal wind's fragility at the deck-normal component U |sin|
    /// (reference/wind-climate.md section 5: unconservative for oblique head winds).
    NormalComponent,
}

impl SkewRule {
    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            SkewRule::NearestSimulated => "nearest_simulated",
            SkewRule::NormalComponent => "normal_component",
        }
    }
}

/// `[year]` as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawYear {
    /// The climate file (`[climate]`), relative to the pipeline file.
    pub climate: String,
    /// The traffic file (`[traffic]`), relative to the pipeline file.
    pub traffic: String,
    /// The bearing of the bridge's +x axis, degrees clockwise from north.
    pub bridge_axis_azimuth_deg: f64,
    /// The skew rule.
    #[serde(default)]
    pub skew_rule: SkewRule,
    /// Draws of the fragility and climate parameters for the 95 % intervals (0: none).
    #[serde(default = "default_draws")]
    pub interval_draws: usize,
}

fn default_draws() -> usize {
    DEFAULT_INTERVAL_DRAWS
}

/// The default number of draws for the intervals.
pub const DEFAULT_INTERVAL_DRAWS: usize = 200;
/// The most draws.
pub const MAX_INTERVAL_DRAWS: usize = 10_000;

/// A lane of the bridge: its name and offset from the axis (+y), m.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct LanePlan {
    /// `simulation.lane`.
    pub name: String,
    /// Offset, m.
    pub offset_m: f64,
}

/// The resolved year, as `plan.json` keeps it.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct YearPlan {
    /// The climate as written (validated).
    pub climate: RawClimate,
    /// The traffic (validated).
    pub traffic: Traffic,
    /// The bearing of the bridge's +x axis, degrees.
    pub bridge_axis_azimuth_deg: f64,
    /// The skew rule.
    pub skew_rule: SkewRule,
    /// Draws for the intervals.
    pub interval_draws: usize,
    /// The seed of the draws (the pipeline's).
    pub seed: u64,
    /// The bridge's lanes.
    pub lanes: Vec<LanePlan>,
    /// The fleet's class labels.
    pub classes: Vec<String>,
    /// `simulation.lane` and `simulation.direction` where the sweep does not vary them.
    pub lane: String,
    /// See `lane`.
    pub direction: String,
    /// `wind.direction_deg` where the sweep does not vary it.
    pub skew_deg: f64,
}

/// What the year is checked against.
pub struct YearContext<'a> {
    /// The bridge file.
    pub bridge: &'a EmbeddedFile,
    /// The fleet.
    pub vehicles: &'a [FleetVehicle],
    /// The sweep's axes.
    pub axes: &'a [Axis],
    /// `[simulation]` with its defaults.
    pub simulation: &'a toml::Table,
    /// `[wind]` with its defaults.
    pub wind: &'a toml::Table,
    /// The pipeline's seed.
    pub seed: u64,
}

/// Parses and checks the two files (errors name the file, line and field) and the year against
/// the study: every traffic class in the fleet, every lane and direction simulated, every speed
/// a swept vehicle speed.
pub fn resolve(
    raw: &RawYear,
    climate: &EmbeddedFile,
    traffic: &EmbeddedFile,
    ctx: &YearContext<'_>,
) -> Result<YearPlan, YearError> {
    let at = |f: &str, m: String| YearError::Pipeline(format!("year.{f}"), m);
    if !(raw.bridge_axis_azimuth_deg.is_finite()
        && (0.0..360.0).contains(&raw.bridge_axis_azimuth_deg))
    {
        return Err(at(
            "bridge_axis_azimuth_deg",
            format!(
                "{}: expected a bearing in [0, 360) degrees clockwise from north",
                raw.bridge_axis_azimuth_deg
            ),
        ));
    }
    if raw.interval_draws > MAX_INTERVAL_DRAWS || raw.interval_draws == 1 {
        return Err(at(
            "interval_draws",
            format!(
                "{}: expected 0 (no intervals) or 2 to {MAX_INTERVAL_DRAWS}",
                raw.interval_draws
            ),
        ));
    }
    let csrc = climate.source();
    let cf: ClimateFile = csrc.parse().map_err(YearError::File)?;
    cf.climate
        .validate("climate")
        .map_err(|(f, m)| YearError::File(csrc.error_at(f, m)))?;
    let tsrc = traffic.source();
    let tf: TrafficFile = tsrc.parse().map_err(YearError::File)?;
    let file_error = |f: String, m: String| YearError::File(tsrc.error_at(f, m));
    tf.traffic
        .validate("traffic")
        .map_err(|(f, m)| file_error(f, m))?;
    let bridge = crate::model::Bridge::from_source(&ctx.bridge.source())
        .map_err(|e| YearError::Pipeline("bridge".into(), e.to_string()))?;
    let lanes: Vec<LanePlan> = (bridge.deck.iter().flat_map(|d| &d.lanes))
        .map(|l| LanePlan {
            name: l.name.clone(),
            offset_m: l.offset_m,
        })
        .collect();
    let classes: Vec<String> = ctx.vehicles.iter().map(|v| v.class.clone()).collect();
    let axis_texts = |key: &str| -> Option<Vec<String>> {
        ctx.axes.iter().find(|a| a.key == key).map(|a| {
            a.values
                .iter()
                .map(|v| v.as_str().map(str::to_string).unwrap_or(v.to_string()))
                .collect()
        })
    };
    let setting = |t: &toml::Table, k: &str, d: &str| {
        t.get(k).and_then(|v| v.as_str()).unwrap_or(d).to_string()
    };
    let lane = setting(ctx.simulation, "lane", "lane1");
    let direction = setting(ctx.simulation, "direction", "eastbound");
    let lanes_run = axis_texts("simulation.lane").unwrap_or_else(|| vec![lane.clone()]);
    let directions_run =
        axis_texts("simulation.direction").unwrap_or_else(|| vec![direction.clone()]);
    let speeds: Vec<f64> = (ctx.axes.iter())
        .find(|a| a.key == VEHICLE_KEY)
        .map(|a| a.values.iter().filter_map(toml::Value::as_float).collect())
        .unwrap_or_default();
    for (i, c) in tf.traffic.classes.iter().enumerate() {
        let cf = format!("traffic.classes[{i}]");
        if !classes.contains(&c.class) {
            return Err(file_error(
                format!("{cf}.class"),
                format!(
                    "\"{}\": the study's fleet has no such class (it has {classes:?})",
                    c.class
                ),
            ));
        }
        for (j, s) in c.split.iter().enumerate() {
            if !lanes_run.contains(&s.lane) {
                return Err(file_error(
                    format!("{cf}.split[{j}].lane"),
                    format!("\"{}\": the study runs the lanes {lanes_run:?}", s.lane),
                ));
            }
            if !directions_run.contains(&s.direction) {
                return Err(file_error(
                    format!("{cf}.split[{j}].direction"),
                    format!(
                        "\"{}\": the study runs the directions {directions_run:?}",
                        s.direction
                    ),
                ));
            }
        }
        for (j, s) in c.speeds.iter().enumerate() {
            if !speeds.contains(&s.speed_kmh) {
                return Err(file_error(
                    format!("{cf}.speeds[{j}].speed_kmh"),
                    format!(
                        "{} km/h: not a swept vehicle speed ({speeds:?}): the year uses the \
                         fragility curve of that speed",
                        s.speed_kmh
                    ),
                ));
            }
        }
    }
    let skew_deg = ctx
        .wind
        .get("direction_deg")
        .and_then(toml::Value::as_float)
        .unwrap_or(crate::simulate::run_config::NORMAL_WIND_DIRECTION_DEG);
    Ok(YearPlan {
        climate: cf.climate,
        traffic: tf.traffic,
        bridge_axis_azimuth_deg: raw.bridge_axis_azimuth_deg,
        skew_rule: raw.skew_rule,
        interval_draws: raw.interval_draws,
        seed: ctx.seed,
        lanes,
        classes,
        lane,
        direction,
        skew_deg,
    })
}

/// Why a `[year]` cannot be used: a field of the pipeline, or a located error in one of its two
/// files.
#[derive(Debug)]
pub enum YearError {
    /// A field of `[year]` (or the bridge): (field, message).
    Pipeline(String, String),
    /// An error in the climate or traffic file.
    File(crate::config::ConfigError),
}
