//! Planning-time checks of `[analysis.safety]` against the bridge and the sweep: the zone
//! resolved to a range of x (`bridge`: the deck path; a name: the bridge file's `[deck] zones`),
//! inside the road; the low-pass cut-off below every logged Nyquist frequency; the hold time
//! shorter than the fastest stay in the zone. Errors are (field, message) for the pipeline's
//! located error.

use crate::analysis::safety::{SafetySettings, ZoneSetting};
use crate::model::Bridge;
use crate::simulate::EmbeddedFile;
use crate::units;

use crate::pipeline::spec::keys::{Axis, VEHICLE_KEY};

/// The logged rates of the sweep: `simulation.log_rate_hz` and the values of a sweep over it.
pub fn log_rates_hz(simulation: &toml::Table, axes: &[Axis]) -> Vec<f64> {
    let as_f64 = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let mut rates: Vec<f64> = simulation
        .get("log_rate_hz")
        .and_then(as_f64)
        .into_iter()
        .collect();
    for a in axes.iter().filter(|a| a.key == "simulation.log_rate_hz") {
        rates.extend(a.values.iter().filter_map(as_f64));
    }
    rates
}

/// The swept vehicle speeds, km/h.
pub fn vehicle_speeds_kmh(axes: &[Axis]) -> Vec<f64> {
    axes.iter()
        .filter(|a| a.key == VEHICLE_KEY)
        .flat_map(|a| a.values.iter().filter_map(|v| v.as_float()))
        .collect()
}

/// The zone as a named range of x, after the checks of the module doc.
pub fn resolve(
    s: &SafetySettings,
    bridge_file: &EmbeddedFile,
    log_rates_hz: &[f64],
    vehicle_speeds_kmh: &[f64],
) -> Result<ZoneSetting, (&'static str, String)> {
    if let Some(fc) = s.cutoff_hz()
        && let Some(rate) = log_rates_hz.iter().copied().reduce(f64::min)
        && fc >= rate / 2.0
    {
        return Err((
            "analysis.safety.lowpass_hz",
            format!(
                "{fc} Hz: expected a cut-off below the log's Nyquist frequency {} Hz (simulation.log_rate_hz = {rate})",
                rate / 2.0
            ),
        ));
    }
    let bridge = Bridge::from_source(&bridge_file.source())
        .map_err(|e| ("bridge", format!("the bridge file does not read: {e}")))?;
    let deck = bridge
        .deck
        .as_ref()
        .ok_or(("bridge", "the bridge file has no [deck]".to_string()))?;
    let x0 = bridge.nodes[deck.path[0]].x_m;
    let x1 = bridge.nodes[*deck.path.last().expect("a validated path")].x_m;
    let (road0, road1) = (
        x0 - deck.approach_west_length_m,
        x1 + deck.approach_east_length_m,
    );
    let (name, from_m, to_m) = match &s.zone {
        ZoneSetting::Name(n) if n == "path" => ("path".to_string(), road0, road1),
        ZoneSetting::Name(n) if n == "bridge" => ("bridge".to_string(), x0, x1),
        ZoneSetting::Name(n) => match deck.zones.iter().find(|z| &z.name == n) {
            Some(z) => (n.clone(), z.from_m, z.to_m),
            None => {
                let known: Vec<&str> = deck.zones.iter().map(|z| z.name.as_str()).collect();
                return Err((
                    "analysis.safety.zone",
                    format!(
                        "`{n}`: expected `path`, `bridge`, a `[deck] zones` name of {} ({known:?}) or {{ from_m, to_m }}",
                        bridge_file.file
                    ),
                ));
            }
        },
        ZoneSetting::Range { name, from_m, to_m } => (
            name.clone().unwrap_or_else(|| format!("x_{from_m}-{to_m}")),
            *from_m,
            *to_m,
        ),
    };
    if !(from_m >= road0 && to_m <= road1) {
        return Err((
            "analysis.safety.zone",
            format!(
                "`{name}` [{from_m}, {to_m}] m lies outside the vehicle's path: the road covers [{road0}, {road1}] m"
            ),
        ));
    }
    if let Some(v_kmh) = vehicle_speeds_kmh.iter().copied().reduce(f64::max) {
        let stay_s = (to_m - from_m) / units::kmh_to_mps(v_kmh);
        if s.min_duration_s > stay_s {
            return Err((
                "analysis.safety.min_duration_s",
                format!(
                    "{} s: longer than the crossing of zone `{name}` ({} m at {v_kmh} km/h: {stay_s:.3} s)",
                    s.min_duration_s,
                    to_m - from_m
                ),
            ));
        }
    }
    // `path` stays unbounded (the whole record); the others become ranges.
    Ok(if name == "path" {
        ZoneSetting::Name(name)
    } else {
        ZoneSetting::Range {
            name: Some(name),
            from_m,
            to_m,
        }
    })
}
