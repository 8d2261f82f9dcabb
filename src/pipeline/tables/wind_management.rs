//! The wind management plan's tables at aggregate (module doc of `super`): the points, the
//! plan, and the restrictions, from the run outcomes and the comfort tables.

use std::collections::BTreeMap;

use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::plan_file::PlanFile;
use crate::pipeline::spec::wind_management::{WindManagementPlan, WindManagementSettings};
use crate::pipeline::tables::critical::CurvePoint;
use crate::pipeline::tables::restriction;
use crate::signal::{ComfortClass, Fragility, fit_fragility, wilson};
use crate::table::{ComfortRow, ThirdOctaveRow, WindManagementPointRow, WindManagementRow};

/// Where a level is first reached along ascending (wind, value) points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reached {
    /// Between two simulated winds (linear), at this wind.
    Within(f64),
    /// Already at the first point (the no-wind baseline when `true`).
    AtFirst { without_wind: bool },
    /// Not up to the last point.
    Above,
    /// No points.
    NoValues,
}

/// The first wind at which `value >= level` along `points` (ascending wind), linear between the
/// bracketing points.
pub fn first_reached(points: &[(f64, f64)], level: f64) -> Reached {
    match points.iter().position(|p| p.1 >= level) {
        _ if points.is_empty() => Reached::NoValues,
        None => Reached::Above,
        Some(0) => Reached::AtFirst {
            without_wind: points[0].0 == 0.0,
        },
        Some(i) => {
            let ((w0, v0), (w1, v1)) = (points[i - 1], points[i]);
            Reached::Within(w0 + (level - v0) / (v1 - v0) * (w1 - w0))
        }
    }
}

fn reached_status(r: Reached) -> (&'static str, Option<f64>) {
    match r {
        Reached::Within(w) => ("within_range", Some(w)),
        Reached::AtFirst { without_wind: true } => ("without_wind", None),
        Reached::AtFirst {
            without_wind: false,
        } => ("below_range", None),
        Reached::Above => ("above_range", None),
        Reached::NoValues => ("no_values", None),
    }
}

/// The per-run comfort values: the driver's total seat value and the deck's worst Irwin ratio.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunComfort {
    /// sqrt(sum of the seat axes' a_w^2), m/s2.
    pub driver_total_rms_mps2: Option<f64>,
    /// The largest ratio of a control-point band to Irwin's curve.
    pub pedestrian_ratio: Option<f64>,
}

/// The comfort values of every run with comfort rows; `irwin_curves` are the deck curve names
/// of the chosen multiplier.
pub fn run_comfort(
    comfort: &[ComfortRow],
    third_octave: &[ThirdOctaveRow],
    irwin_curves: &[String],
) -> BTreeMap<String, RunComfort> {
    let mut out: BTreeMap<String, RunComfort> = BTreeMap::new();
    let mut squares: BTreeMap<&str, f64> = BTreeMap::new();
    for c in comfort.iter().filter(|c| c.location == "seat") {
        *squares.entry(&c.run_id).or_default() += c.weighted_rms_mps2.powi(2);
    }
    for (id, s) in squares {
        out.entry(id.to_string()).or_default().driver_total_rms_mps2 = Some(s.sqrt());
    }
    for t in third_octave {
        let (Some(curve), Some(ratio)) = (&t.limit_curve, t.ratio_to_limit) else {
            continue;
        };
        if t.location == "seat" || !irwin_curves.contains(curve) {
            continue;
        }
        let e = &mut out.entry(t.run_id.clone()).or_default().pedestrian_ratio;
        *e = Some(e.map_or(ratio, |r: f64| r.max(ratio)));
    }
    out
}

/// One run as the plan's tables see it.
#[derive(Clone, Debug)]
pub struct PlanRun<'a> {
    /// The run's criterion point (group, speed, seed, U_b, value; none: no value).
    pub point: &'a CurvePoint,
    /// Its comfort values (none: no comfort rows).
    pub comfort: Option<RunComfort>,
}

/// The run facts of a group: (vehicle class, lane, direction).
pub type GroupFacts = (String, String, String);

/// The facts of every group of the plan.
pub fn group_facts(plan: &PlanFile) -> BTreeMap<String, GroupFacts> {
    let text = |typed: &BTreeMap<String, crate::table::ParameterValue>, k: &str| match typed.get(k)
    {
        Some(crate::table::ParameterValue::Text(t)) => t.clone(),
        _ => String::new(),
    };
    plan.runs
        .groups()
        .map(|(group, typed)| {
            (
                group.to_string(),
                (
                    text(typed, "vehicle_class"),
                    text(typed, "lane"),
                    text(typed, "direction"),
                ),
            )
        })
        .collect()
}

/// The plan's two tables from the runs (stated criterion at `threshold`).
pub fn plan_tables(
    wm: &WindManagementPlan,
    settings: &WindManagementSettings,
    facts: &BTreeMap<String, GroupFacts>,
    runs: &[PlanRun<'_>],
    threshold: f64,
) -> Result<(Vec<WindManagementRow>, Vec<WindManagementPointRow>), String> {
    // group -> speed -> runs.
    let mut groups: BTreeMap<&str, Vec<(f64, Vec<&PlanRun<'_>>)>> = BTreeMap::new();
    for r in runs {
        let speeds = groups.entry(&r.point.group_json).or_default();
        match speeds
            .iter_mut()
            .find(|(v, _)| *v == r.point.vehicle_speed_kmh)
        {
            Some((_, list)) => list.push(r),
            None => speeds.push((r.point.vehicle_speed_kmh, vec![r])),
        }
    }
    let rank = settings.driver_comfort_rank as usize;
    let driver_class = ComfortClass::ALL[rank];
    let driver_level = crate::signal::COMFORT_THRESHOLDS_MPS2[rank - 1];
    let (mut rows, mut points) = (Vec::new(), Vec::new());
    for (group, mut speeds) in groups {
        speeds.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (class, lane, direction) = facts.get(group).cloned().unwrap_or_default();
        for (speed, list) in speeds {
            if !wm.speed_limits_kmh.contains(&speed) {
                continue;
            }
            let outcomes: Vec<(f64, bool)> = list
                .iter()
                .filter_map(|r| {
                    r.point
                        .max_abs_ltr
                        .map(|v| (r.point.basic_wind_speed_mps, v >= threshold))
                })
                .collect();
            let fit = fit_fragility(&outcomes);
            let mut winds: Vec<f64> = list.iter().map(|r| r.point.basic_wind_speed_mps).collect();
            winds.sort_by(f64::total_cmp);
            winds.dedup();
            let mut driver = Vec::new();
            let mut pedestrian = Vec::new();
            let mut left_out = 0;
            for &u in &winds {
                let at: Vec<&&PlanRun<'_>> = list
                    .iter()
                    .filter(|r| r.point.basic_wind_speed_mps == u)
                    .collect();
                let outcome: Vec<bool> = at
                    .iter()
                    .filter_map(|r| r.point.max_abs_ltr.map(|v| v >= threshold))
                    .collect();
                let (n, k) = (
                    outcome.len() as u64,
                    outcome.iter().filter(|y| **y).count() as u64,
                );
                // Comfort from the runs that do not reach the threshold.
                let standing: Vec<RunComfort> = at
                    .iter()
                    .filter(|r| r.point.max_abs_ltr.is_some_and(|v| v < threshold))
                    .filter_map(|r| r.comfort)
                    .collect();
                left_out += at
                    .iter()
                    .filter(|r| r.point.max_abs_ltr.is_some_and(|v| v >= threshold))
                    .filter(|r| r.comfort.is_some())
                    .count();
                let mean = |values: Vec<f64>| {
                    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
                };
                let seat: Vec<f64> = standing
                    .iter()
                    .filter_map(|c| c.driver_total_rms_mps2)
                    .collect();
                let deck: Vec<f64> = standing.iter().filter_map(|c| c.pedestrian_ratio).collect();
                let (n_seat, n_deck) = (seat.len() as i64, deck.len() as i64);
                let (seat, deck) = (mean(seat), mean(deck));
                let w = wm.reported_mps(u)?;
                if let Some(a) = seat {
                    driver.push((w, a));
                }
                if let Some(r) = deck {
                    pedestrian.push((w, r));
                }
                let class_of = seat
                    .map(|a| ComfortClass::from_weighted_rms(a).map_err(|e| e.to_string()))
                    .transpose()?;
                let (lo, hi) = if n > 0 {
                    wilson(k, n, 0.95)
                } else {
                    (0.0, 1.0)
                };
                points.push(WindManagementPointRow {
                    group_json: group.to_string(),
                    vehicle_class: class.clone(),
                    lane: lane.clone(),
                    direction: direction.clone(),
                    vehicle_speed_kmh: speed,
                    threshold,
                    basic_wind_speed_mps: u,
                    anemometer_wind_mps: w,
                    n_runs: n as i64,
                    n_overturning: k as i64,
                    fraction: (n > 0).then(|| k as f64 / n as f64),
                    wilson_lower: (n > 0).then_some(lo),
                    wilson_upper: (n > 0).then_some(hi),
                    fitted_probability: fit.probability(u),
                    n_comfort_runs: n_seat,
                    driver_total_rms_mps2: seat,
                    driver_comfort_class: class_of.map(|c| c.label().to_string()),
                    driver_comfort_class_rank: class_of.map(|c| c.rank() as i64),
                    n_deck_runs: n_deck,
                    pedestrian_ratio_to_irwin: deck,
                    irwin_multiplier: wm.irwin_multiplier,
                });
            }
            let windy: Vec<f64> = winds.iter().copied().filter(|u| *u > 0.0).collect();
            let (Some(&lowest), Some(&highest)) = (windy.first(), windy.last()) else {
                continue;
            };
            let level = level_wind(&fit, settings.probability, &outcomes, &windy);
            let convert = |u: Option<f64>| u.map(|u| wm.reported_mps(u)).transpose();
            let (driver_status, driver_wind) = reached_status(first_reached(&driver, driver_level));
            let (pedestrian_status, pedestrian_wind) =
                reached_status(first_reached(&pedestrian, 1.0));
            let mut notes: Vec<String> = level.note.into_iter().collect();
            if left_out > 0 {
                notes.push(format!(
                    "{left_out} run(s) reaching the LTR threshold left out of the comfort means"
                ));
            }
            rows.push(WindManagementRow {
                group_json: group.to_string(),
                vehicle_class: class.clone(),
                lane: lane.clone(),
                direction: direction.clone(),
                vehicle_speed_kmh: speed,
                threshold,
                probability: settings.probability,
                status: level.status.to_string(),
                fit_status: fit.status.name().to_string(),
                n_runs: fit.n_runs as i64,
                n_overturning: fit.n_overturning as i64,
                basic_wind_speed_mps: level.wind,
                basic_wind_speed_lower_mps: level.lower,
                basic_wind_speed_upper_mps: level.upper,
                anemometer_wind_mps: convert(level.wind)?,
                anemometer_wind_lower_mps: convert(level.lower)?,
                anemometer_wind_upper_mps: convert(level.upper)?,
                anemometer_statistic: wm.statistic.name(),
                anemometer_height_m: wm.anemometer_height_m,
                lowest_simulated_wind_mps: wm.reported_mps(lowest)?,
                highest_simulated_wind_mps: wm.reported_mps(highest)?,
                driver_comfort_limit_class: driver_class.label().to_string(),
                driver_comfort_wind_mps: driver_wind,
                driver_comfort_status: driver_status.into(),
                pedestrian_comfort_wind_mps: pedestrian_wind,
                pedestrian_comfort_status: pedestrian_status.into(),
                note: (!notes.is_empty()).then(|| notes.join("; ")),
            });
        }
    }
    Ok((rows, points))
}

/// The U_b at which a speed's probability reaches the level.
struct LevelWind {
    status: &'static str,
    wind: Option<f64>,
    lower: Option<f64>,
    upper: Option<f64>,
    note: Option<String>,
}

fn level_wind(fit: &Fragility, p: f64, outcomes: &[(f64, bool)], windy: &[f64]) -> LevelWind {
    use crate::signal::FitStatus;
    let (lowest, highest) = (windy[0], windy[windy.len() - 1]);
    let none = |status, note: String| LevelWind {
        status,
        wind: None,
        lower: None,
        upper: None,
        note: Some(note),
    };
    match fit.status {
        FitStatus::Ok => {
            let u = fit.wind_at(p).expect("a fit");
            let (lo, hi) = fit.wind_interval_at(p, 0.95).unzip();
            if u > highest {
                none(
                    "above_range",
                    format!(
                        "the fit reaches {p} at U_b = {u:.2} m/s, above the highest simulated {highest} m/s: not used"
                    ),
                )
            } else if u < lowest {
                none(
                    "below_range",
                    format!(
                        "the fit reaches {p} at U_b = {u:.2} m/s, below the lowest simulated {lowest} m/s: not used"
                    ),
                )
            } else {
                LevelWind {
                    status: "within_range",
                    wind: Some(u),
                    lower: lo,
                    upper: hi,
                    note: None,
                }
            }
        }
        FitStatus::AllPass | FitStatus::NoRuns => none(
            "above_range",
            format!("no run overturns up to U_b = {highest} m/s"),
        ),
        FitStatus::AllFail | FitStatus::FailsWithoutWind => none(
            "below_range",
            format!("runs overturn at the lowest simulated U_b ({lowest} m/s) or without wind"),
        ),
        FitStatus::Separated(..) | FitStatus::NotIncreasing => {
            // No finite fit: the highest swept U_b below the first with an overturning run.
            let first_fail = windy
                .iter()
                .copied()
                .find(|u| outcomes.iter().any(|o| o.0 == *u && o.1))
                .expect("some run overturns");
            match windy.iter().copied().rev().find(|u| *u < first_fail) {
                None => none(
                    "below_range",
                    format!(
                        "no finite fit ({}); runs overturn at the lowest simulated U_b ({lowest} m/s)",
                        fit.status.name()
                    ),
                ),
                Some(u) => LevelWind {
                    status: "bracketed",
                    wind: Some(u),
                    lower: None,
                    upper: Some(first_fail),
                    note: Some(format!(
                        "no finite fit ({}): no run overturns at U_b = {u} m/s, one does at {first_fail} m/s; the level lies below {first_fail} m/s, {u} m/s is used (not a probability estimate)",
                        fit.status.name()
                    )),
                },
            }
        }
    }
}

/// The deck curves of Irwin's multiplier `m` (the `third_octave.limit_curve` names).
pub fn irwin_curve_names(m: f64) -> Vec<String> {
    crate::analysis::limits::DECK_CURVES
        .iter()
        .map(|base| crate::analysis::limits::scaled_curve_name(base, m))
        .collect()
}

/// The aggregate stage's input to the plan: the stated criterion's points and their runs.
pub struct PlanInput<'a> {
    /// One point per run (`aggregate`'s stated points).
    pub points: &'a [CurvePoint],
    /// The run id of each point.
    pub run_ids: &'a [&'a str],
    /// The LTR threshold.
    pub threshold: f64,
}

/// Builds and writes `wind_management`, `wind_management_points` and `wind_restrictions` into
/// `tables_dir` (the comfort and third-octave tables must be there); the paths and a note.
pub fn write_tables(
    tables_dir: &std::path::Path,
    plan: &PlanFile,
    plan_sha256: &str,
    wm: &WindManagementPlan,
    settings: &WindManagementSettings,
    input: &PlanInput<'_>,
) -> Result<(Vec<std::path::PathBuf>, Option<String>), PipelineError> {
    use crate::table::{self, Table, WindRestrictionRow};
    let failed = |message: String| PipelineError::Output {
        dir: tables_dir.to_path_buf(),
        message: format!("wind management plan: {message}"),
    };
    let comfort: Vec<ComfortRow> =
        table::read_rows_where(&tables_dir.join("comfort.parquet"), |r: &ComfortRow| {
            r.location == "seat"
        })?;
    let curves = irwin_curve_names(wm.irwin_multiplier);
    let third: Vec<ThirdOctaveRow> = table::read_rows_where(
        &tables_dir.join("third_octave.parquet"),
        |r: &ThirdOctaveRow| r.location != "seat" && r.ratio_to_limit.is_some(),
    )?;
    let by_run = run_comfort(&comfort, &third, &curves);
    let runs: Vec<PlanRun<'_>> = input
        .points
        .iter()
        .zip(input.run_ids)
        .map(|(point, id)| PlanRun {
            point,
            comfort: by_run.get(*id).copied(),
        })
        .collect();
    let facts = group_facts(plan);
    let (rows, points) =
        plan_tables(wm, settings, &facts, &runs, input.threshold).map_err(failed)?;
    let resolved = WindManagementSettings {
        irwin_multiplier: Some(wm.irwin_multiplier),
        ..settings.clone()
    };
    let lines = restriction::restrictions(&rows, &resolved, &wm.speed_limits_kmh, &wm.classes);
    let group_files = plan.file_context(plan_sha256, plan.group_parameter_block()?);
    let plain = plan.file_context(plan_sha256, crate::table::ParameterBlock::none());
    let write = |name: &str| tables_dir.join(format!("{name}.parquet"));
    let mut out = Vec::new();
    let path = write(WindManagementRow::NAME);
    table::write_table_to_with(&path, &rows, &group_files)?;
    out.push(path);
    let path = write(WindManagementPointRow::NAME);
    table::write_table_to_with(&path, &points, &group_files)?;
    out.push(path);
    let path = write(WindRestrictionRow::NAME);
    table::write_table_to_with(&path, &lines, &plain)?;
    out.push(path);
    let no_comfort = runs.iter().filter(|r| r.comfort.is_none()).count();
    let note = (no_comfort > 0).then(|| {
        format!(
            "wind management: {no_comfort} run(s) without comfort rows (failed or overturned): no comfort value"
        )
    });
    Ok((out, note))
}
