//! A site's wind climate as a sector Weibull table (`[climate]`, the layout of the European Wind
//! Atlas and WAsP: per direction sector its frequency, A and k), the reference its speeds are
//! stated at, its conversion to the study's basic wind speed U_b, and its fit from a measured
//! anemometer series.

use serde::{Deserialize, Serialize};

use super::Problem;
use super::weibull::{Weibull, fit_weibull};
use crate::excitation::{MeanWind, TerrainCategory};

/// The mean's averaging time the basic wind speed is stated in (EN 1991-1-4 4.2), s.
pub const TEN_MINUTES_S: f64 = 600.0;

/// Hours in a (365-day) year.
pub const HOURS_PER_YEAR: f64 = 8760.0;

/// How far the frequencies may sum away from 1.
pub const FREQUENCY_SUM_TOLERANCE: f64 = 1e-6;

/// A sum of shares as an error shows it: 8 decimals, trailing zeros dropped (0.9, not
/// 0.8999999999999999).
pub(crate) fn shown_sum(sum: f64) -> String {
    let s = format!("{sum:.8}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// One direction sector as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawSector {
    /// The direction the wind comes from at the sector's centre, degrees clockwise from north.
    pub direction_deg: f64,
    /// The share of the time the wind blows from this sector (calms are `calm_frequency`).
    pub frequency: f64,
    /// Weibull scale A of the mean speed, m/s.
    pub scale_mps: f64,
    /// Weibull shape k.
    pub shape: f64,
    /// Standard error of A, m/s (a fit's; 0 or absent: taken as known).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd_scale_mps: Option<f64>,
    /// Standard error of k.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd_shape: Option<f64>,
}

/// `[climate]` as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawClimate {
    /// `measured`, `fitted`, `representative` or `assumed`.
    pub status: String,
    /// Where the numbers come from and why they are what they are.
    pub source: String,
    /// The height above ground the speeds are stated at, m (required).
    pub height_m: Option<f64>,
    /// The EN 1991-1-4 terrain category around the mast (`"0"`, `"I"` ... `"IV"`).
    pub terrain: String,
    /// The averaging time of the mean speeds, s (required: 600 for 10-minute means, 3600 for
    /// hourly means).
    pub averaging_time_s: Option<f64>,
    /// The 10-minute mean over this mean (needed unless `averaging_time_s` is 600: e.g. 1.05 for
    /// hourly means in open terrain, ESDU), with `ten_minute_factor_source`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ten_minute_factor: Option<f64>,
    /// Where `ten_minute_factor` comes from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ten_minute_factor_source: Option<String>,
    /// The share of calm time (no sector), so that the frequencies and it sum to 1.
    #[serde(default)]
    pub calm_frequency: f64,
    /// How the sectors' standard errors are drawn for the intervals: `independent` (each
    /// sector fitted on its own records, a fit's) or `common` (one assumption for every sector:
    /// all sectors' A and k move together).
    #[serde(default)]
    pub sector_errors: SectorErrors,
    /// The sectors.
    pub sectors: Vec<RawSector>,
}

/// [`RawClimate::sector_errors`].
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SectorErrors {
    /// Each sector's errors drawn on their own.
    #[default]
    Independent,
    /// One draw for every sector.
    Common,
}

/// A file holding `[climate]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClimateFile {
    /// The climate.
    pub climate: RawClimate,
}

/// A validated sector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sector {
    /// Where the wind comes from, degrees clockwise from north.
    pub direction_deg: f64,
    /// Its share of the time.
    pub frequency: f64,
    /// The mean speed's distribution at the climate's reference.
    pub weibull: Weibull,
    /// Standard error of A, m/s.
    pub sd_scale_mps: f64,
    /// Standard error of k.
    pub sd_shape: f64,
}

/// A validated climate.
#[derive(Clone, Debug, PartialEq)]
pub struct Climate {
    /// The sectors, as written.
    pub sectors: Vec<Sector>,
    /// The calm share.
    pub calm_frequency: f64,
    /// How the standard errors are drawn.
    pub sector_errors: SectorErrors,
    /// U_b per climate speed: a climate speed u is the basic wind speed u times this.
    pub basic_per_climate: f64,
}

impl RawClimate {
    /// Validates the table (`field` is its path, `climate`): frequencies that sum to 1, positive
    /// Weibull parameters, a stated height and averaging time.
    pub fn validate(&self, field: &str) -> Result<Climate, Problem> {
        let at = |name: &str| format!("{field}.{name}");
        const STATUSES: [&str; 4] = ["measured", "fitted", "representative", "assumed"];
        if !STATUSES.contains(&self.status.as_str()) {
            return Err((
                at("status"),
                format!("\"{}\": expected one of {STATUSES:?}", self.status),
            ));
        }
        let height_m = self.height_m.ok_or_else(|| {
            (
                at("height_m"),
                "missing: the height above ground the speeds are stated at, m".to_string(),
            )
        })?;
        let averaging_s = self.averaging_time_s.ok_or_else(|| {
            (
                at("averaging_time_s"),
                "missing: the averaging time of the mean speeds, s (600 for 10-minute means)"
                    .to_string(),
            )
        })?;
        if !(averaging_s.is_finite() && averaging_s > 0.0) {
            return Err((
                at("averaging_time_s"),
                format!("{averaging_s}: expected a positive time in s"),
            ));
        }
        let factor = match (self.ten_minute_factor, &self.ten_minute_factor_source) {
            _ if averaging_s == TEN_MINUTES_S => self.ten_minute_factor.unwrap_or(1.0),
            (Some(f), Some(_)) if f.is_finite() && f > 0.0 => f,
            (Some(f), Some(_)) => {
                return Err((
                    at("ten_minute_factor"),
                    format!("{f}: expected a positive ratio"),
                ));
            }
            (_, None) | (None, _) => {
                return Err((
                    at("ten_minute_factor"),
                    format!(
                        "the speeds are {averaging_s} s means: the study's wind is a 10-minute \
                         mean, so state the 10-minute mean over this mean (`ten_minute_factor`, \
                         e.g. 1.05 for hourly means) and its `ten_minute_factor_source`"
                    ),
                ));
            }
        };
        let terrain: TerrainCategory = self.terrain.parse().map_err(|m| (at("terrain"), m))?;
        let unit = MeanWind::new(terrain, 1.0, 1.0, "climate")
            .map_err(|e| (at("height_m"), e.to_string()))?;
        let climate_per_basic = unit
            .speed_mps(height_m, &at("height_m"))
            .map_err(|e| (at("height_m"), e.to_string()))?;
        let basic_per_climate = factor / climate_per_basic;
        if !(0.0..=1.0).contains(&self.calm_frequency) {
            return Err((
                at("calm_frequency"),
                format!("{}: expected a share in [0, 1]", self.calm_frequency),
            ));
        }
        if self.sectors.is_empty() {
            return Err((at("sectors"), "empty: expected at least one sector".into()));
        }
        let mut sectors = Vec::with_capacity(self.sectors.len());
        for (i, s) in self.sectors.iter().enumerate() {
            let sf = format!("{field}.sectors[{i}]");
            if !(s.direction_deg.is_finite() && (0.0..360.0).contains(&s.direction_deg)) {
                return Err((
                    format!("{sf}.direction_deg"),
                    format!(
                        "{}: expected degrees in [0, 360) clockwise from north",
                        s.direction_deg
                    ),
                ));
            }
            if sectors
                .iter()
                .any(|o: &Sector| o.direction_deg == s.direction_deg)
            {
                return Err((
                    format!("{sf}.direction_deg"),
                    format!("{}: a second sector with this direction", s.direction_deg),
                ));
            }
            if !(s.frequency.is_finite() && (0.0..=1.0).contains(&s.frequency)) {
                return Err((
                    format!("{sf}.frequency"),
                    format!("{}: expected a share in [0, 1]", s.frequency),
                ));
            }
            let weibull = Weibull::new(s.scale_mps, s.shape, &sf)?;
            let sd = |name: &str, v: Option<f64>| match v {
                None => Ok(0.0),
                Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
                Some(x) => Err((
                    format!("{sf}.{name}"),
                    format!("{x}: expected a standard error >= 0"),
                )),
            };
            sectors.push(Sector {
                direction_deg: s.direction_deg,
                frequency: s.frequency,
                weibull,
                sd_scale_mps: sd("sd_scale_mps", s.sd_scale_mps)?,
                sd_shape: sd("sd_shape", s.sd_shape)?,
            });
        }
        let sum = sectors.iter().map(|s| s.frequency).sum::<f64>() + self.calm_frequency;
        if (sum - 1.0).abs() > FREQUENCY_SUM_TOLERANCE {
            return Err((
                at("sectors"),
                format!(
                    "the sector frequencies and calm_frequency sum to {}: expected 1 (within \
                     {FREQUENCY_SUM_TOLERANCE})",
                    shown_sum(sum)
                ),
            ));
        }
        Ok(Climate {
            sectors,
            calm_frequency: self.calm_frequency,
            sector_errors: self.sector_errors,
            basic_per_climate,
        })
    }
}

impl Climate {
    /// The sector's distribution of the basic wind speed U_b.
    pub fn basic_weibull(&self, sector: &Sector) -> Weibull {
        sector.weibull.scaled(self.basic_per_climate)
    }

    /// Hours per year in which the 10-minute mean basic wind speed exceeds `basic_mps`:
    /// 8760 sum_s f_s exp(-(u / A_s)^k_s), u and A_s in U_b.
    pub fn hours_above(&self, basic_mps: f64) -> f64 {
        HOURS_PER_YEAR
            * self
                .sectors
                .iter()
                .map(|s| s.frequency * self.basic_weibull(s).exceedance(basic_mps))
                .sum::<f64>()
    }
}

/// A measured series: speeds and the directions they come from, in time order.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Mean speeds, m/s.
    pub speed_mps: Vec<f64>,
    /// Directions they come from, degrees clockwise from north.
    pub direction_deg: Vec<f64>,
}

/// Speeds below this are calms in a fit (a cup anemometer's threshold is about 0.5 m/s).
pub const DEFAULT_CALM_BELOW_MPS: f64 = 0.5;

/// Fits a sector Weibull climate to `series` with `sector_count` equal sectors (the first
/// centred on north): each sector's frequency is its share of the records, its A and k the
/// maximum-likelihood fit of its non-calm speeds, and their standard errors those of the Fisher
/// information with the effective sample size N_s (1 - r) / (1 + r), r the series' lag-1
/// autocorrelation of the speed (an AR(1) reading of the hour-to-hour persistence). `reference`
/// is the climate the fit fills in (status, source, height, terrain, averaging).
pub fn fit_climate(
    series: &Series,
    sector_count: usize,
    calm_below_mps: f64,
    reference: RawClimate,
) -> Result<RawClimate, Problem> {
    if !(1..=72).contains(&sector_count) {
        return Err((
            "sectors".into(),
            format!("{sector_count}: expected 1 to 72 sectors"),
        ));
    }
    let n = series.speed_mps.len();
    if n != series.direction_deg.len() || n < 2 {
        return Err((
            "series".into(),
            format!(
                "{n} speeds and {} directions: expected as many of each, at least 2",
                series.direction_deg.len()
            ),
        ));
    }
    for (name, values) in [
        ("speed_mps", &series.speed_mps),
        ("direction_deg", &series.direction_deg),
    ] {
        if let Some((i, v)) = values
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err((
                format!("{name}[{i}]"),
                format!("{v}: expected a finite value >= 0 (a gap must be left out of the file)"),
            ));
        }
    }
    let r = lag_one_autocorrelation(&series.speed_mps).clamp(0.0, 0.999);
    let width = 360.0 / sector_count as f64;
    let mut by_sector: Vec<Vec<f64>> = vec![Vec::new(); sector_count];
    let mut calms = 0usize;
    for (&u, &d) in series.speed_mps.iter().zip(&series.direction_deg) {
        if u < calm_below_mps {
            calms += 1;
            continue;
        }
        let s = (((d % 360.0) + 0.5 * width) / width).floor() as usize % sector_count;
        by_sector[s].push(u);
    }
    let mut sectors = Vec::new();
    for (s, speeds) in by_sector.iter().enumerate() {
        let direction_deg = s as f64 * width;
        let frequency = speeds.len() as f64 / n as f64;
        if speeds.len() < 2 {
            if !speeds.is_empty() {
                return Err((
                    format!("sector {direction_deg} deg"),
                    "a single record: too few to fit; use fewer sectors".into(),
                ));
            }
            continue;
        }
        let n_eff = speeds.len() as f64 * (1.0 - r) / (1.0 + r);
        let fit = fit_weibull(speeds, Some(n_eff), &format!("sector {direction_deg} deg"))?;
        sectors.push(RawSector {
            direction_deg,
            frequency,
            scale_mps: fit.weibull.scale_mps,
            shape: fit.weibull.shape,
            sd_scale_mps: Some(fit.sd_scale_mps),
            sd_shape: Some(fit.sd_shape),
        });
    }
    Ok(RawClimate {
        calm_frequency: calms as f64 / n as f64,
        sectors,
        ..reference
    })
}

/// The lag-1 autocorrelation of a series.
fn lag_one_autocorrelation(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>();
    if var == 0.0 {
        return 0.0;
    }
    x.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum::<f64>() / var
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn raw(sectors: Vec<RawSector>) -> RawClimate {
        RawClimate {
            status: "assumed".into(),
            source: "test".into(),
            height_m: Some(10.0),
            terrain: "II".into(),
            averaging_time_s: Some(TEN_MINUTES_S),
            ten_minute_factor: None,
            ten_minute_factor_source: None,
            calm_frequency: 0.0,
            sector_errors: SectorErrors::Independent,
            sectors,
        }
    }

    fn sector(direction_deg: f64, frequency: f64) -> RawSector {
        RawSector {
            direction_deg,
            frequency,
            scale_mps: 2.2,
            shape: 1.3,
            sd_scale_mps: None,
            sd_shape: None,
        }
    }

    /// At 10 m in terrain II the 10-minute mean is c_r(10) U_b = 0.19 ln(10 / 0.05) U_b
    /// (EN 1991-1-4 4.3-4.4); at 40 m in terrain III, 0.19 (0.3 / 0.05)^0.07 ln(40 / 0.3) U_b;
    /// hourly means times the stated factor.
    #[test]
    fn conversion_to_the_basic_wind_is_the_en_profile_and_the_averaging_factor() {
        let c = raw(vec![sector(0.0, 1.0)]).validate("climate").unwrap();
        assert!((c.basic_per_climate * 0.19 * 200f64.ln() - 1.0).abs() < 1e-12);
        let mut r = raw(vec![sector(0.0, 1.0)]);
        r.height_m = Some(40.0);
        r.terrain = "III".into();
        r.averaging_time_s = Some(3600.0);
        r.ten_minute_factor = Some(1.05);
        r.ten_minute_factor_source = Some("ESDU".into());
        let c = r.validate("climate").unwrap();
        let cr = 0.19 * 6f64.powf(0.07) * (40.0f64 / 0.3).ln();
        assert!((c.basic_per_climate - 1.05 / cr).abs() < 1e-12);
    }

    /// The bad inputs, each naming its field.
    #[test]
    fn bad_climates_name_the_field_and_value() {
        let e = raw(vec![sector(0.0, 0.5), sector(90.0, 0.4)])
            .validate("climate")
            .unwrap_err();
        assert_eq!(e.0, "climate.sectors");
        assert!(e.1.contains("sum to 0.9"), "{}", e.1);
        let mut s = sector(90.0, 1.0);
        s.shape = -1.0;
        assert_eq!(
            raw(vec![s]).validate("climate").unwrap_err().0,
            "climate.sectors[0].shape"
        );
        let mut r = raw(vec![sector(0.0, 1.0)]);
        r.height_m = None;
        assert_eq!(r.validate("climate").unwrap_err().0, "climate.height_m");
        let mut r = raw(vec![sector(0.0, 1.0)]);
        r.averaging_time_s = None;
        assert_eq!(
            r.validate("climate").unwrap_err().0,
            "climate.averaging_time_s"
        );
        let mut r = raw(vec![sector(0.0, 1.0)]);
        r.averaging_time_s = Some(3600.0);
        assert_eq!(
            r.validate("climate").unwrap_err().0,
            "climate.ten_minute_factor"
        );
        // Within the tolerance is accepted.
        raw(vec![sector(0.0, 0.5), sector(180.0, 0.5 + 5e-7)])
            .validate("climate")
            .unwrap();
    }

    /// The closed form H(u) = 8760 sum_s f_s exp(-(u / A_s)^k_s) against synthetic years: each
    /// hour's sector drawn by the frequencies (calms included), its speed from the sector's
    /// Weibull by inversion, the hours above u counted; over 200 years the mean count is within
    /// 4 standard errors of the years' own spread.
    #[test]
    fn hours_above_match_synthetic_years() {
        use rand::RngExt;
        let mut r = raw(vec![
            RawSector {
                scale_mps: 4.0,
                shape: 1.8,
                ..sector(90.0, 0.3)
            },
            RawSector {
                scale_mps: 2.2,
                shape: 1.3,
                ..sector(270.0, 0.5)
            },
            RawSector {
                scale_mps: 6.0,
                shape: 2.4,
                ..sector(180.0, 0.1)
            },
        ]);
        r.calm_frequency = 0.1;
        let c = r.validate("climate").unwrap();
        let mut rng = crate::rng::stream(11, "synthetic-years");
        let thresholds = [3.0, 6.0, 9.0];
        let years = 200;
        let mut counts = vec![Vec::new(); thresholds.len()];
        for _ in 0..years {
            let mut above = [0u32; 3];
            for _ in 0..HOURS_PER_YEAR as usize {
                let pick = rng.random::<f64>();
                let mut acc = 0.0;
                let Some(s) = c.sectors.iter().find(|s| {
                    acc += s.frequency;
                    pick < acc
                }) else {
                    continue; // calm
                };
                let u = c.basic_weibull(s).exceeded_with(1.0 - rng.random::<f64>());
                for (a, t) in above.iter_mut().zip(thresholds) {
                    *a += u32::from(u > t);
                }
            }
            for (list, a) in counts.iter_mut().zip(above) {
                list.push(a as f64);
            }
        }
        for (list, t) in counts.iter().zip(thresholds) {
            let n = list.len() as f64;
            let mean = list.iter().sum::<f64>() / n;
            let sd = (list.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            let closed = c.hours_above(t);
            assert!(
                (mean - closed).abs() < 4.0 * sd / n.sqrt(),
                "H({t}) = {closed} h, synthetic {mean} +- {}",
                sd / n.sqrt()
            );
        }
    }

    /// A series drawn from a known two-sector climate is fitted back: frequencies within their
    /// binomial sampling error, A and k within 4 standard errors.
    #[test]
    fn a_series_from_a_known_climate_is_fitted_back() {
        use rand::RngExt;
        let mut rng = crate::rng::stream(7, "climate-fit-test");
        let truth = [(90.0, 0.6, 3.0, 1.8), (270.0, 0.4, 5.0, 2.2)];
        let n = 50_000;
        let mut series = Series {
            speed_mps: Vec::new(),
            direction_deg: Vec::new(),
        };
        for _ in 0..n {
            let (d, _, a, k) = if rng.random::<f64>() < 0.6 {
                truth[0]
            } else {
                truth[1]
            };
            let w = Weibull::new(a, k, "t").unwrap();
            series
                .speed_mps
                .push(w.exceeded_with(1.0 - rng.random::<f64>()));
            series
                .direction_deg
                .push(d + 10.0 * (rng.random::<f64>() - 0.5));
        }
        let fit = fit_climate(&series, 12, 0.0, raw(Vec::new())).unwrap();
        let c = fit.validate("climate").unwrap();
        assert_eq!(c.sectors.len(), 2);
        for (s, (d, f, a, k)) in c.sectors.iter().zip(truth) {
            assert_eq!(s.direction_deg, d);
            assert!((s.frequency - f).abs() < 4.0 * (f * (1.0 - f) / n as f64).sqrt());
            assert!((s.weibull.scale_mps - a).abs() < 4.0 * s.sd_scale_mps);
            assert!((s.weibull.shape - k).abs() < 4.0 * s.sd_shape);
        }
    }
}
