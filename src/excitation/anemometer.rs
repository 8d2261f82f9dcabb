//! The bridge's anemometer: a reference point on the site and what it reports, and the
//! conversion between the model's basic wind speed U_b and that report (issue 13 part 4).
//!
//! A wind management plan states its thresholds in the wind an operator reads on the bridge's
//! anemometer; the simulator speaks U_b (EN 1991-1-4, 10 m above terrain of category II). At the
//! anemometer's height z above the ground:
//!
//! - `mean_10min`: the 10-minute mean U(z) = c_r(z) c_o U_b of [`MeanWind`] (EN 1991-1-4 4.3;
//!   the basic wind velocity is a 10-minute mean, EN 1991-1-4 4.2);
//! - `peak_en1991`: EN 1991-1-4's peak velocity, the speed of its peak velocity pressure
//!   q_p = (1 + 7 I_v) rho U^2 / 2 (eq. 4.8), v_p = U sqrt(1 + 7 I_v), a gust of about 3 s
//!   (reference/safety-and-fleet.md, verified in a stored copy of the standard), with
//!   I_v(z) = 1 / (c_o ln(z / z0)) ([`MeanWind::turbulence_intensity_u`], k_I = 1);
//! - `{ gust_s = tau }`: the expected largest tau-second moving average within the 10 minutes,
//!   U_tau = U (1 + g I_u sigma_tau / sigma_u), the Gaussian gust model of Greenway (1979, J. Ind.
//!   Aerodyn. 5, "An analytical approach to wind velocity gust factors": Gaussian wind, gust =
//!   the maximum of the wind filtered by the gust duration) with the Davenport / Cartwright and
//!   Longuet-Higgins peak factor g = sqrt(2 ln(nu T)) + gamma / sqrt(2 ln(nu T)) (gamma = 0.5772,
//!   Euler's constant; T = 600 s), as in the "gust wind report" method note seen on studylib
//!   (doc 26248824: "u_gust = u_mean (1 + k_p I_u)", nu from the spectral moments of the spectrum
//!   filtered by a moving average of the gust duration, sample period 10 min, gust 3 s by
//!   default). Here sigma_tau^2 = m_0 and nu = sqrt(m_2 / m_0), with
//!   m_k = int_0^inf f^k S_u(f) sinc^2(pi f tau) df over the model's own one-point spectrum
//!   ([`super::spectrum::kaimal_psd`] with the configured L_u and A_u), so the gust is the one
//!   of the simulated turbulence. No anemometer response filter (an ideal sonic instrument; a cup
//!   anemometer's distance constant of a few metres would lower the shortest gusts slightly).
//!
//! Cross-checks (tests): the 3 s gust at 10 m in terrain II is 4 % below EN's 3 s peak (EN's
//! 1 + 7 I_v is the linearised pressure factor 1 + 2 g I with g = 3.5 on the unfiltered sigma_u)
//! and within 1 % of Durst's curve (1.53 U_3600 at 3 s, read from the curve in an eng-tips
//! thread; the 10-minute mean about 1.05 U_3600: recalled).
//!
//! Both directions: [`Anemometer::reading`] (U_b -> report) and [`Anemometer::basic_speed_mps`]
//! (report -> U_b). The mean and the EN peak are proportional to U_b; the spectral gust factor
//! depends on U through the spectrum's time scale L_u / U, so the inverse iterates
//! U <- report / G(U) (a contraction: G changes slowly with U; the tests round-trip to 1e-10).
//!
//! The site: the anemometer must stand within the plan rectangle of the structure ([`Site`],
//! from a bridge: its nodes, the approach platforms and the deck half width) and between the
//! ground and 200 m above it (the profile's validity). Pure numerics, no IO.

use serde::{Deserialize, Serialize};

use super::mean_wind::MAX_HEIGHT_M;
use super::spectrum::{kaimal_fraction_below, kaimal_psd};
use super::{ExcitationError, MeanWind, TerrainCategory, Turbulence, require_positive};
use crate::config::{ConfigError, SourceFile};
use crate::model::Bridge;
use crate::model::wind_points::Ground;

/// The averaging period of the mean wind and the observation period of the gusts, s
/// (EN 1991-1-4 4.2: the basic wind velocity is a 10-minute mean).
pub const MEAN_PERIOD_S: f64 = 600.0;

/// Euler's constant gamma, the mean of the Gumbel distribution of the standardised maximum.
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// EN 1991-1-4 eq. 4.8: q_p = (1 + PEAK_PRESSURE_FACTOR I_v) q_m.
const PEAK_PRESSURE_FACTOR: f64 = 7.0;

/// The plan extent of the site and its ground, in the bridge's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Site {
    /// Smallest and largest x, m.
    pub x_range_m: [f64; 2],
    /// Smallest and largest y, m.
    pub y_range_m: [f64; 2],
    /// The ground under the site (the bridge's `[site]`): a height above ground is measured
    /// from the ground beneath the point.
    pub ground: Ground,
}

impl Site {
    /// A validated site: finite bounds, each range in order.
    pub fn new(
        x_range_m: [f64; 2],
        y_range_m: [f64; 2],
        ground_z_m: f64,
    ) -> Result<Site, ExcitationError> {
        for (field, r) in [("site.x_range_m", x_range_m), ("site.y_range_m", y_range_m)] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
                return Err(ExcitationError::invalid(
                    field,
                    format!(
                        "[{}, {}]: expected finite bounds, smallest first",
                        r[0], r[1]
                    ),
                ));
            }
        }
        if !ground_z_m.is_finite() {
            return Err(ExcitationError::invalid(
                "site.ground_z_m",
                format!("{ground_z_m}: expected a finite elevation"),
            ));
        }
        Ok(Site {
            x_range_m,
            y_range_m,
            ground: Ground::Flat { z_m: ground_z_m },
        })
    }

    /// The site of a bridge: the plan rectangle of its nodes, extended along x by the approach
    /// platforms beyond the deck path's ends and across by the deck's half width; the ground of
    /// its `[site]`.
    pub fn of_bridge(bridge: &Bridge) -> Site {
        let mut x = [f64::INFINITY, f64::NEG_INFINITY];
        let mut y = [f64::INFINITY, f64::NEG_INFINITY];
        for n in &bridge.nodes {
            x = [x[0].min(n.x_m), x[1].max(n.x_m)];
            y = [y[0].min(n.y_m), y[1].max(n.y_m)];
        }
        if let Some(deck) = &bridge.deck {
            let end_x = |i: usize| bridge.nodes[deck.path[i]].x_m;
            let (first, last) = (end_x(0), end_x(deck.path.len() - 1));
            let (west, east) = (first.min(last), first.max(last));
            x = [
                x[0].min(west - deck.approach_west_length_m),
                x[1].max(east + deck.approach_east_length_m),
            ];
            y = [y[0] - deck.half_width_m, y[1] + deck.half_width_m];
        }
        Site {
            x_range_m: x,
            y_range_m: y,
            ground: bridge.ground.clone(),
        }
    }
}

/// What the anemometer reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Statistic {
    /// The 10-minute mean.
    Mean10Min,
    /// EN 1991-1-4's peak velocity U sqrt(1 + 7 I_v) (about a 3 s gust).
    PeakEn1991,
    /// The largest moving average of this duration within 10 minutes (Gaussian peak factor).
    Gust {
        /// The gust duration tau, s.
        duration_s: f64,
    },
}

/// The raw `[anemometer]` table.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawAnemometer {
    /// Position along the bridge, m (bridge frame).
    pub x_m: f64,
    /// Position across, m.
    pub y_m: f64,
    /// Elevation in the bridge's z, m (or `height_above_ground_m`).
    pub z_m: Option<f64>,
    /// Height above the site's ground, m (or `z_m`).
    pub height_above_ground_m: Option<f64>,
    /// What it reports: `"mean_10min"`, `"peak_en1991"` or `{ gust_s = <duration> }` (kept as a
    /// TOML value so that a wrong form gets its own message, not serde's untagged-enum one).
    pub statistic: toml::Value,
}

/// A document holding only `[anemometer]` (for [`Anemometer::from_source`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAnemometerFile {
    anemometer: RawAnemometer,
}

/// A validated anemometer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anemometer {
    /// Position along the bridge, m.
    pub x_m: f64,
    /// Position across, m.
    pub y_m: f64,
    /// Height above the ground, m.
    pub height_m: f64,
    /// What it reports.
    pub statistic: Statistic,
}

/// The gust statistics of [`Statistic::Gust`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GustStatistics {
    /// sigma_tau / sigma_u: the standard deviation left by the moving average.
    pub sigma_ratio: f64,
    /// nu = sqrt(m_2 / m_0), the zero up-crossing rate of the averaged fluctuation, Hz.
    pub upcrossing_rate_hz: f64,
    /// g = sqrt(2 ln(nu T)) + gamma / sqrt(2 ln(nu T)).
    pub peak_factor: f64,
}

/// What the anemometer reads in a given mean wind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// The 10-minute mean at the anemometer, m/s.
    pub mean_speed_mps: f64,
    /// The along-wind turbulence intensity there.
    pub intensity_u: f64,
    /// The gust statistics (only for a gust of a stated duration).
    pub gust: Option<GustStatistics>,
    /// Reported speed / mean speed.
    pub gust_factor: f64,
    /// The reported speed, m/s.
    pub reported_speed_mps: f64,
}

impl Anemometer {
    /// Validates `raw` against `site`; `field` prefixes the error paths (`anemometer`).
    pub fn from_raw(
        raw: &RawAnemometer,
        site: &Site,
        field: &str,
    ) -> Result<Anemometer, ExcitationError> {
        for (name, value, range) in [
            ("x_m", raw.x_m, site.x_range_m),
            ("y_m", raw.y_m, site.y_range_m),
        ] {
            if !(value.is_finite() && (range[0]..=range[1]).contains(&value)) {
                return Err(ExcitationError::invalid(
                    format!("{field}.{name}"),
                    format!(
                        "{value} m is outside the site: expected a position within [{}, {}] m",
                        range[0], range[1]
                    ),
                ));
            }
        }
        let (height_m, height_field) = match (raw.z_m, raw.height_above_ground_m) {
            (Some(z), None) => (z - site.ground.z_at_m(raw.x_m), "z_m"),
            (None, Some(h)) => (h, "height_above_ground_m"),
            _ => {
                return Err(ExcitationError::invalid(
                    field,
                    "expected exactly one of `z_m` and `height_above_ground_m`",
                ));
            }
        };
        if !(height_m.is_finite() && height_m > 0.0 && height_m <= MAX_HEIGHT_M) {
            return Err(ExcitationError::invalid(
                format!("{field}.{height_field}"),
                format!(
                    "the anemometer would stand {height_m} m above the ground (z = {} m): \
                     expected a height in (0, {MAX_HEIGHT_M}] m, the range of the EN 1991-1-4 \
                     profile",
                    site.ground.z_at_m(raw.x_m)
                ),
            ));
        }
        let statistic = statistic_from_raw(&raw.statistic, &format!("{field}.statistic"))?;
        Ok(Anemometer {
            x_m: raw.x_m,
            y_m: raw.y_m,
            height_m,
            statistic,
        })
    }

    /// Parses a document whose only table is `[anemometer]` and validates it against `site`;
    /// errors name the file, line, field and value.
    pub fn from_source(src: &SourceFile, site: &Site) -> Result<Anemometer, ConfigError> {
        let raw: RawAnemometerFile = src.parse()?;
        Anemometer::from_raw(&raw.anemometer, site, "anemometer")
            .map_err(|e| src.error_at(e.field().to_string(), e.to_string_message()))
    }

    /// What the anemometer reads in the mean wind `wind` (its U_b, terrain, orography) with the
    /// turbulence `turbulence` (L_u and A_u of the u spectrum).
    pub fn reading(
        &self,
        wind: &MeanWind,
        turbulence: &Turbulence,
    ) -> Result<Reading, ExcitationError> {
        let mean_speed_mps = wind.speed_mps(self.height_m, "anemometer.height_m")?;
        let intensity_u = wind.turbulence_intensity_u(self.height_m, "anemometer.height_m")?;
        let (gust, gust_factor) = match self.statistic {
            Statistic::Mean10Min => (None, 1.0),
            Statistic::PeakEn1991 => (None, (1.0 + PEAK_PRESSURE_FACTOR * intensity_u).sqrt()),
            Statistic::Gust { duration_s } => {
                turbulence.validate("turbulence")?;
                let g = gust_statistics(
                    turbulence.length_scale_u_m / mean_speed_mps,
                    turbulence.spectrum_a[0],
                    duration_s,
                )?;
                (Some(g), 1.0 + g.peak_factor * intensity_u * g.sigma_ratio)
            }
        };
        Ok(Reading {
            mean_speed_mps,
            intensity_u,
            gust,
            gust_factor,
            reported_speed_mps: mean_speed_mps * gust_factor,
        })
    }

    /// The basic wind speed U_b at which the anemometer reports `reported_mps`, in the terrain
    /// and orography given, with the turbulence given.
    pub fn basic_speed_mps(
        &self,
        reported_mps: f64,
        terrain: TerrainCategory,
        orography: f64,
        turbulence: &Turbulence,
    ) -> Result<f64, ExcitationError> {
        require_positive("anemometer.reported_speed_mps", reported_mps)?;
        let at = |basic_speed_mps: f64| -> Result<Reading, ExcitationError> {
            let wind = MeanWind::new(terrain, orography, basic_speed_mps, "mean_wind")?;
            self.reading(&wind, turbulence)
        };
        // U_b -> report is U_b c(z) G(U): start from G = 1 and iterate U_b <- report / (c G).
        let unit = at(1.0)?;
        let mean_per_basic = unit.mean_speed_mps;
        let mut basic = reported_mps / mean_per_basic;
        for _ in 0..MAX_INVERSE_ITERATIONS {
            let r = at(basic)?;
            let next = reported_mps / (mean_per_basic * r.gust_factor);
            if (next - basic).abs() <= INVERSE_TOLERANCE * next {
                return Ok(next);
            }
            basic = next;
        }
        Err(ExcitationError::invalid(
            "anemometer.reported_speed_mps",
            format!(
                "{reported_mps} m/s: the basic wind speed did not converge in \
                 {MAX_INVERSE_ITERATIONS} iterations"
            ),
        ))
    }
}

/// The statistic from its TOML value; `field` is its path.
fn statistic_from_raw(value: &toml::Value, field: &str) -> Result<Statistic, ExcitationError> {
    let expected = "expected \"mean_10min\", \"peak_en1991\" or { gust_s = <duration in s> }";
    match value {
        toml::Value::String(n) if n == "mean_10min" => Ok(Statistic::Mean10Min),
        toml::Value::String(n) if n == "peak_en1991" => Ok(Statistic::PeakEn1991),
        toml::Value::Table(t) if t.len() == 1 && t.contains_key("gust_s") => {
            let gust_field = format!("{field}.gust_s");
            let duration_s = match &t["gust_s"] {
                toml::Value::Float(v) => *v,
                toml::Value::Integer(v) => *v as f64,
                other => {
                    return Err(ExcitationError::invalid(
                        gust_field,
                        format!("{other}: expected a duration in seconds"),
                    ));
                }
            };
            if !(duration_s.is_finite() && duration_s > 0.0 && duration_s < MEAN_PERIOD_S) {
                return Err(ExcitationError::invalid(
                    gust_field,
                    format!(
                        "a gust of {duration_s} s: expected a duration > 0 and shorter than the \
                         {MEAN_PERIOD_S} s averaging period"
                    ),
                ));
            }
            Ok(Statistic::Gust { duration_s })
        }
        other => Err(ExcitationError::invalid(
            field,
            format!("unknown statistic {other}: {expected}"),
        )),
    }
}

/// The inverse's fixed-point iteration: at most this many steps, to this relative change.
const MAX_INVERSE_ITERATIONS: usize = 100;
const INVERSE_TOLERANCE: f64 = 1e-13;

/// Panels per decade of the geometric grid below 1/tau, per 1/tau of the linear grid above it,
/// and the linear grid's extent in units of 1/tau (beyond it sin^2 is averaged to 1/2 and the
/// spectrum's integral is closed form).
const LOG_PANELS_PER_DECADE: usize = 64;
const LINEAR_PANELS_PER_PERIOD: usize = 32;
const LINEAR_PERIODS: usize = 500;
/// The lowest frequency of the quadrature, in units of the spectrum's corner 1 / (1.5 A T_L);
/// below it S = S(0) and the filter = 1 (relative error below 1e-8).
const LOWEST_FRACTION_OF_CORNER: f64 = 1e-8;

/// sigma_tau / sigma_u, the up-crossing rate and the peak factor of the `duration_s` moving
/// average of a Kaimal-type u fluctuation with time scale `time_scale_s` = L_u / U and constant
/// `a` = A_u, observed over [`MEAN_PERIOD_S`].
pub fn gust_statistics(
    time_scale_s: f64,
    a: f64,
    duration_s: f64,
) -> Result<GustStatistics, ExcitationError> {
    require_positive("anemometer.statistic.gust_s", duration_s)?;
    let [m0, m2] = filtered_moments(time_scale_s, a, duration_s);
    let upcrossing_rate_hz = (m2 / m0).sqrt();
    let crossings = upcrossing_rate_hz * MEAN_PERIOD_S;
    // The asymptotic peak factor needs many crossings: nu T >= e keeps 2 ln(nu T) >= 2.
    if crossings < std::f64::consts::E {
        return Err(ExcitationError::invalid(
            "anemometer.statistic.gust_s",
            format!(
                "a gust of {duration_s} s leaves {crossings:.2} up-crossings in {MEAN_PERIOD_S} s: \
                 the peak-factor formula needs nu T >= e; expected a shorter gust"
            ),
        ));
    }
    let root = (2.0 * crossings.ln()).sqrt();
    Ok(GustStatistics {
        sigma_ratio: m0.sqrt(),
        upcrossing_rate_hz,
        peak_factor: root + EULER_GAMMA / root,
    })
}

/// [m_0, m_2] of the unit-variance spectrum filtered by sinc^2(pi f tau) (moments in Hz).
fn filtered_moments(time_scale_s: f64, a: f64, tau_s: f64) -> [f64; 2] {
    let psd = |f: f64| kaimal_psd(f, 1.0, time_scale_s, 1.0, a);
    let filter = |f: f64| {
        let x = std::f64::consts::PI * f * tau_s;
        if x == 0.0 { 1.0 } else { (x.sin() / x).powi(2) }
    };
    let integrand = |f: f64| {
        let s = psd(f) * filter(f);
        [s, f * f * s]
    };
    let corner_hz = 1.0 / (1.5 * a * time_scale_s);
    let f_lo = LOWEST_FRACTION_OF_CORNER * corner_hz;
    let f_1 = 1.0 / tau_s;
    // [0, f_lo]: S(0) f_lo (m_2's part is of order f_lo^3, dropped).
    let mut m = [psd(0.0) * f_lo, 0.0];
    // [f_lo, f_1]: Simpson in ln f (the integrand times f).
    if f_1 > f_lo {
        let decades = (f_1 / f_lo).log10();
        let panels = 2 * ((decades * LOG_PANELS_PER_DECADE as f64 / 2.0).ceil() as usize).max(1);
        let h = (f_1 / f_lo).ln() / panels as f64;
        simpson(&mut m, panels, h, |i| {
            let f = f_lo * (i as f64 * h).exp();
            integrand(f).map(|v| v * f)
        });
    }
    // [f_1, K f_1]: Simpson in f, fine enough for the oscillating filter.
    let f_hi = LINEAR_PERIODS as f64 * f_1;
    let panels = LINEAR_PANELS_PER_PERIOD * LINEAR_PERIODS;
    let h = (f_hi - f_1) / panels as f64;
    simpson(&mut m, panels, h, |i| integrand(f_1 + i as f64 * h));
    // Beyond f_hi: sin^2 averages to 1/2, so f^2 sinc^2 -> 1 / (2 pi^2 tau^2): m_2's tail is that
    // times the spectrum's closed-form integral above f_hi; m_0's tail, with 1/f^2 more, uses the
    // spectrum's asymptote a T_L (1.5 a T_L f)^(-5/3): int f^(-11/3) = (3/8) f_hi^(-8/3).
    let pi2tau2 = 2.0 * (std::f64::consts::PI * tau_s).powi(2);
    m[1] += (1.0 - kaimal_fraction_below(f_hi, time_scale_s, 1.0, a)) / pi2tau2;
    m[0] += a
        * time_scale_s
        * (1.5 * a * time_scale_s).powf(-5.0 / 3.0)
        * 0.375
        * f_hi.powf(-8.0 / 3.0)
        / pi2tau2;
    m
}

/// Adds composite Simpson over `panels` (even) panels of width `h` of the samples `at(i)`,
/// i = 0..=panels, to `sum`.
fn simpson(sum: &mut [f64; 2], panels: usize, h: f64, at: impl Fn(usize) -> [f64; 2]) {
    let mut acc = [0.0; 2];
    for i in 0..=panels {
        let w = if i == 0 || i == panels {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let v = at(i);
        acc[0] += w * v[0];
        acc[1] += w * v[1];
    }
    sum[0] += acc[0] * h / 3.0;
    sum[1] += acc[1] * h / 3.0;
}
