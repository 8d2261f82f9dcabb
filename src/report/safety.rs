//! The safety figures: the critical wind curve (fig. 15b) of the stated criterion with the raw
//! one beside it, the fragility curves per vehicle speed (fitted lognormal CDFs with the observed
//! fractions over seeds), and the probabilistic critical wind curve (the fragility curve's U_b at
//! `analysis.safety.probability`) beside the single-seed curve.

use std::collections::BTreeSet;
use std::path::Path;

use super::chart::{Chart, Series};
use super::{Figure, ReportError, line};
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
    if let Some(stat) = &statistic {
        for criterion in ["stated", "raw"] {
            let s = line(
                format!(
                    "{criterion}: fragility curve at {}",
                    &stat["fragility_".len()..]
                ),
                curve(criterion, &|r| &r.statistic == stat),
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
            "Probabilistic critical wind curve: the basic wind speed at which the fitted fragility curve reaches the chosen probability ({}), stated criterion and, dashed, raw; beside it the single-seed curve of seed {}.",
            statistic.as_deref().unwrap_or("none"),
            first_seed.map_or("-".to_string(), |s| s.to_string())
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
