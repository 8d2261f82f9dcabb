//! The sweep's axes as the pipeline file gives them: `[sweep]` keys, each a list or a range
//! `{ from, to, step }`; the two speeds and the seed checked as such, `analysis.ltr_threshold`
//! as the critical wind curve's thresholds, every other key a dotted path into `[wind]`,
//! `[road]` or `[simulation]` whose every value must make a valid table, or into the bridge or
//! vehicle file ([`file_values`]) whose every value must leave the file valid.

use std::collections::BTreeMap;

use crate::pipeline::error::PipelineError;
use crate::pipeline::spec::fields::Fields;
use crate::pipeline::spec::file_values::{self, FileKey, InputFile};
use crate::pipeline::spec::fleet::FLEET_KEY;
use crate::pipeline::spec::keys::{
    Axis, SEED_KEY, THRESHOLD_KEY, VEHICLE_KEY, WIND_KEY, check_section,
};
use crate::simulate::EmbeddedFile;

/// The axes of `[sweep]`, each checked, no value twice.
pub(super) struct SweepAxes {
    /// `basic_wind_speed_mps` (with 0 first for the no-wind baseline).
    pub wind: Vec<toml::Value>,
    /// `vehicle_speed_kmh`.
    pub vehicle: Vec<toml::Value>,
    /// `seed` (`[0]` when not swept).
    pub seed: Vec<toml::Value>,
    /// The swept settings, in the file's key order.
    pub others: Vec<Axis>,
    /// The LTR thresholds of the critical wind curve.
    pub thresholds: Vec<f64>,
}

/// Parses `[sweep]`: `ltr_threshold` is the analysis' (the thresholds unless swept), with
/// `no_wind_baseline` a basic wind speed 0 is added first; `[wind, road, simulation]` are the
/// pipeline's tables, which each swept value must leave valid.
pub(super) fn parse(
    sweep: &toml::Table,
    (ltr_threshold, no_wind_baseline): (f64, bool),
    [wind, road, simulation]: [&toml::Table; 3],
    files: &Files<'_>,
    f: &Fields<'_>,
) -> Result<SweepAxes, PipelineError> {
    let mut special: BTreeMap<&str, Vec<toml::Value>> = BTreeMap::new();
    let mut others: Vec<Axis> = Vec::new();
    let mut thresholds = vec![ltr_threshold];
    for (key, value) in sweep {
        let keys = ["sweep", key.as_str()];
        let values = axis_values(value).map_err(|m| f.at_keys(&keys, m))?;
        if values.is_empty() {
            return Err(f.at_keys(&keys, "the axis has no values".into()));
        }
        match key.as_str() {
            WIND_KEY | VEHICLE_KEY => {
                let mut floats = Vec::new();
                for v in &values {
                    let x = number(v)
                        .ok_or_else(|| f.at_keys(&keys, format!("value {v}: expected a number")))?;
                    // A vehicle at 0 km/h is parked for `simulation.duration_s`.
                    let parked = simulation.contains_key("duration_s");
                    let ok = if key == WIND_KEY {
                        x >= 0.0
                    } else {
                        x > 0.0 || parked && x == 0.0
                    };
                    if !x.is_finite() || !ok {
                        return Err(f.at_keys(
                            &keys,
                            format!(
                                "value {x}: expected a finite speed {}",
                                if key == WIND_KEY {
                                    ">= 0"
                                } else {
                                    "> 0 (or 0, a parked vehicle, with simulation.duration_s)"
                                }
                            ),
                        ));
                    }
                    if key == VEHICLE_KEY && parked && x != 0.0 {
                        return Err(f.at_keys(
                            &keys,
                            format!(
                                "value {x}: simulation.duration_s is for a parked vehicle: expected 0 km/h (a crossing lasts until the vehicle leaves the road)"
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
                        return Err(f.at_keys(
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
                            return Err(f.at_keys(
                                &keys,
                                format!("value {v}: expected a positive LTR threshold"),
                            ));
                        }
                    }
                }
            }
            _ if FileKey::parse(key).is_some() => {
                let file_key = FileKey::parse(key)
                    .expect("checked")
                    .map_err(|m| f.at_keys(&keys, m))?;
                if let Some(other) = others.iter().find(|a| {
                    FileKey::parse(&a.key)
                        .and_then(Result::ok)
                        .is_some_and(|k| k.file == file_key.file && k.path == file_key.path)
                }) {
                    return Err(f.at_keys(
                        &keys,
                        format!("`{}` already sweeps this field: keep one", other.key),
                    ));
                }
                for v in &values {
                    files
                        .check(&file_key, v)
                        .map_err(|m| f.at_keys(&keys, format!("value {v}: {m}")))?;
                }
                others.push(Axis::new(key, values));
            }
            _ => {
                let (section, rest) = key.split_once('.').unwrap_or((key.as_str(), ""));
                let table = match section {
                    "wind" => wind,
                    "road" => road,
                    "simulation" => simulation,
                    "analysis" => {
                        return Err(f.at_keys(
                            &keys,
                            "analysis settings apply to every run; only `analysis.ltr_threshold` can be swept (it multiplies the critical wind curve, not the runs)".into(),
                        ));
                    }
                    _ => {
                        return Err(f.at_keys(
                            &keys,
                            format!(
                                "unknown sweep key `{key}`: expected `{WIND_KEY}`, `{VEHICLE_KEY}`, `{SEED_KEY}`, `{THRESHOLD_KEY}`, `{FLEET_KEY}` (the fleet), a dotted path into [wind], [road] or [simulation] (e.g. `road.spectrum.class`), or into the bridge or vehicle file (`bridge.sections.deck.area_m2`, `vehicle.body.mass_kg`, `vehicle.aerodynamics.coefficients.roll:scale`)"
                            ),
                        ));
                    }
                };
                if rest.is_empty() {
                    return Err(f.at_keys(
                        &keys,
                        format!("`{key}` is a whole table: sweep one of its fields"),
                    ));
                }
                // Every value must make a valid table.
                for v in &values {
                    let mut t = table.clone();
                    file_values::set_setting(&mut t, rest, v.clone())
                        .and_then(|()| check_section(section, t))
                        .map_err(|m| f.at_keys(&keys, format!("value {v}: {m}")))?;
                }
                others.push(Axis::new(key, values));
            }
        }
    }
    for required in [WIND_KEY, VEHICLE_KEY] {
        if !special.contains_key(required) {
            return Err(f.at(
                "sweep",
                format!("the sweep needs a `{required}` axis (a list or {{ from, to, step }})"),
            ));
        }
    }
    let mut wind_values = special.remove(WIND_KEY).expect("checked");
    if no_wind_baseline && !wind_values.iter().any(|v| number(v) == Some(0.0)) {
        wind_values.insert(0, toml::Value::Float(0.0));
    }
    check_unique(&wind_values).map_err(|m| f.at_keys(&["sweep", WIND_KEY], m))?;
    let vehicle_values = special.remove(VEHICLE_KEY).expect("checked");
    check_unique(&vehicle_values).map_err(|m| f.at_keys(&["sweep", VEHICLE_KEY], m))?;
    let seed_values = special
        .remove(SEED_KEY)
        .unwrap_or_else(|| vec![toml::Value::Integer(0)]);
    check_unique(&seed_values).map_err(|m| f.at_keys(&["sweep", SEED_KEY], m))?;
    for a in &others {
        check_unique(&a.values).map_err(|m| f.at_keys(&["sweep", &a.key], m))?;
    }
    Ok(SweepAxes {
        wind: wind_values,
        vehicle: vehicle_values,
        seed: seed_values,
        others,
        thresholds,
    })
}

/// The files a `bridge.` or `vehicle.` key reaches into, with the paths errors show.
pub(super) struct Files<'a> {
    /// The bridge and its path as errors show it.
    pub bridge: (&'a EmbeddedFile, &'a str),
    /// The vehicles and their paths as errors show them.
    pub vehicles: Vec<(&'a EmbeddedFile, String)>,
}

impl Files<'_> {
    /// Whether one value of a file key leaves every file it reaches valid.
    fn check(&self, key: &FileKey, value: &toml::Value) -> Result<(), String> {
        let files = match key.file {
            InputFile::Bridge => vec![(self.bridge.0, self.bridge.1.to_string())],
            InputFile::Vehicle => self.vehicles.clone(),
        };
        for (file, shown) in files {
            let text = file_values::apply(&file.text, &[(key, value)])
                .map_err(|m| format!("{shown}: {m}"))?;
            file_values::check(key.file, &shown, text)?;
        }
        Ok(())
    }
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
