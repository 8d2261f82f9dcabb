//! The resolved configuration of one run: everything the simulator needs, self-contained (the
//! bridge and vehicle files' texts are included), so that the `run.toml` a log embeds reproduces
//! the run without any other file.
//!
//! A pipeline (src/pipeline) expands its sweep into one [`RunConfig`] per run; `wvbi verify`
//! reads one back from a log. The sub-tables [`WindSettings`], [`RoadSettings`] and
//! [`SimulationSettings`] are the same TOML tables a pipeline file has (`[wind]`, `[road]`,
//! `[simulation]`), so their field paths in errors are the same in both.
//!
//! ```toml
//! seed = 7                         # the run's own seed: wind and road streams derive from it
//! basic_wind_speed_mps = 20.0      # 0 = no wind at all (the baseline)
//! vehicle_speed_kmh = 100.0
//! [parameters]                     # the sweep values that define the run (for the tables)
//! basic_wind_speed_mps = 20.0
//! [bridge]
//! file = "data/bridges/wild_bridge.toml"   # where the text came from (informational)
//! text = "..."                              # the file's content
//! [vehicle]
//! file = "data/vehicles/high_sided_truck.toml"
//! text = "..."
//! [wind]                           # optional: defaults below
//! [road]                           # optional
//! [simulation]                     # optional
//! ```

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, SourceFile};
use crate::excitation::Turbulence;
use crate::excitation::road_config::{RawSpectrum, RawTyre};
use crate::excitation::wind_config::{RawCoherence, RawTime};
use crate::units;

/// A file the run depends on, by value.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EmbeddedFile {
    /// The path the text was read from, as the user gave it (used in error messages only).
    pub file: String,
    /// The file's content.
    pub text: String,
}

impl EmbeddedFile {
    /// The text as a [`SourceFile`] named by `file`, so that errors point into the original file.
    pub fn source(&self) -> SourceFile {
        SourceFile::from_text(&self.file, self.text.clone())
    }
}

/// `[wind]`: the turbulent wind field, without what the run supplies (the seed, the basic wind
/// speed and the points: the bridge's wind points, see `model::Bridge::wind_points`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WindSettings {
    /// EN 1991-1-4 terrain category "0", "I", "II", "III", "IV".
    #[serde(default = "default_terrain")]
    pub terrain: String,
    /// Orography factor c_o.
    #[serde(default = "one")]
    pub orography: f64,
    /// The wind's time grid (the `[time]` table of a wind configuration, `data/wind/example.toml`).
    #[serde(default = "default_wind_time")]
    pub time: RawTime,
    /// Turbulence parameters (default: the paper's).
    #[serde(default)]
    pub turbulence: Turbulence,
    /// Davenport coherence decay constants (default: N400).
    #[serde(default)]
    pub coherence: RawCoherence,
    /// Largest spacing of the wind points along the deck, m.
    #[serde(default = "default_deck_spacing_m")]
    pub deck_spacing_m: f64,
    /// Largest spacing of the wind points along the arch, pier and column chains, m (the nodes
    /// between points are loaded from them: `model::wind_points`).
    #[serde(default = "default_structure_spacing_m")]
    pub structure_spacing_m: f64,
    /// Air density, kg/m3.
    #[serde(default = "default_air_density")]
    pub air_density_kgpm3: f64,
    /// `false`: the EN 1991-1-4 mean wind alone, no turbulence (no buffeting on the bridge, the
    /// truck in the steady relative wind of eqs. 7-8): a test or a steady study. The mean wind
    /// still loads the bridge (static force, aeroelastic terms).
    #[serde(default = "yes")]
    pub turbulent: bool,
    /// The mean wind's direction, degrees from the bridge's +x axis towards +y (the direction it
    /// blows to): 90 = normal to the deck, blowing towards +y (the default, the only case before
    /// issue 13); in [0, 180] (a wind from the +y side is not modelled: the bridge's aerodynamic
    /// data are for a wind from the -y side). Left out of the canonical TOML at 90, so that runs
    /// keep their ids. The rule: [`WindSettings::mean_wind_axis`].
    #[serde(
        default = "default_direction_deg",
        deserialize_with = "direction_deg",
        skip_serializing_if = "is_normal_direction"
    )]
    pub direction_deg: f64,
    /// The ground the mean wind's heights are measured from ([`Exposure`]); left out of the
    /// canonical TOML at the default `terrain`, so that runs keep their ids.
    #[serde(default, skip_serializing_if = "Exposure::is_terrain")]
    pub exposure: Exposure,
}

/// The ground each wind point's height (and so its mean speed, turbulence intensity and
/// spectra, EN 1991-1-4) is measured from.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Exposure {
    /// The bridge file's `[site]` ground under each point (a valley profile: the deck near an
    /// abutment stands a few metres above its slope).
    #[default]
    Terrain,
    /// A flat ground at the site's lowest point (`Ground::datum_z_m`, the valley floor): every
    /// point's height above the valley floor, one ground for the whole bridge, as a study that
    /// describes no terrain takes it.
    ValleyFloor,
}

impl Exposure {
    fn is_terrain(&self) -> bool {
        *self == Exposure::Terrain
    }

    /// The ground the wind's heights are measured from, over the bridge's `site` ground.
    pub fn ground(self, site: &crate::model::site::Ground) -> crate::model::site::Ground {
        match self {
            Exposure::Terrain => site.clone(),
            Exposure::ValleyFloor => crate::model::site::Ground::Flat {
                z_m: site.datum_z_m(),
            },
        }
    }
}

/// The default mean wind direction: normal to the deck.
pub const NORMAL_WIND_DIRECTION_DEG: f64 = 90.0;

fn default_direction_deg() -> f64 {
    NORMAL_WIND_DIRECTION_DEG
}

fn is_normal_direction(deg: &f64) -> bool {
    *deg == NORMAL_WIND_DIRECTION_DEG
}

fn direction_deg<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    use serde::de::Error;
    let deg = f64::deserialize(d)?;
    if !(deg.is_finite() && (0.0..360.0).contains(&deg)) {
        return Err(D::Error::custom(format!(
            "{deg}: expected an angle in [0, 360) degrees from the bridge's +x axis (90 = normal to the deck)"
        )));
    }
    if deg > 180.0 {
        return Err(D::Error::custom(format!(
            "{deg} degrees: a wind from the +y side (180 < direction_deg < 360) is not modelled (the bridge's aerodynamic data are for a wind from the -y side): expected [0, 180]"
        )));
    }
    Ok(deg)
}

impl WindSettings {
    /// The mean wind's unit vector (x along the deck, y across), `None` at the default 90
    /// degrees (exactly (0, 1): the code keeps its normal-wind path, so results stay byte for
    /// byte). The skew rule (issue 13 part 3): the field's u is along this vector, v along z x
    /// it (at 90 degrees: -x, as before), so the air velocity is a = (U + u) e + v (z x e) + w z;
    /// the coherence sees the separations projected along and across e; the bridge takes the
    /// component normal to the deck axis (the cosine rule): mean U sin(theta), turbulence u
    /// sin(theta) + v cos(theta); the vehicle the full vector.
    pub fn mean_wind_axis(&self) -> Option<[f64; 2]> {
        if is_normal_direction(&self.direction_deg) {
            None
        } else {
            let r = self.direction_deg.to_radians();
            Some([r.cos(), r.sin()])
        }
    }
}

fn default_terrain() -> String {
    "II".into()
}

fn one() -> f64 {
    1.0
}

/// The paper's N_f = 1024 frequencies up to 12 Hz, at a wind time step of 0.01 s (the coupled
/// integration interpolates the field linearly in time; 0.01 s keeps the interpolation's loss
/// below 5 % at 12 Hz and the field small).
fn default_wind_time() -> RawTime {
    RawTime {
        dt_s: Some(0.01),
        frequencies: Some(1024),
        cutoff_hz: Some(12.0),
        ..RawTime::default()
    }
}

fn default_deck_spacing_m() -> f64 {
    crate::model::wind_points::DEFAULT_DECK_SPACING_M
}

fn default_structure_spacing_m() -> f64 {
    crate::model::wind_points::DEFAULT_STRUCTURE_SPACING_M
}

fn default_air_density() -> f64 {
    units::STANDARD_AIR_DENSITY_KGPM3
}

impl Default for WindSettings {
    fn default() -> Self {
        WindSettings {
            terrain: default_terrain(),
            orography: one(),
            time: default_wind_time(),
            turbulence: Turbulence::default(),
            coherence: RawCoherence::default(),
            deck_spacing_m: default_deck_spacing_m(),
            structure_spacing_m: default_structure_spacing_m(),
            air_density_kgpm3: default_air_density(),
            turbulent: true,
            direction_deg: NORMAL_WIND_DIRECTION_DEG,
            exposure: Exposure::Terrain,
        }
    }
}

/// `[road]`: the ISO 8608 road under the two wheel tracks, over the approach platforms and the
/// deck. The track spacing is the vehicle's track width and the grid covers the vehicle's path,
/// so neither is given here.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RoadSettings {
    /// The spectrum (class or G_d(n0), waviness, band); default class B, the paper's "good"
    /// road (64e-6 m3 at 0.1 cycle/m; see `data/road/example.toml`).
    #[serde(default = "default_spectrum")]
    pub spectrum: RawSpectrum,
    /// Track coherence: "isotropic" or "table".
    #[serde(default = "default_coherence")]
    pub coherence: String,
    /// With `coherence = "table"`: rows `[wavenumber_cpm, coherency]`.
    pub coherence_table: Option<Vec<[f64; 2]>>,
    /// Grid step, m.
    #[serde(default = "default_road_step_m")]
    pub step_m: f64,
    /// Tyre-patch smoothing (none when absent).
    pub tyre: Option<RawTyre>,
    /// `false` gives a perfectly smooth road (a test or a wind-only study).
    #[serde(default = "yes")]
    pub rough: bool,
}

fn default_spectrum() -> RawSpectrum {
    RawSpectrum {
        class: Some("B".into()),
        g_d_n0_m3: None,
        waviness: 2.0,
        band_cpm: [0.01, 10.0],
    }
}

fn default_coherence() -> String {
    "isotropic".into()
}

fn default_road_step_m() -> f64 {
    0.02
}

fn yes() -> bool {
    true
}

impl Default for RoadSettings {
    fn default() -> Self {
        RoadSettings {
            spectrum: default_spectrum(),
            coherence: default_coherence(),
            coherence_table: None,
            step_m: default_road_step_m(),
            tyre: None,
            rough: true,
        }
    }
}

/// The equation solver.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// The bridge in modal coordinates (the aeroelastic terms projected: a coupled modal system).
    Modal,
    /// The full finite-element model, no modal truncation.
    Direct,
}

/// How the tyres meet the deck.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ContactModel {
    /// Perfectly guided (the paper's): the tyre follows the surface; a tensile tyre force is
    /// reported as a lift-off event but the tyre keeps pulling.
    Guided,
    /// The contact opens when the tyre force would be tensile (iterated within the step) and
    /// closes when it would be compressive again.
    Unilateral,
}

/// The direction of travel along the deck (`simulation.direction`).
///
/// The rule: a westbound vehicle drives along -x, turned 180 degrees about z from an eastbound
/// one: its wheels at x_cg - x_j, y = lane - y_j (x_j, y_j in the vehicle frame), its lateral
/// tyre and deck motions and the air velocity in its frame mirrored in x and y, the convective
/// terms with the velocity -V. The wind field and the bridge are the same for both directions.
/// So on a steady crosswind a westbound vehicle sees the wind from its left (negative yaw) and
/// its load moves to its right wheels: LTR (left minus right) changes sign.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Along +x (from the west abutment): the mean wind comes from the driver's right.
    #[default]
    Eastbound,
    /// Along -x: the mean wind comes from the driver's left.
    Westbound,
}

impl Direction {
    /// +1 eastbound, -1 westbound: the vehicle's x axis along the bridge's.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Eastbound => 1.0,
            Direction::Westbound => -1.0,
        }
    }

    /// The name in the pipeline file and the tables.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Eastbound => "eastbound",
            Direction::Westbound => "westbound",
        }
    }

    fn is_eastbound(&self) -> bool {
        *self == Direction::Eastbound
    }
}

/// `[simulation]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimulationSettings {
    /// `modal` or `direct`.
    #[serde(default = "default_solver")]
    pub solver: Solver,
    /// Modal solver: the number of modes kept (exclusive with `modes_below_hz`).
    pub modes: Option<usize>,
    /// Modal solver: keep every mode below this frequency, Hz (default 25 Hz when neither is given: within
    /// 2 % of the direct solver on the Wild Bridge, `tests/simulate_run.rs`).
    pub modes_below_hz: Option<f64>,
    /// Integration time step, s (the paper's 0.001).
    #[serde(default = "default_time_step_s")]
    pub time_step_s: f64,
    /// HHT-alpha parameter in [-1/3, 0] (default -0.05).
    #[serde(default = "default_alpha")]
    pub hht_alpha: f64,
    /// The rate of the logged channels, Hz; a divisor of the integration rate (anti-alias
    /// decimation when below it).
    #[serde(default = "default_log_rate_hz")]
    pub log_rate_hz: f64,
    /// `unilateral` (the default: a tyre carries no tension, so LTR stays in [-1, 1] and a
    /// lift-off is an event) or `guided` (the paper's: the tyre follows the surface).
    #[serde(default = "default_contact")]
    pub contact: ContactModel,
    /// The lane the vehicle drives on (a `deck.lanes` name of the bridge file).
    #[serde(default = "default_lane")]
    pub lane: String,
    /// The direction of travel: `eastbound` (+x, the default: the mean wind, blowing towards
    /// +y, comes from the driver's right) or `westbound` (-x: the wind from the driver's left).
    /// Left out of the canonical TOML at its default, so that runs keep their ids.
    #[serde(default, skip_serializing_if = "Direction::is_eastbound")]
    pub direction: Direction,
    /// Gravity, m/s2.
    #[serde(default = "default_gravity")]
    pub gravity_mps2: f64,
    /// The sidewalk channel's points: the deck path nodes at most this far apart, m (default
    /// 2.5: every node of the shipped Wild Bridge's 2.5 m deck elements), so that the recorded
    /// output does not follow the mesh.
    #[serde(default = "default_sidewalk_spacing_m")]
    pub sidewalk_spacing_m: f64,
    /// The UTC instant simulation time 0 is stamped at in the log (RFC 3339; default
    /// `crate::log::DEFAULT_LOG_EPOCH_UTC`, fixed so that logs stay byte-identical).
    #[serde(default)]
    pub log_epoch_utc: crate::log::LogEpoch,
    /// The bridge in the turbulent wind for this long before the log starts, s, the vehicle
    /// held at its start off the deck: the crossing then meets a developed buffeting response
    /// (without it the bridge starts at rest in its mean-wind equilibrium when the crossing
    /// starts; a lightly damped mode needs about 1 / (zeta omega) to build up: 15 s at 1 Hz and
    /// 1 %). Left out of the canonical TOML at 0, so that runs keep their ids.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub spin_up_s: f64,
    /// With `vehicle_speed_kmh = 0`: the vehicle parked at its start (off the deck) for this
    /// long, s: a record of the bridge in the wind alone. Only with a parked vehicle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// The gravity moment of the rolled vehicle (its geometric stiffness, `vehicle::matrices`):
    /// `false` drops it, a model linear about the upright vehicle. Left out of the canonical TOML
    /// at its default (`true`), so that runs keep their ids.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub vehicle_gravity_moment: bool,
    /// Accelerometer noise on the logged deck accelerations (sidewalk and control points), a
    /// fraction of each series' RMS over the record: Gaussian white noise added after the
    /// decimation to the log rate (`run::add_sensor_noise`). 0 (the default: the exact
    /// response) is left out of the canonical TOML, so that runs keep their ids.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sensor_noise: f64,
}

fn is_true(x: &bool) -> bool {
    *x
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn default_sidewalk_spacing_m() -> f64 {
    2.5
}

fn default_solver() -> Solver {
    Solver::Modal
}

fn default_time_step_s() -> f64 {
    0.001
}

fn default_alpha() -> f64 {
    -0.05
}

fn default_log_rate_hz() -> f64 {
    250.0
}

fn default_contact() -> ContactModel {
    ContactModel::Unilateral
}

fn default_lane() -> String {
    "lane1".into()
}

fn default_gravity() -> f64 {
    units::STANDARD_GRAVITY_MPS2
}

impl Default for SimulationSettings {
    fn default() -> Self {
        SimulationSettings {
            solver: default_solver(),
            modes: None,
            modes_below_hz: None,
            time_step_s: default_time_step_s(),
            hht_alpha: default_alpha(),
            log_rate_hz: default_log_rate_hz(),
            contact: default_contact(),
            lane: default_lane(),
            direction: Direction::Eastbound,
            gravity_mps2: default_gravity(),
            sidewalk_spacing_m: default_sidewalk_spacing_m(),
            log_epoch_utc: crate::log::LogEpoch::default(),
            spin_up_s: 0.0,
            duration_s: None,
            vehicle_gravity_moment: true,
            sensor_noise: 0.0,
        }
    }
}

/// The default modal cutoff when neither `modes` nor `modes_below_hz` is given, Hz.
pub const DEFAULT_MODES_BELOW_HZ: f64 = 25.0;

/// A `[simulation]` value no run can use: the field (its key under `[simulation]`) and what was
/// found and expected.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingsProblem {
    /// The key under `[simulation]`, e.g. `log_rate_hz`.
    pub field: &'static str,
    /// The value found and what was expected.
    pub message: String,
}

impl SimulationSettings {
    /// Every check of these settings that needs neither the bridge nor the vehicle, so that a
    /// sweep refuses a bad value when it plans (naming the first run that has it) instead of
    /// failing every run that does: the HHT parameters, the log rate, the modes asked for, the
    /// sidewalk spacing and gravity.
    pub fn validate(&self) -> Result<(), SettingsProblem> {
        self.hht()?;
        self.log_decimation()?;
        if self.solver == Solver::Modal {
            self.mode_request()?;
        }
        if !(self.sidewalk_spacing_m.is_finite() && self.sidewalk_spacing_m > 0.0) {
            return Err(SettingsProblem {
                field: "sidewalk_spacing_m",
                message: format!(
                    "{}: expected a positive spacing, m",
                    self.sidewalk_spacing_m
                ),
            });
        }
        if !(self.gravity_mps2.is_finite() && self.gravity_mps2 > 0.0) {
            return Err(SettingsProblem {
                field: "gravity_mps2",
                message: format!(
                    "{}: expected a positive acceleration, m/s2",
                    self.gravity_mps2
                ),
            });
        }
        if !(self.spin_up_s.is_finite() && self.spin_up_s >= 0.0) {
            return Err(SettingsProblem {
                field: "spin_up_s",
                message: format!("{}: expected 0 or a positive duration, s", self.spin_up_s),
            });
        }
        if let Some(d) = self.duration_s
            && !(d.is_finite() && d > 0.0)
        {
            return Err(SettingsProblem {
                field: "duration_s",
                message: format!("{d}: expected a positive duration, s"),
            });
        }
        if !(0.0..1.0).contains(&self.sensor_noise) {
            return Err(SettingsProblem {
                field: "sensor_noise",
                message: format!(
                    "{}: expected a fraction of the signal's RMS in [0, 1)",
                    self.sensor_noise
                ),
            });
        }
        Ok(())
    }

    /// The HHT-alpha coefficients of `hht_alpha` and `time_step_s`.
    pub fn hht(&self) -> Result<crate::dynamics::HhtCoefficients, SettingsProblem> {
        let params = crate::dynamics::HhtParams {
            alpha: self.hht_alpha,
            time_step_s: self.time_step_s,
        };
        crate::dynamics::HhtCoefficients::new(params).map_err(|e| SettingsProblem {
            // The integrator names its parameter; `alpha` is `hht_alpha` here.
            field: match &e {
                crate::dynamics::DynamicsError::Parameter { name: "alpha", .. } => "hht_alpha",
                _ => "time_step_s",
            },
            message: e.to_string(),
        })
    }

    /// The decimation factor from the integration rate (1 / `time_step_s`) to `log_rate_hz`:
    /// a whole number, at least 1.
    pub fn log_decimation(&self) -> Result<usize, SettingsProblem> {
        let rate_hz = 1.0 / self.time_step_s;
        let factor = (rate_hz / self.log_rate_hz).round();
        if self.log_rate_hz.is_finite()
            && self.log_rate_hz > 0.0
            && factor >= 1.0
            && (factor * self.log_rate_hz - rate_hz).abs() < 1e-9 * rate_hz
        {
            Ok(factor as usize)
        } else {
            Err(SettingsProblem {
                field: "log_rate_hz",
                message: format!(
                    "{} Hz: expected the integration rate {rate_hz} Hz divided by a whole number",
                    self.log_rate_hz
                ),
            })
        }
    }

    /// The modes the modal solver keeps: `modes`, `modes_below_hz` (at most one of them), or
    /// every mode below [`DEFAULT_MODES_BELOW_HZ`].
    pub fn mode_request(&self) -> Result<crate::model::modal::ModeRequest, SettingsProblem> {
        use crate::model::modal::ModeRequest;
        match (self.modes, self.modes_below_hz) {
            (Some(n), None) if n > 0 => Ok(ModeRequest::Count(n)),
            (None, Some(f)) if f.is_finite() && f > 0.0 => Ok(ModeRequest::BelowHz(f)),
            (None, None) => Ok(ModeRequest::BelowHz(DEFAULT_MODES_BELOW_HZ)),
            _ => Err(SettingsProblem {
                field: "modes",
                message: "expected at most one of `modes` (a positive count) and \
                          `modes_below_hz` (a positive frequency)"
                    .into(),
            }),
        }
    }
}

/// The resolved configuration of one run.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// The run's seed (streams `wind` and `road` of `rng::stream`).
    pub seed: u64,
    /// EN 1991-1-4 basic wind speed v_b, m/s; 0 for no wind.
    pub basic_wind_speed_mps: f64,
    /// Vehicle speed, km/h.
    pub vehicle_speed_kmh: f64,
    /// The sweep values that define this run (informational: copied to the `runs` table).
    #[serde(default)]
    pub parameters: BTreeMap<String, toml::Value>,
    /// The bridge file.
    pub bridge: EmbeddedFile,
    /// The vehicle file.
    pub vehicle: EmbeddedFile,
    /// The wind field.
    #[serde(default)]
    pub wind: WindSettings,
    /// The road.
    #[serde(default)]
    pub road: RoadSettings,
    /// The solver settings.
    #[serde(default)]
    pub simulation: SimulationSettings,
}

impl RunConfig {
    /// Reads a run configuration (a `run.toml`, e.g. from a log's attachment). The content is
    /// validated when the run is prepared ([`super::prepare`]), which locates its errors in
    /// `src` (or, for the bridge and vehicle, in their embedded files).
    pub fn from_source(src: &SourceFile) -> Result<RunConfig, ConfigError> {
        src.parse()
    }

    /// The canonical TOML text (every default written out): what a log embeds, and what the run
    /// id hashes.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a RunConfig always serialises (plain data)")
    }

    /// The content hash of [`RunConfig::to_toml`]: sha256, first 16 hex digits.
    pub fn run_id(&self) -> String {
        crate::log::run::sha256_hex(self.to_toml().as_bytes())[..16].to_string()
    }

    /// Whether the run has no wind at all (a baseline).
    pub fn is_no_wind(&self) -> bool {
        self.basic_wind_speed_mps == 0.0
    }
}

/// The text of a parameter value in tables and logs: strings as they are, numbers in Rust's
/// shortest round-trip form (`60`, `0.5`), booleans `true`/`false`, anything else as TOML.
pub fn parameter_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(x) => format!("{x}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}
