//! The study's fragility curves by simulated configuration and speed, and the skew rule that
//! carries a climate sector's wind to one of them.

use std::collections::BTreeMap;

use crate::climate::{CurveUncertainty, FailureCurve};
use crate::pipeline::folder::plan_file::PlanFile;
use crate::pipeline::spec::year::{SkewRule, YearPlan};
use crate::table::{FragilityRow, OverturningProbabilityRow, ParameterValue};

/// A simulated configuration: (class, lane, direction, skew bits).
pub(super) type Config = (String, String, String, u64);

/// The fragility curves of the study, by configuration and speed.
pub(super) struct Curves {
    pub(super) curves: Vec<FailureCurve>,
    pub(super) uncertainty: Vec<CurveUncertainty>,
    /// (configuration, speed bits) -> curve.
    pub(super) index: BTreeMap<(Config, u64), usize>,
    /// The skews simulated per (class, lane, direction).
    pub(super) skews: BTreeMap<(String, String, String), Vec<f64>>,
}

/// The group facts of a plan group: class, lane, direction and skew, with the year's defaults
/// where the sweep does not vary them.
pub(super) fn config_of(typed: &BTreeMap<String, ParameterValue>, year: &YearPlan) -> Config {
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

pub(super) fn curves(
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
pub(super) struct SectorMap {
    /// The simulated configuration it is carried to.
    pub(super) config: Config,
    /// The factor on the wind (1, or |sin| for the normal-component rule).
    pub(super) factor: f64,
}

pub(super) fn reversed(direction: &str) -> &str {
    match direction {
        "eastbound" => "westbound",
        _ => "eastbound",
    }
}

/// The lane nearest to the mirror image (-offset) of `lane`.
pub(super) fn mirrored_lane(lane: &str, year: &YearPlan) -> String {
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
pub(super) fn map_sector(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::climate::bridge_frame_angle_deg;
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
}
