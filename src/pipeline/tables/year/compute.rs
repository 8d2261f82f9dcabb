//! The year for one realisation: the exposures (a class in a lane and direction, its sectors
//! mapped, its bands), the draws of the fits' and the climate's parameters, and every quantity
//! of the tables in a fixed order.

use std::collections::BTreeMap;
use std::path::Path;

use super::bands::{Band, Regime, bands};
use super::curves::{Config, Curves, SectorMap, curves, map_sector};
use crate::climate::annual::{draw_curve, draw_weibull, standard_normal_pair};
use crate::climate::sectors::SectorErrors;
use crate::climate::{Climate, FailureCurve, Weibull, band_probability, bridge_frame_angle_deg};
use crate::pipeline::folder::plan_file::PlanFile;
use crate::pipeline::spec::keys::WIND_KEY;
use crate::pipeline::spec::wind_management::WindManagementPlan;
use crate::pipeline::spec::year::YearPlan;
use crate::table::{FragilityRow, OverturningProbabilityRow, WindRestrictionRow};

/// One class in one lane and direction: its crossings, speeds, sectors and bands.
pub(super) struct Exposure {
    pub(super) group: String,
    pub(super) class: String,
    pub(super) lane: String,
    pub(super) direction: String,
    pub(super) crossings_per_year: f64,
    /// (speed, share) without restriction.
    pub(super) speeds: Vec<(f64, f64)>,
    /// Per climate sector.
    pub(super) sectors: Vec<SectorMap>,
    pub(super) bands: Vec<Band>,
    pub(super) note: Option<String>,
}

/// The inputs of one realisation: each sector's U_b Weibull and every curve.
pub(super) struct Realisation {
    pub(super) weibulls: Vec<Weibull>,
    pub(super) curves: Vec<FailureCurve>,
}

/// A group of `annual_hours`: its name, classes and thresholds as (reading, U_b).
pub(super) type HoursGroup = (String, Vec<String>, Vec<(f64, f64)>);

/// The study's whole year, ready to be computed for any realisation.
pub(super) struct Year<'a> {
    pub(super) climate: Climate,
    pub(super) curves: Curves,
    pub(super) exposures: Vec<Exposure>,
    /// The groups of `annual_hours`.
    pub(super) groups: Vec<HoursGroup>,
    pub(super) plan: &'a YearPlan,
    /// The highest simulated U_b, m/s.
    pub(super) highest_basic_mps: f64,
}

impl Year<'_> {
    pub(super) fn realisation(&self, draw: usize) -> Realisation {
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

    pub(super) fn curve(&self, config: &Config, speed_kmh: f64) -> usize {
        self.curves.index[&(config.clone(), speed_kmh.to_bits())]
    }

    /// (unrestricted, restricted) expected overturnings a year of `e` in U_b in [lo, hi).
    pub(super) fn rates(
        &self,
        r: &Realisation,
        e: &Exposure,
        lo: f64,
        hi: f64,
        regime: Regime,
    ) -> (f64, f64) {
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
    pub(super) fn quantities(&self, draw: usize) -> Vec<f64> {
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
    pub(super) fn hours(&self, lo: f64, hi: f64) -> f64 {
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
pub(super) const THRESHOLD_STEP_MPS: f64 = 1.0;

pub(super) fn build<'a>(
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
pub(super) fn highest_simulated_basic_mps(plan: &PlanFile) -> f64 {
    (plan.axes.iter())
        .filter(|(k, _)| k == WIND_KEY)
        .flat_map(|(_, v)| v.iter().filter_map(|t| t.parse::<f64>().ok()))
        .fold(0.0, f64::max)
}
