//! The wind management plan (issue 13 parts 5 and 6): `[analysis.wind_management]`, checked at
//! planning, and its tables, built by the aggregate stage from the same run outcomes as the
//! probability tables (the stated criterion; a run that overturns at the start counts as
//! overturning) and from the comfort and third-octave tables:
//!
//! - `wind_management_points`: per (group, vehicle speed, U_b) the anemometer's reading, the
//!   observed fraction overturning (Wilson interval) and the fitted probability, the driver's
//!   mean total seat value sqrt(a_wy^2 + a_wz^2) (ISO 2631-1 8.2.3 on the seat surface, k = 1;
//!   the longitudinal axis is not simulated) and its Annex C class, and the deck's mean worst
//!   ratio of a control point's third-octave rms to Irwin's curve (the `third_octave` rows of
//!   the chosen multiplier). Comfort means leave out the runs that reach the LTR threshold (the
//!   seat of an overturning truck is not a comfort value) and the runs without comfort rows
//!   (failed runs: "no comfort value", never an error).
//! - `wind_management`: per (group, vehicle speed) the U_b at which the fragility curve reaches
//!   `probability`, its 95 % interval by the delta method on ln U_b (`Fragility::wind_interval_at`),
//!   both converted to the anemometer's reading (`excitation::anemometer`); without a finite
//!   fit, the observed bracket. The anemometer winds at which the driver's comfort reaches the
//!   class of `driver_comfort_rank` and the deck's ratio to Irwin's curve reaches 1 (linear
//!   between the simulated winds, the no-wind baseline included).
//! - `wind_restrictions`: the lines an operator publishes (`crate::pipeline::tables::restriction`).
//!
//! This file holds the settings and their resolution at planning; `tables.rs` builds the
//! tables at aggregate.

use serde::{Deserialize, Serialize};

use crate::excitation::anemometer::{Anemometer, RawAnemometer, Site, Statistic};
use crate::excitation::{MeanWind, TerrainCategory, Turbulence};
use crate::pipeline::spec::fleet::FleetVehicle;
use crate::pipeline::spec::keys::{Axis, VEHICLE_KEY, WIND_KEY};
use crate::simulate::EmbeddedFile;

/// The criteria a restriction can come from (`limits_from`).
pub const LIMIT_SOURCES: [&str; 2] = ["safety", "driver_comfort"];

/// `[analysis.wind_management]`: the plan's settings (pipelines/README.md).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WindManagementSettings {
    /// The probability of overturning at which a speed limit ends, in (0, 1).
    #[serde(default = "default_probability")]
    pub probability: f64,
    /// The speed limits the operator may impose, km/h: swept vehicle speeds (empty: every one).
    #[serde(default)]
    pub speed_limits_kmh: Vec<f64>,
    /// Thresholds are rounded down to a multiple of this, m/s.
    #[serde(default = "default_rounding_mps")]
    pub rounding_mps: f64,
    /// Classes that share their lines (the worst member governs); a class in no group is a
    /// group of its own.
    #[serde(default)]
    pub groups: Vec<ClassGroup>,
    /// What ends a speed limit: `safety` and/or `driver_comfort`.
    #[serde(default = "default_limits_from")]
    pub limits_from: Vec<String>,
    /// The ISO 2631-1 Annex C rank (1-5) whose lower bound is the driver's comfort limit.
    #[serde(default = "default_driver_rank")]
    pub driver_comfort_rank: u8,
    /// The Irwin multiplier of the pedestrian comfort curve (one of `analysis.irwin_multipliers`;
    /// default the first).
    pub irwin_multiplier: Option<f64>,
    /// The bridge's anemometer: where it stands and what it reports.
    pub anemometer: RawAnemometer,
}

/// A group of classes with one set of lines.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClassGroup {
    /// The name the lines use ("high-sided vehicles").
    pub name: String,
    /// Class labels of the fleet.
    pub classes: Vec<String>,
}

fn default_probability() -> f64 {
    0.01
}
fn default_rounding_mps() -> f64 {
    1.0
}
fn default_limits_from() -> Vec<String> {
    LIMIT_SOURCES.iter().map(|s| s.to_string()).collect()
}
fn default_driver_rank() -> u8 {
    3
}

/// What `plan.json` keeps of the plan besides its settings: the validated anemometer and the
/// one wind profile it converts with.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct WindManagementPlan {
    /// Position along the bridge, m.
    pub anemometer_x_m: f64,
    /// Position across, m.
    pub anemometer_y_m: f64,
    /// Height above the ground, m.
    pub anemometer_height_m: f64,
    /// What it reports.
    pub statistic: StatisticPlan,
    /// `wind.terrain`.
    pub terrain: String,
    /// `wind.orography`.
    pub orography: f64,
    /// `wind.turbulence`.
    pub turbulence: Turbulence,
    /// The speed limits, km/h, descending.
    pub speed_limits_kmh: Vec<f64>,
    /// The Irwin multiplier of the pedestrian curve.
    pub irwin_multiplier: f64,
    /// The fleet's class labels, in order.
    pub classes: Vec<String>,
}

/// [`Statistic`] as `plan.json` writes it.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum StatisticPlan {
    /// The 10-minute mean.
    Mean10min,
    /// EN 1991-1-4's peak velocity.
    PeakEn1991,
    /// A gust of this duration, s.
    Gust(f64),
}

impl StatisticPlan {
    fn of(s: Statistic) -> StatisticPlan {
        match s {
            Statistic::Mean10Min => StatisticPlan::Mean10min,
            Statistic::PeakEn1991 => StatisticPlan::PeakEn1991,
            Statistic::Gust { duration_s } => StatisticPlan::Gust(duration_s),
        }
    }

    fn statistic(self) -> Statistic {
        match self {
            StatisticPlan::Mean10min => Statistic::Mean10Min,
            StatisticPlan::PeakEn1991 => Statistic::PeakEn1991,
            StatisticPlan::Gust(duration_s) => Statistic::Gust { duration_s },
        }
    }

    /// The `anemometer_statistic` column: `mean_10min`, `peak_en1991`, `gust_3s`.
    pub fn name(self) -> String {
        match self {
            StatisticPlan::Mean10min => "mean_10min".into(),
            StatisticPlan::PeakEn1991 => "peak_en1991".into(),
            StatisticPlan::Gust(d) => format!("gust_{d}s"),
        }
    }

    /// For captions: "10-minute mean".
    pub fn describe(self) -> String {
        match self {
            StatisticPlan::Mean10min => "10-minute mean".into(),
            StatisticPlan::PeakEn1991 => "EN 1991-1-4 peak (about a 3 s gust)".into(),
            StatisticPlan::Gust(d) => format!("{d} s gust"),
        }
    }
}

/// The `[wind]` fields the conversion needs one value of.
const PROFILE_KEYS: [&str; 3] = ["wind.terrain", "wind.orography", "wind.turbulence"];

/// An error at a field of the pipeline: (field path, message).
pub(crate) type FieldError = (String, String);

fn field(name: &str) -> String {
    format!("analysis.wind_management.{name}")
}

fn list(values: &[String]) -> String {
    values
        .iter()
        .map(|v| format!("`{v}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Checks the settings against the sweep, the fleet, the bridge's site and the wind settings;
/// the plan `plan.json` keeps.
pub(crate) fn resolve(
    s: &WindManagementSettings,
    bridge: &EmbeddedFile,
    axes: &[Axis],
    vehicles: &[FleetVehicle],
    wind: &toml::Table,
    irwin_multipliers: &[f64],
) -> Result<WindManagementPlan, FieldError> {
    if !(s.probability > 0.0 && s.probability < 1.0) {
        return Err((
            field("probability"),
            format!("{}: expected a probability in (0, 1)", s.probability),
        ));
    }
    if !(s.rounding_mps.is_finite() && s.rounding_mps > 0.0) {
        return Err((
            field("rounding_mps"),
            format!("{}: expected a positive step, m/s", s.rounding_mps),
        ));
    }
    let swept: Vec<f64> = axes
        .iter()
        .find(|a| a.key == VEHICLE_KEY)
        .map(|a| a.values.iter().filter_map(toml::Value::as_float).collect())
        .unwrap_or_default();
    let mut limits = if s.speed_limits_kmh.is_empty() {
        swept.clone()
    } else {
        s.speed_limits_kmh.clone()
    };
    for v in &limits {
        if !swept.contains(v) {
            return Err((
                field("speed_limits_kmh"),
                format!(
                    "{v} km/h is not a swept vehicle speed: expected one of {}",
                    swept
                        .iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    limits.sort_by(|a, b| b.total_cmp(a));
    limits.dedup();
    let classes: Vec<String> = vehicles.iter().map(|v| v.class.clone()).collect();
    let mut grouped: Vec<&str> = Vec::new();
    for (i, g) in s.groups.iter().enumerate() {
        if g.name.trim().is_empty() || g.classes.is_empty() {
            return Err((
                field(&format!("groups[{i}]")),
                "expected a `name` and at least one class".into(),
            ));
        }
        for c in &g.classes {
            if !classes.contains(c) {
                return Err((
                    field(&format!("groups[{i}].classes")),
                    format!(
                        "class `{c}` of group `{}` is not a class of the fleet: expected one of {}",
                        g.name,
                        list(&classes)
                    ),
                ));
            }
            if grouped.contains(&c.as_str()) {
                return Err((
                    field(&format!("groups[{i}].classes")),
                    format!("class `{c}` is in two groups: give each class one group"),
                ));
            }
            grouped.push(c);
        }
    }
    for l in &s.limits_from {
        if !LIMIT_SOURCES.contains(&l.as_str()) {
            return Err((
                field("limits_from"),
                format!("`{l}`: expected `safety` and/or `driver_comfort`"),
            ));
        }
    }
    if !(1..=5).contains(&s.driver_comfort_rank) {
        return Err((
            field("driver_comfort_rank"),
            format!(
                "{}: expected an ISO 2631-1 Annex C rank from 1 (a little uncomfortable) to 5 (extremely uncomfortable)",
                s.driver_comfort_rank
            ),
        ));
    }
    let irwin_multiplier = s.irwin_multiplier.unwrap_or(irwin_multipliers[0]);
    if !irwin_multipliers.contains(&irwin_multiplier) {
        return Err((
            field("irwin_multiplier"),
            format!(
                "{irwin_multiplier}: not one of `analysis.irwin_multipliers` ({:?}), whose curves the analysis compares with",
                irwin_multipliers
            ),
        ));
    }
    if let Some(a) = axes.iter().find(|a| {
        PROFILE_KEYS
            .iter()
            .any(|k| a.key == *k || a.key.starts_with(&format!("{k}.")))
    }) {
        return Err((
            field("anemometer"),
            format!(
                "the sweep varies `{}`: the anemometer's reading is converted with one wind profile (terrain, orography, turbulence); run one plan per profile",
                a.key
            ),
        ));
    }
    let bridge = crate::model::Bridge::from_source(&bridge.source())
        .map_err(|e| ("bridge".to_string(), e.to_string()))?;
    let site = Site::of_bridge(&bridge);
    let anemometer = Anemometer::from_raw(&s.anemometer, &site, &field("anemometer"))
        .map_err(|e| (e.field().to_string(), e.to_string_message()))?;
    let settings: crate::simulate::WindSettings = toml::Value::Table(wind.clone())
        .try_into()
        .map_err(|e: toml::de::Error| ("wind".to_string(), e.message().to_string()))?;
    let plan = WindManagementPlan {
        anemometer_x_m: anemometer.x_m,
        anemometer_y_m: anemometer.y_m,
        anemometer_height_m: anemometer.height_m,
        statistic: StatisticPlan::of(anemometer.statistic),
        terrain: settings.terrain,
        orography: settings.orography,
        turbulence: settings.turbulence,
        speed_limits_kmh: limits,
        irwin_multiplier,
        classes,
    };
    // The conversion must work over the sweep's winds (a gust too long for the model's
    // spectrum, say, is an error now, not at aggregate).
    let winds = axes
        .iter()
        .find(|a| a.key == WIND_KEY)
        .map(|a| a.values.iter().filter_map(toml::Value::as_float).collect())
        .unwrap_or_else(Vec::new);
    for u in winds.into_iter().filter(|u| *u > 0.0) {
        plan.reported_mps(u)
            .map_err(|m| (field("anemometer.statistic"), m))?;
    }
    Ok(plan)
}

impl WindManagementPlan {
    fn anemometer(&self) -> Anemometer {
        Anemometer {
            x_m: self.anemometer_x_m,
            y_m: self.anemometer_y_m,
            height_m: self.anemometer_height_m,
            statistic: self.statistic.statistic(),
        }
    }

    /// The basic wind speed at which the anemometer reads `reported_mps` (0 for 0): the inverse
    /// of [`WindManagementPlan::reported_mps`].
    pub fn basic_mps(&self, reported_mps: f64) -> Result<f64, String> {
        if reported_mps == 0.0 {
            return Ok(0.0);
        }
        let terrain: TerrainCategory = self.terrain.parse()?;
        self.anemometer()
            .basic_speed_mps(reported_mps, terrain, self.orography, &self.turbulence)
            .map_err(|e| format!("an anemometer reading of {reported_mps} m/s: {e}"))
    }

    /// The anemometer's reading at the basic wind speed `u_b_mps` (0 without wind).
    pub fn reported_mps(&self, u_b_mps: f64) -> Result<f64, String> {
        if u_b_mps == 0.0 {
            return Ok(0.0);
        }
        let terrain: TerrainCategory = self.terrain.parse()?;
        let wind =
            MeanWind::new(terrain, self.orography, u_b_mps, "wind").map_err(|e| e.to_string())?;
        self.anemometer()
            .reading(&wind, &self.turbulence)
            .map(|r| r.reported_speed_mps)
            .map_err(|e| format!("U_b = {u_b_mps} m/s: {e}"))
    }
}
