//! The sweep's probability tables (`overturning_probability`, `fragility`, and the
//! `critical_wind` rows `fragility_pNN`) from the runs' criterion values; the statistics (Wilson
//! interval, lognormal fragility fit by maximum likelihood) are `crate::signal`'s
//! (src/signal/probability.rs).

use std::collections::BTreeMap;

use crate::pipeline::tables::critical::{CriterionColumns, CurvePoint};
use crate::signal::{FitStatus, Fragility, fit_fragility, wilson};
use crate::table::{CriticalWindRow, FragilityRow, OverturningProbabilityRow};

/// The name of a probability level in `critical_wind` (`fragility_p05`).
pub fn fragility_statistic(p: f64) -> String {
    let pct = p * 100.0;
    if (pct - pct.round()).abs() < 1e-9 {
        format!("fragility_p{:02}", pct.round() as i64)
    } else {
        format!("fragility_p{pct}")
    }
}

fn fit_note(f: &Fragility) -> Option<String> {
    match &f.status {
        FitStatus::Ok => None,
        FitStatus::AllPass => Some(format!(
            "no run of {} reaches the threshold: no fragility curve (P below the swept winds)",
            f.n_runs
        )),
        FitStatus::AllFail => Some(format!(
            "every run of {} reaches the threshold: no fragility curve (P = 1 at the swept winds)",
            f.n_runs
        )),
        FitStatus::Separated(pass, fail) => Some(format!(
            "the outcomes are separated: every run passes at U_b <= {pass} m/s and fails at U_b >= {fail} m/s; the maximum-likelihood curve is a step there (beta -> 0), no finite fit"
        )),
        FitStatus::NotIncreasing => {
            Some("the fitted curve falls with the wind speed (b <= 0): not a fragility curve".into())
        }
        FitStatus::FailsWithoutWind => Some(
            "a run without wind reaches the threshold: the lognormal curve (P = 0 at U_b = 0) does not apply".into(),
        ),
        FitStatus::NoRuns => Some("no ok run with wind".into()),
    }
}

/// One vehicle speed's ok runs: (vehicle speed, [(U_b, criterion value, seed)]).
type SpeedOutcomes<'a> = (f64, Vec<(f64, f64, &'a str)>);

/// The sweep's probability tables for one criterion: `overturning_probability` rows (per
/// group, threshold, vehicle speed, wind speed; ascending), `fragility` rows (per group,
/// threshold, vehicle speed) and the `critical_wind` rows `fragility_pNN` at `probability`.
pub fn probability_tables(
    points: &[CurvePoint],
    thresholds: &[f64],
    criterion: &CriterionColumns,
    probability: f64,
) -> (
    Vec<OverturningProbabilityRow>,
    Vec<FragilityRow>,
    Vec<CriticalWindRow>,
) {
    // group -> vehicle speed (bits, ascending by value) -> (U_b, criterion value, seed) of ok runs.
    let mut groups: BTreeMap<&str, Vec<SpeedOutcomes<'_>>> = BTreeMap::new();
    for p in points {
        let Some(v) = p.max_abs_ltr else { continue };
        let speeds = groups.entry(&p.group_json).or_default();
        let i = match speeds.iter().position(|(s, _)| *s == p.vehicle_speed_kmh) {
            Some(i) => i,
            None => {
                speeds.push((p.vehicle_speed_kmh, Vec::new()));
                speeds.len() - 1
            }
        };
        speeds[i].1.push((p.basic_wind_speed_mps, v, &p.seed));
    }
    let (mut probability_rows, mut fragility_rows, mut critical_rows) =
        (Vec::new(), Vec::new(), Vec::new());
    for (group, mut speeds) in groups {
        speeds.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &threshold in thresholds {
            for (speed, runs) in &speeds {
                let outcomes: Vec<(f64, bool)> =
                    runs.iter().map(|(u, v, _)| (*u, *v >= threshold)).collect();
                let fit = fit_fragility(&outcomes);
                let mut winds: Vec<f64> = outcomes.iter().map(|o| o.0).collect();
                winds.sort_by(f64::total_cmp);
                winds.dedup();
                for u in winds {
                    let at: Vec<bool> = outcomes.iter().filter(|o| o.0 == u).map(|o| o.1).collect();
                    let (n, k) = (at.len() as u64, at.iter().filter(|y| **y).count() as u64);
                    let (lo, hi) = wilson(k, n, 0.95);
                    probability_rows.push(OverturningProbabilityRow {
                        group_json: group.to_string(),
                        criterion: criterion.criterion.clone(),
                        threshold,
                        vehicle_speed_kmh: *speed,
                        basic_wind_speed_mps: u,
                        n_runs: n as i64,
                        n_overturning: k as i64,
                        fraction: k as f64 / n as f64,
                        wilson_lower: lo,
                        wilson_upper: hi,
                        fitted_probability: fit.probability(u),
                    });
                }
                let note = fit_note(&fit);
                fragility_rows.push(FragilityRow {
                    group_json: group.to_string(),
                    criterion: criterion.criterion.clone(),
                    threshold,
                    vehicle_speed_kmh: *speed,
                    status: fit.status.name().into(),
                    n_runs: fit.n_runs as i64,
                    n_overturning: fit.n_overturning as i64,
                    median_basic_wind_speed_mps: fit.median_mps,
                    log_std: fit.log_std,
                    se_log_median: fit.se_log_median,
                    se_log_std: fit.se_log_std,
                    basic_wind_speed_p01_mps: fit.wind_at(0.01),
                    basic_wind_speed_p05_mps: fit.wind_at(0.05),
                    basic_wind_speed_p50_mps: fit.wind_at(0.5),
                    log_likelihood: fit.log_likelihood,
                    note: note.clone(),
                });
                let mut seeds: Vec<&str> = runs.iter().map(|r| r.2).collect();
                seeds.sort_unstable();
                seeds.dedup();
                let mut r = criterion.row(
                    group,
                    *speed,
                    threshold,
                    None,
                    fragility_statistic(probability),
                );
                r.critical_basic_wind_speed_mps = fit.wind_at(probability);
                r.n_runs = runs.len() as i64;
                r.n_seeds = seeds.len() as i64;
                r.note = note;
                critical_rows.push(r);
            }
        }
    }
    (probability_rows, fragility_rows, critical_rows)
}
