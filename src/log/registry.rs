//! The channel registry: the one place that lists wvbi's reserved channels (topic, message type,
//! units, what the labelled entries are), and the channel metadata keys every wvbi channel carries.
//!
//! Channel metadata (MCAP channel record, string to string):
//!
//! | key | value |
//! |---|---|
//! | `wvbi.schema_version` | [`LOG_SCHEMA_VERSION`] |
//! | `unit` | the unit shared by every field, when they share one (`m/s2`) |
//! | `unit.<field>` | the unit of each field (`unit.yaw_angle` = `rad`) |
//! | `sample_rate_hz` | the nominal rate of the channel, decimal |
//! | `labels` | JSON array of strings: the name of each entry of the array fields |
//! | `x_m`, `y_m`, `z_m` | JSON arrays of numbers: the position of each entry (when it has one) |
//! | `offset_m` | JSON array of numbers: each entry's offset across the deck from its axis, m ([`Reserved::SensorAcceleration`]) |
//! | `direction` | JSON array of strings, `vertical` or `lateral`: what each entry measures ([`Reserved::SensorAcceleration`]) |
//! | `entry_units` | JSON array of strings: per-entry units ([`MessageType::BodyState`]) |
//! | `description` | one line on what the channel holds |

use std::collections::BTreeMap;

use super::LogError;
use super::schema::{LOG_SCHEMA_VERSION, MessageType};

/// A reserved channel: its topic, type and units are fixed by wvbi; the simulator (or a stage such
/// as the wind generator) supplies the rate, the labels and the positions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReservedChannel {
    /// The topic.
    pub topic: &'static str,
    /// The message type.
    pub message: MessageType,
    /// The unit of each field of `message`, in field order.
    pub field_units: &'static [&'static str],
    /// What one labelled entry is ("sidewalk point"), empty when the type has no arrays.
    pub entry: &'static str,
    /// Whether each entry must have an `x_m` position.
    pub needs_x: bool,
    /// One line for `description`.
    pub description: &'static str,
}

/// Names of the reserved channels, for code that writes or reads one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reserved {
    /// `/bridge/sidewalk/acceleration`: vertical and lateral acceleration at every sidewalk point.
    SidewalkAcceleration,
    /// `/bridge/control/acceleration`: vertical and lateral acceleration at the named control points.
    ControlAcceleration,
    /// `/bridge/control/displacement`: vertical and lateral displacement at the named control points.
    ControlDisplacement,
    /// `/bridge/sensors/acceleration`: the bridge file's `[deck] sensors`, one entry per sensor
    /// and direction (labelled with the sensor's name), with `x_m`, `offset_m` and `direction`.
    SensorAcceleration,
    /// `/vehicle/seat/acceleration`: the driver's seat, vertical and lateral.
    SeatAcceleration,
    /// `/vehicle/body/state`: displacement, velocity, acceleration of the vehicle's DOFs.
    BodyState,
    /// `/vehicle/tyre/force`: vertical and lateral contact force per wheel. Label the wheels
    /// `<axle>_left` and `<axle>_right` (left = leeward, +y): the analysis pairs them into the
    /// load transfer ratio (F_left - F_right) / (F_left + F_right) of each axle (paper eq. 15).
    TyreForce,
    /// `/vehicle/position`: x along the deck.
    VehiclePosition,
    /// `/wind/vehicle`: relative wind speed and yaw angle at the vehicle.
    WindVehicle,
    /// `/wind/field/u`: along-wind component at the wind field points.
    WindFieldU,
    /// `/wind/field/v`: lateral component at the wind field points.
    WindFieldV,
    /// `/wind/field/w`: vertical component at the wind field points.
    WindFieldW,
}

const VL_MPS2: &[&str] = &["m/s2", "m/s2"];

/// The directions a deck entry (`direction` metadata) measures.
pub const DIRECTIONS: [&str; 2] = ["vertical", "lateral"];

/// Every reserved channel, in the order `Reserved` lists them.
pub const RESERVED: [ReservedChannel; 12] = [
    ReservedChannel {
        topic: "/bridge/sidewalk/acceleration",
        message: MessageType::VerticalLateral,
        field_units: VL_MPS2,
        entry: "sidewalk point",
        needs_x: true,
        description: "deck acceleration at the sidewalk points: vertical (+z up), lateral (+y leeward)",
    },
    ReservedChannel {
        topic: "/bridge/control/acceleration",
        message: MessageType::VerticalLateral,
        field_units: VL_MPS2,
        entry: "control point",
        needs_x: true,
        description: "deck acceleration at the named control points: vertical (+z up), lateral (+y leeward)",
    },
    ReservedChannel {
        topic: "/bridge/control/displacement",
        message: MessageType::VerticalLateral,
        field_units: &["m", "m"],
        entry: "control point",
        needs_x: true,
        description: "deck displacement at the named control points: vertical (+z up), lateral (+y leeward)",
    },
    ReservedChannel {
        topic: "/bridge/sensors/acceleration",
        message: MessageType::FieldValues,
        field_units: &["m/s2"],
        entry: "sensor direction",
        needs_x: true,
        description: "deck acceleration at the bridge file's sensors, one entry per sensor and direction (direction: vertical +z up, lateral +y leeward; offset_m across the deck)",
    },
    ReservedChannel {
        topic: "/vehicle/seat/acceleration",
        message: MessageType::VerticalLateralPoint,
        field_units: VL_MPS2,
        entry: "",
        needs_x: false,
        description: "driver's seat acceleration: vertical (+z up), lateral (+y leeward)",
    },
    ReservedChannel {
        topic: "/vehicle/body/state",
        message: MessageType::BodyState,
        field_units: &["m|rad", "m/s|rad/s", "m/s2|rad/s2"],
        entry: "degree of freedom",
        needs_x: false,
        description: "vehicle degrees of freedom: displacement, velocity, acceleration (units per entry in entry_units)",
    },
    ReservedChannel {
        topic: "/vehicle/tyre/force",
        message: MessageType::VerticalLateral,
        field_units: &["N", "N"],
        entry: "wheel",
        needs_x: false,
        description: "tyre contact force on each wheel from the deck: vertical (+z up), lateral (+y leeward); wheels labelled <axle>_left / <axle>_right (left = leeward, +y)",
    },
    ReservedChannel {
        topic: "/vehicle/position",
        message: MessageType::VehiclePosition,
        field_units: &["m"],
        entry: "",
        needs_x: false,
        description: "vehicle reference point along the deck, x from the west abutment",
    },
    ReservedChannel {
        topic: "/wind/vehicle",
        message: MessageType::RelativeWind,
        field_units: &["m/s", "rad"],
        entry: "",
        needs_x: false,
        description: "wind relative to the vehicle: speed and yaw angle",
    },
    ReservedChannel {
        topic: "/wind/field/u",
        message: MessageType::FieldValues,
        field_units: &["m/s"],
        entry: "wind field point",
        needs_x: true,
        description: "wind speed, along-wind component u (mean plus turbulence), at the wind field points",
    },
    ReservedChannel {
        topic: "/wind/field/v",
        message: MessageType::FieldValues,
        field_units: &["m/s"],
        entry: "wind field point",
        needs_x: true,
        description: "wind speed, lateral turbulence component v, at the wind field points",
    },
    ReservedChannel {
        topic: "/wind/field/w",
        message: MessageType::FieldValues,
        field_units: &["m/s"],
        entry: "wind field point",
        needs_x: true,
        description: "wind speed, vertical turbulence component w, at the wind field points",
    },
];

impl Reserved {
    /// Every reserved channel.
    pub const ALL: [Reserved; 12] = [
        Reserved::SidewalkAcceleration,
        Reserved::ControlAcceleration,
        Reserved::ControlDisplacement,
        Reserved::SensorAcceleration,
        Reserved::SeatAcceleration,
        Reserved::BodyState,
        Reserved::TyreForce,
        Reserved::VehiclePosition,
        Reserved::WindVehicle,
        Reserved::WindFieldU,
        Reserved::WindFieldV,
        Reserved::WindFieldW,
    ];

    /// The registry entry.
    pub fn info(self) -> &'static ReservedChannel {
        &RESERVED[self as usize]
    }

    /// The topic.
    pub fn topic(self) -> &'static str {
        self.info().topic
    }

    /// The reserved channel with this topic.
    pub fn from_topic(topic: &str) -> Option<Reserved> {
        Reserved::ALL.into_iter().find(|r| r.topic() == topic)
    }
}

/// What a channel is: everything the writer needs to declare it, and everything the reader gives
/// back from its metadata.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelSpec {
    /// The topic.
    pub topic: String,
    /// The message type.
    pub message: MessageType,
    /// The unit of each field, in field order.
    pub field_units: Vec<String>,
    /// The nominal sample rate, Hz.
    pub sample_rate_hz: f64,
    /// The name of each entry of the array fields (empty for a type without arrays).
    pub labels: Vec<String>,
    /// Positions of the entries, m (each as long as `labels` when present).
    pub x_m: Option<Vec<f64>>,
    /// Positions of the entries, m.
    pub y_m: Option<Vec<f64>>,
    /// Positions of the entries, m.
    pub z_m: Option<Vec<f64>>,
    /// Each entry's offset across the deck from its axis, m (the sensors).
    pub offset_m: Option<Vec<f64>>,
    /// What each entry measures, `vertical` or `lateral` (the sensors).
    pub direction: Option<Vec<String>>,
    /// Per-entry units, for types whose entries differ ([`MessageType::BodyState`]).
    pub entry_units: Option<Vec<String>>,
    /// One line on what the channel holds.
    pub description: String,
    /// Further metadata keys, written as given.
    pub extra: BTreeMap<String, String>,
}

impl ChannelSpec {
    /// A reserved channel at `sample_rate_hz` with these entry labels (empty for a type without
    /// arrays). Add positions with [`ChannelSpec::with_x_m`] where the registry needs them.
    pub fn reserved(channel: Reserved, sample_rate_hz: f64, labels: Vec<String>) -> ChannelSpec {
        let info = channel.info();
        ChannelSpec {
            topic: info.topic.to_string(),
            message: info.message,
            field_units: info.field_units.iter().map(|u| u.to_string()).collect(),
            sample_rate_hz,
            labels,
            x_m: None,
            y_m: None,
            z_m: None,
            offset_m: None,
            direction: None,
            entry_units: None,
            description: info.description.to_string(),
            extra: BTreeMap::new(),
        }
    }

    /// A channel that is not reserved (a stage's own diagnostics), with one unit for every field.
    pub fn custom(
        topic: impl Into<String>,
        message: MessageType,
        unit: &str,
        sample_rate_hz: f64,
        labels: Vec<String>,
    ) -> ChannelSpec {
        ChannelSpec {
            topic: topic.into(),
            message,
            field_units: vec![unit.to_string(); message.fields().len()],
            sample_rate_hz,
            labels,
            x_m: None,
            y_m: None,
            z_m: None,
            offset_m: None,
            direction: None,
            entry_units: None,
            description: String::new(),
            extra: BTreeMap::new(),
        }
    }

    /// Sets the x position of every entry.
    pub fn with_x_m(mut self, x_m: Vec<f64>) -> ChannelSpec {
        self.x_m = Some(x_m);
        self
    }

    /// Sets the x, y, z position of every entry.
    pub fn with_positions_m(mut self, x_m: Vec<f64>, y_m: Vec<f64>, z_m: Vec<f64>) -> ChannelSpec {
        self.x_m = Some(x_m);
        self.y_m = Some(y_m);
        self.z_m = Some(z_m);
        self
    }

    /// Sets each entry's offset across the deck and its direction (`vertical`, `lateral`).
    pub fn with_deck_layout(mut self, offset_m: Vec<f64>, direction: Vec<String>) -> ChannelSpec {
        self.offset_m = Some(offset_m);
        self.direction = Some(direction);
        self
    }

    /// Sets per-entry units.
    pub fn with_entry_units(mut self, units: Vec<String>) -> ChannelSpec {
        self.entry_units = Some(units);
        self
    }

    /// The number of f64 values in one message of this channel.
    pub fn width(&self) -> usize {
        self.message.width(self.labels.len())
    }

    /// The unit shared by every field, if they share one.
    pub fn unit(&self) -> Option<&str> {
        let first = self.field_units.first()?;
        self.field_units
            .iter()
            .all(|u| u == first)
            .then_some(first.as_str())
    }

    /// The index of `field` (one of the message type's) and `entry` in a message's flat values.
    pub fn value_index(&self, field: &str, entry: usize) -> Option<usize> {
        let n = self.labels.len();
        let mut at = 0;
        for f in self.message.fields() {
            if f.name == field {
                return if f.per_entry {
                    (entry < n).then_some(at + entry)
                } else {
                    (entry == 0).then_some(at)
                };
            }
            at += if f.per_entry { n } else { 1 };
        }
        None
    }

    /// Checks the spec against its type and the registry.
    pub fn validate(&self) -> Result<(), LogError> {
        let bad = |message: String| LogError::BadChannel {
            topic: self.topic.clone(),
            message,
        };
        if self.topic.is_empty() {
            return Err(bad("the topic is empty".into()));
        }
        if !(self.sample_rate_hz.is_finite() && self.sample_rate_hz > 0.0) {
            return Err(bad(format!(
                "sample_rate_hz must be positive and finite, got {}",
                self.sample_rate_hz
            )));
        }
        let fields = self.message.fields();
        if self.field_units.len() != fields.len() {
            return Err(bad(format!(
                "{} has {} fields but {} units were given",
                self.message.schema_name(),
                fields.len(),
                self.field_units.len()
            )));
        }
        if self.message.has_entries() {
            if self.labels.is_empty() {
                return Err(bad(format!(
                    "{} has array fields: give one label per entry",
                    self.message.schema_name()
                )));
            }
            if u32::try_from(self.labels.len()).is_err() {
                return Err(bad("too many entries".into()));
            }
        } else if !self.labels.is_empty() {
            return Err(bad(format!(
                "{} has no array fields, so it takes no labels (got {})",
                self.message.schema_name(),
                self.labels.len()
            )));
        }
        let n = self.labels.len();
        for (name, pos) in [("x_m", &self.x_m), ("y_m", &self.y_m), ("z_m", &self.z_m)] {
            if let Some(p) = pos
                && p.len() != n
            {
                return Err(bad(format!("{name} has {} entries, labels {n}", p.len())));
            }
        }
        if let Some(p) = &self.offset_m
            && p.len() != n
        {
            return Err(bad(format!("offset_m has {} entries, labels {n}", p.len())));
        }
        if let Some(d) = &self.direction {
            if d.len() != n {
                return Err(bad(format!(
                    "direction has {} entries, labels {n}",
                    d.len()
                )));
            }
            if let Some(other) = d.iter().find(|d| !DIRECTIONS.contains(&d.as_str())) {
                return Err(bad(format!(
                    "direction `{other}`: expected one of {DIRECTIONS:?}"
                )));
            }
        }
        if let Some(u) = &self.entry_units
            && u.len() != n
        {
            return Err(bad(format!(
                "entry_units has {} entries, labels {n}",
                u.len()
            )));
        }
        if let Some(reserved) = Reserved::from_topic(&self.topic) {
            let info = reserved.info();
            if info.message != self.message {
                return Err(bad(format!(
                    "the reserved channel's type is {}, not {}",
                    info.message.schema_name(),
                    self.message.schema_name()
                )));
            }
            if info.needs_x && self.x_m.is_none() {
                return Err(bad(format!(
                    "the reserved channel needs the x position of every {} (with_x_m)",
                    info.entry
                )));
            }
            if reserved == Reserved::SensorAcceleration
                && (self.offset_m.is_none() || self.direction.is_none())
            {
                return Err(bad(
                    "the sensors need each entry's offset_m and direction (with_deck_layout)"
                        .into(),
                ));
            }
            if reserved == Reserved::BodyState && self.entry_units.is_none() {
                return Err(bad(
                    "the body state needs entry_units (m or rad per DOF)".into()
                ));
            }
        }
        Ok(())
    }

    /// The channel metadata written into the log.
    pub fn to_metadata(&self) -> BTreeMap<String, String> {
        let mut m = self.extra.clone();
        m.insert("wvbi.schema_version".into(), LOG_SCHEMA_VERSION.to_string());
        if let Some(unit) = self.unit() {
            m.insert("unit".into(), unit.into());
        }
        for (field, unit) in self.message.fields().iter().zip(&self.field_units) {
            m.insert(format!("unit.{}", field.name), unit.clone());
        }
        m.insert("sample_rate_hz".into(), format!("{}", self.sample_rate_hz));
        if self.message.has_entries() {
            m.insert("labels".into(), json_strings(&self.labels));
        }
        for (name, pos) in [("x_m", &self.x_m), ("y_m", &self.y_m), ("z_m", &self.z_m)] {
            if let Some(p) = pos {
                m.insert(name.into(), json_numbers(p));
            }
        }
        if let Some(p) = &self.offset_m {
            m.insert("offset_m".into(), json_numbers(p));
        }
        if let Some(d) = &self.direction {
            m.insert("direction".into(), json_strings(d));
        }
        if let Some(u) = &self.entry_units {
            m.insert("entry_units".into(), json_strings(u));
        }
        if !self.description.is_empty() {
            m.insert("description".into(), self.description.clone());
        }
        m
    }

    /// Rebuilds a spec from a wvbi channel's metadata (the reader's side of [`Self::to_metadata`]).
    pub fn from_metadata(
        topic: &str,
        message: MessageType,
        metadata: &BTreeMap<String, String>,
    ) -> Result<ChannelSpec, LogError> {
        let bad = |message: String| LogError::BadChannel {
            topic: topic.to_string(),
            message,
        };
        let mut extra = metadata.clone();
        let mut take = |key: &str| extra.remove(key);
        let sample_rate_hz = take("sample_rate_hz")
            .ok_or_else(|| bad("channel metadata has no sample_rate_hz".into()))?
            .parse::<f64>()
            .map_err(|e| bad(format!("sample_rate_hz: {e}")))?;
        let common = take("unit");
        let mut field_units = Vec::new();
        for f in message.fields() {
            let unit = take(&format!("unit.{}", f.name))
                .or_else(|| common.clone())
                .ok_or_else(|| bad(format!("channel metadata has no unit for `{}`", f.name)))?;
            field_units.push(unit);
        }
        let strings = |key: &str, text| json_array::<String>(key, text, "strings").map_err(bad);
        let labels = strings("labels", take("labels"))?.unwrap_or_default();
        let direction = strings("direction", take("direction"))?;
        let entry_units = strings("entry_units", take("entry_units"))?;
        let mut numbers = |key: &str| json_array::<f64>(key, take(key), "numbers").map_err(bad);
        let x_m = numbers("x_m")?;
        let y_m = numbers("y_m")?;
        let z_m = numbers("z_m")?;
        let offset_m = numbers("offset_m")?;
        let description = take("description").unwrap_or_default();
        extra.remove("wvbi.schema_version");
        Ok(ChannelSpec {
            topic: topic.to_string(),
            message,
            field_units,
            sample_rate_hz,
            labels,
            x_m,
            y_m,
            z_m,
            offset_m,
            direction,
            entry_units,
            description,
            extra,
        })
    }
}

/// The JSON array of `what` in a metadata value `text` (none when the key is absent).
fn json_array<T: serde::de::DeserializeOwned>(
    key: &str,
    text: Option<String>,
    what: &str,
) -> Result<Option<Vec<T>>, String> {
    text.map(|s| {
        serde_json::from_str::<Vec<T>>(&s)
            .map_err(|e| format!("{key} is not a JSON array of {what}: {e}"))
    })
    .transpose()
}

fn json_strings(v: &[String]) -> String {
    serde_json::to_string(v).expect("strings serialise")
}

fn json_numbers(v: &[f64]) -> String {
    // serde_json writes the shortest representation that round-trips; NaN/inf become null, which
    // the reader then refuses: positions must be finite.
    serde_json::to_string(v).expect("numbers serialise")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_order_matches_enum() {
        for r in Reserved::ALL {
            assert_eq!(Reserved::from_topic(r.topic()), Some(r));
            assert_eq!(r.info().field_units.len(), r.info().message.fields().len());
        }
    }

    #[test]
    fn metadata_round_trip() {
        let spec = ChannelSpec::reserved(
            Reserved::SidewalkAcceleration,
            200.0,
            vec!["s0".into(), "s,1 \"quoted\"".into()],
        )
        .with_x_m(vec![0.0, 0.1 + 0.2]);
        spec.validate().unwrap();
        let m = spec.to_metadata();
        assert_eq!(m["unit"], "m/s2");
        let back = ChannelSpec::from_metadata(&spec.topic, spec.message, &m).unwrap();
        assert_eq!(back, spec);
    }

    #[test]
    fn validation_names_the_problem() {
        let spec = ChannelSpec::reserved(Reserved::SidewalkAcceleration, 200.0, vec!["a".into()]);
        let e = spec.validate().unwrap_err().to_string();
        assert!(e.contains("x position"), "{e}");
        let spec = ChannelSpec::reserved(Reserved::SeatAcceleration, 0.0, vec![]);
        assert!(
            spec.validate()
                .unwrap_err()
                .to_string()
                .contains("sample_rate_hz")
        );
    }
}
