//! The anemometer (issue 13 part 4) against hand values: the EN 1991-1-4 mean and peak at the
//! anemometer, the gust statistics against an independent quadrature of the filtered spectrum
//! and the Davenport peak factor written out, the 3 s gust against EN's peak and Durst's curve,
//! both directions of the conversion, and every bad input named.

use wvbi::config::SourceFile;
use wvbi::excitation::anemometer::{
    Anemometer, MEAN_PERIOD_S, RawAnemometer, Site, Statistic, gust_statistics,
};
use wvbi::excitation::{MeanWind, TerrainCategory, Turbulence};
use wvbi::model::Bridge;

/// A site 0..200 m along, -10..10 m across, ground at z = -15 m (the Wild Bridge's datum).
fn site() -> Site {
    Site::new([0.0, 200.0], [-10.0, 10.0], -15.0).unwrap()
}

fn anemometer(height_m: f64, statistic: Statistic) -> Anemometer {
    Anemometer {
        x_m: 100.0,
        y_m: 0.0,
        height_m,
        statistic,
    }
}

fn category_ii(basic_speed_mps: f64) -> MeanWind {
    MeanWind::new(TerrainCategory::II, 1.0, basic_speed_mps, "mean_wind").unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn the_mean_and_the_en_peak_equal_hand_values() {
    let turb = Turbulence::default();
    // Terrain II, U_b = 25 m/s, 10 m: U = 0.19 ln(10 / 0.05) 25 = 0.19 * 5.298317 * 25 = 25.16701;
    // I = 1 / 5.298317 = 0.1887391; EN peak sqrt(1 + 7 I) = sqrt(2.3211742) = 1.5235400.
    let mean = anemometer(10.0, Statistic::Mean10Min)
        .reading(&category_ii(25.0), &turb)
        .unwrap();
    assert!(
        (mean.reported_speed_mps - 25.16701).abs() < 1e-4,
        "{mean:?}"
    );
    assert!((mean.intensity_u - 0.1887391).abs() < 1e-7);
    assert_eq!(mean.gust_factor, 1.0);
    let peak = anemometer(10.0, Statistic::PeakEn1991)
        .reading(&category_ii(25.0), &turb)
        .unwrap();
    assert!((peak.gust_factor - 1.5235400).abs() < 1e-7, "{peak:?}");
    assert!((peak.reported_speed_mps - 25.16701 * 1.5235400).abs() < 1e-3);
    // Terrain III (z0 = 0.3, k_r = 0.215389), 50 m: U = 0.215389 ln(166.667) 25 = 27.5483;
    // I = 1 / 5.115996 = 0.195465; peak sqrt(1 + 1.368256) = 1.538914.
    let wind = MeanWind::new(TerrainCategory::III, 1.0, 25.0, "m").unwrap();
    let r = anemometer(50.0, Statistic::PeakEn1991)
        .reading(&wind, &turb)
        .unwrap();
    assert!((r.mean_speed_mps - 27.5483).abs() < 1e-3, "{r:?}");
    assert!((r.gust_factor - 1.538914).abs() < 1e-6, "{r:?}");
    // Below z_min (5 m in III) the profile holds its z_min value: 0.215389 ln(16.667) 25.
    let low = anemometer(3.0, Statistic::Mean10Min)
        .reading(&wind, &turb)
        .unwrap();
    assert!((low.mean_speed_mps - 0.215389 * 2.813411 * 25.0).abs() < 1e-3);
}

/// An independent quadrature of m_0 and m_2 for the unit-variance Kaimal spectrum
/// S(f) = A T / (1 + 1.5 A f T)^(5/3) filtered by sinc^2(pi f tau): the trapezoidal rule on a
/// uniform grid of 2e-5 / tau Hz... fine steps up to 3000 / tau, then the closed-form tail with
/// sin^2 averaged to 1/2 (m_2: int S = (1 + 1.5 A F T)^(-2/3) over (2 pi^2 tau^2); m_0 below
/// 1e-9 relative there, dropped).
fn brute_force_moments(time_scale_s: f64, a: f64, tau_s: f64) -> [f64; 2] {
    let f_max = 3000.0 / tau_s;
    // Resolve both the spectrum's corner and the filter's period.
    let corner = 1.0 / (1.5 * a * time_scale_s);
    let df = (corner / 200.0).min(1.0 / (tau_s * 200.0));
    let n = (f_max / df).ceil() as usize;
    let df = f_max / n as f64;
    let (mut m0, mut m2) = (0.0, 0.0);
    for i in 0..=n {
        let f = i as f64 * df;
        let s = a * time_scale_s / (1.0 + 1.5 * a * f * time_scale_s).powf(5.0 / 3.0);
        let x = std::f64::consts::PI * f * tau_s;
        let h = if i == 0 { 1.0 } else { (x.sin() / x).powi(2) };
        let w = if i == 0 || i == n { 0.5 } else { 1.0 };
        m0 += w * s * h * df;
        m2 += w * f * f * s * h * df;
    }
    let tail = (1.0 + 1.5 * a * f_max * time_scale_s).powf(-2.0 / 3.0);
    m2 += tail / (2.0 * (std::f64::consts::PI * tau_s).powi(2));
    [m0, m2]
}

#[test]
fn gust_statistics_equal_an_independent_quadrature_and_the_peak_factor_formula() {
    let a = 6.8;
    for (time_scale_s, tau_s) in [(100.0 / 25.167, 3.0), (100.0 / 32.8, 1.0), (4.0, 10.0)] {
        let g = gust_statistics(time_scale_s, a, tau_s).unwrap();
        let [m0, m2] = brute_force_moments(time_scale_s, a, tau_s);
        let nu = (m2 / m0).sqrt();
        assert!(
            rel(g.sigma_ratio, m0.sqrt()) < 1e-4,
            "tau {tau_s}: sigma ratio {} vs {}",
            g.sigma_ratio,
            m0.sqrt()
        );
        assert!(
            rel(g.upcrossing_rate_hz, nu) < 1e-4,
            "tau {tau_s}: nu {} vs {nu}",
            g.upcrossing_rate_hz
        );
        // Davenport: g = sqrt(2 ln(nu T)) + 0.5772 / sqrt(2 ln(nu T)), T = 600 s.
        let x = (2.0 * (g.upcrossing_rate_hz * 600.0).ln()).sqrt();
        assert!((g.peak_factor - (x + 0.5772 / x)).abs() < 1e-4);
    }
    // Hand figures of the 3 s gust at 10 m, terrain II, U = 25.167 m/s, L_u = 100 m (computed
    // with numpy by trapezoid on 4e6 points to 667 Hz, no tail: nu slightly low):
    // sigma ratio 0.8359, nu 0.0675 Hz, g 2.933.
    let g = gust_statistics(100.0 / 25.167, a, 3.0).unwrap();
    assert!((g.sigma_ratio - 0.8359).abs() < 2e-4, "{g:?}");
    assert!((g.upcrossing_rate_hz - 0.0675).abs() < 3e-4, "{g:?}");
    assert!((g.peak_factor - 2.933).abs() < 3e-3, "{g:?}");
    assert_eq!(MEAN_PERIOD_S, 600.0);
}

#[test]
fn the_three_second_gust_agrees_with_en_and_durst() {
    let turb = Turbulence::default();
    let gust = anemometer(10.0, Statistic::Gust { duration_s: 3.0 })
        .reading(&category_ii(25.0), &turb)
        .unwrap();
    let en = anemometer(10.0, Statistic::PeakEn1991)
        .reading(&category_ii(25.0), &turb)
        .unwrap();
    // EN's q_p = (1 + 7 I_v) q_m is (1 + 2 g I) q_m with g = 3.5 on the whole sigma_u and
    // g^2 I^2 dropped; the spectral 3 s gust filters sigma (0.84 of it) with g = 2.9: a few per
    // cent lower, 1.463 against 1.524 here.
    let ratio = gust.gust_factor / en.gust_factor;
    assert!(ratio > 0.94 && ratio < 1.0, "gust {gust:?} EN {en:?}");
    // Durst's curve (open terrain, 10 m): U_3s = 1.53 U_3600 (read from the curve, eng-tips
    // thread 78530), U_600 about 1.05 U_3600 (recalled): U_3s / U_600 = 1.457.
    assert!(
        rel(gust.gust_factor, 1.53 / 1.05) < 0.03,
        "{}",
        gust.gust_factor
    );
    // Longer gusts are smaller, and the shortest approach sigma_tau = sigma_u.
    let mut last = f64::INFINITY;
    for tau in [0.5, 1.0, 3.0, 10.0, 60.0] {
        let r = anemometer(10.0, Statistic::Gust { duration_s: tau })
            .reading(&category_ii(25.0), &turb)
            .unwrap();
        assert!(
            r.gust_factor < last && r.gust_factor > 1.0,
            "{tau} s: {r:?}"
        );
        last = r.gust_factor;
    }
    let tiny = gust_statistics(100.0 / 25.0, 6.8, 0.01).unwrap();
    assert!(tiny.sigma_ratio > 0.99, "{tiny:?}");
}

#[test]
fn basic_speed_and_report_convert_both_ways() {
    let turb = Turbulence::default();
    for statistic in [
        Statistic::Mean10Min,
        Statistic::PeakEn1991,
        Statistic::Gust { duration_s: 3.0 },
        Statistic::Gust { duration_s: 20.0 },
    ] {
        for (terrain, height_m) in [(TerrainCategory::II, 10.0), (TerrainCategory::I, 62.0)] {
            for ub in [8.0, 20.0, 35.0] {
                let a = anemometer(height_m, statistic);
                let wind = MeanWind::new(terrain, 1.0, ub, "m").unwrap();
                let reported = a.reading(&wind, &turb).unwrap().reported_speed_mps;
                let back = a.basic_speed_mps(reported, terrain, 1.0, &turb).unwrap();
                assert!(
                    rel(back, ub) < 1e-10,
                    "{statistic:?} {terrain} {height_m} m: {ub} -> {reported} -> {back}"
                );
            }
        }
    }
    // Hand: a mean of 30 m/s at 10 m in terrain II is U_b = 30 / (0.19 * 5.298317) = 29.8009.
    let ub = anemometer(10.0, Statistic::Mean10Min)
        .basic_speed_mps(30.0, TerrainCategory::II, 1.0, &turb)
        .unwrap();
    assert!((ub - 29.8009).abs() < 1e-3, "{ub}");
    // And an EN peak of 30 m/s there: 30 / (25.16701 / 25 * 1.5235400) = 19.5603.
    let ub = anemometer(10.0, Statistic::PeakEn1991)
        .basic_speed_mps(30.0, TerrainCategory::II, 1.0, &turb)
        .unwrap();
    assert!(
        (ub - 30.0 / (0.19 * 5.298317 * 1.5235400)).abs() < 1e-3,
        "{ub}"
    );
}

const GOOD: &str =
    "[anemometer]\nx_m = 100.0\ny_m = 5.0\nz_m = 40.0\nstatistic = { gust_s = 3.0 }\n";

fn parse(text: &str) -> Result<Anemometer, String> {
    Anemometer::from_source(&SourceFile::from_text("plan.toml", text), &site())
        .map_err(|e| e.to_string())
}

fn assert_error(text: &str, parts: &[&str]) {
    let e = parse(text).expect_err(text);
    for p in parts {
        assert!(e.contains(p), "{e:?} lacks {p:?}");
    }
    assert!(e.starts_with("plan.toml:"), "{e}");
}

#[test]
fn the_table_is_read_and_bad_input_names_field_and_value() {
    let a = parse(GOOD).unwrap();
    // z = 40 m over the ground at -15 m: 55 m above it.
    assert_eq!(a.height_m, 55.0);
    assert_eq!(a.statistic, Statistic::Gust { duration_s: 3.0 });
    let mean = parse(&GOOD.replace("{ gust_s = 3.0 }", "\"mean_10min\"")).unwrap();
    assert_eq!(mean.statistic, Statistic::Mean10Min);
    let above = parse(&GOOD.replace("z_m = 40.0", "height_above_ground_m = 12.0")).unwrap();
    assert_eq!(above.height_m, 12.0);
    let integer = parse(&GOOD.replace("3.0", "3")).unwrap();
    assert_eq!(integer.statistic, Statistic::Gust { duration_s: 3.0 });

    assert_error(
        &GOOD.replace("x_m = 100.0", "x_m = 250.0"),
        &["anemometer.x_m", "250", "outside the site", "[0, 200]"],
    );
    assert_error(
        &GOOD.replace("y_m = 5.0", "y_m = -40.0"),
        &["anemometer.y_m", "-40", "outside the site"],
    );
    assert_error(
        &GOOD.replace("z_m = 40.0", "z_m = -20.0"),
        &["anemometer.z_m", "-5", "above the ground"],
    );
    assert_error(
        &GOOD.replace("z_m = 40.0", "height_above_ground_m = 250.0"),
        &["anemometer.height_above_ground_m", "250", "200"],
    );
    assert_error(
        &GOOD.replace("z_m = 40.0", "z_m = 40.0\nheight_above_ground_m = 5.0"),
        &["anemometer", "exactly one"],
    );
    assert_error(&GOOD.replace("z_m = 40.0\n", ""), &["exactly one"]);
    assert_error(
        &GOOD.replace("3.0", "0.0"),
        &["anemometer.statistic.gust_s", "0 s", "> 0"],
    );
    assert_error(
        &GOOD.replace("3.0", "-3.0"),
        &["anemometer.statistic.gust_s", "-3"],
    );
    assert_error(
        &GOOD.replace("3.0", "900.0"),
        &["anemometer.statistic.gust_s", "900", "600"],
    );
    assert_error(
        &GOOD.replace("3.0", "\"3 s\""),
        &["anemometer.statistic.gust_s", "3 s"],
    );
    assert_error(
        &GOOD.replace("{ gust_s = 3.0 }", "\"mean\""),
        &["anemometer.statistic", "\"mean\"", "mean_10min"],
    );
    assert_error(
        &GOOD.replace("gust_s", "gust"),
        &["anemometer.statistic", "gust_s"],
    );
    assert_error(&GOOD.replace("y_m", "why_m"), &["why_m"]);
    // A gust too long for the asymptotic peak factor.
    let long = anemometer(10.0, Statistic::Gust { duration_s: 590.0 })
        .reading(&category_ii(25.0), &Turbulence::default())
        .unwrap_err();
    assert_eq!(long.field(), "anemometer.statistic.gust_s");
    assert!(long.to_string().contains("nu T"), "{long}");
    // A bad site.
    let e = Site::new([10.0, 0.0], [0.0, 1.0], 0.0).unwrap_err();
    assert_eq!(e.field(), "site.x_range_m");
    // A reported speed that is not positive.
    let e = anemometer(10.0, Statistic::Mean10Min)
        .basic_speed_mps(-1.0, TerrainCategory::II, 1.0, &Turbulence::default())
        .unwrap_err();
    assert_eq!(e.field(), "anemometer.reported_speed_mps");
}

#[test]
fn a_mast_at_the_wild_bridge_arch_crown_is_on_the_site() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/bridges/wild_bridge.toml");
    let bridge = Bridge::from_source(&SourceFile::read(path).unwrap()).unwrap();
    let site = Site::of_bridge(&bridge);
    let deck = bridge.deck.as_ref().unwrap();
    // The site covers every node, the approaches and the deck width.
    for n in &bridge.nodes {
        assert!(n.x_m >= site.x_range_m[0] && n.x_m <= site.x_range_m[1]);
        assert!(n.y_m >= site.y_range_m[0] && n.y_m <= site.y_range_m[1]);
    }
    let first = bridge.nodes[deck.path[0]].x_m;
    assert!(site.x_range_m[0] <= first - deck.approach_west_length_m);
    assert_eq!(site.ground, bridge.ground);
    // The highest node (the arch crown or the deck above it) with a 10 m mast.
    let crown = bridge
        .nodes
        .iter()
        .max_by(|a, b| a.z_m.total_cmp(&b.z_m))
        .unwrap();
    let raw = RawAnemometer {
        x_m: crown.x_m,
        y_m: crown.y_m,
        z_m: Some(crown.z_m + 10.0),
        height_above_ground_m: None,
        statistic: toml::Value::String("peak_en1991".into()),
    };
    let a = Anemometer::from_raw(&raw, &site, "anemometer").unwrap();
    assert!((a.height_m - (crown.z_m + 10.0 - bridge.ground.z_at_m(crown.x_m))).abs() < 1e-12);
    // 200 m beyond the east end is off the site.
    let off = RawAnemometer {
        x_m: site.x_range_m[1] + 200.0,
        ..raw
    };
    let e = Anemometer::from_raw(&off, &site, "anemometer").unwrap_err();
    assert_eq!(e.field(), "anemometer.x_m");
}
