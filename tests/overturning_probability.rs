//! The probability of overturning: the Wilson score interval and the lognormal fragility fit
//! (src/signal/probability.rs, src/pipeline/probability.rs) against values computed by hand, including the degenerate
//! cases (every run passing, every run failing, separated outcomes), which must be clear
//! outcomes, not NaN.

use wvbi::pipeline::tables::critical::{CriterionColumns, CurvePoint};
use wvbi::pipeline::tables::probability::probability_tables;
use wvbi::signal::{FitStatus, fit_fragility, normal_cdf, normal_pdf, normal_quantile, wilson};

/// Wilson by hand: centre (p + z^2/2n) / (1 + z^2/n), half z sqrt(p(1-p)/n + z^2/4n^2) /
/// (1 + z^2/n), z = 1.959963984540054 (the 97.5 % normal quantile, tables). The four cases are
/// those of Newcombe (1998, Stat. Med. 17, Table I, method 3; recalled: 81/263 0.2553-0.3662,
/// 15/148 0.0624-0.1605, 0/20 0-0.1611, 1/29 0.0061-0.1718), which the formula reproduces to
/// their four decimals.
#[test]
fn wilson_interval_by_hand() {
    let z: f64 = 1.959963984540054;
    assert!((normal_quantile(0.975) - z).abs() < 1e-12);
    let by_hand = |k: f64, n: f64| {
        let p = k / n;
        let d = 1.0 + z * z / n;
        let c = (p + z * z / (2.0 * n)) / d;
        let h = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
        (c - h, c + h)
    };
    for (k, n, lo, hi) in [
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
        (20, 20, 0.8389, 1.0),
    ] {
        let (a, b) = wilson(k, n, 0.95);
        let (ha, hb) = by_hand(k as f64, n as f64);
        assert!((a - ha.max(0.0)).abs() < 1e-12 && (b - hb.min(1.0)).abs() < 1e-12);
        assert!(
            (a - lo).abs() < 5e-5 && (b - hi).abs() < 5e-5,
            "{k}/{n}: {a} {b}"
        );
    }
    // 0/20 exactly: upper = (z^2/n) / (1 + z^2/n).
    let u = z * z / 20.0;
    assert!((wilson(0, 20, 0.95).1 - u / (1.0 + u)).abs() < 1e-15);
    assert_eq!(wilson(0, 0, 0.95), (0.0, 1.0));
}

/// The interval contains its estimate exactly, the ends included: `fraction BETWEEN
/// wilson_lower AND wilson_upper` holds for every cell (issue 25: 33 of the 96 cells of
/// pipelines/monte_carlo.toml had a lower bound of 1.4e-17 over a fraction of 0).
#[test]
fn wilson_interval_contains_its_estimate_exactly() {
    for n in 1..=300u64 {
        for k in 0..=n {
            let p = k as f64 / n as f64;
            let (lo, hi) = wilson(k, n, 0.95);
            assert!(lo <= p && p <= hi, "{k}/{n}: {lo} <= {p} <= {hi}");
        }
        assert_eq!(wilson(0, n, 0.95).0, 0.0, "0/{n}");
        assert_eq!(wilson(n, n, 0.95).1, 1.0, "{n}/{n}");
    }
}

#[test]
fn normal_quantile_inverts_the_cdf() {
    for p in [
        1e-10,
        1e-4,
        0.01,
        0.02425,
        0.05,
        0.3,
        0.5,
        0.75,
        0.99,
        1.0 - 1e-6,
    ] {
        let x = normal_quantile(p);
        assert!((normal_cdf(x) - p).abs() < 1e-14 * p.max(1e-2), "{p}: {x}");
    }
    assert!((normal_quantile(0.75) - 0.674_489_750_196_081_7).abs() < 1e-13);
    assert!((normal_cdf(1.0) - 0.841_344_746_068_542_9).abs() < 1e-15);
}

fn outcomes(levels: &[(f64, usize, usize)]) -> Vec<(f64, bool)> {
    let mut out = Vec::new();
    for &(u, n, k) in levels {
        for i in 0..n {
            out.push((u, i < k));
        }
    }
    out
}

/// Two wind speeds, 1 of 4 and 3 of 4 runs failing: the model is saturated, so the maximum puts
/// Phi exactly through both fractions: ln u_i = ln theta + beta z_i with z = -+Phi^-1(3/4), so
/// theta = sqrt(10 x 20), beta = ln 2 / (2 z0). The standard errors by the delta method through
/// the two group probits (Var z_i = p(1-p) / (n phi(z_i)^2)): Var beta = beta^2 (V1 + V2) /
/// (z2 - z1)^2, Var ln theta = beta^2 (z2^2 V1 + z1^2 V2) / (z2 - z1)^2 (the observed
/// information of a saturated fit equals this).
#[test]
fn saturated_two_level_fit_by_hand() {
    let f = fit_fragility(&outcomes(&[(0.0, 4, 0), (10.0, 4, 1), (20.0, 4, 3)]));
    assert_eq!(f.status, FitStatus::Ok);
    assert_eq!((f.n_runs, f.n_overturning), (8, 4));
    let z0 = 0.674_489_750_196_081_7;
    let beta = 2f64.ln() / (2.0 * z0);
    let theta = 200f64.sqrt();
    let v = 0.25 * 0.75 / (4.0 * normal_pdf(z0).powi(2));
    let se_beta = (beta * beta * 2.0 * v / (4.0 * z0 * z0)).sqrt();
    let se_mu = (beta * beta * v / 2.0).sqrt();
    let close = |got: Option<f64>, want: f64, tol: f64, what: &str| {
        let g = got.unwrap_or_else(|| panic!("{what}: none"));
        assert!(
            (g - want).abs() <= tol * want.abs(),
            "{what}: {g} vs {want}"
        );
    };
    close(f.median_mps, theta, 1e-9, "theta");
    close(f.log_std, beta, 1e-9, "beta");
    close(f.se_log_median, se_mu, 1e-7, "se ln theta");
    close(f.se_log_std, se_beta, 1e-7, "se beta");
    close(f.probability(10.0), 0.25, 1e-9, "P(10)");
    close(f.wind_at(0.5), theta, 1e-9, "U_50");
    close(
        f.wind_at(0.05),
        theta * (beta * normal_quantile(0.05)).exp(),
        1e-12,
        "U_05",
    );
    // Log-likelihood: 4 [ln 1/4 + 3 ln 3/4] ... per level: ln(1/4) + 3 ln(3/4), twice.
    let ll = 2.0 * (0.25f64.ln() + 3.0 * 0.75f64.ln());
    close(f.log_likelihood, ll, 1e-9, "log-likelihood");
}

/// Three levels (not saturated): the maximum against a brute-force search of the same
/// likelihood over (ln theta, beta), refined on shrinking grids.
#[test]
fn three_level_fit_is_the_likelihood_maximum() {
    let data = outcomes(&[(10.0, 5, 1), (15.0, 5, 2), (20.0, 5, 4)]);
    let f = fit_fragility(&data);
    assert_eq!(f.status, FitStatus::Ok);
    let ll = |mu: f64, beta: f64| -> f64 {
        data.iter()
            .map(|(u, y)| {
                let p = normal_cdf((u.ln() - mu) / beta);
                if *y { p.ln() } else { (1.0 - p).ln() }
            })
            .sum()
    };
    let (mut mu, mut beta, mut span) = (15f64.ln(), 0.5, 0.5);
    for _ in 0..40 {
        let mut best = (f64::NEG_INFINITY, mu, beta);
        for i in -10..=10 {
            for j in -10..=10 {
                let (m, b) = (
                    mu + span * i as f64 / 10.0,
                    beta * (1.0 + span * j as f64 / 10.0),
                );
                if b > 0.0 && ll(m, b) > best.0 {
                    best = (ll(m, b), m, b);
                }
            }
        }
        (mu, beta) = (best.1, best.2);
        span *= 0.6;
    }
    assert!((f.median_mps.unwrap().ln() - mu).abs() < 1e-6, "{f:?} {mu}");
    assert!((f.log_std.unwrap() - beta).abs() < 1e-6, "{f:?} {beta}");
    assert!((f.log_likelihood.unwrap() - ll(mu, beta)).abs() < 1e-9);
    assert!(f.se_log_median.unwrap() > 0.0 && f.se_log_std.unwrap() > 0.0);
}

#[test]
fn degenerate_outcomes_are_named_not_nan() {
    let all_pass = fit_fragility(&outcomes(&[(10.0, 3, 0), (20.0, 3, 0)]));
    assert_eq!(all_pass.status, FitStatus::AllPass);
    assert_eq!(all_pass.median_mps, None);
    assert_eq!(all_pass.wind_at(0.05), None);
    let all_fail = fit_fragility(&outcomes(&[(0.0, 3, 0), (10.0, 3, 3), (20.0, 3, 3)]));
    assert_eq!(all_fail.status, FitStatus::AllFail);
    // Every pass at or below every failure: a step, no finite maximum.
    let separated = |f: &wvbi::signal::Fragility, pass: f64, fail: f64| match f.status {
        FitStatus::Separated(a, b) => {
            assert!(
                (a - pass).abs() < 1e-12 && (b - fail).abs() < 1e-12,
                "{f:?}"
            );
            assert_eq!((f.median_mps, f.log_std), (None, None));
        }
        _ => panic!("not separated: {f:?}"),
    };
    let step = fit_fragility(&outcomes(&[(10.0, 3, 0), (15.0, 3, 1), (20.0, 3, 3)]));
    separated(&step, 15.0, 15.0);
    let clean = fit_fragility(&outcomes(&[(10.0, 3, 0), (20.0, 3, 3)]));
    separated(&clean, 10.0, 20.0);
    assert_eq!(
        fit_fragility(&outcomes(&[(0.0, 1, 1), (10.0, 2, 1)])).status,
        FitStatus::FailsWithoutWind
    );
    assert_eq!(fit_fragility(&[]).status, FitStatus::NoRuns);
    // Overturning less likely in stronger wind.
    let down = fit_fragility(&outcomes(&[(10.0, 4, 3), (20.0, 4, 1)]));
    assert_eq!(down.status, FitStatus::NotIncreasing);
    assert_eq!(down.median_mps, None);
}

/// The tables of a sweep: two seeds x three winds at one speed, a baseline; fractions, Wilson
/// and the critical wind row at the chosen probability.
#[test]
fn probability_tables_of_a_small_sweep() {
    let mut points = Vec::new();
    for (seed, values) in [
        ("0", [0.1, 0.5, 0.9, 1.3]),
        ("1", [0.1, 0.7, 1.1, 1.4]),
        ("2", [0.2, 1.05, 0.95, 1.6]),
    ] {
        for (u, v) in [0.0, 10.0, 20.0, 30.0].iter().zip(values) {
            points.push(CurvePoint {
                group_json: "{}".into(),
                vehicle_speed_kmh: 100.0,
                seed: seed.into(),
                basic_wind_speed_mps: *u,
                max_abs_ltr: Some(v),
            });
        }
    }
    let columns = CriterionColumns {
        criterion: "stated".into(),
        axle: "front+rear".into(),
        lowpass_hz: Some(2.0),
        min_duration_s: 0.0,
        zone: "bridge".into(),
    };
    let (p, f, c) = probability_tables(&points, &[1.0], &columns, 0.05);
    let fractions: Vec<(f64, i64, i64)> = p
        .iter()
        .map(|r| (r.basic_wind_speed_mps, r.n_runs, r.n_overturning))
        .collect();
    assert_eq!(
        fractions,
        vec![(0.0, 3, 0), (10.0, 3, 1), (20.0, 3, 1), (30.0, 3, 3)]
    );
    let (lo, hi) = wilson(1, 3, 0.95);
    assert_eq!((p[1].wilson_lower, p[1].wilson_upper), (lo, hi));
    assert_eq!(f.len(), 1);
    assert_eq!(f[0].status, "ok");
    let fit = fit_fragility(&outcomes(&[
        (0.0, 3, 0),
        (10.0, 3, 1),
        (20.0, 3, 1),
        (30.0, 3, 3),
    ]));
    // The same outcomes in another order: the same fit (to rounding).
    let near = |a: Option<f64>, b: Option<f64>| {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert!((a - b).abs() < 1e-9 * b.abs(), "{a} vs {b}");
    };
    near(f[0].median_basic_wind_speed_mps, fit.median_mps);
    assert_eq!(c.len(), 1);
    assert_eq!(c[0].statistic, "fragility_p05");
    near(c[0].critical_basic_wind_speed_mps, fit.wind_at(0.05));
    assert_eq!((c[0].n_runs, c[0].n_seeds), (12, 3));
    assert_eq!(c[0].criterion, "stated");
    near(p[1].fitted_probability, fit.probability(10.0));
}

/// The interval of the U_b at a probability (delta method), on a saturated two-level fit with
/// unequal counts (1 of 4 at 10 m/s, 6 of 8 at 20 m/s: the fractions 1/4 and 3/4 again, so
/// theta and beta are as above), by hand through the two group probits z_1 = -z0, z_2 = z0
/// (Var z_i = p(1-p) / (n_i phi(z_i)^2)): ln U_p = ln theta + beta z_p is a function of (z_1, z_2)
/// with d/dz_1 = beta (z_p - z_2) / (z_2 - z_1), d/dz_2 = beta (z_1 - z_p) / (z_2 - z_1), so
/// Var ln U_p = beta^2 ((z_p - z_2)^2 V_1 + (z_1 - z_p)^2 V_2) / (z_2 - z_1)^2; and
/// cov(ln theta, beta) = -beta^2 (z_2 V_1 + z_1 V_2) / (z_2 - z_1)^2.
#[test]
fn interval_of_the_wind_at_a_probability_by_hand() {
    let f = fit_fragility(&outcomes(&[(10.0, 4, 1), (20.0, 8, 6)]));
    assert_eq!(f.status, FitStatus::Ok);
    let z0 = 0.674_489_750_196_081_7;
    let (z1, z2) = (-z0, z0);
    let beta = 2f64.ln() / (2.0 * z0);
    let phi2 = normal_pdf(z0).powi(2);
    let (v1, v2) = (0.1875 / (4.0 * phi2), 0.1875 / (8.0 * phi2));
    let d = (z2 - z1).powi(2);
    let cov = -beta * beta * (z2 * v1 + z1 * v2) / d;
    let got = f.cov_log_median_log_std.expect("a covariance");
    assert!((got - cov).abs() <= 1e-6 * cov.abs(), "{got} vs {cov}");
    for p in [0.01, 0.05, 0.5] {
        let zp = normal_quantile(p);
        let var = beta * beta * ((zp - z2).powi(2) * v1 + (z1 - zp).powi(2) * v2) / d;
        let centre = f.wind_at(p).unwrap();
        let half = normal_quantile(0.975) * var.sqrt();
        let (lo, hi) = f.wind_interval_at(p, 0.95).expect("an interval");
        assert!((lo.ln() - (centre.ln() - half)).abs() < 1e-6, "p {p}: {lo}");
        assert!((hi.ln() - (centre.ln() + half)).abs() < 1e-6, "p {p}: {hi}");
        assert!(lo < centre && centre < hi);
    }
    // No fit, no interval.
    let all_pass = fit_fragility(&outcomes(&[(10.0, 3, 0), (20.0, 3, 0)]));
    assert_eq!(all_pass.wind_interval_at(0.01, 0.95), None);
}
