//! The channel map that lets `wvbi analyze` read logs it did not write.
//!
//! ```toml
//! rate_hz = 200              # optional: the uniform rate irregular signals are resampled to
//!
//! [[signal]]
//! topic = "/sensor/seat"
//! field = "az"               # field path into the decoded message: accel.z, values[3]
//! location = "seat"
//! kind = "seat"              # seat (ride comfort metrics) or deck (bridge metrics)
//! axis = "vertical"          # vertical, lateral, longitudinal
//! unit = "m/s2"              # m/s2 or g
//! time_field = "header.stamp"  # optional; default: the message log time
//! time_unit = "s"            # optional, for a numeric time field: s, ms, us, ns (default s)
//! x_m = 77.0                 # optional: position along the deck (deck signals)
//! offset_m = 5.5             # optional: offset across the deck from its axis, m (+y; default 0)
//! ```
//!
//! A time field may be a number (in `time_unit`) or a ROS time (`{sec, nanosec}` or
//! `{secs, nsecs}`).

use std::path::Path;

use serde::Deserialize;

use crate::config::{ConfigError, SourceFile};
use crate::log::ros2msg::{PathStep, parse_path};

/// What a signal is analysed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Ride comfort: ISO 2631-1 weighted metrics, FDP curves.
    Seat,
    /// Bridge deck: peak envelope and peak limits, ISO 2631-2 base / Irwin-style curves.
    Deck,
}

/// The direction of an acceleration signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// z, up.
    Vertical,
    /// y, across the deck.
    Lateral,
    /// x, along the deck.
    Longitudinal,
}

impl Axis {
    /// The name used in tables.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Vertical => "vertical",
            Axis::Lateral => "lateral",
            Axis::Longitudinal => "longitudinal",
        }
    }
}

impl Kind {
    /// The name used in messages.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Seat => "seat",
            Kind::Deck => "deck",
        }
    }
}

/// Acceleration units a map may name, with their factor to m/s2.
pub const ACCELERATION_UNITS: [(&str, f64); 6] = [
    ("m/s2", 1.0),
    ("m/s^2", 1.0),
    ("m/s²", 1.0),
    ("mps2", 1.0),
    ("g", crate::units::STANDARD_GRAVITY_MPS2),
    ("mg", crate::units::STANDARD_GRAVITY_MPS2 * 1e-3),
];

/// The factor of a unit to m/s2.
pub fn unit_factor(unit: &str) -> Option<f64> {
    ACCELERATION_UNITS
        .iter()
        .find(|(u, _)| *u == unit)
        .map(|(_, f)| *f)
}

/// Numeric time units with their factor to s.
pub const TIME_UNITS: [(&str, f64); 4] = [("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    rate_hz: Option<f64>,
    #[serde(default)]
    signal: Vec<RawSignal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSignal {
    topic: String,
    field: String,
    location: String,
    kind: Kind,
    axis: Axis,
    unit: String,
    time_field: Option<String>,
    time_unit: Option<String>,
    x_m: Option<f64>,
    offset_m: Option<f64>,
}

/// One mapped signal, validated.
#[derive(Clone, Debug)]
pub struct MappedSignal {
    /// Its index in the map (`signal[i]` in messages).
    pub index: usize,
    /// The topic.
    pub topic: String,
    /// The field path as written.
    pub field: String,
    /// The field path, parsed.
    pub path: Vec<PathStep>,
    /// The location name.
    pub location: String,
    /// Which metrics apply.
    pub kind: Kind,
    /// The axis.
    pub axis: Axis,
    /// The unit as written.
    pub unit: String,
    /// Its factor to m/s2.
    pub to_mps2: f64,
    /// The time field, parsed, when the time is not the log time.
    pub time_path: Option<Vec<PathStep>>,
    /// The time field as written.
    pub time_field: Option<String>,
    /// Factor of a numeric time field to s.
    pub time_to_s: f64,
    /// Position along the deck, m.
    pub x_m: Option<f64>,
    /// Offset across the deck from its axis, m (+y).
    pub offset_m: Option<f64>,
}

/// A validated channel map.
#[derive(Clone, Debug)]
pub struct ChannelMap {
    /// Where it came from.
    pub path: std::path::PathBuf,
    /// The rate irregular signals are resampled to (default: from their median step).
    pub rate_hz: Option<f64>,
    /// The signals.
    pub signals: Vec<MappedSignal>,
}

impl ChannelMap {
    /// Reads and validates a map file.
    pub fn read(path: impl AsRef<Path>) -> Result<ChannelMap, ConfigError> {
        ChannelMap::parse(&SourceFile::read(path)?)
    }

    /// Validates a map held in memory.
    pub fn parse(src: &SourceFile) -> Result<ChannelMap, ConfigError> {
        let raw: RawMap = src.parse()?;
        if raw.signal.is_empty() {
            return Err(src.error_at("signal", "the map names no [[signal]]"));
        }
        if let Some(r) = raw.rate_hz
            && !(r.is_finite() && r > 0.0)
        {
            return Err(src.error_at("rate_hz", format!("{r} is not a positive rate in Hz")));
        }
        let mut signals = Vec::new();
        for (i, s) in raw.signal.into_iter().enumerate() {
            let at = |f: &str| format!("signal[{i}].{f}");
            let path = parse_path(&s.field).map_err(|e| src.error_at(at("field"), e))?;
            let to_mps2 = unit_factor(&s.unit).ok_or_else(|| {
                src.error_at(
                    at("unit"),
                    format!(
                        "unit `{}` is not known; use one of: {}",
                        s.unit,
                        ACCELERATION_UNITS.map(|(u, _)| u).join(", ")
                    ),
                )
            })?;
            let time_path = match &s.time_field {
                Some(t) => Some(parse_path(t).map_err(|e| src.error_at(at("time_field"), e))?),
                None => None,
            };
            let time_to_s = match &s.time_unit {
                None => 1.0,
                Some(u) => TIME_UNITS
                    .iter()
                    .find(|(n, _)| n == u)
                    .map(|(_, f)| *f)
                    .ok_or_else(|| {
                        src.error_at(
                            at("time_unit"),
                            format!("time unit `{u}` is not known; use one of: s, ms, us, ns"),
                        )
                    })?,
            };
            if s.time_unit.is_some() && s.time_field.is_none() {
                return Err(src.error_at(
                    at("time_unit"),
                    "time_unit needs a time_field (the log time is always ns)",
                ));
            }
            for (name, value) in [("x_m", s.x_m), ("offset_m", s.offset_m)] {
                if let Some(v) = value.filter(|v| !v.is_finite()) {
                    let message = format!("{name} = {v}: expected a finite position, m");
                    return Err(src.error_at(at(name), message));
                }
            }
            if s.location.trim().is_empty() {
                return Err(src.error_at(at("location"), "the location name is empty"));
            }
            signals.push(MappedSignal {
                index: i,
                topic: s.topic,
                field: s.field,
                path,
                location: s.location,
                kind: s.kind,
                axis: s.axis,
                unit: s.unit,
                to_mps2,
                time_path,
                time_field: s.time_field,
                time_to_s,
                x_m: s.x_m,
                offset_m: s.offset_m,
            });
        }
        for (i, a) in signals.iter().enumerate() {
            if let Some(b) = signals[..i]
                .iter()
                .find(|b| b.location == a.location && b.axis == a.axis)
            {
                return Err(src.error_at(
                    format!("signal[{i}].location"),
                    format!(
                        "location `{}` axis {} is already mapped by signal[{}]",
                        a.location,
                        a.axis.name(),
                        b.index
                    ),
                ));
            }
        }
        Ok(ChannelMap {
            path: src.path.clone(),
            rate_hz: raw.rate_hz,
            signals,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<ChannelMap, ConfigError> {
        ChannelMap::parse(&SourceFile::from_text("map.toml", text))
    }

    const OK: &str = "[[signal]]\ntopic = \"/s\"\nfield = \"accel.z\"\nlocation = \"seat\"\nkind = \"seat\"\naxis = \"vertical\"\nunit = \"g\"\n";

    #[test]
    fn a_good_map() {
        let m = parse(OK).unwrap();
        assert_eq!(m.signals.len(), 1);
        assert_eq!(m.signals[0].to_mps2, 9.80665);
        assert_eq!(m.signals[0].path.len(), 2);
    }

    #[test]
    fn unknown_unit_is_located() {
        let e = parse(&OK.replace("\"g\"", "\"ft/s2\""))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("map.toml:7:"), "{e}");
        assert!(e.contains("unit `ft/s2` is not known"), "{e}");
    }

    #[test]
    fn bad_kind_axis_and_path() {
        let e = parse(&OK.replace("kind = \"seat\"", "kind = \"floor\""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("floor"), "{e}");
        let e = parse(&OK.replace("accel.z", "accel.["))
            .unwrap_err()
            .to_string();
        assert!(e.contains("signal[0].field"), "{e}");
        let e = parse("rate_hz = 100\n").unwrap_err().to_string();
        assert!(e.contains("no [[signal]]"), "{e}");
        let twice = format!("{OK}{OK}");
        let e = parse(&twice).unwrap_err().to_string();
        assert!(e.contains("already mapped"), "{e}");
    }
}
