//! The probability of overturning over the seeds of a sweep: per (vehicle speed, U_b) the
//! fraction of runs that meet the criterion with its 95 % Wilson score interval, and per vehicle
//! speed a fragility curve P(U_b) = Phi((ln U_b - ln theta) / beta) (a lognormal CDF) fitted by
//! maximum likelihood to the binary run outcomes.
//!
//! The fit is a probit regression of the outcome on x = ln U_b: z = a + b x, b = 1 / beta,
//! a = -ln(theta) / beta; its log-likelihood is concave in (a, b), maximised by Newton's method
//! with step halving. Standard errors from the observed information (minus the Hessian at the
//! maximum), carried to (ln theta, beta) by the delta method (J = d(ln theta, beta) / d(a, b)).
//! Runs at U_b = 0 (the no-wind baselines) have P = 0 under the model: they enter nothing
//! unless one overturns (status `fails_without_wind`).
//!
//! The maximum does not exist when every run passes (`all_pass`), every run fails
//! (`all_fail`), or the outcomes are separated by a wind speed (every pass at or below every
//! failure: `separated`, beta -> 0; the note gives the bracket): these are outcomes, with null
//! parameters, never NaN. A fit with b <= 0 (overturning less likely in stronger wind) is
//! `not_increasing`.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// The standard normal CDF.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z * FRAC_1_SQRT_2)
}

/// The standard normal density.
pub fn normal_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * PI).sqrt()
}

/// The standard normal quantile, p in (0, 1): Acklam's rational approximation refined by one
/// Halley step on [`normal_cdf`] (relative error ~1e-15).
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        let r = (-2.0 * q.ln()).sqrt();
        (((((C[0] * r + C[1]) * r + C[2]) * r + C[3]) * r + C[4]) * r + C[5])
            / ((((D[0] * r + D[1]) * r + D[2]) * r + D[3]) * r + 1.0)
    };
    let x = if p < 0.02425 {
        tail(p)
    } else if p > 1.0 - 0.02425 {
        -tail(1.0 - p)
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

/// The Wilson score interval of k successes in n trials at two-sided level `level`
/// (0.95: z = 1.96): (centre +- half) with centre = (p + z^2 / 2n) / (1 + z^2 / n),
/// half = z sqrt(p (1 - p) / n + z^2 / 4 n^2) / (1 + z^2 / n). n = 0: (0, 1).
///
/// The interval always holds its estimate p = k / n: at k = 0 the lower bound is 0 and at
/// k = n the upper bound is 1, exactly (centre - half is 0 there in exact arithmetic; in floating
/// point it came out as 1.4e-17, so `fraction BETWEEN wilson_lower AND wilson_upper` was false).
pub fn wilson(k: u64, n: u64, level: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = normal_quantile(0.5 + level / 2.0);
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denominator;
    let lower = (centre - half).min(p).max(0.0);
    let upper = (centre + half).max(p).min(1.0);
    (lower, upper)
}

/// What the fit found.
#[derive(Clone, Debug, PartialEq)]
pub enum FitStatus {
    /// A maximum: the parameters are set.
    Ok,
    /// No run overturns.
    AllPass,
    /// Every run (with wind) overturns.
    AllFail,
    /// A wind speed separates passes from failures: (highest passing, lowest failing) U_b.
    Separated(f64, f64),
    /// The maximum has b <= 0.
    NotIncreasing,
    /// A run without wind overturns.
    FailsWithoutWind,
    /// No run.
    NoRuns,
}

impl FitStatus {
    /// The `status` column.
    pub fn name(&self) -> &'static str {
        match self {
            FitStatus::Ok => "ok",
            FitStatus::AllPass => "all_pass",
            FitStatus::AllFail => "all_fail",
            FitStatus::Separated(..) => "separated",
            FitStatus::NotIncreasing => "not_increasing",
            FitStatus::FailsWithoutWind => "fails_without_wind",
            FitStatus::NoRuns => "no_runs",
        }
    }
}

/// A fitted lognormal fragility curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Fragility {
    /// What the fit found.
    pub status: FitStatus,
    /// theta, the median U_b, m/s.
    pub median_mps: Option<f64>,
    /// beta, the standard deviation of ln U_b.
    pub log_std: Option<f64>,
    /// Standard error of ln theta.
    pub se_log_median: Option<f64>,
    /// Standard error of beta.
    pub se_log_std: Option<f64>,
    /// Covariance of ln theta and beta (observed information, delta method).
    pub cov_log_median_log_std: Option<f64>,
    /// The maximised log-likelihood.
    pub log_likelihood: Option<f64>,
    /// Runs and overturning runs that entered (U_b > 0).
    pub n_runs: u64,
    /// Of those, the runs that overturn.
    pub n_overturning: u64,
}

impl Fragility {
    /// P(U_b) of the fitted curve.
    pub fn probability(&self, u_mps: f64) -> Option<f64> {
        let (t, b) = (self.median_mps?, self.log_std?);
        Some(if u_mps > 0.0 {
            normal_cdf((u_mps / t).ln() / b)
        } else {
            0.0
        })
    }

    /// The U_b at probability p in (0, 1): theta exp(beta Phi^-1(p)).
    pub fn wind_at(&self, p: f64) -> Option<f64> {
        Some(self.median_mps? * (self.log_std? * normal_quantile(p)).exp())
    }

    /// The two-sided `level` interval of the U_b at probability p: ln U_p = ln theta + beta z_p
    /// with z_p = Phi^-1(p) has, by the delta method, the variance
    /// se(ln theta)^2 + z_p^2 se(beta)^2 + 2 z_p cov(ln theta, beta); the interval is
    /// exp(ln U_p -+ z se), z = Phi^-1((1 + level) / 2), so it stays positive.
    pub fn wind_interval_at(&self, p: f64, level: f64) -> Option<(f64, f64)> {
        let z_p = normal_quantile(p);
        let (s_m, s_b, c) = (
            self.se_log_median?,
            self.se_log_std?,
            self.cov_log_median_log_std?,
        );
        let var = s_m * s_m + z_p * z_p * s_b * s_b + 2.0 * z_p * c;
        let half = normal_quantile((1.0 + level) / 2.0) * var.max(0.0).sqrt();
        let centre = self.wind_at(p)?.ln();
        Some(((centre - half).exp(), (centre + half).exp()))
    }
}

/// ln Phi(z) and the inverse Mills ratios phi/Phi (for y = 1) and phi/(1 - Phi) (y = 0).
fn terms(z: f64, y: bool) -> (f64, f64, f64) {
    // d/dz ln P and d2/dz2 ln P, with P = Phi(z) (y) or 1 - Phi(z) (not y).
    let (s, zz) = if y { (1.0, z) } else { (-1.0, -z) };
    let cdf = normal_cdf(zz).max(f64::MIN_POSITIVE);
    let lambda = normal_pdf(zz) / cdf;
    (cdf.ln(), s * lambda, -lambda * (zz + lambda))
}

/// Log-likelihood, gradient and Hessian in (a, b).
fn evaluate(points: &[(f64, bool)], a: f64, b: f64) -> (f64, [f64; 2], [[f64; 2]; 2]) {
    let mut l = 0.0;
    let mut g = [0.0; 2];
    let mut h = [[0.0; 2]; 2];
    for &(x, y) in points {
        let (lp, d1, d2) = terms(a + b * x, y);
        l += lp;
        g[0] += d1;
        g[1] += d1 * x;
        h[0][0] += d2;
        h[0][1] += d2 * x;
        h[1][1] += d2 * x * x;
    }
    h[1][0] = h[0][1];
    (l, g, h)
}

/// Fits the lognormal fragility curve to (U_b, overturned) outcomes.
pub fn fit_fragility(outcomes: &[(f64, bool)]) -> Fragility {
    let mut f = Fragility {
        status: FitStatus::NoRuns,
        median_mps: None,
        log_std: None,
        se_log_median: None,
        se_log_std: None,
        cov_log_median_log_std: None,
        log_likelihood: None,
        n_runs: 0,
        n_overturning: 0,
    };
    if outcomes.iter().any(|(u, y)| *u <= 0.0 && *y) {
        f.status = FitStatus::FailsWithoutWind;
        return f;
    }
    let points: Vec<(f64, bool)> = outcomes
        .iter()
        .filter(|(u, _)| *u > 0.0)
        .map(|(u, y)| (u.ln(), *y))
        .collect();
    f.n_runs = points.len() as u64;
    f.n_overturning = points.iter().filter(|p| p.1).count() as u64;
    if points.is_empty() {
        return f;
    }
    if f.n_overturning == 0 {
        f.status = FitStatus::AllPass;
        return f;
    }
    if f.n_overturning == f.n_runs {
        f.status = FitStatus::AllFail;
        return f;
    }
    let max_pass = points
        .iter()
        .filter(|p| !p.1)
        .map(|p| p.0)
        .fold(f64::MIN, f64::max);
    let min_fail = points
        .iter()
        .filter(|p| p.1)
        .map(|p| p.0)
        .fold(f64::MAX, f64::min);
    if max_pass <= min_fail {
        f.status = FitStatus::Separated(max_pass.exp(), min_fail.exp());
        return f;
    }
    // Start: b from the spread of x, a from the overall fraction.
    let n = points.len() as f64;
    let mean = points.iter().map(|p| p.0).sum::<f64>() / n;
    let sd = (points.iter().map(|p| (p.0 - mean).powi(2)).sum::<f64>() / n).sqrt();
    let mut b = 1.0 / sd.max(1e-3);
    let mut a = normal_quantile(f.n_overturning as f64 / n) - b * mean;
    let (mut l, mut g, mut h) = evaluate(&points, a, b);
    for _ in 0..200 {
        // Newton step: -H^-1 g (H negative definite).
        let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        if det.abs() < f64::MIN_POSITIVE {
            break;
        }
        let da = -(h[1][1] * g[0] - h[0][1] * g[1]) / det;
        let db = -(-h[1][0] * g[0] + h[0][0] * g[1]) / det;
        let mut step = 1.0;
        let mut moved = false;
        while step > 1e-10 {
            let (na, nb) = (a + step * da, b + step * db);
            let (nl, ng, nh) = evaluate(&points, na, nb);
            if nl >= l {
                (a, b, l, g, h) = (na, nb, nl, ng, nh);
                moved = true;
                break;
            }
            step *= 0.5;
        }
        if !moved || (da.abs() + db.abs()) * step < 1e-13 * (1.0 + a.abs() + b.abs()) {
            break;
        }
    }
    if b <= 0.0 {
        f.status = FitStatus::NotIncreasing;
        f.log_likelihood = Some(l);
        return f;
    }
    // Observed information I = -H; Cov(a, b) = I^-1.
    let (i00, i01, i11) = (-h[0][0], -h[0][1], -h[1][1]);
    let det = i00 * i11 - i01 * i01;
    let cov = [[i11 / det, -i01 / det], [-i01 / det, i00 / det]];
    // (mu, beta) = (-a / b, 1 / b): J = [[-1/b, a/b^2], [0, -1/b^2]].
    let j = [[-1.0 / b, a / (b * b)], [0.0, -1.0 / (b * b)]];
    // (J Cov J^T)[r][c].
    let covariance = |r: usize, c: usize| {
        j[r][0] * j[c][0] * cov[0][0]
            + (j[r][0] * j[c][1] + j[r][1] * j[c][0]) * cov[0][1]
            + j[r][1] * j[c][1] * cov[1][1]
    };
    let var = |r: usize| covariance(r, r);
    f.status = FitStatus::Ok;
    f.median_mps = Some((-a / b).exp());
    f.log_std = Some(1.0 / b);
    f.se_log_median = (det > 0.0).then(|| var(0).sqrt());
    f.se_log_std = (det > 0.0).then(|| var(1).sqrt());
    f.cov_log_median_log_std = (det > 0.0).then(|| covariance(0, 1));
    f.log_likelihood = Some(l);
    f
}
