//! The two-parameter Weibull distribution of a mean wind speed, and its maximum-likelihood fit
//! with the standard errors of the Fisher information.

use std::f64::consts::PI;

use super::Problem;

/// Euler's constant gamma (the Fisher information of the Weibull distribution contains 1 - gamma).
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// p(u) = (k / A) (u / A)^(k - 1) exp(-(u / A)^k), u >= 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weibull {
    /// The scale A, m/s.
    pub scale_mps: f64,
    /// The shape k.
    pub shape: f64,
}

impl Weibull {
    /// A validated distribution: both parameters finite and positive; `field` names them in
    /// the error.
    pub fn new(scale_mps: f64, shape: f64, field: &str) -> Result<Weibull, Problem> {
        for (name, v) in [("scale_mps", scale_mps), ("shape", shape)] {
            if !(v.is_finite() && v > 0.0) {
                return Err((
                    format!("{field}.{name}"),
                    format!("{v}: expected a positive Weibull {}", &name[..5]),
                ));
            }
        }
        Ok(Weibull { scale_mps, shape })
    }

    /// P(U > u) = exp(-(u / A)^k) (1 for u <= 0).
    pub fn exceedance(&self, u_mps: f64) -> f64 {
        if u_mps <= 0.0 {
            1.0
        } else {
            (-(u_mps / self.scale_mps).powf(self.shape)).exp()
        }
    }

    /// The density p(u), 1/(m/s).
    pub fn density(&self, u_mps: f64) -> f64 {
        if u_mps <= 0.0 {
            return 0.0;
        }
        let x = u_mps / self.scale_mps;
        self.shape / self.scale_mps * x.powf(self.shape - 1.0) * (-x.powf(self.shape)).exp()
    }

    /// The speed exceeded with probability `q` in (0, 1]: A (-ln q)^(1/k).
    pub fn exceeded_with(&self, q: f64) -> f64 {
        self.scale_mps * (-q.ln()).powf(1.0 / self.shape)
    }

    /// The distribution of `factor` U: Weibull(factor A, k).
    pub fn scaled(&self, factor: f64) -> Weibull {
        Weibull {
            scale_mps: self.scale_mps * factor,
            shape: self.shape,
        }
    }
}

/// A fit and its standard errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeibullFit {
    /// The maximum-likelihood distribution.
    pub weibull: Weibull,
    /// The samples that entered (positive speeds).
    pub n: usize,
    /// The effective number of independent samples the standard errors use.
    pub n_effective: f64,
    /// Standard error of A, m/s: A sqrt(1 + 6 (1 - gamma)^2 / pi^2) / (k sqrt(N_eff)).
    pub sd_scale_mps: f64,
    /// Standard error of k: k sqrt(6) / (pi sqrt(N_eff)).
    pub sd_shape: f64,
}

/// The inverse Fisher information of (A, k) per sample, as the relative standard errors' squares
/// times N: var(A) N = (A / k)^2 (1 + 6 (1 - gamma)^2 / pi^2), var(k) N = 6 k^2 / pi^2 (the
/// standard result for the two-parameter Weibull; reference/wind-climate.md quotes 1.05 and 0.78).
pub fn standard_errors(weibull: &Weibull, n_effective: f64) -> (f64, f64) {
    let (a, k) = (weibull.scale_mps, weibull.shape);
    let sd_scale = a / k * (1.0 + 6.0 * (1.0 - EULER_GAMMA).powi(2) / (PI * PI)).sqrt();
    let sd_shape = k * 6f64.sqrt() / PI;
    (sd_scale / n_effective.sqrt(), sd_shape / n_effective.sqrt())
}

/// The largest shape the fit looks for (a wind climate's k lies between about 1 and 4).
const MAX_SHAPE: f64 = 100.0;

/// Fits a Weibull distribution by maximum likelihood (Stevens and Smulders 1979): k solves
/// sum u^k ln u / sum u^k - 1/k = mean(ln u) (bisection on the increasing left side, on speeds
/// scaled by their geometric mean), A = (mean u^k)^(1/k). Zero speeds (calms) are the caller's:
/// every sample must be positive. `n_effective` (default: the count) sets the standard errors.
pub fn fit_weibull(
    samples_mps: &[f64],
    n_effective: Option<f64>,
    field: &str,
) -> Result<WeibullFit, Problem> {
    if samples_mps.len() < 2 {
        return Err((
            field.to_string(),
            format!(
                "{} positive speeds: a Weibull fit needs at least 2",
                samples_mps.len()
            ),
        ));
    }
    if let Some((i, u)) = samples_mps
        .iter()
        .enumerate()
        .find(|(_, u)| !(u.is_finite() && **u > 0.0))
    {
        return Err((
            format!("{field}[{i}]"),
            format!("{u}: expected a positive, finite speed"),
        ));
    }
    let n = samples_mps.len() as f64;
    let mean_ln = samples_mps.iter().map(|u| u.ln()).sum::<f64>() / n;
    let scaled: Vec<f64> = samples_mps.iter().map(|u| u.ln() - mean_ln).collect();
    if scaled.iter().all(|l| l.abs() < 1e-12) {
        return Err((
            field.to_string(),
            "every speed is the same: a Weibull fit needs spread".to_string(),
        ));
    }
    // With l = ln(u / geometric mean), the condition is sum e^(k l) l / sum e^(k l) = 1/k.
    let g = |k: f64| {
        let m = scaled.iter().fold(f64::NEG_INFINITY, |m, l| m.max(k * l));
        let (mut s, mut sl) = (0.0, 0.0);
        for l in &scaled {
            let w = (k * l - m).exp();
            s += w;
            sl += w * l;
        }
        sl / s - 1.0 / k
    };
    let (mut lo, mut hi) = (1e-3, MAX_SHAPE);
    if g(hi) < 0.0 {
        return Err((
            field.to_string(),
            format!("the speeds' shape exceeds {MAX_SHAPE}: not a wind climate"),
        ));
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-14 * hi {
            break;
        }
    }
    let shape = 0.5 * (lo + hi);
    let mean_pow = scaled.iter().map(|l| (shape * l).exp()).sum::<f64>() / n;
    let weibull = Weibull {
        scale_mps: mean_ln.exp() * mean_pow.powf(1.0 / shape),
        shape,
    };
    let n_effective = n_effective.unwrap_or(n).clamp(1.0, n);
    let (sd_scale_mps, sd_shape) = standard_errors(&weibull, n_effective);
    Ok(WeibullFit {
        weibull,
        n: samples_mps.len(),
        n_effective,
        sd_scale_mps,
        sd_shape,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    /// Inverse-transform samples u = A (-ln v)^(1/k), v uniform in (0, 1].
    fn samples(w: &Weibull, n: usize, seed: u64) -> Vec<f64> {
        let mut rng = crate::rng::stream(seed, "weibull-test");
        (0..n)
            .map(|_| w.exceeded_with(1.0 - rng.random::<f64>()))
            .collect()
    }

    /// The fit's round trip (issue 29 part 4): 10^5 samples give A and k within 2 %; here also
    /// within 4 of their own standard errors, the sampling theory's bound.
    #[test]
    fn fit_recovers_its_parameters_from_ten_to_the_five_samples() {
        for (a, k, seed) in [(2.2, 1.3, 1), (6.0, 2.0, 2), (3.0, 1.0, 3), (9.0, 3.5, 4)] {
            let w = Weibull::new(a, k, "t").unwrap();
            let fit = fit_weibull(&samples(&w, 100_000, seed), None, "t").unwrap();
            let (fa, fk) = (fit.weibull.scale_mps, fit.weibull.shape);
            assert!((fa / a - 1.0).abs() < 0.02, "A {fa} vs {a}");
            assert!((fk / k - 1.0).abs() < 0.02, "k {fk} vs {k}");
            assert!((fa - a).abs() < 4.0 * fit.sd_scale_mps, "A {fa} vs {a}");
            assert!((fk - k).abs() < 4.0 * fit.sd_shape, "k {fk} vs {k}");
        }
    }

    /// The standard errors are those of the sampling distribution: over 400 fits of 200 samples
    /// the spread of k and A matches the Fisher values within the spread's own sampling error
    /// (a standard deviation from 400 values is known to about 1/sqrt(800) = 3.5 %: 15 % is
    /// over 4 of them).
    #[test]
    fn standard_errors_match_the_spread_of_repeated_fits() {
        let w = Weibull::new(3.0, 1.6, "t").unwrap();
        let (mut ka, mut aa) = (Vec::new(), Vec::new());
        for seed in 0..400 {
            let f = fit_weibull(&samples(&w, 200, 100 + seed), None, "t").unwrap();
            ka.push(f.weibull.shape);
            aa.push(f.weibull.scale_mps);
        }
        let sd = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
        };
        let (sa, sk) = standard_errors(&w, 200.0);
        assert!((sd(&ka) / sk - 1.0).abs() < 0.15, "{} vs {sk}", sd(&ka));
        assert!((sd(&aa) / sa - 1.0).abs() < 0.15, "{} vs {sa}", sd(&aa));
    }

    /// Closed forms: the mean is A Gamma(1 + 1/k); for k = 1 the exponential distribution.
    #[test]
    fn exceedance_and_density_are_the_closed_forms() {
        let w = Weibull::new(4.0, 1.0, "t").unwrap();
        assert!((w.exceedance(4.0) - (-1f64).exp()).abs() < 1e-15);
        assert!((w.density(2.0) - 0.25 * (-0.5f64).exp()).abs() < 1e-15);
        assert_eq!(w.exceedance(0.0), 1.0);
        let w = Weibull::new(2.2, 1.3, "t").unwrap();
        assert!((w.exceedance(w.exceeded_with(1e-4)) - 1e-4).abs() < 1e-16);
    }

    #[test]
    fn bad_parameters_and_samples_name_the_field() {
        assert_eq!(
            Weibull::new(0.0, 1.3, "climate.sectors[2]").unwrap_err().0,
            "climate.sectors[2].scale_mps"
        );
        assert_eq!(Weibull::new(2.0, f64::NAN, "s").unwrap_err().0, "s.shape");
        let e = fit_weibull(&[1.0, 0.0, 2.0], None, "speed_mps").unwrap_err();
        assert_eq!(e.0, "speed_mps[1]");
        assert!(
            fit_weibull(&[1.0], None, "u")
                .unwrap_err()
                .1
                .contains("at least 2")
        );
        assert!(
            fit_weibull(&[2.0; 5], None, "u")
                .unwrap_err()
                .1
                .contains("spread")
        );
    }
}
