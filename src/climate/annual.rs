//! The year's integrals: hours in a wind band, and the expected overturnings of a stream of
//! crossings whose per-crossing probability of overturning at a 10-minute mean U_b is a fragility
//! curve, under a sector Weibull climate (reference/wind-climate.md section 4):
//!
//! lambda = N sum_s f_s sum_v r_v integral P_(s,v)(w_s u) p_s(u) du over the band,
//!
//! N crossings a year, f_s the sector's frequency, p_s its Weibull density of U_b, r_v the share
//! of crossings at speed v, P the fragility curve of the configuration the sector maps to, w_s the
//! skew rule's factor on the wind (1, or |sin| of the angle to the deck for the normal-component
//! rule). Traffic is independent of the wind and of the hour (it falls in storms: conservative).

use rand::RngExt;

use super::weibull::Weibull;
use crate::signal::{normal_cdf, normal_quantile};

/// The probability of overturning in one crossing at the 10-minute mean basic wind speed u.
#[derive(Clone, Debug, PartialEq)]
pub enum FailureCurve {
    /// A lognormal fragility fit Phi(ln(u / theta) / beta).
    Lognormal {
        /// theta, m/s.
        median_mps: f64,
        /// beta.
        log_std: f64,
    },
    /// Without a finite fit, the observed fractions held conservatively: P(u) =
    /// `probabilities[j]` for `winds_mps[j-1] < u <= winds_mps[j]` (from 0), and 1 above the
    /// highest simulated wind.
    Steps {
        /// The simulated winds, ascending, m/s.
        winds_mps: Vec<f64>,
        /// The fraction reached up to each (non-decreasing).
        probabilities: Vec<f64>,
    },
    /// No overturning at any wind (a wind that does not reach the deck's normal).
    Never,
}

impl FailureCurve {
    /// P(u).
    pub fn probability(&self, u_mps: f64) -> f64 {
        match self {
            _ if u_mps <= 0.0 => 0.0,
            FailureCurve::Lognormal {
                median_mps,
                log_std,
            } => normal_cdf((u_mps / median_mps).ln() / log_std),
            FailureCurve::Steps {
                winds_mps,
                probabilities,
            } => match winds_mps.iter().position(|w| u_mps <= *w) {
                Some(j) => probabilities[j],
                None => 1.0,
            },
            FailureCurve::Never => 0.0,
        }
    }

    /// The curve of the wind `factor` u: P'(u) = P(factor u).
    pub fn of_scaled_wind(&self, factor: f64) -> FailureCurve {
        match self {
            _ if factor <= 0.0 => FailureCurve::Never,
            FailureCurve::Lognormal {
                median_mps,
                log_std,
            } => FailureCurve::Lognormal {
                median_mps: median_mps / factor,
                log_std: *log_std,
            },
            FailureCurve::Steps {
                winds_mps,
                probabilities,
            } => FailureCurve::Steps {
                winds_mps: winds_mps.iter().map(|w| w / factor).collect(),
                probabilities: probabilities.clone(),
            },
            FailureCurve::Never => FailureCurve::Never,
        }
    }
}

/// Gauss-Legendre nodes and weights on [-1, 1], 6 points.
const GL6: [(f64, f64); 6] = [
    (-0.932_469_514_203_152, 0.171_324_492_379_170),
    (-0.661_209_386_466_265, 0.360_761_573_048_139),
    (-0.238_619_186_083_197, 0.467_913_934_572_691),
    (0.238_619_186_083_197, 0.467_913_934_572_691),
    (0.661_209_386_466_265, 0.360_761_573_048_139),
    (0.932_469_514_203_152, 0.171_324_492_379_170),
];

/// Where exp(-t) underflows relative to 1: the Weibull tail beyond t = (u / A)^k = 745 is zero.
const TAIL_EXPONENT: f64 = 745.0;
/// Below theta exp(-9 beta) the lognormal curve is below Phi(-9) = 1e-19.
const LOWER_STANDARD_SCORES: f64 = 9.0;
/// Panels per the smaller of beta and 1/k in ln u.
const PANELS_PER_SCALE: f64 = 3.0;

/// P(lo < U <= hi and overturning) = integral_lo^hi P(u) p(u) du for U ~ `weibull` (hi may be
/// infinite). Steps exactly, from the Weibull's exceedance; the lognormal by 6-point
/// Gauss-Legendre panels in ln u (the integrand is smooth on the scales beta and 1/k there).
pub fn band_probability(curve: &FailureCurve, weibull: &Weibull, lo_mps: f64, hi_mps: f64) -> f64 {
    if hi_mps <= lo_mps {
        return 0.0;
    }
    match curve {
        FailureCurve::Never => 0.0,
        FailureCurve::Steps {
            winds_mps,
            probabilities,
        } => {
            let mut edges = vec![0.0];
            edges.extend(winds_mps.iter().copied());
            edges.push(f64::INFINITY);
            let mut sum = 0.0;
            for (j, w) in edges.windows(2).enumerate() {
                let p = probabilities.get(j).copied().unwrap_or(1.0);
                let (a, b) = (w[0].max(lo_mps), w[1].min(hi_mps));
                if b > a && p > 0.0 {
                    sum += p * (weibull.exceedance(a) - weibull.exceedance(b));
                }
            }
            sum
        }
        FailureCurve::Lognormal {
            median_mps,
            log_std,
        } => {
            let (a, k) = (weibull.scale_mps, weibull.shape);
            let y_top = (a * TAIL_EXPONENT.powf(1.0 / k)).ln();
            let y_lo = lo_mps
                .max(median_mps * (-LOWER_STANDARD_SCORES * log_std).exp())
                .ln();
            let y_hi = if hi_mps.is_finite() {
                hi_mps.ln().min(y_top)
            } else {
                y_top
            };
            if y_hi <= y_lo {
                return 0.0;
            }
            let h = log_std.min(1.0 / k) / PANELS_PER_SCALE;
            let panels = ((y_hi - y_lo) / h).ceil().max(1.0) as usize;
            let width = (y_hi - y_lo) / panels as f64;
            let mut sum = 0.0;
            for i in 0..panels {
                let mid = y_lo + (i as f64 + 0.5) * width;
                for (x, w) in GL6 {
                    let u = (mid + 0.5 * width * x).exp();
                    sum += w * curve.probability(u) * weibull.density(u) * u;
                }
            }
            sum * 0.5 * width
        }
    }
}

/// The fragility fit's uncertainty: standard errors of ln theta and beta (observed information).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CurveUncertainty {
    /// se(ln theta).
    pub se_log_median: f64,
    /// se(beta).
    pub se_log_std: f64,
}

/// A standard normal deviate by inversion (portable: only the stream's uniform draws).
pub fn standard_normal(rng: &mut impl rand::Rng) -> f64 {
    let u: f64 = rng.random::<f64>();
    normal_quantile(u.clamp(1e-300, 1.0 - 1e-16))
}

/// The smallest fraction of its nominal value a drawn positive parameter keeps.
const MIN_DRAWN_FRACTION: f64 = 0.05;

/// A realisation of a curve: ln theta and beta drawn independently from normals with their
/// standard errors (the fragility table keeps no covariance), beta kept positive.
pub fn draw_curve(
    curve: &FailureCurve,
    u: &CurveUncertainty,
    rng: &mut impl rand::Rng,
) -> FailureCurve {
    match curve {
        FailureCurve::Lognormal {
            median_mps,
            log_std,
        } => {
            let z1 = standard_normal(rng);
            let z2 = standard_normal(rng);
            FailureCurve::Lognormal {
                median_mps: median_mps * (u.se_log_median * z1).exp(),
                log_std: (log_std + u.se_log_std * z2).max(MIN_DRAWN_FRACTION * log_std),
            }
        }
        other => other.clone(),
    }
}

/// Two standard normal deviates.
pub fn standard_normal_pair(rng: &mut impl rand::Rng) -> (f64, f64) {
    (standard_normal(rng), standard_normal(rng))
}

/// A realisation of a sector's Weibull: A and k at the standard deviates `(z1, z2)` of their
/// standard errors, kept positive.
pub fn draw_weibull(
    w: &Weibull,
    sd_scale_mps: f64,
    sd_shape: f64,
    (z1, z2): (f64, f64),
) -> Weibull {
    Weibull {
        scale_mps: (w.scale_mps + sd_scale_mps * z1).max(MIN_DRAWN_FRACTION * w.scale_mps),
        shape: (w.shape + sd_shape * z2).max(MIN_DRAWN_FRACTION * w.shape),
    }
}

/// The 2.5 % and 97.5 % points of `values` (sorted in place; linear between order statistics).
pub fn interval_95(values: &mut [f64]) -> (f64, f64) {
    values.sort_by(f64::total_cmp);
    let at = |q: f64| {
        let x = q * (values.len() - 1) as f64;
        let (i, f) = (x.floor() as usize, x - x.floor());
        let j = (i + 1).min(values.len() - 1);
        values[i] + f * (values[j] - values[i])
    };
    (at(0.025), at(0.975))
}

/// The wind's direction in the bridge frame, degrees from +x towards +y (the direction it
/// blows to), for a wind from `from_deg` (clockwise from north) on a bridge whose +x axis points
/// to the bearing `axis_azimuth_deg`: the frame is right-handed with z up, so +y points to the
/// bearing axis - 90, and a direction at bridge angle phi points to the bearing axis - phi.
pub fn bridge_frame_angle_deg(from_deg: f64, axis_azimuth_deg: f64) -> f64 {
    (axis_azimuth_deg - from_deg - 180.0).rem_euclid(360.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sharp curve (beta -> 0) gives the sheet's closed form exp(-(theta / A)^k); a smooth one
    /// the integral by a different rule (the trapezoid on 10^6 steps in u).
    #[test]
    fn band_probability_is_the_hand_integral() {
        let w = Weibull::new(2.2, 1.3, "t").unwrap();
        let sharp = FailureCurve::Lognormal {
            median_mps: 12.0,
            log_std: 1e-4,
        };
        let p = band_probability(&sharp, &w, 0.0, f64::INFINITY);
        assert!((p / w.exceedance(12.0) - 1.0).abs() < 1e-3, "{p}");
        let smooth = FailureCurve::Lognormal {
            median_mps: 15.0,
            log_std: 0.2,
        };
        let n = 1_000_000;
        let (lo, hi) = (0.0, 80.0);
        let du = (hi - lo) / n as f64;
        let f = |u: f64| smooth.probability(u) * w.density(u);
        let mut trap = 0.5 * (f(lo) + f(hi));
        for i in 1..n {
            trap += f(lo + i as f64 * du);
        }
        trap *= du;
        let p = band_probability(&smooth, &w, 0.0, f64::INFINITY);
        assert!((p / trap - 1.0).abs() < 1e-6, "{p} vs {trap}");
        // Bands add up.
        let split =
            band_probability(&smooth, &w, 0.0, 9.0) + band_probability(&smooth, &w, 9.0, 1e9);
        assert!((split / p - 1.0).abs() < 1e-9);
        // Steps: exact.
        let steps = FailureCurve::Steps {
            winds_mps: vec![8.0, 12.0],
            probabilities: vec![0.0, 0.5],
        };
        let exact = 0.5 * (w.exceedance(8.0) - w.exceedance(12.0)) + w.exceedance(12.0);
        assert!((band_probability(&steps, &w, 0.0, f64::INFINITY) - exact).abs() < 1e-18);
    }

    /// East-west bridge (+x east): a wind from the south blows towards +y (90), from the north
    /// towards -y (270), from the west along +x (0).
    #[test]
    fn bridge_frame_angle_of_the_compass() {
        assert_eq!(bridge_frame_angle_deg(180.0, 90.0), 90.0);
        assert_eq!(bridge_frame_angle_deg(0.0, 90.0), 270.0);
        assert_eq!(bridge_frame_angle_deg(270.0, 90.0), 0.0);
        // Rotating the axis and the wind together changes nothing.
        for r in [13.0, 90.0, 200.0] {
            assert_eq!(
                bridge_frame_angle_deg(150.0 + r, 40.0 + r),
                bridge_frame_angle_deg(150.0, 40.0)
            );
        }
    }

    #[test]
    fn interval_of_uniform_values() {
        let mut v: Vec<f64> = (0..=1000).map(|i| i as f64).collect();
        assert_eq!(interval_95(&mut v), (25.0, 975.0));
    }
}
