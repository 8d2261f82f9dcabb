//! The wind management plan (issue 13 parts 5 and 6): the restriction rule against hand-made
//! tables (src/pipeline/restriction.rs), the plan's tables from hand-made runs against hand
//! values (the anemometer's 10-minute mean c_r(z) U_b, the saturated fragility fit, linear
//! comfort crossings, overturning runs left out of the comfort means, runs without comfort rows),
//! the shipped pipeline's run count, and bad settings named with file, field and value.

use std::collections::BTreeMap;
use std::path::Path;

use wvbi::pipeline::spec::wind_management::{
    ClassGroup, StatisticPlan, WindManagementPlan, WindManagementSettings,
};
use wvbi::pipeline::tables::critical::CurvePoint;
use wvbi::pipeline::tables::restriction::restrictions;
use wvbi::pipeline::tables::wind_management::{
    GroupFacts, PlanRun, RunComfort, first_reached, plan_tables,
};
use wvbi::pipeline::{Override, Pipeline};
use wvbi::table::WindManagementRow;

fn settings(groups: &[(&str, &[&str])]) -> WindManagementSettings {
    let raw: WindManagementSettings = toml::from_str(
        "[anemometer]\nx_m = 0.0\ny_m = 0.0\nheight_above_ground_m = 10.0\nstatistic = \"mean_10min\"\n",
    )
    .expect("settings");
    WindManagementSettings {
        groups: groups
            .iter()
            .map(|(n, c)| ClassGroup {
                name: n.to_string(),
                classes: c.iter().map(|s| s.to_string()).collect(),
            })
            .collect(),
        irwin_multiplier: Some(1.0),
        ..raw
    }
}

/// A `wind_management` row: `safety` is (status, anemometer wind).
fn row(class: &str, lane: &str, speed: f64, safety: (&str, Option<f64>)) -> WindManagementRow {
    WindManagementRow {
        group_json: format!(
            "{{\"simulation.lane\":\"{lane}\",\"vehicle\":\"{class}\",\"wind.direction_deg\":\"60\"}}"
        ),
        vehicle_class: class.into(),
        lane: lane.into(),
        direction: "eastbound".into(),
        vehicle_speed_kmh: speed,
        threshold: 1.0,
        probability: 0.01,
        status: safety.0.into(),
        fit_status: "ok".into(),
        n_runs: 36,
        n_overturning: 3,
        basic_wind_speed_mps: None,
        basic_wind_speed_lower_mps: None,
        basic_wind_speed_upper_mps: None,
        anemometer_wind_mps: safety.1,
        anemometer_wind_lower_mps: None,
        anemometer_wind_upper_mps: None,
        anemometer_statistic: "mean_10min".into(),
        anemometer_height_m: 10.0,
        lowest_simulated_wind_mps: 9.1,
        highest_simulated_wind_mps: 40.0,
        driver_comfort_limit_class: "very uncomfortable".into(),
        driver_comfort_wind_mps: None,
        driver_comfort_status: "above_range".into(),
        pedestrian_comfort_wind_mps: None,
        pedestrian_comfort_status: "above_range".into(),
        note: None,
    }
}

const LIMITS: [f64; 3] = [120.0, 80.0, 60.0];

fn classes(c: &[&str]) -> Vec<String> {
    c.iter().map(|s| s.to_string()).collect()
}

fn texts(rows: &[wvbi::table::WindRestrictionRow], group: &str) -> Vec<String> {
    rows.iter()
        .filter(|r| r.group == group)
        .map(|r| r.text.clone())
        .collect()
}

/// The worst lane and class of a group governs; every threshold is rounded down; a class that
/// never reaches the level has no restriction; one that reaches it at the lowest simulated
/// wind is closed at every simulated wind.
#[test]
fn the_rule_on_a_hand_made_table() {
    let s = settings(&[("high-sided vehicles", &["truck", "van"])]);
    let rows = vec![
        row("truck", "lane1", 120.0, ("within_range", Some(15.7))),
        row("truck", "lane2", 120.0, ("within_range", Some(14.2))),
        row("van", "lane1", 120.0, ("within_range", Some(18.0))),
        row("truck", "lane1", 80.0, ("within_range", Some(17.9))),
        row("van", "lane1", 80.0, ("bracketed", Some(19.5))),
        row("truck", "lane1", 60.0, ("within_range", Some(21.3))),
        row("van", "lane1", 60.0, ("above_range", None)),
        row("car", "lane1", 120.0, ("above_range", None)),
        row("car", "lane1", 80.0, ("above_range", None)),
        row("car", "lane1", 60.0, ("above_range", None)),
        row("coach", "lane1", 120.0, ("below_range", None)),
        row("coach", "lane1", 80.0, ("below_range", None)),
        row("coach", "lane1", 60.0, ("below_range", None)),
    ];
    let out = restrictions(
        &rows,
        &s,
        &LIMITS,
        &classes(&["truck", "van", "coach", "car"]),
    );
    assert_eq!(
        texts(&out, "high-sided vehicles"),
        [
            "above 14 m/s: high-sided vehicles at most 80 km/h",
            "above 17 m/s: high-sided vehicles at most 60 km/h",
            "above 21 m/s: closed to high-sided vehicles",
        ]
    );
    let first = out
        .iter()
        .find(|r| r.group == "high-sided vehicles")
        .unwrap();
    assert_eq!(first.from_wind_mps, Some(14.0));
    assert_eq!(first.max_speed_kmh, Some(80.0));
    assert_eq!(first.governed_by, "safety");
    assert_eq!(
        first.governing,
        "truck, lane2, eastbound, wind.direction_deg = 60, 120 km/h"
    );
    assert_eq!(
        texts(&out, "car"),
        ["car: no restriction up to the highest simulated wind (40 m/s)"]
    );
    assert_eq!(
        texts(&out, "coach"),
        [
            "at every simulated wind (the limit is reached at or below the lowest, 9.1 m/s): closed to coach"
        ]
    );
    let coach = out.iter().find(|r| r.group == "coach").unwrap();
    assert_eq!(
        (coach.bound.as_str(), coach.max_speed_kmh),
        ("at_or_below_lowest", None)
    );
    // Groups in the settings' order, then the ungrouped classes in fleet order, then pedestrians.
    let order: Vec<&str> = out.iter().map(|r| r.group.as_str()).collect();
    assert_eq!(
        order,
        [
            "high-sided vehicles",
            "high-sided vehicles",
            "high-sided vehicles",
            "coach",
            "car",
            "pedestrians"
        ]
    );
}

/// A slower limit that ends sooner ends the faster ones with it (vehicles may drive slower
/// than the limit); ends that round to the same wind are one line; a slowest limit never
/// reached leaves the group open.
#[test]
fn slower_limits_bound_faster_ones_and_equal_ends_merge() {
    let s = settings(&[]);
    let rows = vec![
        row("truck", "lane1", 120.0, ("within_range", Some(15.0))),
        row("truck", "lane1", 80.0, ("within_range", Some(13.4))),
        row("truck", "lane1", 60.0, ("within_range", Some(18.2))),
    ];
    let out = restrictions(&rows, &s, &LIMITS, &classes(&["truck"]));
    assert_eq!(
        texts(&out, "truck"),
        [
            "above 13 m/s: truck at most 60 km/h",
            "above 18 m/s: closed to truck"
        ]
    );
    let rows = vec![
        row("van", "lane1", 120.0, ("within_range", Some(14.2))),
        row("van", "lane1", 80.0, ("within_range", Some(14.8))),
        row("van", "lane1", 60.0, ("above_range", None)),
    ];
    let out = restrictions(&rows, &s, &LIMITS, &classes(&["van"]));
    assert_eq!(
        texts(&out, "van"),
        [
            "above 14 m/s: van at most 60 km/h",
            "van: not closed up to the highest simulated wind (40 m/s)"
        ]
    );
    // A 5 m/s rounding step.
    let coarse = WindManagementSettings {
        rounding_mps: 5.0,
        ..s
    };
    let out = restrictions(&rows, &coarse, &LIMITS, &classes(&["van"]));
    assert_eq!(texts(&out, "van")[0], "above 10 m/s: van at most 60 km/h");
}

/// Where the driver's comfort ends a speed limit before safety does, the line says so; with
/// `limits_from = ["safety"]` it does not count; a comfort limit reached without wind (the
/// road) is no wind limit.
#[test]
fn comfort_sets_the_limit_where_it_is_lower() {
    let mut rows = vec![
        row("coach", "lane1", 120.0, ("within_range", Some(30.0))),
        row("coach", "lane1", 80.0, ("within_range", Some(33.0))),
        row("coach", "lane1", 60.0, ("within_range", Some(36.0))),
    ];
    rows[0].driver_comfort_status = "within_range".into();
    rows[0].driver_comfort_wind_mps = Some(22.5);
    rows[1].driver_comfort_status = "without_wind".into();
    let s = settings(&[]);
    let out = restrictions(&rows, &s, &LIMITS, &classes(&["coach"]));
    assert_eq!(
        texts(&out, "coach")[0],
        "above 22 m/s: coach at most 80 km/h (driver comfort, not safety)"
    );
    assert_eq!(out[0].governed_by, "driver_comfort");
    let safety_only = WindManagementSettings {
        limits_from: vec!["safety".into()],
        ..s
    };
    let out = restrictions(&rows, &safety_only, &LIMITS, &classes(&["coach"]));
    assert_eq!(
        texts(&out, "coach")[0],
        "above 30 m/s: coach at most 80 km/h"
    );
}

/// The pedestrians' line: the lowest wind over every row at which the deck reaches Irwin's curve.
#[test]
fn the_pedestrian_line_takes_the_lowest_wind() {
    let mut rows = vec![
        row("car", "lane1", 120.0, ("above_range", None)),
        row("truck", "lane2", 60.0, ("above_range", None)),
    ];
    rows[0].pedestrian_comfort_status = "within_range".into();
    rows[0].pedestrian_comfort_wind_mps = Some(19.6);
    rows[1].pedestrian_comfort_status = "within_range".into();
    rows[1].pedestrian_comfort_wind_mps = Some(17.2);
    let out = restrictions(&rows, &settings(&[]), &LIMITS, &classes(&["car", "truck"]));
    let p: Vec<_> = out.iter().filter(|r| r.group == "pedestrians").collect();
    assert_eq!(p.len(), 1);
    assert_eq!(p[0].from_wind_mps, Some(17.0));
    assert_eq!(
        p[0].text,
        "above 17 m/s: the deck exceeds Irwin's pedestrian comfort curve x 1 (a footway matter, not a vehicle restriction)"
    );
    assert!(p[0].governing.starts_with("truck, lane2"));
}

#[test]
fn first_reached_is_linear_between_the_bracketing_points() {
    use wvbi::pipeline::tables::wind_management::Reached;
    let pts = [(0.0, 0.5), (10.0, 0.9), (20.0, 1.4)];
    assert_eq!(first_reached(&pts, 1.25), Reached::Within(17.0));
    assert_eq!(
        first_reached(&pts, 0.4),
        Reached::AtFirst { without_wind: true }
    );
    assert_eq!(
        first_reached(&pts[1..], 0.4),
        Reached::AtFirst {
            without_wind: false
        }
    );
    assert_eq!(first_reached(&pts, 2.0), Reached::Above);
    assert_eq!(first_reached(&[], 2.0), Reached::NoValues);
}

/// EN 1991-1-4 terrain II: c_r(10 m) = 0.19 ln(10 / 0.05) (k_r = 0.19, z0 = 0.05 m).
fn c_r_10m() -> f64 {
    0.19 * (10.0f64 / 0.05).ln()
}

fn hand_plan() -> WindManagementPlan {
    WindManagementPlan {
        anemometer_x_m: 0.0,
        anemometer_y_m: 0.0,
        anemometer_height_m: 10.0,
        statistic: StatisticPlan::Mean10min,
        terrain: "II".into(),
        orography: 1.0,
        turbulence: Default::default(),
        speed_limits_kmh: vec![80.0],
        irwin_multiplier: 1.0,
        classes: vec!["truck".into()],
    }
}

/// One group at 80 km/h: 1 of 4 seeds overturning at U_b 10 m/s, 2 of 4 at 20 m/s, none
/// without wind: the saturated fit passes through both fractions, Phi^-1(1/4) = -z0 at 10 m/s
/// and 0 at 20 m/s, so theta = 20 m/s and beta = ln 2 / z0; the level p = 0.4 is at
/// theta exp(beta Phi^-1(0.4)), and the anemometer (10-minute mean at 10 m, terrain II) reads
/// c_r(10) times that. The driver's seat totals (standing runs only) 0.5, 0.9, 1.4 m/s2 at 0,
/// 10, 20 m/s: "very uncomfortable" (1.25) is reached at 10 + (0.35 / 0.5) 10 m/s of U_b,
/// linear in the anemometer's wind. An overturning run's seat value (100 m/s2) is left out;
/// a run without comfort rows (seed 3) is no value.
#[test]
fn plan_tables_against_hand_values() {
    let group = "{\"vehicle\":\"truck\"}".to_string();
    let mut points = Vec::new();
    let mut comfort = Vec::new();
    for (u, fails, seat) in [(0.0, 0, 0.5), (10.0, 1, 0.9), (20.0, 2, 1.4)] {
        for seed in 0..4 {
            let over = seed < fails;
            points.push(CurvePoint {
                group_json: group.clone(),
                vehicle_speed_kmh: 80.0,
                seed: seed.to_string(),
                basic_wind_speed_mps: u,
                max_abs_ltr: Some(if over { 1.0 } else { 0.4 }),
            });
            comfort.push(match (over, seed) {
                (true, _) => Some(RunComfort {
                    driver_total_rms_mps2: Some(100.0),
                    pedestrian_ratio: Some(0.1),
                }),
                (false, 3) => None,
                (false, _) => Some(RunComfort {
                    driver_total_rms_mps2: Some(seat),
                    pedestrian_ratio: Some(u / 40.0),
                }),
            });
        }
    }
    let runs: Vec<PlanRun<'_>> = points
        .iter()
        .zip(&comfort)
        .map(|(point, c)| PlanRun { point, comfort: *c })
        .collect();
    let facts: BTreeMap<String, GroupFacts> = [(
        group.clone(),
        ("truck".into(), "lane1".into(), "eastbound".into()),
    )]
    .into_iter()
    .collect();
    let s = WindManagementSettings {
        probability: 0.4,
        driver_comfort_rank: 4,
        ..settings(&[])
    };
    let (rows, pts) = plan_tables(&hand_plan(), &s, &facts, &runs, 1.0).expect("tables");
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    let z0 = 0.674_489_750_196_081_7;
    let level = 20.0 * (2f64.ln() / z0 * wvbi::signal::normal_quantile(0.4)).exp();
    assert_eq!(r.status, "within_range");
    assert!(
        (r.basic_wind_speed_mps.unwrap() - level).abs() < 1e-8 * level,
        "{r:?}"
    );
    let w = c_r_10m() * level;
    assert!(
        (r.anemometer_wind_mps.unwrap() - w).abs() < 1e-9 * w,
        "{r:?}"
    );
    let (lo, hi) = (
        r.anemometer_wind_lower_mps.unwrap(),
        r.anemometer_wind_upper_mps.unwrap(),
    );
    assert!((lo - c_r_10m() * r.basic_wind_speed_lower_mps.unwrap()).abs() < 1e-9 * w);
    assert!((hi - c_r_10m() * r.basic_wind_speed_upper_mps.unwrap()).abs() < 1e-9 * w);
    assert!(lo < w && w < hi);
    assert_eq!((r.n_runs, r.n_overturning), (8, 3));
    assert!((r.lowest_simulated_wind_mps - 10.0 * c_r_10m()).abs() < 1e-9);
    assert!((r.highest_simulated_wind_mps - 20.0 * c_r_10m()).abs() < 1e-9);
    // Driver comfort: linear between the standing means.
    assert_eq!(r.driver_comfort_status, "within_range");
    assert_eq!(r.driver_comfort_limit_class, "very uncomfortable");
    let driver = c_r_10m() * (10.0 + 0.35 / 0.5 * 10.0);
    assert!((r.driver_comfort_wind_mps.unwrap() - driver).abs() < 1e-9 * driver);
    // The deck's ratio u / 40 never reaches 1.
    assert_eq!(r.pedestrian_comfort_status, "above_range");
    // The points: counts, the comfort means of the standing runs with comfort rows.
    assert_eq!(pts.len(), 3);
    let at20 = &pts[2];
    assert_eq!((at20.n_runs, at20.n_overturning), (4, 2));
    assert_eq!(
        at20.n_comfort_runs, 1,
        "two standing runs, one without comfort rows"
    );
    assert!((at20.driver_total_rms_mps2.unwrap() - 1.4).abs() < 1e-12);
    let at10 = &pts[1];
    assert_eq!(at10.n_comfort_runs, 2);
    assert!((at10.driver_total_rms_mps2.unwrap() - 0.9).abs() < 1e-12);
    assert_eq!(at10.driver_comfort_class.as_deref(), Some("uncomfortable"));
    assert_eq!(at10.driver_comfort_class_rank, Some(3));
    assert!((at10.fitted_probability.unwrap() - 0.25).abs() < 1e-9);
    assert_eq!(pts[0].anemometer_wind_mps, 0.0);
    // At p = 1 % the fit lies below the lowest simulated wind: not extrapolated.
    let low = WindManagementSettings {
        probability: 0.01,
        ..s
    };
    let (rows, _) = plan_tables(&hand_plan(), &low, &facts, &runs, 1.0).expect("tables");
    assert_eq!(rows[0].status, "below_range");
    assert_eq!(rows[0].anemometer_wind_mps, None);
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn shipped() -> String {
    std::fs::read_to_string(repo().join("pipelines/wind_management.toml")).expect("shipped plan")
}

fn plan_text(text: &str) -> Result<Pipeline, wvbi::pipeline::PipelineError> {
    Pipeline::from_text(
        "pipelines/wind_management.toml",
        text,
        &repo().join("pipelines"),
        &[] as &[Override],
    )
}

#[test]
fn the_shipped_plan_plans_its_runs() {
    let p = plan_text(&shipped()).expect("the shipped plan");
    // 5 classes x 2 lanes x 2 directions x 2 skews x 6 seeds x 3 speeds x (7 + baseline) winds.
    assert_eq!(p.run_count(), 5 * 2 * 2 * 2 * 6 * 3 * 8);
    let wm = p.wind_management.as_ref().expect("a plan");
    assert_eq!(wm.speed_limits_kmh, [120.0, 80.0, 60.0]);
    // z = 30 m over the valley floor at the crown (z = -15 m).
    assert!((wm.anemometer_height_m - 45.0).abs() < 1e-9);
}

fn bad(from: &str, to: &str) -> String {
    let text = shipped();
    assert!(text.contains(from), "{from}");
    match plan_text(&text.replacen(from, to, 1)) {
        Ok(_) => panic!("{to}: accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_settings_name_the_file_the_field_and_the_value() {
    let file = "pipelines/wind_management.toml";
    for (from, to, field, value) in [
        (
            "probability = 0.01",
            "probability = 1.5",
            "analysis.wind_management.probability",
            "1.5",
        ),
        (
            "probability = 0.01",
            "probability = 0.0",
            "analysis.wind_management.probability",
            "0",
        ),
        (
            "speed_limits_kmh = [120.0, 80.0, 60.0]",
            "speed_limits_kmh = [120.0, 100.0, 60.0]",
            "analysis.wind_management.speed_limits_kmh",
            "100 km/h",
        ),
        (
            "classes = [\"coach\"]",
            "classes = [\"bus\"]",
            "analysis.wind_management.groups[1].classes",
            "`bus`",
        ),
        (
            "x_m = 78.5",
            "x_m = 900.0",
            "analysis.wind_management.anemometer.x_m",
            "900",
        ),
        (
            "driver_comfort_rank = 4",
            "driver_comfort_rank = 7",
            "analysis.wind_management.driver_comfort_rank",
            "7",
        ),
        (
            "limits_from = [\"safety\", \"driver_comfort\"]",
            "limits_from = [\"safety\", \"pedestrians\"]",
            "analysis.wind_management.limits_from",
            "pedestrians",
        ),
    ] {
        let e = bad(from, to);
        assert!(e.contains(file), "{e}");
        assert!(e.contains(&format!("field `{field}`")), "{e}");
        assert!(e.contains(value), "{e}");
    }
    // A class in two groups.
    let e = bad("classes = [\"coach\"]", "classes = [\"box_van\"]");
    assert!(e.contains("`box_van` is in two groups"), "{e}");
    // The conversion needs one wind profile.
    let e = bad(
        "\"wind.direction_deg\" = [90.0, 60.0]",
        "\"wind.direction_deg\" = [90.0, 60.0]\n\"wind.terrain\" = [\"II\", \"III\"]",
    );
    assert!(e.contains("`wind.terrain`"), "{e}");
}
