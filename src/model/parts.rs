//! The parts of a validated bridge, as plain data: nodes, members, springs, rigid links,
//! masses, the deck with its offsets, control points and zones, the damping, the sections'
//! aerodynamics and the calibration parameters. Below the checks that build them
//! (`bridge_check`) and the [`Bridge`](super::bridge::Bridge) that holds them.

use nalgebra::Vector3;
use serde::Serialize;

use super::element::{FrameProperties, LocalAxes};

/// DOF names in order: the index of a DOF within a node.
pub const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

/// What a member is, for wind loading and reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MemberGroup {
    Deck,
    Arch,
    Pier,
    Column,
    Other,
}

impl MemberGroup {
    pub(super) fn parse(text: &str) -> Option<MemberGroup> {
        Some(match text {
            "deck" => MemberGroup::Deck,
            "arch" => MemberGroup::Arch,
            "pier" => MemberGroup::Pier,
            "column" => MemberGroup::Column,
            "other" => MemberGroup::Other,
            _ => return None,
        })
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Node {
    pub id: String,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

impl Node {
    pub fn position(&self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.z_m)
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Member {
    pub id: String,
    /// Node indices i, j.
    pub nodes: [usize; 2],
    pub section: String,
    pub material: String,
    pub group: MemberGroup,
    /// The wind-loading class of its section (a key of [`Bridge::aerodynamics`]); `None` when the
    /// section has no `aero_class` or `aero_class = "none"`: no wind load.
    pub aero_class: Option<String>,
    pub properties: FrameProperties,
    /// Local x, y, z axes (global components) and length.
    #[serde(skip)]
    pub axes: LocalAxes,
}

/// A linear spring between a node and ground, or between two nodes, per global DOF.
#[derive(Clone, Debug, Serialize)]
pub struct Spring {
    pub node: usize,
    pub to_node: Option<usize>,
    /// [kx, ky, kz] N/m, then [krx, kry, krz] N m/rad.
    pub stiffness: [f64; 6],
}

#[derive(Clone, Debug, Serialize)]
pub struct RigidLink {
    pub master: usize,
    pub slaves: Vec<usize>,
}

#[derive(Clone, Debug, Serialize)]
pub struct LumpedMass {
    pub node: usize,
    pub mass_kg: f64,
    pub rotary_inertia_kgm2: [f64; 3],
}

#[derive(Clone, Debug, Serialize)]
pub struct Offset {
    pub name: String,
    pub offset_m: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct ControlPoint {
    pub name: String,
    pub x_m: f64,
    pub offset_m: f64,
}

/// What an accelerometer measures at its deck point: u_z + theta_x e (vertical, +z up) or u_y
/// (lateral, +y leeward), as the simulator's deck points (`simulate::contact::DeckLine`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorDirection {
    Vertical,
    Lateral,
}

impl SensorDirection {
    /// Every direction, as the bridge file and the log name them.
    pub const ALL: [SensorDirection; 2] = [SensorDirection::Vertical, SensorDirection::Lateral];

    /// The name in the bridge file and the log (`vertical`, `lateral`).
    pub fn name(self) -> &'static str {
        match self {
            SensorDirection::Vertical => "vertical",
            SensorDirection::Lateral => "lateral",
        }
    }

    /// The direction of this name.
    pub fn parse(name: &str) -> Option<SensorDirection> {
        SensorDirection::ALL.into_iter().find(|d| d.name() == name)
    }
}

/// An accelerometer on the deck surface (`[deck] sensors`): one channel per direction.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeckSensor {
    pub name: String,
    /// Along the deck, m (within the deck path).
    pub x_m: f64,
    /// Across, from the deck axis (+y), m.
    pub offset_m: f64,
    /// At least one, each once, in the file's order.
    pub directions: Vec<SensorDirection>,
}

/// The road line over the deck.
#[derive(Clone, Debug, Serialize)]
pub struct Deck {
    /// Deck node indices, west to east.
    pub path: Vec<usize>,
    pub lanes: Vec<Offset>,
    pub sidewalk_offset_m: Option<f64>,
    pub half_width_m: f64,
    pub control_points: Vec<ControlPoint>,
    /// The accelerometers (`[deck] sensors`), in the file's order; none: the log's sidewalk and
    /// control points are the record.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sensors: Vec<DeckSensor>,
    pub approach_west_length_m: f64,
    pub approach_east_length_m: f64,
    /// Named ranges of x along the road (`[deck] zones`), within the road (platforms included).
    pub zones: Vec<Zone>,
}

impl Deck {
    /// The sensors' channels, in the log's order: the sensors in the file's order, each
    /// sensor's directions in its order.
    pub fn sensor_channels(&self) -> impl Iterator<Item = (&DeckSensor, SensorDirection)> {
        (self.sensors.iter()).flat_map(|s| s.directions.iter().map(move |d| (s, *d)))
    }
}

/// A named range of x along the road, m (from < to).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Zone {
    pub name: String,
    pub from_m: f64,
    pub to_m: f64,
}

/// Rayleigh damping C = alpha M + beta K.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Rayleigh {
    pub mass_coefficient_per_s: f64,
    pub stiffness_coefficient_s: f64,
}

impl Rayleigh {
    /// Coefficients giving damping ratios zeta_1, zeta_2 at f_1, f_2:
    /// zeta = alpha / (2 omega) + beta omega / 2.
    pub fn from_ratios(zeta_1: f64, f1_hz: f64, zeta_2: f64, f2_hz: f64) -> Rayleigh {
        let (w1, w2) = (
            2.0 * std::f64::consts::PI * f1_hz,
            2.0 * std::f64::consts::PI * f2_hz,
        );
        let beta = 2.0 * (zeta_2 * w2 - zeta_1 * w1) / (w2 * w2 - w1 * w1);
        let alpha = 2.0 * zeta_1 * w1 - beta * w1 * w1;
        Rayleigh {
            mass_coefficient_per_s: alpha,
            stiffness_coefficient_s: beta,
        }
    }

    /// The damping ratio at a frequency.
    pub fn ratio_at(&self, freq_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * freq_hz;
        self.mass_coefficient_per_s / (2.0 * w) + self.stiffness_coefficient_s * w / 2.0
    }
}

/// The class name that means "no wind load" (it cannot name an `[aerodynamics]` table).
pub const NO_AERO_CLASS: &str = "none";

/// Aerodynamic data of one section class, from the bridge file's `[aerodynamics.<class>]` table
/// (paper eqs. 9-14; `wvbi::aero` re-exports it). Coefficients at the static angle alpha_s, in the
/// mean-wind axes: drag along the mean wind, lift normal to it, moment positive nose-up.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SectionAero {
    /// D, the reference depth of the drag coefficient, m.
    pub reference_depth_m: f64,
    /// B, the reference width of the lift and moment coefficients, m.
    pub reference_width_m: f64,
    /// C_D, C_L, C_M at alpha_s.
    pub drag: f64,
    pub lift: f64,
    pub moment: f64,
    /// C_D', C_L', C_M' at alpha_s, per radian.
    pub drag_slope_per_rad: f64,
    pub lift_slope_per_rad: f64,
    pub moment_slope_per_rad: f64,
    /// alpha_s, rad: the angle the coefficients were read at (informative: the mean wind is
    /// horizontal, so the force directions do not depend on it).
    pub static_angle_rad: f64,
    /// Where the values come from.
    pub source: String,
}

/// A parameter `wvbi calibrate` may vary: its nominal value (from the stated geometry and
/// material) and its bounds as ratios of it (`min_ratio <= 1 <= max_ratio`).
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationParameter {
    pub path: String,
    pub nominal: f64,
    pub min_ratio: f64,
    pub max_ratio: f64,
    /// How the nominal value is derived (may be empty).
    pub source: String,
}

impl CalibrationParameter {
    /// The lower bound, in the parameter's unit.
    pub fn min(&self) -> f64 {
        self.nominal * self.min_ratio
    }

    /// The upper bound, in the parameter's unit.
    pub fn max(&self) -> f64 {
        self.nominal * self.max_ratio
    }
}
