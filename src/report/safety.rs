//! The safety figures: the critical wind curve (fig. 15b) of the stated criterion with the raw
//! one beside it, the fragility curves per vehicle speed (fitted lognormal CDFs with the observed
//! fractions over seeds), and the probabilistic critical wind curve (the fragility curve's U_b at
//! `analysis.safety.probability`) beside the single-seed curve; and the LTR along the deck
//! (fig. 15a) from a run's log.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use super::chart::{Chart, Series};
use super::slice::{Figure, Slice, line, nearest, reference};
use super::{ReportError, ReportSettings};
use crate::table::{self, CriticalWindRow, FragilityRow, OverturningProbabilityRow};

fn marked(mut s: Series) -> Series {
    s.markers = true;
    s
}

/// The criterion's description for captions: "stated (front+rear, 2 Hz low-pass, hold 0 s,
/// zone bridge)".
fn describe(r: &CriticalWindRow) -> String {
    format!(
        "{} ({}, {}, hold {} s, zone {})",
        r.criterion,
        r.axle,
        r.lowpass_hz
            .map_or("unfiltered".to_string(), |f| format!("{f} Hz low-pass")),
        r.min_duration_s,
        r.zone
    )
}

/// Figs. 15b-d.
pub(super) fn figures(tables: &Path) -> Result<Vec<Figure>, ReportError> {
    let critical: Vec<CriticalWindRow> = table::read_rows(&tables.join("critical_wind.parquet"))?;
    let first = critical
        .first()
        .map(|r| (r.group_json.clone(), r.threshold));
    let rows: Vec<&CriticalWindRow> = critical
        .iter()
        .filter(|r| Some((r.group_json.clone(), r.threshold)) == first)
        .collect();
    let threshold = first.as_ref().map_or(1.0, |g| g.1);
    let seeds: BTreeSet<u64> = rows.iter().filter_map(|r| r.seed).collect();
    let first_seed = seeds.iter().next().copied();
    let curve = |criterion: &str, pick: &dyn Fn(&CriticalWindRow) -> bool| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.criterion == criterion && pick(r))
            .filter_map(|r| {
                r.critical_basic_wind_speed_mps
                    .map(|c| (r.vehicle_speed_kmh, c))
            })
            .collect()
    };
    let label = |criterion: &str| {
        rows.iter()
            .find(|r| r.criterion == criterion)
            .map_or(criterion.to_string(), |r| describe(r))
    };
    let seed_row = |r: &CriticalWindRow| r.statistic == "seed" && r.seed == first_seed;

    // Fig. 15b: per seed (one seed) or the statistics over seeds, both criteria.
    let mut series = Vec::new();
    for criterion in ["stated", "raw"] {
        let stats: Vec<&str> = if seeds.len() <= 1 {
            vec!["seed"]
        } else {
            vec!["mean", "min"]
        };
        for stat in stats {
            let name = if stat == "seed" {
                label(criterion)
            } else {
                format!("{stat}, {criterion}")
            };
            let s = line(name, curve(criterion, &|r| r.statistic == stat), true);
            series.push(marked(if criterion == "raw" {
                Series {
                    reference: true,
                    ..s
                }
            } else {
                s
            }));
        }
    }
    let mut figures = vec![Figure {
        stem: "fig15b_critical_wind_curve".into(),
        caption: format!(
            "Critical wind curve: the lowest basic wind speed at which the criterion value reaches {threshold}, against the vehicle speed (paper fig. 15b){}: the stated criterion {} and, dashed, the raw one (max |LTR| of any axle, unfiltered, whole path). Speeds with no crossing up to the top swept wind speed are left out (see the critical_wind table).",
            if seeds.len() > 1 {
                format!(", over {} seeds", seeds.len())
            } else {
                String::new()
            },
            label("stated")
        ),
        chart: Chart {
            title: format!("Critical wind curve (|LTR| = {threshold})"),
            x_label: "vehicle speed (km/h)".into(),
            y_label: "critical basic wind speed U_b (m/s)".into(),
            x_log: false,
            y_log: false,
            series,
        },
    }];

    // Fig. 15c: fragility curves of the stated criterion.
    let fragility: Vec<FragilityRow> = table::read_rows(&tables.join("fragility.parquet"))?;
    let observed: Vec<OverturningProbabilityRow> =
        table::read_rows(&tables.join("overturning_probability.parquet"))?;
    let same = |g: &str, c: &str, t: f64| Some((g.to_string(), t)) == first && c == "stated";
    let top = observed
        .iter()
        .map(|r| r.basic_wind_speed_mps)
        .fold(0.0, f64::max);
    let mut series = Vec::new();
    for f in fragility
        .iter()
        .filter(|f| same(&f.group_json, &f.criterion, f.threshold))
    {
        let v = f.vehicle_speed_kmh;
        let points: Vec<(f64, f64)> = observed
            .iter()
            .filter(|o| same(&o.group_json, &o.criterion, o.threshold) && o.vehicle_speed_kmh == v)
            .map(|o| (o.basic_wind_speed_mps, o.fraction))
            .collect();
        series.push(marked(line(format!("{v} km/h, observed"), points, true)));
        if let (Some(theta), Some(beta)) = (f.median_basic_wind_speed_mps, f.log_std) {
            let fitted: Vec<(f64, f64)> = (1..=100)
                .map(|i| {
                    let u = top * i as f64 / 100.0;
                    let p = crate::signal::normal_cdf((u / theta).ln() / beta);
                    (u, p)
                })
                .collect();
            series.push(line(
                format!("{v} km/h, lognormal fit (theta {theta:.1} m/s, beta {beta:.2})"),
                fitted,
                false,
            ));
        }
    }
    figures.push(Figure {
        stem: "fig15c_fragility_curves".into(),
        caption: format!(
            "Fragility curves: the fraction of seeds whose stated criterion value reaches {threshold} at each basic wind speed (markers; 95 % Wilson intervals in table overturning_probability) and the lognormal CDF fitted by maximum likelihood (lines; table fragility: speeds without a finite fit, e.g. separated outcomes, have markers only)."
        ),
        chart: Chart {
            title: format!("Probability of |LTR| >= {threshold} (stated criterion)"),
            x_label: "basic wind speed U_b (m/s)".into(),
            y_label: "probability".into(),
            x_log: false,
            y_log: false,
            series,
        },
    });

    // Fig. 15d: the probabilistic critical wind curve beside the single-seed one.
    let statistic = rows
        .iter()
        .map(|r| r.statistic.clone())
        .find(|s| s.starts_with("fragility_p"));
    let mut series = Vec::new();
    let mut fitted = false;
    if let Some(stat) = &statistic {
        for criterion in ["stated", "raw"] {
            let points = curve(criterion, &|r| &r.statistic == stat);
            // No finite fit at any speed (one seed, or separated outcomes): no curve to draw.
            if points.is_empty() {
                continue;
            }
            fitted = true;
            let s = line(
                format!(
                    "{criterion}: fragility curve at {}",
                    &stat["fragility_".len()..]
                ),
                points,
                true,
            );
            series.push(marked(if criterion == "raw" {
                Series {
                    reference: true,
                    ..s
                }
            } else {
                s
            }));
        }
    }
    if let Some(seed) = first_seed {
        series.push(marked(line(
            format!("stated: seed {seed} alone"),
            curve("stated", &seed_row),
            true,
        )));
    }
    figures.push(Figure {
        stem: "fig15d_probabilistic_critical_wind".into(),
        caption: format!(
            "Probabilistic critical wind curve: the basic wind speed at which the fitted fragility curve reaches the chosen probability ({}), stated criterion and, dashed, raw; beside it the single-seed curve of seed {}.{}",
            statistic.as_deref().unwrap_or("none"),
            first_seed.map_or("-".to_string(), |s| s.to_string()),
            if fitted {
                ""
            } else {
                " No fragility curve has a finite fit at any vehicle speed (one seed, or outcomes separated by the wind speed: table fragility), so only the single-seed curve is drawn."
            }
        ),
        chart: Chart {
            title: "Probabilistic critical wind curve".into(),
            x_label: "vehicle speed (km/h)".into(),
            y_label: "basic wind speed U_b (m/s)".into(),
            x_log: false,
            y_log: false,
            series,
        },
    });
    Ok(figures)
}

/// Fig. 15a: the LTR of each axle against the vehicle position, from a run's log. The run:
/// `[report] ltr_run` (the nearest swept speeds), else the windiest crossing at the report's
/// vehicle speed; when that run has no log (its truck overturned), the windiest crossing at its
/// vehicle speed that has one, the note and the caption saying so.
pub(super) fn ltr_figure(
    dir: &Path,
    slice: &Slice,
    s: &ReportSettings,
    notes: &mut Vec<String>,
) -> Figure {
    // The wind asked for (the slice's winds are those of ok runs, of any vehicle speed).
    let (asked_u, ltr_v) = match &s.ltr_run {
        Some(r) => (
            r.basic_wind_speed_mps,
            nearest(&slice.vehicles, r.vehicle_speed_kmh).unwrap_or(r.vehicle_speed_kmh),
        ),
        None => (slice.winds.last().copied().unwrap_or(0.0), slice.vehicle),
    };
    // The windiest ok crossing at that speed at or below the asked wind (a truck that
    // overturned left no log), else the calmest above it.
    let at_v: Vec<f64> = (slice.winds.iter().copied())
        .filter(|w| slice.run(*w, ltr_v).is_some())
        .collect();
    let logged = (at_v.iter().rev().find(|w| **w <= asked_u + 1e-9))
        .or(at_v.first())
        .copied();
    let ltr_u = logged.unwrap_or(asked_u);
    let mut caption_note = String::new();
    if logged.is_some_and(|u| (u - asked_u).abs() > 1e-9) {
        let m = format!(
            "no ok run at U_b = {asked_u} m/s, V = {ltr_v} km/h (its truck overturned, or it failed): drawn at U_b = {ltr_u} m/s, the {} ok crossing at that speed",
            if ltr_u < asked_u {
                "windiest lower"
            } else {
                "calmest higher"
            }
        );
        caption_note = format!(" {m}.");
        notes.push(format!("fig15a: {m}"));
    }
    let ltr_series = match slice.run(ltr_u, ltr_v) {
        Some(run) => match ltr_along_deck(&dir.join("logs").join(format!("{}.mcap", run.run_id))) {
            Ok(mut s) => {
                // The verge of overturning (paper fig. 15a): all the load on the leeward wheels.
                let xs = s.iter().flat_map(|l| l.points.iter().map(|p| p.0));
                let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(x), b.max(x))
                });
                if x0 < x1 {
                    s.push(reference(
                        "LTR = 1 (overturning)".into(),
                        vec![(x0, 1.0), (x1, 1.0)],
                    ));
                }
                s
            }
            Err(m) => {
                notes.push(format!("fig15a: {m}"));
                Vec::new()
            }
        },
        None => {
            notes.push(format!(
                "fig15a: no ok run at U_b = {ltr_u} m/s, V = {ltr_v} km/h"
            ));
            Vec::new()
        }
    };
    Figure {
        stem: "fig15a_ltr_along_deck".into(),
        caption: format!(
            "Load transfer ratio of each axle against the vehicle position, U_b = {ltr_u} m/s, V = {ltr_v} km/h (paper fig. 15a).{caption_note}"
        ),
        chart: Chart {
            title: format!("LTR along the deck, U_b = {ltr_u} m/s, V = {ltr_v} km/h"),
            x_label: "vehicle position x (m)".into(),
            y_label: "LTR (-)".into(),
            x_log: false,
            y_log: false,
            series: ltr_series,
        },
    }
}

/// The LTR of each axle against the vehicle position, from a log's tyre forces.
fn ltr_along_deck(log: &Path) -> Result<Vec<Series>, String> {
    let reader = crate::log::LogReader::open(log).map_err(|e| e.to_string())?;
    let ex = crate::analysis::extract::from_wvbi_log(&reader, None).map_err(|e| e.to_string())?;
    let tyres = ex.tyres.ok_or("the log has no tyre forces")?;
    let path = ex.path.ok_or("the log has no vehicle position")?;
    type Pair<'a> = (Option<&'a Vec<f64>>, Option<&'a Vec<f64>>);
    let mut axles: BTreeMap<&str, Pair<'_>> = BTreeMap::new();
    for (name, f) in tyres.wheels.iter().zip(&tyres.vertical_n) {
        if let Some(a) = name.strip_suffix("_left") {
            axles.entry(a).or_default().0 = Some(f);
        } else if let Some(a) = name.strip_suffix("_right") {
            axles.entry(a).or_default().1 = Some(f);
        }
    }
    let mut out = Vec::new();
    for (axle, (l, r)) in axles {
        let (Some(l), Some(r)) = (l, r) else { continue };
        let ltr = crate::signal::ltr_series(l, r).map_err(|e| e.to_string())?;
        // At most ~2000 points: every k-th sample.
        let step = (ltr.len() / 2000).max(1);
        let pts: Vec<(f64, f64)> = ltr
            .iter()
            .enumerate()
            .step_by(step)
            .filter_map(|(k, v)| {
                path.x_at(tyres.start_s + k as f64 / tyres.sample_rate_hz)
                    .map(|x| (x, *v))
            })
            .collect();
        out.push(line(format!("{axle} axle"), pts, false));
    }
    Ok(out)
}
