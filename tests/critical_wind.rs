//! The critical wind curve on synthetic safety values against crossings computed by hand:
//! interpolation, the baseline as the lowest bracket, no crossing (null, top speed as bracket),
//! a crossing at the lowest speed (an upper bound), failed runs skipped, statistics over seeds
//! with censored seeds, groups and thresholds.

use wvbi::pipeline::tables::critical::{
    CriterionColumns, CriticalOptions, CurvePoint, critical_wind,
};
use wvbi::table::CriticalWindRow;

fn point(group: &str, v: f64, seed: &str, u: f64, ltr: Option<f64>) -> CurvePoint {
    CurvePoint {
        group_json: group.into(),
        vehicle_speed_kmh: v,
        seed: seed.into(),
        basic_wind_speed_mps: u,
        max_abs_ltr: ltr,
    }
}

fn options(thresholds: &[f64]) -> CriticalOptions {
    CriticalOptions {
        thresholds: thresholds.to_vec(),
        criterion: CriterionColumns {
            criterion: "raw".into(),
            axle: "any".into(),
            lowpass_hz: None,
            min_duration_s: 0.0,
            zone: "path".into(),
        },
        quantile: 0.25,
    }
}

fn find<'a>(
    rows: &'a [CriticalWindRow],
    v: f64,
    stat: &str,
    seed: Option<&str>,
) -> &'a CriticalWindRow {
    rows.iter()
        .find(|r| {
            r.vehicle_speed_kmh == v
                && r.statistic == stat
                && r.seed == seed.map(|s| s.parse::<u64>().unwrap())
        })
        .unwrap_or_else(|| panic!("no row {v} {stat} {seed:?}"))
}

fn close(got: Option<f64>, want: f64) {
    let g = got.expect("a value");
    assert!((g - want).abs() < 1e-12, "got {g}, want {want}");
}

#[test]
fn crossings_by_hand() {
    let g = "{}";
    let pts = vec![
        // 60 km/h: 0.30 at 0 (baseline), 0.55 at 10, 0.95 at 20, 1.15 at 30 -> 20 + 0.05/0.20*10 = 22.5
        point(g, 60.0, "0", 0.0, Some(0.30)),
        point(g, 60.0, "0", 10.0, Some(0.55)),
        point(g, 60.0, "0", 20.0, Some(0.95)),
        point(g, 60.0, "0", 30.0, Some(1.15)),
        // 90 km/h: never reaches 1.0.
        point(g, 90.0, "0", 0.0, Some(0.30)),
        point(g, 90.0, "0", 10.0, Some(0.50)),
        point(g, 90.0, "0", 30.0, Some(0.99)),
        // 120 km/h: a failed run at 20 is skipped: 0.7 at 10, 1.3 at 30 -> 10 + 0.3/0.6*20 = 20;
        // the crossing is not monotone afterwards (0.9 at 40), the first one counts.
        point(g, 120.0, "0", 10.0, Some(0.70)),
        point(g, 120.0, "0", 20.0, None),
        point(g, 120.0, "0", 30.0, Some(1.30)),
        point(g, 120.0, "0", 40.0, Some(0.90)),
        // 150 km/h: reached at the lowest point already (no baseline): an upper bound.
        point(g, 150.0, "0", 10.0, Some(1.10)),
        point(g, 150.0, "0", 20.0, Some(1.40)),
        // Exactly at the threshold counts as reaching it.
        point(g, 180.0, "0", 10.0, Some(0.5)),
        point(g, 180.0, "0", 20.0, Some(1.0)),
    ];
    let rows = critical_wind(&pts, &options(&[1.0]));
    let r = find(&rows, 60.0, "seed", Some("0"));
    close(r.critical_basic_wind_speed_mps, 22.5);
    assert_eq!(
        (r.lower_basic_wind_speed_mps, r.upper_basic_wind_speed_mps),
        (Some(20.0), Some(30.0))
    );
    assert_eq!((r.ltr_at_lower, r.ltr_at_upper), (Some(0.95), Some(1.15)));
    assert_eq!((r.n_runs, r.n_seeds, r.n_no_crossing), (4, 1, 0));
    assert_eq!(r.note, None);

    let r = find(&rows, 90.0, "seed", Some("0"));
    assert_eq!(r.critical_basic_wind_speed_mps, None);
    assert_eq!(r.lower_basic_wind_speed_mps, Some(30.0));
    assert_eq!(r.upper_basic_wind_speed_mps, None);
    assert_eq!(r.n_no_crossing, 1);
    assert!(
        r.note.as_deref().unwrap().contains("not reached up to 30"),
        "{:?}",
        r.note
    );
    // A censored single seed: mean, max null; min null (no uncensored value).
    assert_eq!(
        find(&rows, 90.0, "mean", None).critical_basic_wind_speed_mps,
        None
    );
    assert_eq!(
        find(&rows, 90.0, "min", None).critical_basic_wind_speed_mps,
        None
    );

    let r = find(&rows, 120.0, "seed", Some("0"));
    close(r.critical_basic_wind_speed_mps, 20.0);
    assert_eq!(r.n_runs, 3);
    assert!(
        r.note.as_deref().unwrap().contains("1 run(s)"),
        "{:?}",
        r.note
    );

    let r = find(&rows, 150.0, "seed", Some("0"));
    close(r.critical_basic_wind_speed_mps, 10.0);
    assert_eq!(
        (r.lower_basic_wind_speed_mps, r.upper_basic_wind_speed_mps),
        (None, Some(10.0))
    );
    assert!(r.note.as_deref().unwrap().contains("upper bound"));

    close(
        find(&rows, 180.0, "seed", Some("0")).critical_basic_wind_speed_mps,
        20.0,
    );

    // Order: ascending vehicle speed, per speed the seed rows then the statistics.
    let order: Vec<(f64, &str)> = rows
        .iter()
        .map(|r| (r.vehicle_speed_kmh, r.statistic.as_str()))
        .collect();
    assert_eq!(
        order[..6],
        [
            (60.0, "seed"),
            (60.0, "mean"),
            (60.0, "min"),
            (60.0, "max"),
            (60.0, "std"),
            (60.0, "q25")
        ]
    );
}

#[test]
fn statistics_over_seeds() {
    let g = "{}";
    let mut pts = Vec::new();
    // Five seeds at 100 km/h, each linear in U: ltr = U / c_s, crossing at c_s.
    for (seed, c) in [
        ("0", 20.0),
        ("1", 24.0),
        ("2", 16.0),
        ("3", 22.0),
        ("10", 18.0),
    ] {
        for u in [0.0, 10.0, 20.0, 30.0] {
            pts.push(point(g, 100.0, seed, u, Some(u / c)));
        }
    }
    let rows = critical_wind(&pts, &options(&[1.0]));
    // Seeds in numeric order.
    let seeds: Vec<u64> = rows.iter().filter_map(|r| r.seed).collect();
    assert_eq!(seeds, [0, 1, 2, 3, 10]);
    // Piecewise-linear interpolation of a straight line is exact.
    close(
        find(&rows, 100.0, "seed", Some("1")).critical_basic_wind_speed_mps,
        24.0,
    );
    close(
        find(&rows, 100.0, "mean", None).critical_basic_wind_speed_mps,
        20.0,
    );
    close(
        find(&rows, 100.0, "min", None).critical_basic_wind_speed_mps,
        16.0,
    );
    close(
        find(&rows, 100.0, "max", None).critical_basic_wind_speed_mps,
        24.0,
    );
    // Sample std of 16, 18, 20, 22, 24: sqrt(40 / 4).
    close(
        find(&rows, 100.0, "std", None).critical_basic_wind_speed_mps,
        10f64.sqrt(),
    );
    // Type-7 25 % quantile of 5 values: the 2nd smallest.
    close(
        find(&rows, 100.0, "q25", None).critical_basic_wind_speed_mps,
        18.0,
    );
    let mean = find(&rows, 100.0, "mean", None);
    assert_eq!((mean.n_runs, mean.n_seeds, mean.n_no_crossing), (20, 5, 0));

    // Seed 1 never crosses (censored): mean, max, std null; min and the low quantile stay.
    let pts: Vec<CurvePoint> = pts
        .into_iter()
        .map(|mut p| {
            if p.seed == "1" {
                p.max_abs_ltr = p.max_abs_ltr.map(|l| l * 0.5);
            }
            p
        })
        .collect();
    let rows = critical_wind(&pts, &options(&[1.0]));
    assert_eq!(
        find(&rows, 100.0, "seed", Some("1")).critical_basic_wind_speed_mps,
        None
    );
    assert_eq!(
        find(&rows, 100.0, "mean", None).critical_basic_wind_speed_mps,
        None
    );
    assert_eq!(
        find(&rows, 100.0, "max", None).critical_basic_wind_speed_mps,
        None
    );
    assert_eq!(
        find(&rows, 100.0, "std", None).critical_basic_wind_speed_mps,
        None
    );
    close(
        find(&rows, 100.0, "min", None).critical_basic_wind_speed_mps,
        16.0,
    );
    close(
        find(&rows, 100.0, "q25", None).critical_basic_wind_speed_mps,
        18.0,
    );
    let mean = find(&rows, 100.0, "mean", None);
    assert_eq!(mean.n_no_crossing, 1);
    assert!(mean.note.as_deref().unwrap().contains("1 of 5 seeds"));
}

#[test]
fn groups_and_thresholds_make_separate_curves() {
    let mut pts = Vec::new();
    for (group, scale) in [
        (r#"{"road.spectrum.class":"A"}"#, 1.0),
        (r#"{"road.spectrum.class":"C"}"#, 2.0),
    ] {
        for u in [0.0, 10.0, 20.0] {
            pts.push(point(group, 80.0, "0", u, Some(scale * u / 20.0)));
        }
    }
    let rows = critical_wind(&pts, &options(&[0.5, 1.0]));
    // 2 groups x 2 thresholds x (1 seed + 5 statistics).
    assert_eq!(rows.len(), 24);
    let value = |group: &str, t: f64| {
        rows.iter()
            .find(|r| r.group_json.contains(group) && r.threshold == t && r.statistic == "seed")
            .unwrap()
            .critical_basic_wind_speed_mps
    };
    close(value("\"A\"", 0.5), 10.0);
    close(value("\"A\"", 1.0), 20.0);
    close(value("\"C\"", 0.5), 5.0);
    close(value("\"C\"", 1.0), 10.0);
}
