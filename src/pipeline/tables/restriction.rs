//! The rule that turns a wind management plan's numbers (table `wind_management`) into the
//! lines an operator publishes (table `wind_restrictions`), with the settings of
//! `[analysis.wind_management]` (pipelines/README.md):
//!
//! 1. A row's limit is the anemometer wind at which its speed stops being acceptable: the wind
//!    at which the probability of overturning reaches `probability` (status `within_range`, or
//!    `bracketed`: the observed bracket's lower end), or, when `limits_from` has
//!    `driver_comfort`, the wind at which the driver's comfort reaches the class of
//!    `driver_comfort_rank`, whichever is lower. `above_range` (not reached up to the highest
//!    simulated wind) is no limit; `below_range` (reached at or below the lowest simulated wind)
//!    is a limit at every simulated wind. A comfort limit reached without wind (the road, not
//!    the wind) is no wind limit.
//! 2. The worst row governs: a group's (its classes, every lane, direction and other swept
//!    parameter) limit at a speed is the lowest of its rows'.
//! 3. Vehicles may drive slower than the limit, so a speed limit holds only while every limit at
//!    or below it holds: the wind at which limit s ends is the lowest group limit over the
//!    speed limits <= s.
//! 4. Thresholds are rounded down to a multiple of `rounding_mps` ("above 14 m/s" for 14.7);
//!    limits that end at the same rounded wind give one line (the stricter outcome).
//! 5. The lines, ascending in wind: "above X m/s: G at most S km/h", ..., "above Y m/s: closed
//!    to G"; a group no row limits: "no restriction up to the highest simulated wind"; one whose
//!    slowest limit is never reached ends with "not closed up to the highest simulated wind".
//! 6. Pedestrians (the deck's comfort against Irwin's curve) get their own lines: not a vehicle
//!    restriction, the lowest wind over every row.

use std::cmp::Ordering;

use crate::pipeline::spec::wind_management::WindManagementSettings;
use crate::table::{WindManagementRow, WindRestrictionRow};

/// Where a limit lies in the simulated winds.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Limit {
    /// At or below the lowest simulated wind.
    Below,
    /// At this anemometer wind, m/s.
    At(f64),
    /// Not up to the highest simulated wind.
    Above,
}

impl Limit {
    fn cmp(&self, other: &Limit) -> Ordering {
        let key = |l: &Limit| match l {
            Limit::Below => (0, 0.0),
            Limit::At(w) => (1, *w),
            Limit::Above => (2, 0.0),
        };
        let (a, b) = (key(self), key(other));
        a.0.cmp(&b.0).then(a.1.total_cmp(&b.1))
    }

    fn rounded(self, step: f64) -> Limit {
        match self {
            Limit::At(w) => Limit::At((w / step).floor() * step),
            other => other,
        }
    }
}

/// A limit with what sets it.
#[derive(Clone, Debug)]
struct Governed {
    limit: Limit,
    by: &'static str,
    row: String,
}

fn describe_row(r: &WindManagementRow) -> String {
    let mut parts = vec![r.vehicle_class.clone(), r.lane.clone(), r.direction.clone()];
    if let Ok(serde_json::Value::Object(m)) = serde_json::from_str(&r.group_json) {
        for (k, v) in m {
            if !crate::pipeline::spec::fleet::FACT_KEYS.contains(&k.as_str()) {
                parts.push(format!("{k} = {}", v.as_str().unwrap_or_default()));
            }
        }
    }
    format!("{}, {} km/h", parts.join(", "), r.vehicle_speed_kmh)
}

fn row_limit(r: &WindManagementRow, s: &WindManagementSettings) -> Governed {
    let safety = match r.status.as_str() {
        "within_range" | "bracketed" => r.anemometer_wind_mps.map_or(Limit::Above, Limit::At),
        "below_range" => Limit::Below,
        _ => Limit::Above,
    };
    let driver = match (r.driver_comfort_status.as_str(), r.driver_comfort_wind_mps) {
        ("within_range", Some(w)) if s.limits_from.iter().any(|l| l == "driver_comfort") => {
            Limit::At(w)
        }
        _ => Limit::Above,
    };
    let use_safety = s.limits_from.iter().any(|l| l == "safety");
    let (limit, by) = match (use_safety, driver.cmp(&safety)) {
        (true, Ordering::Less) | (false, _) => (driver, "driver_comfort"),
        (true, _) => (safety, "safety"),
    };
    Governed {
        limit,
        by: if limit == Limit::Above { "none" } else { by },
        row: describe_row(r),
    }
}

fn min_governed(a: Governed, b: Governed) -> Governed {
    if b.limit.cmp(&a.limit) == Ordering::Less {
        b
    } else {
        a
    }
}

/// The groups of the plan: the settings' groups, then each class in no group, in fleet order.
pub fn groups(s: &WindManagementSettings, classes: &[String]) -> Vec<(String, Vec<String>)> {
    let mut out: Vec<(String, Vec<String>)> = s
        .groups
        .iter()
        .map(|g| (g.name.clone(), g.classes.clone()))
        .collect();
    for c in classes {
        if !s.groups.iter().any(|g| g.classes.contains(c)) {
            out.push((c.clone(), vec![c.clone()]));
        }
    }
    out
}

/// A wind for the text: to 0.1 m/s (whole thresholds print as integers).
fn wind_text(w: f64) -> String {
    format!("{}", (w * 10.0).round() / 10.0)
}

/// The restriction lines of the plan. `speed_limits_kmh` descending; `classes` the fleet's.
pub fn restrictions(
    rows: &[WindManagementRow],
    s: &WindManagementSettings,
    speed_limits_kmh: &[f64],
    classes: &[String],
) -> Vec<WindRestrictionRow> {
    let lowest = rows
        .iter()
        .map(|r| r.lowest_simulated_wind_mps)
        .fold(f64::INFINITY, f64::min);
    let highest = rows
        .iter()
        .map(|r| r.highest_simulated_wind_mps)
        .fold(0.0, f64::max);
    let mut out = Vec::new();
    for (name, members) in groups(s, classes) {
        let mut lines: Vec<WindRestrictionRow> = Vec::new();
        let mut push = |bound: &str, from: Option<f64>, max: Option<f64>, g: &Governed, text| {
            lines.push(WindRestrictionRow {
                group: name.clone(),
                classes: members.join(", "),
                line: 0,
                bound: bound.into(),
                from_wind_mps: from,
                max_speed_kmh: max,
                governed_by: g.by.into(),
                governing: g.row.clone(),
                text,
            });
        };
        // Steps 1-2: the group's limit per speed limit (descending).
        let per_speed: Vec<Governed> = speed_limits_kmh
            .iter()
            .map(|v| {
                rows.iter()
                    .filter(|r| r.vehicle_speed_kmh == *v && members.contains(&r.vehicle_class))
                    .map(|r| row_limit(r, s))
                    .reduce(min_governed)
                    .unwrap_or(Governed {
                        limit: Limit::Above,
                        by: "none",
                        row: String::new(),
                    })
            })
            .collect();
        // Step 3: limit s ends at the lowest limit over the speeds <= s; step 4: rounded down.
        let ends: Vec<Governed> = (0..per_speed.len())
            .map(|i| {
                let g = per_speed[i..]
                    .iter()
                    .cloned()
                    .reduce(min_governed)
                    .expect("not empty");
                Governed {
                    limit: g.limit.rounded(s.rounding_mps),
                    ..g
                }
            })
            .collect();
        let none = Governed {
            limit: Limit::Above,
            by: "none",
            row: String::new(),
        };
        if ends.first().is_none_or(|g| g.limit == Limit::Above) {
            push(
                "none",
                None,
                None,
                &none,
                format!(
                    "{name}: no restriction up to the highest simulated wind ({} m/s)",
                    wind_text(highest)
                ),
            );
        }
        // Step 5: one line per distinct end, ascending.
        let mut i = 0;
        while i < ends.len() && ends[i].limit != Limit::Above {
            let mut j = i;
            while j + 1 < ends.len() && ends[j + 1].limit == ends[i].limit {
                j += 1;
            }
            let next = speed_limits_kmh.get(j + 1).copied();
            let outcome = match next {
                Some(v) => format!("{name} at most {v} km/h"),
                None => format!("closed to {name}"),
            };
            let by = if ends[i].by == "driver_comfort" {
                " (driver comfort, not safety)"
            } else {
                ""
            };
            match ends[i].limit {
                Limit::At(w) => push(
                    "above",
                    Some(w),
                    next,
                    &ends[i],
                    format!("above {} m/s: {outcome}{by}", wind_text(w)),
                ),
                _ => push(
                    "at_or_below_lowest",
                    Some(lowest),
                    next,
                    &ends[i],
                    format!(
                        "at every simulated wind (the limit is reached at or below the lowest, {} m/s): {outcome}{by}",
                        wind_text(lowest)
                    ),
                ),
            }
            i = j + 1;
        }
        if ends.last().is_some_and(|g| g.limit == Limit::Above)
            && ends.first().is_some_and(|g| g.limit != Limit::Above)
        {
            push(
                "none",
                None,
                None,
                &none,
                format!(
                    "{name}: not closed up to the highest simulated wind ({} m/s)",
                    wind_text(highest)
                ),
            );
        }
        for (k, l) in lines.iter_mut().enumerate() {
            l.line = k as i64;
        }
        out.extend(lines);
    }
    out.extend(pedestrian_lines(rows, s, lowest, highest));
    out
}

/// Step 6: the deck's pedestrian comfort, the lowest wind over every row.
fn pedestrian_lines(
    rows: &[WindManagementRow],
    s: &WindManagementSettings,
    lowest: f64,
    highest: f64,
) -> Vec<WindRestrictionRow> {
    let Some(worst) = rows.iter().min_by(|a, b| {
        let key = |r: &WindManagementRow| match r.pedestrian_comfort_status.as_str() {
            "without_wind" => (0, 0.0),
            "below_range" => (1, 0.0),
            "within_range" => (2, r.pedestrian_comfort_wind_mps.unwrap_or(0.0)),
            "above_range" => (3, 0.0),
            _ => (4, 0.0),
        };
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    }) else {
        return Vec::new();
    };
    let curve = s
        .irwin_multiplier
        .map_or(String::new(), |m| format!(" x {m}"));
    let subject = format!("the deck exceeds Irwin's pedestrian comfort curve{curve}");
    let (bound, from, text) = match (
        worst.pedestrian_comfort_status.as_str(),
        worst.pedestrian_comfort_wind_mps,
    ) {
        ("within_range", Some(w)) => {
            let w = (w / s.rounding_mps).floor() * s.rounding_mps;
            (
                "above",
                Some(w),
                format!(
                    "above {} m/s: {subject} (a footway matter, not a vehicle restriction)",
                    wind_text(w)
                ),
            )
        }
        ("without_wind", _) => (
            "at_or_below_lowest",
            Some(0.0),
            format!("{subject} even without wind (the traffic's own excitation)"),
        ),
        ("below_range", _) => (
            "at_or_below_lowest",
            Some(lowest),
            format!(
                "at every simulated wind (from {} m/s or below): {subject}",
                wind_text(lowest)
            ),
        ),
        ("above_range", _) => (
            "none",
            None,
            format!(
                "pedestrians: the deck stays within Irwin's curve{curve} up to the highest simulated wind ({} m/s)",
                wind_text(highest)
            ),
        ),
        _ => return Vec::new(),
    };
    vec![WindRestrictionRow {
        group: "pedestrians".into(),
        classes: String::new(),
        line: 0,
        bound: bound.into(),
        from_wind_mps: from,
        max_speed_kmh: None,
        governed_by: "pedestrian_comfort".into(),
        governing: if bound == "none" {
            String::new()
        } else {
            describe_row(worst)
        },
        text,
    }]
}
