//! The `safety` rows: load transfer ratios per axle and for the vehicle (paper eq. 15), wheel
//! lift-offs, and the stated overturning criterion (`[analysis.safety]`, defaults and sources in
//! `data/safety/criterion.toml`) beside the raw one.
//!
//! - Raw: the LTR of the tyre loads as logged, sample by sample, over the whole path (what the
//!   paper plots): `ltr_max`, `ltr_min`.
//! - Stated: the tyre loads low-pass filtered ([`crate::signal::lowpass_zero_phase`], or not),
//!   the LTR per axle, then the largest level of |LTR| held for `min_duration_s` while the
//!   vehicle's centre of gravity (`/vehicle/position`) is in the zone
//!   ([`crate::signal::held_abs_max`]): `criterion_ltr`, with the settings in the row.
//!
//! Wheels are labelled `<axle>_left` / `<axle>_right` (left = leeward, +y); a lift-off is a
//! vertical force <= 0 (with the unilateral contact the force is exactly 0 while a tyre is off).

use serde::{Deserialize, Serialize};

use super::AnalysisError;
use super::extract::{TyreForces, VehiclePath};
use crate::signal;
use crate::table::SafetyRow;

/// The defaults of `[analysis.safety]`, with their sources.
pub const CRITERION_DEFAULTS: &str = include_str!("../../data/safety/criterion.toml");

/// A low-pass cut-off in Hz, or the word `none`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum LowPass {
    /// Cut-off, Hz.
    Hz(f64),
    /// `none` (any other word is an error of [`SafetySettings::check`]).
    Word(String),
}

/// The zone judged: `path`, `bridge`, a `[deck] zones` name of the bridge file, or a range.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum ZoneSetting {
    /// `path`, `bridge` or a zone name of the bridge file.
    Name(String),
    /// A range of x, m (the pipeline resolves names to this, keeping the name).
    Range {
        /// The name reported in the tables (default `x_from-to`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Start, m.
        from_m: f64,
        /// End, m.
        to_m: f64,
    },
}

/// `[analysis.safety]` as written (every field optional; defaults from
/// [`CRITERION_DEFAULTS`]).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SafetySettings {
    /// The axles judged (`front`, `rear`), or `["any"]`: every axle and the vehicle.
    pub axles: Vec<String>,
    /// Low-pass cut-off on the tyre loads, Hz, or `"none"`.
    pub lowpass_hz: LowPass,
    /// The time the threshold must be held, s.
    pub min_duration_s: f64,
    /// The zone judged.
    pub zone: ZoneSetting,
    /// The probability of the fragility curve's critical wind speed, in (0, 1).
    pub probability: f64,
}

/// The data file's form: every field required.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Defaults {
    axles: Vec<String>,
    lowpass_hz: LowPass,
    min_duration_s: f64,
    zone: ZoneSetting,
    probability: f64,
}

impl Default for SafetySettings {
    fn default() -> Self {
        let d: Defaults = toml::from_str(CRITERION_DEFAULTS)
            .expect("data/safety/criterion.toml is embedded and tested");
        SafetySettings {
            axles: d.axles,
            lowpass_hz: d.lowpass_hz,
            min_duration_s: d.min_duration_s,
            zone: d.zone,
            probability: d.probability,
        }
    }
}

/// A range of x along the road (unbounded ends: `None`), with its name.
#[derive(Clone, Debug, PartialEq)]
pub struct Zone {
    /// `path`, `bridge`, a bridge-file zone, or `x_<from>-<to>`.
    pub name: String,
    /// Start, m.
    pub from_m: Option<f64>,
    /// End, m.
    pub to_m: Option<f64>,
}

impl Zone {
    /// The whole path.
    pub fn path() -> Zone {
        Zone {
            name: "path".into(),
            from_m: None,
            to_m: None,
        }
    }

    /// Whether x lies in the zone (ends included).
    pub fn contains(&self, x_m: f64) -> bool {
        self.from_m.is_none_or(|a| x_m >= a) && self.to_m.is_none_or(|b| x_m <= b)
    }

    fn bounded(&self) -> bool {
        self.from_m.is_some() || self.to_m.is_some()
    }
}

/// The stated criterion, resolved to numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct SafetyCriterion {
    /// The axles judged (`any`: every axle and the vehicle).
    pub axles: Vec<String>,
    /// Low-pass cut-off on the tyre loads, Hz (none: unfiltered).
    pub lowpass_hz: Option<f64>,
    /// Hold time, s.
    pub min_duration_s: f64,
    /// The zone.
    pub zone: Zone,
}

impl Default for SafetyCriterion {
    /// The defaults of the data file over the whole path (a log analysed without its bridge
    /// file: `wvbi analyze`).
    fn default() -> Self {
        let mut c = SafetySettings::default().criterion();
        c.zone = Zone::path();
        c
    }
}

impl SafetyCriterion {
    /// The raw criterion: every axle and the vehicle, unfiltered, one sample, the whole path.
    pub fn raw() -> SafetyCriterion {
        SafetyCriterion {
            axles: vec!["any".into()],
            lowpass_hz: None,
            min_duration_s: 0.0,
            zone: Zone::path(),
        }
    }

    /// Whether an axle of the `safety` table is judged.
    pub fn judges(&self, axle: &str) -> bool {
        self.axles.iter().any(|a| a == "any" || a == axle)
    }

    /// The `axle` column of `critical_wind`: the judged axles joined by `+`.
    pub fn axle_label(&self) -> String {
        self.axles.join("+")
    }
}

impl SafetySettings {
    /// The checks that need neither the bridge nor the log: (field, message) of the first
    /// failure.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if self.axles.is_empty() || self.axles.iter().any(|a| a.trim().is_empty()) {
            return Err((
                "analysis.safety.axles",
                format!(
                    "{:?}: expected a non-empty list of axle names, or [\"any\"]",
                    self.axles
                ),
            ));
        }
        match &self.lowpass_hz {
            LowPass::Hz(f) if !(f.is_finite() && *f > 0.0) => {
                return Err((
                    "analysis.safety.lowpass_hz",
                    format!("{f}: expected a positive cut-off in Hz, or \"none\""),
                ));
            }
            LowPass::Word(w) if w != "none" => {
                return Err((
                    "analysis.safety.lowpass_hz",
                    format!("`{w}`: expected a positive cut-off in Hz, or \"none\""),
                ));
            }
            _ => {}
        }
        if !(self.min_duration_s.is_finite() && self.min_duration_s >= 0.0) {
            return Err((
                "analysis.safety.min_duration_s",
                format!("{}: expected a duration >= 0 s", self.min_duration_s),
            ));
        }
        if !(self.probability > 0.0 && self.probability < 1.0) {
            return Err((
                "analysis.safety.probability",
                format!("{}: expected a probability in (0, 1)", self.probability),
            ));
        }
        if let ZoneSetting::Range { from_m, to_m, .. } = &self.zone
            && !(from_m.is_finite() && to_m.is_finite() && from_m < to_m)
        {
            return Err((
                "analysis.safety.zone",
                format!("[{from_m}, {to_m}] m: expected from_m < to_m"),
            ));
        }
        Ok(())
    }

    /// The cut-off, Hz (none: unfiltered).
    pub fn cutoff_hz(&self) -> Option<f64> {
        match self.lowpass_hz {
            LowPass::Hz(f) => Some(f),
            LowPass::Word(_) => None,
        }
    }

    /// The criterion; a zone name other than `path` must have been resolved to a range (the
    /// pipeline does it from the bridge file) and is otherwise kept unbounded under its name.
    pub fn criterion(&self) -> SafetyCriterion {
        let zone = match &self.zone {
            ZoneSetting::Name(n) => Zone {
                name: n.clone(),
                from_m: None,
                to_m: None,
            },
            ZoneSetting::Range { name, from_m, to_m } => Zone {
                name: name.clone().unwrap_or_else(|| format!("x_{from_m}-{to_m}")),
                from_m: Some(*from_m),
                to_m: Some(*to_m),
            },
        };
        SafetyCriterion {
            axles: self.axles.clone(),
            lowpass_hz: self.cutoff_hz(),
            min_duration_s: self.min_duration_s,
            zone,
        }
    }
}

fn setting(setting: &'static str, value: String, message: String) -> AnalysisError {
    AnalysisError::Setting {
        setting,
        value,
        message,
    }
}

/// The samples judged: in the zone (every sample for the whole path).
fn zone_mask(
    c: &SafetyCriterion,
    n: usize,
    x_m: Option<&[f64]>,
) -> Result<Vec<bool>, AnalysisError> {
    let zone_text = || {
        format!(
            "{} [{}, {}] m",
            c.zone.name,
            c.zone.from_m.map_or("-inf".into(), |v| v.to_string()),
            c.zone.to_m.map_or("inf".into(), |v| v.to_string())
        )
    };
    if !c.zone.bounded() {
        return Ok(vec![true; n]);
    }
    let Some(x) = x_m else {
        return Err(setting(
            "analysis.safety.zone",
            zone_text(),
            "the log has no vehicle position (/vehicle/position): only the whole path can be judged".into(),
        ));
    };
    let mask: Vec<bool> = x.iter().map(|x| c.zone.contains(*x)).collect();
    if !mask.iter().any(|b| *b) {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        return Err(setting(
            "analysis.safety.zone",
            zone_text(),
            format!("the zone lies outside the vehicle's path [{lo}, {hi}] m"),
        ));
    }
    Ok(mask)
}

fn longest_run(mask: &[bool]) -> usize {
    let (mut best, mut cur) = (0, 0);
    for b in mask {
        cur = if *b { cur + 1 } else { 0 };
        best = best.max(cur);
    }
    best
}

/// The safety rows of one run: one per axle and one `vehicle` row.
pub fn safety_rows(
    run_id: &str,
    t: &TyreForces,
    path: Option<&VehiclePath>,
    criterion: &SafetyCriterion,
    notes: &mut Vec<String>,
) -> Result<Vec<SafetyRow>, AnalysisError> {
    let mut wheels = Vec::new();
    for (name, forces) in t.wheels.iter().zip(&t.vertical_n) {
        let (axle, side) = if let Some(a) = name.strip_suffix("_left") {
            (a, signal::Side::Leeward)
        } else if let Some(a) = name.strip_suffix("_right") {
            (a, signal::Side::Windward)
        } else {
            notes.push(format!(
                "tyre force label `{name}` is not <axle>_left or <axle>_right: no safety rows"
            ));
            return Ok(Vec::new());
        };
        wheels.push(signal::Wheel {
            name,
            axle,
            side,
            vertical_n: forces,
        });
    }
    if wheels.is_empty() {
        return Ok(Vec::new());
    }
    let (fs, t0) = (t.sample_rate_hz, t.start_s);
    let n = t.vertical_n[0].len();
    let x_m: Option<Vec<f64>> =
        path.and_then(|p| (0..n).map(|k| p.x_at(t0 + k as f64 / fs)).collect());
    let ltr_error = |what: &str| {
        let what = format!("/vehicle/tyre/force ({what})");
        move |source| AnalysisError::Signal { what, source }
    };
    let options = signal::LtrOptions::default();
    let raw = signal::load_transfer(&wheels, fs, t0, x_m.as_deref(), &options)
        .map_err(ltr_error("load transfer ratio"))?;
    // The stated criterion's LTR: from the filtered loads.
    let filtered: Option<Vec<Vec<f64>>> = match criterion.lowpass_hz {
        None => None,
        Some(fc) => {
            if fc.partial_cmp(&(fs / 2.0)) != Some(std::cmp::Ordering::Less) {
                return Err(setting(
                    "analysis.safety.lowpass_hz",
                    fc.to_string(),
                    format!(
                        "the cut-off must lie below the log's Nyquist frequency {} Hz (tyre forces at {fs} Hz)",
                        fs / 2.0
                    ),
                ));
            }
            let f = wheels
                .iter()
                .map(|w| signal::lowpass_zero_phase(w.vertical_n, fs, fc))
                .collect::<Result<Vec<_>, _>>()
                .map_err(ltr_error("low-pass of the tyre loads"))?;
            Some(f)
        }
    };
    let stated = match &filtered {
        None => raw.clone(),
        Some(f) => {
            let w: Vec<signal::Wheel> = wheels
                .iter()
                .zip(f)
                .map(|(w, v)| signal::Wheel {
                    vertical_n: v,
                    ..*w
                })
                .collect();
            signal::load_transfer(&w, fs, t0, x_m.as_deref(), &options)
                .map_err(ltr_error("load transfer ratio of the filtered loads"))?
        }
    };
    let mask = zone_mask(criterion, n, x_m.as_deref())?;
    let hold = signal::hold_samples(criterion.min_duration_s, fs);
    let longest = longest_run(&mask);
    if hold > longest {
        return Err(setting(
            "analysis.safety.min_duration_s",
            criterion.min_duration_s.to_string(),
            format!(
                "longer than the vehicle's longest stay in zone `{}` ({} s)",
                criterion.zone.name,
                longest as f64 / fs
            ),
        ));
    }
    raw.into_iter()
        .zip(stated)
        .map(|(a, s)| {
            // The extreme of largest magnitude, whichever its sign.
            let worst = if a.max.value.abs() >= a.min.value.abs() {
                a.max
            } else {
                a.min
            };
            let first = a
                .lift_offs
                .iter()
                .map(|l| l.start_time_s)
                .min_by(f64::total_cmp);
            let longest = a.lift_offs.iter().reduce(|best, l| {
                if l.duration_s > best.duration_s {
                    l
                } else {
                    best
                }
            });
            let location = x_m
                .as_deref()
                .and_then(|x| signal::path_location(&a.ltr, x, signal::LOCATION_WINDOW_M));
            let (level, at) = signal::held_abs_max(&s.ltr, &mask, hold)
                .expect("a window fits: checked against the longest stay in the zone");
            Ok(SafetyRow {
                run_id: run_id.to_string(),
                axle: a.axle.clone(),
                ltr_max: a.max.value,
                ltr_min: a.min.value,
                time_of_max_s: worst.time_s,
                x_of_max_m: worst.x_m,
                ltr_window_x_m: location.map(|l| l.window_centre_m),
                ltr_window_mean: location.map(|l| l.window_mean),
                ltr_high_from_m: location.map(|l| l.high_from_m),
                ltr_high_to_m: location.map(|l| l.high_to_m),
                lift_off: !a.lift_offs.is_empty(),
                lift_off_events: a.lift_offs.len() as i64,
                first_lift_off_s: first,
                longest_lift_off_s: longest.map(|l| l.duration_s),
                x_of_longest_lift_off_m: longest.and_then(|l| l.start_x_m),
                judged: criterion.judges(&a.axle),
                criterion_ltr: level,
                criterion_time_s: t0 + at as f64 / fs,
                criterion_x_m: x_m.as_ref().map(|x| x[at]),
                criterion_lowpass_hz: criterion.lowpass_hz,
                criterion_min_duration_s: criterion.min_duration_s,
                criterion_zone: criterion.zone.name.clone(),
                criterion_zone_from_m: criterion.zone.from_m,
                criterion_zone_to_m: criterion.zone.to_m,
            })
        })
        .collect()
}

/// The largest |LTR| of a run's safety rows for `axle` (`any`: every row): the raw criterion.
pub fn max_abs_ltr<'a>(rows: impl Iterator<Item = &'a SafetyRow>, axle: &str) -> Option<f64> {
    rows.filter(|r| axle == "any" || r.axle == axle)
        .map(|r| r.ltr_max.abs().max(r.ltr_min.abs()))
        .reduce(f64::max)
}

/// The stated criterion's value of a run: the largest `criterion_ltr` of its judged rows.
pub fn stated_value<'a>(rows: impl Iterator<Item = &'a SafetyRow>) -> Option<f64> {
    rows.filter(|r| r.judged)
        .map(|r| r.criterion_ltr)
        .reduce(f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_data_file_defaults_are_valid() {
        let d = SafetySettings::default();
        assert_eq!(d.check(), Ok(()));
        assert_eq!(d.cutoff_hz(), Some(2.0));
        assert_eq!(d.zone, ZoneSetting::Name("bridge".into()));
        let c = SafetyCriterion::default();
        assert_eq!(c.zone, Zone::path());
        assert!(c.judges("rear") && !c.judges("vehicle"));
        assert!(SafetyCriterion::raw().judges("vehicle"));
    }
}
