//! The critical wind curve (paper fig. 15b): for each vehicle speed, the lowest basic wind speed
//! at which the run's max |LTR| reaches the threshold, linearly interpolated between the two
//! swept wind speeds that bracket the first crossing; per seed, then statistics over seeds.
//!
//! Conventions (also in `schemas/tables/critical_wind.md`):
//! - the points of one curve are the ok runs at one (group, vehicle speed, seed), ascending in
//!   wind speed (the no-wind baseline at 0 m/s is one of them when the sweep has it); failed
//!   runs are left out and the row's note says how many;
//! - no crossing: the value is null (right-censored), the lower bracket is the top speed;
//! - a crossing at the lowest point: the value is that speed (an upper bound), no lower bracket;
//! - statistics over seeds: `mean`, `max`, `std` are null as soon as one seed is censored;
//!   `min` is the smallest uncensored value; the quantile (type 7 interpolation of the values
//!   sorted with censored ones as +infinity) is null when it reaches a censored value.

use std::collections::BTreeMap;

use crate::table::CriticalWindRow;

/// One run's contribution.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvePoint {
    /// The other sweep parameters (JSON object of strings).
    pub group_json: String,
    /// Vehicle speed, km/h.
    pub vehicle_speed_kmh: f64,
    /// The seed value (sweep `seed`), as text.
    pub seed: String,
    /// Basic wind speed, m/s.
    pub basic_wind_speed_mps: f64,
    /// The run's criterion value: the stated criterion's `criterion_ltr`, or the raw max |LTR|
    /// (none: the run failed or has no LTR).
    pub max_abs_ltr: Option<f64>,
}

/// The criterion a curve is drawn for: the columns every `critical_wind` row carries.
#[derive(Clone, Debug, PartialEq)]
pub struct CriterionColumns {
    /// `stated` or `raw`.
    pub criterion: String,
    /// The axles judged (`any` or names joined by `+`).
    pub axle: String,
    /// Low-pass cut-off, Hz (none: unfiltered).
    pub lowpass_hz: Option<f64>,
    /// Hold time, s.
    pub min_duration_s: f64,
    /// The zone's name.
    pub zone: String,
}

impl CriterionColumns {
    /// The columns of a criterion under a name.
    pub fn of(name: &str, c: &crate::analysis::SafetyCriterion) -> CriterionColumns {
        CriterionColumns {
            criterion: name.into(),
            axle: c.axle_label(),
            lowpass_hz: c.lowpass_hz,
            min_duration_s: c.min_duration_s,
            zone: c.zone.name.clone(),
        }
    }

    /// A `critical_wind` row of this criterion with every value empty.
    pub fn row(
        &self,
        group_json: &str,
        vehicle_speed_kmh: f64,
        threshold: f64,
        seed: Option<u64>,
        statistic: String,
    ) -> CriticalWindRow {
        CriticalWindRow {
            group_json: group_json.to_string(),
            vehicle_speed_kmh,
            threshold,
            axle: self.axle.clone(),
            criterion: self.criterion.clone(),
            lowpass_hz: self.lowpass_hz,
            min_duration_s: self.min_duration_s,
            zone: self.zone.clone(),
            seed,
            statistic,
            critical_basic_wind_speed_mps: None,
            lower_basic_wind_speed_mps: None,
            upper_basic_wind_speed_mps: None,
            ltr_at_lower: None,
            ltr_at_upper: None,
            n_runs: 0,
            n_seeds: 0,
            n_no_crossing: 0,
            note: None,
        }
    }
}

/// What to compute.
#[derive(Clone, Debug)]
pub struct CriticalOptions {
    /// LTR thresholds.
    pub thresholds: Vec<f64>,
    /// The criterion whose values the points carry (its columns go into every row).
    pub criterion: CriterionColumns,
    /// The low quantile level in (0, 1).
    pub quantile: f64,
}

/// One seed's crossing.
#[derive(Clone, Debug, PartialEq)]
struct Crossing {
    critical: Option<f64>,
    lower: Option<(f64, f64)>,
    upper: Option<(f64, f64)>,
    n_runs: usize,
    censored: bool,
    note: Option<String>,
}

fn crossing(points: &[(f64, Option<f64>)], threshold: f64) -> Crossing {
    let mut ok: Vec<(f64, f64)> = points
        .iter()
        .filter_map(|(u, l)| l.map(|l| (*u, l)))
        .collect();
    ok.sort_by(|a, b| a.0.total_cmp(&b.0));
    let failed = points.len() - ok.len();
    let mut notes = Vec::new();
    if failed > 0 {
        notes.push(format!("{failed} run(s) without an LTR (failed) left out"));
    }
    let mut c = Crossing {
        critical: None,
        lower: None,
        upper: None,
        n_runs: ok.len(),
        censored: false,
        note: None,
    };
    match ok.iter().position(|(_, l)| *l >= threshold) {
        _ if ok.is_empty() => notes.push("no ok run".into()),
        None => {
            let top = *ok.last().expect("not empty");
            c.lower = Some(top);
            c.censored = true;
            notes.push(format!(
                "the threshold is not reached up to {} m/s (max |LTR| {:.3})",
                top.0, top.1
            ));
        }
        Some(0) => {
            let first = ok[0];
            c.upper = Some(first);
            c.critical = Some(first.0);
            notes.push(format!(
                "already reached at the lowest swept speed {} m/s: the value is an upper bound",
                first.0
            ));
        }
        Some(k) => {
            let (u0, l0) = ok[k - 1];
            let (u1, l1) = ok[k];
            c.lower = Some((u0, l0));
            c.upper = Some((u1, l1));
            c.critical = Some(u0 + (threshold - l0) / (l1 - l0) * (u1 - u0));
        }
    }
    if !notes.is_empty() {
        c.note = Some(notes.join("; "));
    }
    c
}

/// Type-7 quantile of values sorted ascending with censored (None) values as +infinity.
fn quantile(sorted: &[Option<f64>], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    let x_lo = sorted[lo]?;
    if h == lo as f64 {
        return Some(x_lo);
    }
    let x_hi = sorted[hi]?;
    Some(x_lo + (h - lo as f64) * (x_hi - x_lo))
}

fn quantile_name(q: f64) -> String {
    let pct = q * 100.0;
    if (pct - pct.round()).abs() < 1e-9 {
        format!("q{:02}", pct.round() as i64)
    } else {
        format!("q{pct}")
    }
}

fn seed_order(a: &str, b: &str) -> std::cmp::Ordering {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) => x.total_cmp(&y),
        _ => a.cmp(b),
    }
}

/// One vehicle speed's points: per seed, (wind speed, max |LTR|).
type SeedPoints<'a> = Vec<(&'a str, Vec<(f64, Option<f64>)>)>;

/// The rows of `critical_wind`: for each group (by `group_json`), threshold and vehicle speed
/// (ascending): one `seed` row per seed (numeric order), then `mean`, `min`, `max`, `std` and
/// the quantile.
pub fn critical_wind(points: &[CurvePoint], o: &CriticalOptions) -> Vec<CriticalWindRow> {
    // group -> vehicle speed -> seed -> (wind speed, LTR) points
    let mut groups: BTreeMap<&str, Vec<(f64, SeedPoints<'_>)>> = BTreeMap::new();
    for p in points {
        let speeds = groups.entry(&p.group_json).or_default();
        let si = match speeds.iter().position(|(v, _)| *v == p.vehicle_speed_kmh) {
            Some(i) => i,
            None => {
                speeds.push((p.vehicle_speed_kmh, Vec::new()));
                speeds.len() - 1
            }
        };
        let seeds = &mut speeds[si].1;
        let ki = match seeds.iter().position(|(s, _)| *s == p.seed) {
            Some(i) => i,
            None => {
                seeds.push((&p.seed, Vec::new()));
                seeds.len() - 1
            }
        };
        seeds[ki].1.push((p.basic_wind_speed_mps, p.max_abs_ltr));
    }
    let mut rows = Vec::new();
    for (group, mut speeds) in groups {
        speeds.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &threshold in &o.thresholds {
            for (speed, seeds) in &mut speeds {
                seeds.sort_by(|a, b| seed_order(a.0, b.0));
                let row = |seed: Option<u64>, statistic: String| {
                    o.criterion.row(group, *speed, threshold, seed, statistic)
                };
                let mut values: Vec<Option<f64>> = Vec::new();
                let mut n_runs = 0;
                for (seed, pts) in seeds.iter() {
                    let c = crossing(pts, threshold);
                    // The sweep validates seeds as non-negative integers.
                    let mut r = row(seed.parse().ok(), "seed".into());
                    r.critical_basic_wind_speed_mps = c.critical;
                    r.lower_basic_wind_speed_mps = c.lower.map(|p| p.0);
                    r.ltr_at_lower = c.lower.map(|p| p.1);
                    r.upper_basic_wind_speed_mps = c.upper.map(|p| p.0);
                    r.ltr_at_upper = c.upper.map(|p| p.1);
                    r.n_runs = c.n_runs as i64;
                    r.n_seeds = i64::from(c.n_runs > 0);
                    r.n_no_crossing = i64::from(c.censored);
                    r.note = c.note;
                    if c.n_runs > 0 {
                        values.push(c.critical);
                        n_runs += c.n_runs;
                    }
                    rows.push(r);
                }
                let censored = values.iter().filter(|v| v.is_none()).count();
                let defined: Vec<f64> = values.iter().flatten().copied().collect();
                let all = censored == 0 && !defined.is_empty();
                let n = defined.len() as f64;
                let mean = all.then(|| defined.iter().sum::<f64>() / n);
                let std = mean.filter(|_| defined.len() >= 2).map(|m| {
                    (defined.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
                });
                let min = defined.iter().copied().reduce(f64::min);
                let max = if all {
                    defined.iter().copied().reduce(f64::max)
                } else {
                    None
                };
                let mut sorted = values.clone();
                sorted.sort_by(|a, b| match (a, b) {
                    (Some(x), Some(y)) => x.total_cmp(y),
                    (Some(_), None) => std::cmp::Ordering::Less,
                    (None, Some(_)) => std::cmp::Ordering::Greater,
                    (None, None) => std::cmp::Ordering::Equal,
                });
                let q = quantile(&sorted, o.quantile);
                let note = (censored > 0).then(|| {
                    format!(
                        "{censored} of {} seeds do not reach the threshold",
                        values.len()
                    )
                });
                for (name, value) in [
                    ("mean".to_string(), mean),
                    ("min".to_string(), min),
                    ("max".to_string(), max),
                    ("std".to_string(), std),
                    (quantile_name(o.quantile), q),
                ] {
                    let mut r = row(None, name);
                    r.critical_basic_wind_speed_mps = value;
                    r.n_runs = n_runs as i64;
                    r.n_seeds = values.len() as i64;
                    r.n_no_crossing = censored as i64;
                    r.note = note.clone();
                    rows.push(r);
                }
            }
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_the_first_crossing() {
        // 0.4 at 10, 0.8 at 15, 1.2 at 20: 1.0 is crossed at 17.5.
        let c = crossing(
            &[(10.0, Some(0.4)), (20.0, Some(1.2)), (15.0, Some(0.8))],
            1.0,
        );
        assert_eq!(c.critical, Some(17.5));
        assert_eq!(c.lower, Some((15.0, 0.8)));
        assert_eq!(c.upper, Some((20.0, 1.2)));
        assert!(c.note.is_none());
    }

    #[test]
    fn quantile_type_7() {
        let v = [Some(1.0), Some(2.0), Some(3.0), Some(4.0), Some(5.0)];
        assert_eq!(quantile(&v, 0.25), Some(2.0));
        assert_eq!(quantile(&v, 0.1), Some(1.4));
        let c = [Some(1.0), Some(2.0), None];
        assert_eq!(quantile(&c, 0.5), Some(2.0));
        assert_eq!(quantile(&c, 0.75), None);
        assert_eq!(quantile_name(0.05), "q05");
        assert_eq!(quantile_name(0.1), "q10");
    }
}
