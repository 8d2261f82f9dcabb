//! The operator's year at aggregate (issue 29; the integrals in `crate::climate`): the study's
//! fragility curves (table `fragility`, the stated criterion at the first threshold; without a
//! finite fit the observed fractions of `overturning_probability`, held conservatively), the
//! restriction lines of `wind_restrictions` when the study has a wind management plan, the
//! climate and the traffic of `[year]` -> tables `annual_risk` and `annual_hours`.
//!
//! Each class, lane and direction of the traffic meets each climate sector: the sector's wind is
//! carried to a simulated configuration by the skew rule (`spec::year::SkewRule`); the bands of
//! the restriction lines are the anemometer thresholds converted to U_b (the plan's anemometer);
//! in a band a speed limit S makes a class drive at min(v, S), a closure diverts it. The 95 %
//! intervals come from `interval_draws` joint draws of every fragility fit's (ln theta, beta)
//! and every sector's (A, k) from their standard errors (seeded: stream `year-draw-<d>` of the
//! pipeline seed), each draw computing every row, so totals and parts stay consistent.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::climate::annual::{draw_curve, draw_weibull, standard_normal_pair};
use crate::climate::sectors::SectorErrors;
use crate::climate::{
    Climate, CurveUncertainty, FailureCurve, HOURS_PER_YEAR, Weibull, band_probability,
    bridge_frame_angle_deg, interval_95,
};
use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::plan_file::PlanFile;
use crate::pipeline::spec::keys::WIND_KEY;
use crate::pipeline::spec::wind_management::WindManagementPlan;
use crate::pipeline::spec::year::{SkewRule, YearPlan};
use crate::table::{
    self, AnnualHoursRow, AnnualRiskRow, FragilityRow, OverturningProbabilityRow, ParameterValue,
    Table, WindRestrictionRow,
};

/// A simulated configuration: (class, lane, direction, skew bits).
type Config = (String, String, String, u64);

/// The fragility curves of the study, by configuration and speed.
struct Curves {
    curves: Vec<FailureCurve>,
    uncertainty: Vec<CurveUncertainty>,
    /// (configuration, speed bits) -> curve.
    index: BTreeMap<(Config, u64), usize>,
    /// The skews simulated per (class, lane, direction).
    skews: BTreeMap<(String, String, String), Vec<f64>>,
}

/// The group facts of a plan group: class, lane, direction and skew, with the year's defaults
/// where the sweep does not vary them.
fn config_of(typed: &BTreeMap<String, ParameterValue>, year: &YearPlan) -> Config {
    let text = |k: &str, d: &str| match typed.get(k) {
        Some(ParameterValue::Text(t)) => t.clone(),
        _ => d.to_string(),
    };
    let single = if year.classes.len() == 1 {
        year.classes[0].as_str()
    } else {
        ""
    };
    let skew = match typed.get("wind.direction_deg") {
        Some(ParameterValue::Float(f)) => *f,
        _ => year.skew_deg,
    };
    (
        text("vehicle_class", single),
        text("lane", &year.lane),
        text("direction", &year.direction),
        skew.to_bits(),
    )
}

fn curves(
    plan: &PlanFile,
    year: &YearPlan,
    fragility: &[FragilityRow],
    probability: &[OverturningProbabilityRow],
) -> Result<Curves, String> {
    let groups: BTreeMap<&str, Config> = plan
        .runs
        .groups()
        .map(|(g, typed)| (g, config_of(typed, year)))
        .collect();
    let mut out = Curves {
        curves: Vec::new(),
        uncertainty: Vec::new(),
        index: BTreeMap::new(),
        skews: BTreeMap::new(),
    };
    for f in fragility {
        let Some(config) = groups.get(f.group_json.as_str()) else {
            continue;
        };
        let curve = match (f.median_basic_wind_speed_mps, f.log_std) {
            (Some(median_mps), Some(log_std)) if f.status == "ok" => FailureCurve::Lognormal {
                median_mps,
                log_std,
            },
            _ if f.status == "no_runs" => continue,
            _ => {
                let mut points: Vec<(f64, f64)> = probability
                    .iter()
                    .filter(|p| {
                        p.group_json == f.group_json
                            && p.vehicle_speed_kmh == f.vehicle_speed_kmh
                            && p.basic_wind_speed_mps > 0.0
                    })
                    .map(|p| (p.basic_wind_speed_mps, p.fraction))
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                let mut running = if f.status == "fails_without_wind" {
                    1.0
                } else {
                    0.0
                };
                let probabilities = points
                    .iter()
                    .map(|p| {
                        running = f64::max(running, p.1);
                        running
                    })
                    .collect();
                FailureCurve::Steps {
                    winds_mps: points.iter().map(|p| p.0).collect(),
                    probabilities,
                }
            }
        };
        let key = (config.clone(), f.vehicle_speed_kmh.to_bits());
        if out.index.contains_key(&key) {
            return Err(format!(
                "two fragility curves for class {}, lane {}, direction {}, skew {} deg at {} \
                 km/h (group {}): the study varies another parameter; the year needs one curve \
                 per configuration and speed",
                config.0,
                config.1,
                config.2,
                f64::from_bits(config.3),
                f.vehicle_speed_kmh,
                f.group_json
            ));
        }
        out.index.insert(key, out.curves.len());
        out.curves.push(curve);
        out.uncertainty.push(CurveUncertainty {
            se_log_median: f.se_log_median.unwrap_or(0.0),
            se_log_std: f.se_log_std.unwrap_or(0.0),
        });
        let skews = (out.skews)
            .entry((config.0.clone(), config.1.clone(), config.2.clone()))
            .or_default();
        let skew = f64::from_bits(config.3);
        if !skews.contains(&skew) {
            skews.push(skew);
        }
    }
    Ok(out)
}

/// How one sector reaches a class in a lane and direction.
#[derive(Clone, Debug)]
struct SectorMap {
    /// The simulated configuration it is carried to.
    config: Config,
    /// The factor on the wind (1, or |sin| for the normal-component rule).
    factor: f64,
}

fn reversed(direction: &str) -> &str {
    match direction {
        "eastbound" => "westbound",
        _ => "eastbound",
    }
}

/// The lane nearest to the mirror image (-offset) of `lane`.
fn mirrored_lane(lane: &str, year: &YearPlan) -> String {
    let Some(own) = year.lanes.iter().find(|l| l.name == lane) else {
        return lane.to_string();
    };
    (year.lanes.iter())
        .min_by(|a, b| {
            (a.offset_m + own.offset_m)
                .abs()
                .total_cmp(&(b.offset_m + own.offset_m).abs())
        })
        .map(|l| l.name.clone())
        .unwrap_or_else(|| lane.to_string())
}

/// The skew rule for one sector: its wind at bridge angle `phi` (degrees from +x towards +y)
/// on `class` in `lane` and `direction`; `Err` when no simulated configuration can take it.
fn map_sector(
    phi: f64,
    (class, lane, direction): (&str, &str, &str),
    year: &YearPlan,
    curves: &Curves,
    fallbacks: &mut usize,
) -> Result<SectorMap, String> {
    let (phi1, lane1) = if phi > 180.0 {
        (360.0 - phi, mirrored_lane(lane, year))
    } else {
        (phi, lane.to_string())
    };
    let forms = |lane: &str| {
        [
            (phi1, lane.to_string(), direction.to_string()),
            (
                180.0 - phi1,
                lane.to_string(),
                reversed(direction).to_string(),
            ),
        ]
    };
    let mut candidates = forms(&lane1);
    let available = |c: &[(f64, String, String); 2]| {
        c.iter().any(|(_, l, d)| {
            curves
                .skews
                .contains_key(&(class.to_string(), l.clone(), d.clone()))
        })
    };
    if !available(&candidates) {
        *fallbacks += 1;
        candidates = forms(lane);
    }
    let mut best: Option<(f64, f64, SectorMap)> = None;
    for (angle, l, d) in candidates {
        let Some(skews) = curves.skews.get(&(class.to_string(), l.clone(), d.clone())) else {
            continue;
        };
        for &s in skews {
            let (distance, factor) = match year.skew_rule {
                SkewRule::NearestSimulated => ((angle - s).abs(), 1.0),
                SkewRule::NormalComponent if s == 90.0 => (0.0, angle.to_radians().sin().abs()),
                SkewRule::NormalComponent => continue,
            };
            let normality = (s - 90.0).abs();
            let better = match &best {
                None => true,
                Some((bd, bn, _)) => distance < *bd || (distance == *bd && normality < *bn),
            };
            if better {
                let config = (class.to_string(), l.clone(), d.clone(), s.to_bits());
                best = Some((distance, normality, SectorMap { config, factor }));
            }
        }
    }
    best.map(|b| b.2).ok_or_else(|| {
        format!(
            "no simulated configuration for class {class} in lane {lane}, {direction}{}",
            if year.skew_rule == SkewRule::NormalComponent {
                " with a normal wind (90 deg), which the normal-component rule needs"
            } else {
                ""
            }
        )
    })
}

/// What a band does to a class.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Regime {
    /// No restriction.
    Free,
    /// At most this speed, km/h.
    Limit(f64),
    /// Kept off the bridge.
    Closed,
}

/// A wind band of a group: below its first line, or one of its lines.
#[derive(Clone, Debug)]
struct Band {
    kind: &'static str,
    line: Option<i64>,
    text: String,
    from_wind_mps: Option<f64>,
    to_wind_mps: Option<f64>,
    lo_mps: f64,
    hi_mps: f64,
    regime: Regime,
}

/// The bands of a group's restriction lines (`lines` in order), the thresholds converted to U_b.
fn bands(
    lines: &[&WindRestrictionRow],
    to_basic: &dyn Fn(f64) -> Result<f64, String>,
) -> Result<Vec<Band>, String> {
    let active: Vec<&&WindRestrictionRow> = lines
        .iter()
        .filter(|l| l.bound != "none" && l.from_wind_mps.is_some())
        .collect();
    let from = |l: &WindRestrictionRow| -> Result<f64, String> {
        let w = l.from_wind_mps.unwrap_or(0.0);
        if w <= 0.0 { Ok(0.0) } else { to_basic(w) }
    };
    let first_wind = active.first().and_then(|l| l.from_wind_mps);
    let mut out = vec![Band {
        kind: "below_first_line",
        line: None,
        text: match first_wind {
            Some(w) => format!("no restriction in force (below {w} m/s)"),
            None => "no restriction in force".into(),
        },
        from_wind_mps: None,
        to_wind_mps: first_wind,
        lo_mps: 0.0,
        hi_mps: match active.first() {
            Some(l) => from(l)?,
            None => f64::INFINITY,
        },
        regime: Regime::Free,
    }];
    for (i, l) in active.iter().enumerate() {
        let next = active.get(i + 1);
        out.push(Band {
            kind: "line",
            line: Some(l.line),
            text: l.text.clone(),
            from_wind_mps: l.from_wind_mps,
            to_wind_mps: next.and_then(|n| n.from_wind_mps),
            lo_mps: from(l)?,
            hi_mps: match next {
                Some(n) => from(n)?,
                None => f64::INFINITY,
            },
            regime: match l.max_speed_kmh {
                Some(v) => Regime::Limit(v),
                None => Regime::Closed,
            },
        });
    }
    Ok(out)
}

/// One class in one lane and direction: its crossings, speeds, sectors and bands.
struct Exposure {
    group: String,
    class: String,
    lane: String,
    direction: String,
    crossings_per_year: f64,
    /// (speed, share) without restriction.
    speeds: Vec<(f64, f64)>,
    /// Per climate sector.
    sectors: Vec<SectorMap>,
    bands: Vec<Band>,
    note: Option<String>,
}

/// The inputs of one realisation: each sector's U_b Weibull and every curve.
struct Realisation {
    weibulls: Vec<Weibull>,
    curves: Vec<FailureCurve>,
}

/// A group of `annual_hours`: its name, classes and thresholds as (reading, U_b).
type HoursGroup = (String, Vec<String>, Vec<(f64, f64)>);

/// The study's whole year, ready to be computed for any realisation.
struct Year<'a> {
    climate: Climate,
    curves: Curves,
    exposures: Vec<Exposure>,
    /// The groups of `annual_hours`.
    groups: Vec<HoursGroup>,
    plan: &'a YearPlan,
    /// The highest simulated U_b, m/s.
    highest_basic_mps: f64,
}

impl Year<'_> {
    fn realisation(&self, draw: usize) -> Realisation {
        let nominal = Realisation {
            weibulls: (self.climate.sectors.iter())
                .map(|s| self.climate.basic_weibull(s))
                .collect(),
            curves: self.curves.curves.clone(),
        };
        if draw == 0 {
            return nominal;
        }
        let mut rng = crate::rng::stream(self.plan.seed, &format!("year-draw-{draw}"));
        let factor = self.climate.basic_per_climate;
        let common = standard_normal_pair(&mut rng);
        let weibulls = (self.climate.sectors.iter())
            .map(|s| {
                let z = match self.climate.sector_errors {
                    SectorErrors::Common => common,
                    SectorErrors::Independent => standard_normal_pair(&mut rng),
                };
                draw_weibull(&s.weibull, s.sd_scale_mps, s.sd_shape, z).scaled(factor)
            })
            .collect();
        let curves = (self.curves.curves.iter())
            .zip(&self.curves.uncertainty)
            .map(|(c, u)| draw_curve(c, u, &mut rng))
            .collect();
        Realisation { weibulls, curves }
    }

    fn curve(&self, config: &Config, speed_kmh: f64) -> usize {
        self.curves.index[&(config.clone(), speed_kmh.to_bits())]
    }

    /// (unrestricted, restricted) expected overturnings a year of `e` in U_b in [lo, hi).
    fn rates(&self, r: &Realisation, e: &Exposure, lo: f64, hi: f64, regime: Regime) -> (f64, f64) {
        let (mut free, mut held) = (0.0, 0.0);
        for ((m, w), s) in e.sectors.iter().zip(&r.weibulls).zip(&self.climate.sectors) {
            for &(v, share) in &e.speeds {
                let p = |speed: f64| {
                    let c = &r.curves[self.curve(&m.config, speed)];
                    band_probability(&c.of_scaled_wind(m.factor), w, lo, hi)
                };
                let pv = p(v);
                free += s.frequency * share * pv;
                held += s.frequency
                    * share
                    * match regime {
                        Regime::Free => pv,
                        Regime::Limit(limit) if limit < v => p(limit),
                        Regime::Limit(_) => pv,
                        Regime::Closed => 0.0,
                    };
            }
        }
        (free * e.crossings_per_year, held * e.crossings_per_year)
    }

    /// Every quantity of the tables for one realisation, in a fixed order: per exposure, per band
    /// then the year, (unrestricted, restricted); then per group and threshold, the overturnings
    /// if closed above.
    fn quantities(&self, draw: usize) -> Vec<f64> {
        let r = self.realisation(draw);
        let mut out = Vec::new();
        for e in &self.exposures {
            let (mut free, mut held) = (0.0, 0.0);
            for b in &e.bands {
                let (f, h) = self.rates(&r, e, b.lo_mps, b.hi_mps, b.regime);
                out.extend([f, h]);
                free += f;
                held += h;
            }
            out.extend([free, held]);
        }
        for (_, classes, thresholds) in &self.groups {
            // The rate below each threshold, summed band by band between the thresholds.
            let mut below = vec![0.0; thresholds.len()];
            for e in self.exposures.iter().filter(|e| classes.contains(&e.class)) {
                let (mut lo, mut cumulative) = (0.0, 0.0);
                for (b, &(_, basic)) in below.iter_mut().zip(thresholds) {
                    cumulative += self.rates(&r, e, lo, basic, Regime::Free).0;
                    *b += cumulative;
                    lo = basic;
                }
            }
            out.extend(below);
        }
        out
    }

    /// Hours a year with U_b in [lo, hi).
    fn hours(&self, lo: f64, hi: f64) -> f64 {
        self.climate.hours_above(lo)
            - if hi.is_finite() {
                self.climate.hours_above(hi)
            } else {
                0.0
            }
    }
}

/// What the year is computed from.
pub struct YearSources<'a> {
    /// The folder's plan.
    pub plan: &'a PlanFile,
    /// The year's settings.
    pub year: &'a YearPlan,
    /// The folder's tables (`fragility`, `overturning_probability`, `wind_restrictions`).
    pub tables_dir: &'a Path,
}

/// The step of the thresholds of `annual_hours`, m/s.
const THRESHOLD_STEP_MPS: f64 = 1.0;

fn build<'a>(
    src: &YearSources<'a>,
    fragility: &[FragilityRow],
    probability: &[OverturningProbabilityRow],
    restrictions: &[WindRestrictionRow],
) -> Result<Year<'a>, String> {
    let year = src.year;
    let climate = (year.climate.validate("climate")).map_err(|(f, m)| format!("{f}: {m}"))?;
    let curves = curves(src.plan, year, fragility, probability)?;
    let wm: Option<&WindManagementPlan> = src.plan.wind_management.as_ref();
    let to_basic = |w: f64| match wm {
        Some(wm) => wm.basic_mps(w),
        None => Ok(w),
    };
    let mut group_lines: BTreeMap<&str, Vec<&WindRestrictionRow>> = BTreeMap::new();
    for r in restrictions.iter().filter(|r| !r.classes.is_empty()) {
        group_lines.entry(&r.group).or_default().push(r);
    }
    let group_of = |class: &str| -> (String, Vec<String>) {
        for (g, lines) in &group_lines {
            let classes: Vec<String> = lines[0]
                .classes
                .split(',')
                .map(|c| c.trim().to_string())
                .collect();
            if classes.iter().any(|c| c == class) {
                return (g.to_string(), classes);
            }
        }
        (class.to_string(), vec![class.to_string()])
    };
    let mut exposures = Vec::new();
    let mut groups: Vec<HoursGroup> = Vec::new();
    let highest_basic = highest_simulated_basic_mps(src.plan);
    let highest_reading = match wm {
        Some(wm) => wm.reported_mps(highest_basic)?,
        None => highest_basic,
    };
    for c in &year.traffic.classes {
        let (group, classes) = group_of(&c.class);
        let mut lines = group_lines.get(group.as_str()).cloned().unwrap_or_default();
        lines.sort_by_key(|l| l.line);
        let bands = bands(&lines, &to_basic)?;
        if !groups.iter().any(|g| g.0 == group) {
            let steps = (highest_reading / THRESHOLD_STEP_MPS).ceil() as usize;
            let thresholds = (1..=steps)
                .map(|i| {
                    let w = i as f64 * THRESHOLD_STEP_MPS;
                    to_basic(w).map(|b| (w, b))
                })
                .collect::<Result<Vec<_>, String>>()?;
            groups.push((group.clone(), classes, thresholds));
        }
        for s in &c.split {
            let mut fallbacks = 0;
            let sectors = (climate.sectors.iter())
                .map(|sector| {
                    let phi =
                        bridge_frame_angle_deg(sector.direction_deg, year.bridge_axis_azimuth_deg);
                    map_sector(
                        phi,
                        (&c.class, &s.lane, &s.direction),
                        year,
                        &curves,
                        &mut fallbacks,
                    )
                })
                .collect::<Result<Vec<_>, String>>()?;
            let speeds: Vec<(f64, f64)> = c.speeds.iter().map(|v| (v.speed_kmh, v.share)).collect();
            for m in &sectors {
                for &(v, _) in &speeds {
                    let mut needed = vec![v];
                    needed.extend(bands.iter().filter_map(|b| match b.regime {
                        Regime::Limit(l) if l < v => Some(l),
                        _ => None,
                    }));
                    for speed in needed {
                        if !curves
                            .index
                            .contains_key(&(m.config.clone(), speed.to_bits()))
                        {
                            return Err(format!(
                                "no fragility curve for class {} in lane {}, {}, skew {} deg at {speed} km/h (status no_runs, or not simulated)",
                                m.config.0,
                                m.config.1,
                                m.config.2,
                                f64::from_bits(m.config.3)
                            ));
                        }
                    }
                }
            }
            let mut used: Vec<usize> = Vec::new();
            for m in &sectors {
                for (key, &i) in curves.index.range((m.config.clone(), 0)..) {
                    if key.0 != m.config {
                        break;
                    }
                    if !used.contains(&i) {
                        used.push(i);
                    }
                }
            }
            let steps = (used.iter())
                .filter(|&&i| matches!(curves.curves[i], FailureCurve::Steps { .. }))
                .count();
            let mut notes = Vec::new();
            if steps > 0 {
                notes.push(format!(
                    "{steps} of the {} fragility curves it meets have no finite fit (separated, all_pass, ...): their observed fractions are held up to the next simulated wind and P = 1 above the highest (conservative)",
                    used.len()
                ));
            }
            if fallbacks > 0 {
                notes.push(format!(
                    "{fallbacks} sector(s) blow from the side whose mirrored lane or direction the study did not simulate: carried to this lane and direction instead"
                ));
            }
            let note = (!notes.is_empty()).then(|| notes.join("; "));
            exposures.push(Exposure {
                group: group.clone(),
                class: c.class.clone(),
                lane: s.lane.clone(),
                direction: s.direction.clone(),
                crossings_per_year: crate::climate::Traffic::crossings_per_year(c, s),
                speeds,
                sectors,
                bands: bands.clone(),
                note,
            });
        }
    }
    Ok(Year {
        climate,
        curves,
        exposures,
        groups,
        plan: year,
        highest_basic_mps: highest_basic,
    })
}

/// The highest basic wind speed of the sweep, m/s.
fn highest_simulated_basic_mps(plan: &PlanFile) -> f64 {
    (plan.axes.iter())
        .filter(|(k, _)| k == WIND_KEY)
        .flat_map(|(_, v)| v.iter().filter_map(|t| t.parse::<f64>().ok()))
        .fold(0.0, f64::max)
}

/// The two tables' rows.
pub fn year_rows(
    src: &YearSources<'_>,
) -> Result<(Vec<AnnualRiskRow>, Vec<AnnualHoursRow>), PipelineError> {
    let failed = |message: String| PipelineError::Output {
        dir: src.tables_dir.to_path_buf(),
        message: format!("the operator's year: {message}"),
    };
    let threshold = src.plan.thresholds[0];
    let fragility: Vec<FragilityRow> = table::read_rows_where(
        &src.tables_dir.join("fragility.parquet"),
        |r: &FragilityRow| r.criterion == "stated" && r.threshold == threshold,
    )?;
    let probability: Vec<OverturningProbabilityRow> = table::read_rows_where(
        &src.tables_dir.join("overturning_probability.parquet"),
        |r: &OverturningProbabilityRow| r.criterion == "stated" && r.threshold == threshold,
    )?;
    let restrictions_path = src.tables_dir.join("wind_restrictions.parquet");
    let restrictions: Vec<WindRestrictionRow> = if restrictions_path.exists() {
        table::read_rows(&restrictions_path)?
    } else {
        Vec::new()
    };
    let year = build(src, &fragility, &probability, &restrictions).map_err(failed)?;
    let draws = src.year.interval_draws;
    let all: Vec<Vec<f64>> = (0..=draws)
        .into_par_iter()
        .map(|d| year.quantities(d))
        .collect();
    let interval = |i: usize| -> (f64, f64) {
        if draws == 0 {
            return (all[0][i], all[0][i]);
        }
        let mut v: Vec<f64> = all[1..].iter().map(|q| q[i]).collect();
        interval_95(&mut v)
    };
    Ok((
        risk_rows(&year, &all[0], &interval),
        hours_rows(&year, &all[0], &interval, src),
    ))
}

fn risk_rows(
    year: &Year<'_>,
    nominal: &[f64],
    interval: &dyn Fn(usize) -> (f64, f64),
) -> Vec<AnnualRiskRow> {
    let highest = highest_simulated_basic_mps_of(year);
    let r0 = year.realisation(0);
    let mut rows = Vec::new();
    let mut i = 0;
    for e in &year.exposures {
        let share = |lo: f64, hi: f64| {
            let all = year.rates(&r0, e, lo, hi, Regime::Free).0;
            let beyond = year.rates(&r0, e, lo.max(highest), hi, Regime::Free).0;
            if all > 0.0 { beyond / all } else { 0.0 }
        };
        let row = |band: &Band, hours: f64, diverted: f64, i: usize| {
            let ((fl, fu), (hl, hu)) = (interval(i), interval(i + 1));
            AnnualRiskRow {
                group: e.group.clone(),
                vehicle_class: e.class.clone(),
                lane: e.lane.clone(),
                direction: e.direction.clone(),
                band: band.kind.to_string(),
                line: band.line,
                text: band.text.clone(),
                from_wind_mps: band.from_wind_mps,
                to_wind_mps: band.to_wind_mps,
                from_basic_wind_speed_mps: band.lo_mps,
                to_basic_wind_speed_mps: band.hi_mps.is_finite().then_some(band.hi_mps),
                max_speed_kmh: match band.regime {
                    Regime::Limit(v) => Some(v),
                    _ => None,
                },
                closed: band.regime == Regime::Closed,
                hours_per_year: hours,
                crossings_per_year: e.crossings_per_year * hours / HOURS_PER_YEAR,
                crossings_diverted_per_year: diverted,
                overturnings_unrestricted_per_year: nominal[i],
                overturnings_unrestricted_lower: fl,
                overturnings_unrestricted_upper: fu,
                overturnings_restricted_per_year: nominal[i + 1],
                overturnings_restricted_lower: hl,
                overturnings_restricted_upper: hu,
                share_beyond_simulated: share(band.lo_mps, band.hi_mps),
                skew_rule: year.plan.skew_rule.name().to_string(),
                note: e.note.clone(),
            }
        };
        let mut diverted_year = 0.0;
        for b in &e.bands {
            let hours = year.hours(b.lo_mps, b.hi_mps);
            let diverted = if b.regime == Regime::Closed {
                e.crossings_per_year * hours / HOURS_PER_YEAR
            } else {
                0.0
            };
            diverted_year += diverted;
            rows.push(row(b, hours, diverted, i));
            i += 2;
        }
        let whole = Band {
            kind: "year",
            line: None,
            text: "the whole year".into(),
            from_wind_mps: None,
            to_wind_mps: None,
            lo_mps: 0.0,
            hi_mps: f64::INFINITY,
            regime: Regime::Free,
        };
        let mut y = row(&whole, HOURS_PER_YEAR, diverted_year, i);
        y.closed = false;
        rows.push(y);
        i += 2;
    }
    rows
}

fn highest_simulated_basic_mps_of(year: &Year<'_>) -> f64 {
    (year.curves.curves.iter())
        .filter_map(|c| match c {
            FailureCurve::Steps { winds_mps, .. } => winds_mps.last().copied(),
            _ => None,
        })
        .fold(year.highest_basic_mps, f64::max)
}

fn hours_rows(
    year: &Year<'_>,
    nominal: &[f64],
    interval: &dyn Fn(usize) -> (f64, f64),
    src: &YearSources<'_>,
) -> Vec<AnnualHoursRow> {
    let statistic = match &src.plan.wind_management {
        Some(wm) => wm.statistic.name(),
        None => "basic_wind_speed".to_string(),
    };
    let mut i: usize = year.exposures.iter().map(|e| 2 * (e.bands.len() + 1)).sum();
    let mut rows = Vec::new();
    for (group, classes, thresholds) in &year.groups {
        let crossings: f64 = (year.exposures.iter())
            .filter(|e| classes.contains(&e.class))
            .map(|e| e.crossings_per_year)
            .sum();
        for &(wind, basic) in thresholds {
            let hours = year.climate.hours_above(basic);
            let (lo, hi) = interval(i);
            rows.push(AnnualHoursRow {
                group: group.clone(),
                classes: classes.join(", "),
                wind_mps: wind,
                statistic: statistic.clone(),
                basic_wind_speed_mps: basic,
                hours_above_per_year: hours,
                crossings_above_per_year: crossings * hours / HOURS_PER_YEAR,
                overturnings_if_closed_above_per_year: nominal[i],
                overturnings_lower: lo,
                overturnings_upper: hi,
            });
            i += 1;
        }
    }
    rows
}

/// Computes the year and writes `annual_risk` and `annual_hours` into `out_dir`.
pub fn write_year(
    src: &YearSources<'_>,
    out_dir: &Path,
    plan_sha256: &str,
) -> Result<Vec<PathBuf>, PipelineError> {
    let (risk, hours) = year_rows(src)?;
    let mut files = src
        .plan
        .file_context(plan_sha256, crate::table::ParameterBlock::none());
    let (c, t) = (&src.year.climate, &src.year.traffic);
    files.provenance.insert(
        crate::report::year::CLIMATE_STATUS_KEY.into(),
        format!("{} ({})", c.status, c.source),
    );
    files.provenance.insert(
        crate::report::year::TRAFFIC_STATUS_KEY.into(),
        format!("{} ({})", t.status, t.source),
    );
    let mut out = Vec::new();
    let path = out_dir.join(format!("{}.parquet", AnnualRiskRow::NAME));
    table::write_table_to_with(&path, &risk, &files)?;
    out.push(path);
    let path = out_dir.join(format!("{}.parquet", AnnualHoursRow::NAME));
    table::write_table_to_with(&path, &hours, &files)?;
    out.push(path);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::climate::traffic::Traffic;
    use crate::pipeline::spec::year::LanePlan;

    fn year(rule: SkewRule) -> YearPlan {
        let climate: crate::climate::ClimateFile = toml::from_str(
            "[climate]\nstatus = \"assumed\"\nsource = \"t\"\nheight_m = 10.0\nterrain = \"II\"\naveraging_time_s = 600.0\nsectors = [{ direction_deg = 0.0, frequency = 1.0, scale_mps = 3.0, shape = 2.0 }]\n",
        )
        .unwrap();
        YearPlan {
            climate: climate.climate,
            traffic: Traffic {
                status: "assumed".into(),
                source: "t".into(),
                hourly_profile: vec![1.0 / 24.0; 24],
                classes: Vec::new(),
            },
            bridge_axis_azimuth_deg: 90.0,
            skew_rule: rule,
            interval_draws: 0,
            seed: 0,
            lanes: vec![
                LanePlan {
                    name: "lane1".into(),
                    offset_m: 1.75,
                },
                LanePlan {
                    name: "lane2".into(),
                    offset_m: -1.05,
                },
            ],
            classes: vec!["truck".into()],
            lane: "lane1".into(),
            direction: "eastbound".into(),
            skew_deg: 90.0,
        }
    }

    fn simulated(configs: &[(&str, &str)]) -> Curves {
        let mut skews = BTreeMap::new();
        for (l, d) in configs {
            skews.insert(
                ("truck".into(), l.to_string(), d.to_string()),
                vec![90.0, 60.0],
            );
        }
        Curves {
            curves: Vec::new(),
            uncertainty: Vec::new(),
            index: BTreeMap::new(),
            skews,
        }
    }

    /// (lane, direction, skew, factor) a wind from `from` reaches lane1 eastbound at.
    fn mapped(from: f64, rule: SkewRule, curves: &Curves) -> (String, String, f64, f64, usize) {
        let y = year(rule);
        let phi = bridge_frame_angle_deg(from, y.bridge_axis_azimuth_deg);
        let mut fallbacks = 0;
        let m = map_sector(
            phi,
            ("truck", "lane1", "eastbound"),
            &y,
            curves,
            &mut fallbacks,
        )
        .unwrap();
        (
            m.config.1,
            m.config.2,
            f64::from_bits(m.config.3),
            m.factor,
            fallbacks,
        )
    }

    /// The skew rule on an east-west bridge (+x east, +y north) with both lanes, both
    /// directions and the skews 90 and 60 simulated: a south wind is the simulated normal wind;
    /// a north wind its mirror on the lane nearest the mirrored offset (-1.75 m: lane2); a wind
    /// from 210 deg blows at 60 deg to +x (a tail component for an eastbound vehicle); from 150
    /// deg at 120 deg, the mirror of 60 deg for a westbound vehicle; a west wind along the deck
    /// takes the nearest simulated skew, 60; the normal-component rule takes the normal wind
    /// at sin(60 deg) of the speed.
    #[test]
    fn sectors_reach_the_simulated_configurations_by_the_deck_symmetries() {
        let all = simulated(&[
            ("lane1", "eastbound"),
            ("lane1", "westbound"),
            ("lane2", "eastbound"),
            ("lane2", "westbound"),
        ]);
        let n = SkewRule::NearestSimulated;
        let at = |l: &str, d: &str, s: f64, f: f64| (l.to_string(), d.to_string(), s, f, 0);
        assert_eq!(mapped(180.0, n, &all), at("lane1", "eastbound", 90.0, 1.0));
        assert_eq!(mapped(0.0, n, &all), at("lane2", "eastbound", 90.0, 1.0));
        assert_eq!(mapped(210.0, n, &all), at("lane1", "eastbound", 60.0, 1.0));
        assert_eq!(mapped(150.0, n, &all), at("lane1", "westbound", 60.0, 1.0));
        assert_eq!(mapped(270.0, n, &all), at("lane1", "eastbound", 60.0, 1.0));
        let (l, d, s, f, _) = mapped(210.0, SkewRule::NormalComponent, &all);
        assert_eq!((l.as_str(), d.as_str(), s), ("lane1", "eastbound", 90.0));
        assert!((f - 60f64.to_radians().sin()).abs() < 1e-12);
        // Only lane1 eastbound simulated: the north wind falls back to it, and says so.
        let one = simulated(&[("lane1", "eastbound")]);
        assert_eq!(
            mapped(0.0, n, &one),
            ("lane1".into(), "eastbound".into(), 90.0, 1.0, 1)
        );
    }

    /// The bands of a plan's lines: below the first, then each line to the next; a closure.
    #[test]
    fn restriction_lines_become_bands_in_the_basic_wind() {
        let line = |i: i64, from: f64, speed: Option<f64>| WindRestrictionRow {
            group: "g".into(),
            classes: "truck".into(),
            line: i,
            bound: "above".into(),
            from_wind_mps: Some(from),
            max_speed_kmh: speed,
            governed_by: "safety".into(),
            governing: String::new(),
            text: format!("line {i}"),
        };
        let (a, b) = (line(0, 14.0, Some(80.0)), line(1, 21.0, None));
        let half = |w: f64| Ok(0.5 * w);
        let bands = bands(&[&a, &b], &half).unwrap();
        assert_eq!(bands.len(), 3);
        assert_eq!((bands[0].lo_mps, bands[0].hi_mps), (0.0, 7.0));
        assert_eq!(
            (bands[1].lo_mps, bands[1].hi_mps, bands[1].regime),
            (7.0, 10.5, Regime::Limit(80.0))
        );
        assert_eq!((bands[2].lo_mps, bands[2].regime), (10.5, Regime::Closed));
        assert!(bands[2].hi_mps.is_infinite());
    }
}
