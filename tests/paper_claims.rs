//! The paper's claims file: the shipped one is valid against the sweep tables' schemas; a claim
//! naming an unknown table or column (or with a bad acceptance rule) is an error naming the
//! claim's field, the value and what exists.

use wvbi::config::SourceFile;
use wvbi::report::claims::{ClaimsFile, LadderRung, ModelSpec, Reduce};
use wvbi::report::comparison::On;

const CLAIMS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/paper/claims.toml");

fn text() -> String {
    std::fs::read_to_string(CLAIMS).unwrap()
}

fn error_with(from: &str, to: &str) -> String {
    let t = text();
    assert!(t.contains(from), "the claims file has no {from:?}");
    let source = SourceFile::from_text("claims.toml", t.replacen(from, to, 1));
    match ClaimsFile::from_source(&source) {
        Ok(_) => panic!("{from:?} -> {to:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_shipped_claims_are_valid() {
    let f = ClaimsFile::from_source(&SourceFile::read(CLAIMS).unwrap()).unwrap();
    assert!(f.claim.len() >= 9, "{} claims", f.claim.len());
    let c = f
        .claim
        .iter()
        .find(|c| c.id == "fig15b_no_restriction_below_15")
        .unwrap();
    assert_eq!(c.measure.reduce, Reduce::Min);
    assert_eq!(c.accept.at_least, Some(15.0));
}

#[test]
fn an_unknown_table_or_column_is_named() {
    let e = error_with(
        "table = \"safety\", column = \"ltr_max\"",
        "table = \"safty\", column = \"ltr_max\"",
    );
    assert!(
        e.contains("claims.toml:")
            && e.contains("measure.table")
            && e.contains("`safty`")
            && e.contains("critical_wind"),
        "{e}"
    );
    let e = error_with("column = \"ltr_max\"", "column = \"ltr_maximum\"");
    assert!(
        e.contains("measure.column") && e.contains("`ltr_maximum`") && e.contains("ltr_min"),
        "{e}"
    );
    let e = error_with(
        "where = { axle = \"rear\" }",
        "where = { wheel = \"rear\" }",
    );
    assert!(
        e.contains("where.wheel") && e.contains("no column `wheel`"),
        "{e}"
    );
    let e = error_with("column = \"ltr_max\"", "column = \"axle\"");
    assert!(e.contains("expected a numeric column"), "{e}");
}

#[test]
fn the_acceptance_rule_is_checked() {
    let e = error_with(
        "accept = { at_least = 15.0 }",
        "accept = { at_least = 15.0, relative = 0.1 }",
    );
    assert!(e.contains("exactly one"), "{e}");
    let e = error_with(
        "accept = { within = [43.5, 113.5] }",
        "accept = { within = [113.5, 43.5] }",
    );
    assert!(
        e.contains("accept.within") && e.contains("lower first"),
        "{e}"
    );
    let e = error_with(
        "accept = { relative = 0.3 }",
        "accept = { relative = -0.3 }",
    );
    assert!(e.contains("positive relative tolerance"), "{e}");
    let e = error_with(
        "id = \"fig15a_rear_above_front\"",
        "id = \"fig15b_no_restriction_below_15\"",
    );
    assert!(e.contains("used twice"), "{e}");
}

// The evaluator on a synthetic folder whose answers are known by hand.

use std::path::Path;

use wvbi::report::comparison::{evaluate, shipped_claims};
use wvbi::table::{
    self, ComfortRow, CriticalWindRow, PaperComparisonRow, PeakEnvelopeRow, RunParameterRow,
    RunRow, SafetyRow, ThirdOctaveRow,
};

/// (run id, U_b m/s, V km/h, status).
const RUNS: &[(&str, f64, f64, &str)] = &[
    ("r0", 0.0, 100.0, "ok"),
    ("r5", 5.0, 100.0, "ok"),
    ("r25", 25.0, 100.0, "ok"),
    // Failed at the same point: its rows (a huge peak) must not count.
    ("r25_failed", 25.0, 100.0, "failed"),
    ("r60", 20.0, 60.0, "ok"),
];

fn run_tables(dir: &Path) {
    let runs: Vec<RunRow> = RUNS
        .iter()
        .map(|(id, _, _, status)| RunRow {
            run_id: id.to_string(),
            log_path: format!("{id}.mcap"),
            log_sha256: None,
            log_bytes: None,
            status: status.to_string(),
            error: None,
            notes: None,
            truncated: false,
            run_seed: Some(0),
            solver: None,
            log_program_version: None,
            config_sha256: None,
            parameters_json: "{}".into(),
            analysis_program_version: "test".into(),
        })
        .collect();
    table::write_table(dir, &runs).unwrap();
    let params: Vec<RunParameterRow> = RUNS
        .iter()
        .flat_map(|(id, u, v, _)| {
            [("basic_wind_speed_mps", *u), ("vehicle_speed_kmh", *v)].map(|(p, x)| {
                RunParameterRow {
                    run_id: id.to_string(),
                    parameter: p.into(),
                    value: x.to_string(),
                    value_number: Some(x),
                }
            })
        })
        .collect();
    table::write_table(dir, &params).unwrap();
}

fn peak(run: &str, label: &str, axis: &str, peak_mps2: f64) -> PeakEnvelopeRow {
    let limit = 1.0 / 0.6;
    PeakEnvelopeRow {
        run_id: run.into(),
        location: label.into(),
        point_index: 0,
        point_label: label.into(),
        x_m: Some(50.0),
        axis: axis.into(),
        peak_mps2,
        time_of_peak_s: 1.0,
        limit_mps2: Some(limit),
        ratio_to_limit: Some(peak_mps2 / limit),
    }
}

fn comfort(run: &str, axis: &str, weighted_rms_mps2: f64) -> ComfortRow {
    ComfortRow {
        run_id: run.into(),
        location: "seat".into(),
        axis: axis.into(),
        weighting: "Wk".into(),
        weighting_method: "filter".into(),
        weighted_rms_mps2,
        mtvv_mps2: 0.0,
        vdv_mps175: 0.0,
        crest_factor: 0.0,
        peak_mps2: 0.0,
        unweighted_peak_mps2: 0.0,
        comfort_class: "x".into(),
        comfort_class_rank: 0,
        additional_methods_advised: false,
        duration_s: 1.0,
        sample_rate_hz: 500.0,
    }
}

fn safety(run: &str, axle: &str, ltr_max: f64, x_of_max_m: f64) -> SafetyRow {
    SafetyRow {
        run_id: run.into(),
        axle: axle.into(),
        ltr_max,
        ltr_min: -0.1,
        time_of_max_s: 1.0,
        x_of_max_m: Some(x_of_max_m),
        ltr_window_x_m: Some(x_of_max_m),
        ltr_window_mean: Some(ltr_max),
        ltr_high_from_m: None,
        ltr_high_to_m: None,
        lift_off: false,
        lift_off_events: 0,
        first_lift_off_s: None,
        longest_lift_off_s: None,
        x_of_longest_lift_off_m: None,
        judged: true,
        criterion_ltr: ltr_max,
        criterion_time_s: 1.0,
        criterion_x_m: None,
        criterion_lowpass_hz: None,
        criterion_min_duration_s: 0.0,
        criterion_zone: "bridge".into(),
        criterion_zone_from_m: None,
        criterion_zone_to_m: None,
    }
}

fn critical(statistic: &str, speed: Option<f64>) -> CriticalWindRow {
    CriticalWindRow {
        group_json: "{}".into(),
        vehicle_speed_kmh: 100.0,
        threshold: 1.0,
        axle: "any".into(),
        criterion: "stated".into(),
        lowpass_hz: None,
        min_duration_s: 0.0,
        zone: "bridge".into(),
        seed: None,
        statistic: statistic.into(),
        critical_basic_wind_speed_mps: speed,
        lower_basic_wind_speed_mps: None,
        upper_basic_wind_speed_mps: None,
        ltr_at_lower: None,
        ltr_at_upper: None,
        n_runs: 1,
        n_seeds: 1,
        n_no_crossing: 0,
        note: None,
    }
}

/// The synthetic folder: no `third_octave` table.
fn folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    run_tables(dir.path());
    let peaks = vec![
        peak("r0", "C1", "vertical", 0.2),
        peak("r5", "C1", "vertical", 0.3),
        peak("r25", "C1", "vertical", 2.0),
        peak("r25", "C1", "lateral", 9.0),
        peak("r25", "C2", "vertical", 9.0),
        peak("r25_failed", "C1", "vertical", 100.0),
    ];
    table::write_table(dir.path(), &peaks).unwrap();
    let comforts = vec![
        comfort("r0", "vertical", 0.9),
        comfort("r5", "vertical", 1.1),
        comfort("r25", "vertical", 0.85),
        comfort("r25", "lateral", 0.1),
        comfort("r25_failed", "vertical", 0.01),
    ];
    table::write_table(dir.path(), &comforts).unwrap();
    let safeties = vec![
        safety("r60", "rear", 0.8, 120.0),
        safety("r60", "front", 0.5, 60.0),
        safety("r25", "rear", 5.0, 70.0),
    ];
    table::write_table(dir.path(), &safeties).unwrap();
    let criticals = vec![
        critical("seed", None),
        critical("seed", Some(18.0)),
        critical("mean", Some(3.0)),
    ];
    table::write_table(dir.path(), &criticals).unwrap();
    dir
}

fn by_id<'a>(rows: &'a [PaperComparisonRow], id: &str) -> &'a PaperComparisonRow {
    rows.iter().find(|r| r.claim_id == id).unwrap()
}

fn assert_value(r: &PaperComparisonRow, want: f64, reproduced: bool) {
    let got = r
        .wvbi_value
        .unwrap_or_else(|| panic!("{}: {}", r.claim_id, r.why));
    assert!(
        (got - want).abs() <= 1e-12 * want.abs(),
        "{}: {got} vs {want}: {}",
        r.claim_id,
        r.why
    );
    assert_eq!(r.reproduced, Some(reproduced), "{}: {}", r.claim_id, r.why);
    let status = if reproduced {
        "reproduced"
    } else {
        "not_reproduced"
    };
    assert_eq!(r.status, status, "{}", r.claim_id);
}

#[test]
fn the_shipped_claims_give_the_hand_values_on_a_synthetic_folder() {
    let dir = folder();
    let rows = evaluate(
        dir.path(),
        &shipped_claims().unwrap(),
        &On::model(&ModelSpec::default()),
    )
    .unwrap();
    assert_eq!(rows.len(), shipped_claims().unwrap().claim.len());
    // 2.0 / 0.2 = 10: abs(10 / 10.5 - 1) = 0.048 <= 0.3 (the failed run's 100 and the other
    // points and axes left out).
    let r = by_id(&rows, "fig09a_c1_peak_25_vs_no_wind");
    assert_value(r, 10.0, true);
    assert_eq!(
        (r.measure_value, r.reference_value, r.n_values),
        (Some(2.0), Some(0.2), 2)
    );
    // 2.0 / (1 / 0.6) = 1.2: abs(1.2 / 1.5 - 1) = 0.2 <= 0.3.
    assert_value(by_id(&rows, "fig09a_c1_peak_25_vs_a_lim"), 1.2, true);
    // 0.3 / 0.2 = 1.5: abs(1.5 - 1) = 0.5 > 0.2: must fail.
    assert_value(
        by_id(&rows, "fig09a_c1_peak_5_close_to_no_wind"),
        1.5,
        false,
    );
    // min(0.9, 1.1, 0.85) = 0.85 >= 0.8 (lateral and failed rows left out).
    assert_value(
        by_id(&rows, "fig12_seat_vertical_all_uncomfortable"),
        0.85,
        true,
    );
    // At 20 m/s, 60 km/h: rear 0.8 / front 0.5 = 1.6 >= 1.
    assert_value(by_id(&rows, "fig15a_rear_above_front"), 1.6, true);
    // The rear's largest LTR at x = 120 m: outside the arch span [43.5, 113.5] (the 70 m of
    // another run does not count).
    assert_value(
        by_id(&rows, "fig15a_largest_on_the_arch_span"),
        120.0,
        false,
    );
    // Seed rows: min(null = above the sweep, 18) = 18 >= 15 (the mean row's 3 left out).
    let r = by_id(&rows, "fig15b_no_restriction_below_15");
    assert_value(r, 18.0, true);
    assert!(r.why.contains("1 nulls counted as above"), "{}", r.why);
    // No third-octave table: not evaluable, with the reason.
    for id in [
        "fig10b_c1_lateral_bands_25_nearly_reach_irwin",
        "fig13_seat_lateral_1hz_nearly_reaches_fdp",
    ] {
        let r = by_id(&rows, id);
        assert_eq!(
            (r.status.as_str(), r.reproduced, r.wvbi_value),
            ("not_evaluable", None, None)
        );
        assert!(
            r.why.contains("table `third_octave` is absent"),
            "{}",
            r.why
        );
    }
    // No modes table (no bridge in this folder): Table 2 is not evaluable, not "not reproduced".
    for r in rows.iter().filter(|r| r.claim_id.starts_with("table2_")) {
        assert_eq!(r.status, "not_evaluable", "{}: {}", r.claim_id, r.why);
        assert!(r.why.contains("table `modes` is absent"), "{}", r.why);
    }
    // The table and its section.
    table::write_table(dir.path(), &rows).unwrap();
    let back: Vec<PaperComparisonRow> =
        table::read_rows(&table::table_path(dir.path(), "paper_comparison")).unwrap();
    assert_eq!(back, rows);
    let html = wvbi::report::comparison::html_section(&rows);
    assert!(
        html.contains("5 reproduced, 2 not reproduced, 8 not evaluable"),
        "{html}"
    );
}

const CUSTOM: &str = r#"
[[claim]]
id = "band_mean"
source = "test"
statement = "mean of the 0.8 and 1 Hz seat lateral bands"
paper_value = 0.5
measure = { table = "third_octave", column = "ratio_to_limit", where = { location = "seat", axis = "lateral", band_nominal_hz = "0.8|1" }, runs = { vehicle_speed_kmh = 100.0 }, reduce = "mean" }
accept = { relative = 0.1 }

[[claim]]
id = "nulls_skipped"
source = "test"
statement = "max ratio where the 2 Hz band has no limit (null)"
measure = { table = "third_octave", column = "ratio_to_limit", where = { band_nominal_hz = "1.25|2" }, reduce = "max" }
accept = { at_least = 1.0 }

[[claim]]
id = "not_swept"
source = "test"
statement = "a wind speed the folder lacks"
measure = { table = "comfort", column = "weighted_rms_mps2", where = { location = "seat" }, runs = { basic_wind_speed_mps = 7.0 }, reduce = "max" }
accept = { at_least = 0.0 }

[[claim]]
id = "no_rows"
source = "test"
statement = "a location no row has"
measure = { table = "comfort", column = "weighted_rms_mps2", where = { location = "roof" }, reduce = "max" }
accept = { at_least = 0.0 }

[[claim]]
id = "no_rows_not_reproduced"
source = "test"
statement = "a location no row has, which the model should have"
measure = { table = "comfort", column = "weighted_rms_mps2", where = { location = "roof" }, reduce = "max" }
accept = { at_least = 0.0 }
absent = "not_reproduced"

[[claim]]
id = "no_table_not_reproduced"
source = "test"
statement = "a table the folder does not have"
measure = { table = "modes", column = "frequency_hz", where = { target_mode = "1" }, reduce = "min" }
accept = { at_least = 0.0 }
absent = "not_reproduced"

[[claim]]
id = "all_censored"
source = "test"
statement = "no crossing anywhere"
measure = { table = "critical_wind", column = "critical_basic_wind_speed_mps", where = { statistic = "seed" }, reduce = "min", nulls = "above" }
accept = { at_least = 15.0 }
"#;

fn third(run: &str, band: f64, ratio: Option<f64>) -> ThirdOctaveRow {
    ThirdOctaveRow {
        run_id: run.into(),
        location: "seat".into(),
        axis: "lateral".into(),
        band_nominal_hz: band,
        band_center_hz: band,
        rms_mps2: 0.1,
        limit_curve: ratio.map(|_| "fdp".into()),
        limit_mps2: ratio.map(|r| 0.1 / r),
        ratio_to_limit: ratio,
    }
}

#[test]
fn means_alternatives_nulls_and_what_is_not_evaluable() {
    let dir = folder();
    let thirds = vec![
        third("r0", 0.8, Some(0.4)),
        third("r25", 1.0, Some(0.62)),
        third("r25", 1.25, Some(0.9)),
        third("r25", 2.0, None),
        third("r60", 1.0, Some(9.0)),
    ];
    table::write_table(dir.path(), &thirds).unwrap();
    // Every seed row null: above the sweep.
    table::write_table(
        dir.path(),
        &[critical("seed", None), critical("seed", None)],
    )
    .unwrap();
    let claims = ClaimsFile::from_source(&SourceFile::from_text("custom.toml", CUSTOM)).unwrap();
    let rows = evaluate(dir.path(), &claims, &On::model(&ModelSpec::default())).unwrap();
    // (0.4 + 0.62) / 2 = 0.51 at 100 km/h (r60 at 60 km/h left out): abs(0.51 / 0.5 - 1) = 0.02.
    assert_value(by_id(&rows, "band_mean"), 0.51, true);
    // max(0.9) with the null band left out: 0.9 < 1.
    let r = by_id(&rows, "nulls_skipped");
    assert_value(r, 0.9, false);
    assert!(r.why.contains("1 nulls left out"), "{}", r.why);
    let r = by_id(&rows, "not_swept");
    assert_eq!(r.status, "not_evaluable");
    assert!(
        r.why.contains("`basic_wind_speed_mps` = 7 is not swept") && r.why.contains("0, 5, 20, 25"),
        "{}",
        r.why
    );
    let r = by_id(&rows, "no_rows");
    assert_eq!(r.status, "not_evaluable");
    assert!(
        r.why
            .contains("no row of `comfort` matches location = roof"),
        "{}",
        r.why
    );
    // The same with `absent = "not_reproduced"`: the rows are the model's answer; but a table
    // the folder lacks still says nothing.
    let r = by_id(&rows, "no_rows_not_reproduced");
    assert_eq!(
        (r.status.as_str(), r.reproduced),
        ("not_reproduced", Some(false))
    );
    assert!(
        r.why
            .contains("no row of `comfort` matches location = roof"),
        "{}",
        r.why
    );
    let r = by_id(&rows, "no_table_not_reproduced");
    assert_eq!(
        (r.status.as_str(), r.reproduced),
        ("not_evaluable", None),
        "{}",
        r.why
    );
    let r = by_id(&rows, "all_censored");
    assert_eq!(
        (r.reproduced, r.wvbi_value, r.n_values),
        (Some(true), None, 2)
    );
    assert!(
        r.why.contains("2 nulls counted as above the sweep"),
        "{}",
        r.why
    );
}

#[test]
fn runs_on_a_table_without_run_id_and_above_with_a_reference_are_errors() {
    // An aggregate table selects by run parameters through its `group_json`; a table with
    // neither that nor `run_id` cannot.
    let e = error_with(
        "table = \"critical_wind\", column = \"critical_basic_wind_speed_mps\", where = { statistic = \"seed\" }, reduce",
        "table = \"annual_hours\", column = \"hours_above_per_year\", runs = { vehicle_speed_kmh = 60.0 }, reduce",
    );
    assert!(
        e.contains("runs.vehicle_speed_kmh")
            && e.contains("neither a `run_id` nor a `group_json` column"),
        "{e}"
    );
    let e = error_with(
        "axis = \"vertical\" }, runs = { basic_wind_speed_mps = 25.0, vehicle_speed_kmh = 100.0 }, reduce = \"max\" }",
        "axis = \"vertical\" }, runs = { basic_wind_speed_mps = 25.0, vehicle_speed_kmh = 100.0 }, reduce = \"max\", nulls = \"above\" }",
    );
    assert!(
        e.contains("measure.nulls") && e.contains("reference"),
        "{e}"
    );
}

fn critical_of(group: &str, criterion: &str, speed: f64) -> CriticalWindRow {
    CriticalWindRow {
        group_json: group.into(),
        criterion: criterion.into(),
        ..critical("seed", Some(speed))
    }
}

/// A claim with `criterion = "model"` is judged on the folder's model's criterion, and a ladder
/// rung's claims on its own runs: aggregate rows through their `group_json`.
#[test]
fn claims_follow_the_model_criterion_and_the_ladder_rung() {
    let dir = folder();
    table::write_table(
        dir.path(),
        &[
            critical_of(r#"{"ladder_rung":"0"}"#, "raw", 11.0),
            critical_of(r#"{"ladder_rung":"0"}"#, "stated", 17.0),
            critical_of(r#"{"ladder_rung":"1"}"#, "raw", 9.0),
            critical_of(r#"{"ladder_rung":"1"}"#, "stated", 16.0),
        ],
    )
    .unwrap();
    let claims = shipped_claims().unwrap();
    let id = "fig15b_no_restriction_below_15";
    let model = |criterion: &str| ModelSpec {
        name: "m".into(),
        criterion: criterion.into(),
        description: String::new(),
    };
    // Every rung: min over both rungs' rows of the model's criterion.
    let raw = evaluate(dir.path(), &claims, &On::model(&model("raw"))).unwrap();
    let r = by_id(&raw, id);
    assert_value(r, 9.0, false);
    assert_eq!(
        (r.model.as_str(), r.criterion.as_deref()),
        ("m", Some("raw"))
    );
    let stated = evaluate(dir.path(), &claims, &On::model(&model("stated"))).unwrap();
    assert_value(by_id(&stated, id), 16.0, true);
    // A claim naming no criterion has none in its row.
    assert_eq!(by_id(&raw, "fig15a_rear_above_front").criterion, None);
    let rung = |name: &str, criterion: &str, axis_value: i64| LadderRung {
        name: name.into(),
        setting: String::new(),
        paper_value: String::new(),
        wvbi_value: String::new(),
        criterion: criterion.into(),
        axis_value,
        source: String::new(),
    };
    let rungs = [
        rung("paper", "raw", 0),
        rung("b", "raw", 1),
        rung("c", "stated", 1),
    ];
    let rows = wvbi::report::comparison::ladder(dir.path(), &claims, &rungs).unwrap();
    let on = |i: i64| {
        rows.iter()
            .find(|r| r.rung_index == i && r.claim_id == id)
            .unwrap()
    };
    assert_eq!(on(0).value, Some(11.0));
    assert_eq!(on(0).reproduced, Some(false));
    assert_eq!(on(1).value, Some(9.0));
    assert_eq!(on(2).value, Some(16.0));
    assert_eq!(on(2).reproduced, Some(true));
    assert!(
        on(2).why.contains("groups with ladder_rung = 1"),
        "{}",
        on(2).why
    );
    assert_eq!(rows.len(), 3 * claims.claim.len());
}

#[test]
fn a_claim_naming_a_criterion_its_table_lacks_or_an_unknown_one_is_an_error() {
    let bad = |criterion: &str, table: &str, column: &str| {
        let text = format!(
            "[[claim]]\nid = \"x\"\nsource = \"s\"\nstatement = \"t\"\nmeasure = {{ table = \"{table}\", column = \"{column}\", reduce = \"max\" }}\naccept = {{ at_least = 1.0 }}\ncriterion = \"{criterion}\"\n"
        );
        ClaimsFile::from_source(&SourceFile::from_text("claims.toml", &text))
            .unwrap_err()
            .to_string()
    };
    let e = bad("filtered", "critical_wind", "critical_basic_wind_speed_mps");
    assert!(
        e.contains("claims.toml") && e.contains("claim[0].criterion") && e.contains("`filtered`"),
        "{e}"
    );
    let e = bad("raw", "safety", "ltr_max");
    assert!(
        e.contains("claim[0].criterion") && e.contains("table `safety` has no `criterion` column"),
        "{e}"
    );
}
