//! Golden test: the tables the code writes match `schemas/tables/*.md` column for column, and a
//! written file carries its schema in Parquet and its versions in the key-value metadata.

use std::collections::BTreeSet;

use wvbi::table::{self, ColumnDef, ComfortRow, Table};

/// (column, type, nullable) rows of a table document.
fn documented(name: &str) -> Vec<(String, String, bool)> {
    let path = format!("{}/schemas/tables/{name}.md", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut out = Vec::new();
    for line in text.lines() {
        let cells: Vec<&str> = line
            .trim()
            .trim_matches('|')
            .split('|')
            .map(str::trim)
            .collect();
        if cells.len() < 4 || cells[0] == "column" || cells[0].starts_with("---") {
            continue;
        }
        assert!(
            !cells[3].is_empty(),
            "{path}: column {} has no description",
            cells[0]
        );
        let nullable = match cells[2] {
            "yes" => true,
            "no" => false,
            other => panic!("{path}: nullable must be yes or no, got {other}"),
        };
        out.push((cells[0].to_string(), cells[1].to_string(), nullable));
    }
    out
}

fn as_rows(cols: &[ColumnDef]) -> Vec<(String, String, bool)> {
    cols.iter()
        .map(|c| (c.name.to_string(), c.ty.name().to_string(), c.nullable))
        .collect()
}

#[test]
fn code_and_documents_agree() {
    let mut names = BTreeSet::new();
    for (name, cols) in table::all_tables() {
        assert_eq!(
            as_rows(&cols),
            documented(name),
            "table `{name}`: the code and schemas/tables/{name}.md disagree; change both (and bump TABLE_SCHEMA_VERSION)"
        );
        names.insert(name.to_string());
    }
    // Every document belongs to a table.
    let dir = format!("{}/schemas/tables", env!("CARGO_MANIFEST_DIR"));
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        assert!(names.contains(&stem), "{} documents no table", p.display());
    }
}

/// The frozen column list of version 2 (the table's own columns; the parameter block follows
/// them, `schemas/README.md`): a change here is a schema change. Version 1 had `runs.seed` as
/// text, no `comfort_class_rank`, `critical_wind.seed` as text, no parameter block, and none of
/// the safety criterion's columns, the lift-off columns, the probability tables, `paper_comparison` or the wind management plan's three tables.
/// `identified_modes` and `stabilization` (`wvbi identify`), `inputs` (what a run folder's
/// results stand on), `sensitivity` and `design_outputs` (a sampling design's measures), `critical_search`
/// (the root-searched critical winds), `modes` (each run's bridge modes), `annual_risk` and
/// `annual_hours` (the operator's year) are new
/// tables in version 2: no existing file's columns changed. Version 3 added
/// `paper_comparison.model` and `.criterion` (the model a claim was measured on, the criterion it
/// was judged on), `safety`'s saturation-proof location of the largest LTR (`ltr_window_x_m`,
/// `ltr_window_mean`, `ltr_high_from_m`, `ltr_high_to_m`), `design_outputs.claim_id` and `.reproduced`
/// (a design measure that is a claim) and the table `replication_ladder`; `setup_modes` (`wvbi
/// identify --setups`, the setups of a multi-setup record) is new in version 3: no existing
/// file's columns changed.
#[test]
fn golden_columns_of_schema_version_3() {
    assert_eq!(table::TABLE_SCHEMA_VERSION, "3");
    let golden: &[(&str, &str)] = &[
        (
            "runs",
            "run_id:string log_path:string log_sha256:string? log_bytes:int64? status:string error:string? notes:string? truncated:bool run_seed:uint64? solver:string? log_program_version:string? config_sha256:string? parameters_json:string analysis_program_version:string",
        ),
        (
            "run_parameters",
            "run_id:string parameter:string value:string value_number:double?",
        ),
        (
            "comfort",
            "run_id:string location:string axis:string weighting:string weighting_method:string weighted_rms_mps2:double mtvv_mps2:double vdv_mps175:double crest_factor:double peak_mps2:double unweighted_peak_mps2:double comfort_class:string comfort_class_rank:int64 additional_methods_advised:bool duration_s:double sample_rate_hz:double",
        ),
        (
            "third_octave",
            "run_id:string location:string axis:string band_nominal_hz:double band_center_hz:double rms_mps2:double limit_curve:string? limit_mps2:double? ratio_to_limit:double?",
        ),
        (
            "peak_envelope",
            "run_id:string location:string point_index:int64 point_label:string x_m:double? axis:string peak_mps2:double time_of_peak_s:double limit_mps2:double? ratio_to_limit:double?",
        ),
        (
            "spectra",
            "run_id:string location:string axis:string spectrum:string frequency_hz:double amplitude_mps2:double? psd_mps2_sq_per_hz:double?",
        ),
        (
            "safety",
            "run_id:string axle:string ltr_max:double ltr_min:double time_of_max_s:double x_of_max_m:double? ltr_window_x_m:double? ltr_window_mean:double? ltr_high_from_m:double? ltr_high_to_m:double? lift_off:bool lift_off_events:int64 first_lift_off_s:double? longest_lift_off_s:double? x_of_longest_lift_off_m:double? judged:bool criterion_ltr:double criterion_time_s:double criterion_x_m:double? criterion_lowpass_hz:double? criterion_min_duration_s:double criterion_zone:string criterion_zone_from_m:double? criterion_zone_to_m:double?",
        ),
        (
            "modes",
            "run_id:string mode:int64 frequency_hz:double kind:string mass_fraction_x:double mass_fraction_y:double mass_fraction_z:double mass_fraction_rx:double reference_mode:int64? mac:double? target_mode:int64? target_frequency_hz:double? target_relative_error:double?",
        ),
        (
            "critical_wind",
            "group_json:string vehicle_speed_kmh:double threshold:double axle:string criterion:string lowpass_hz:double? min_duration_s:double zone:string seed:uint64? statistic:string critical_basic_wind_speed_mps:double? lower_basic_wind_speed_mps:double? upper_basic_wind_speed_mps:double? ltr_at_lower:double? ltr_at_upper:double? n_runs:int64 n_seeds:int64 n_no_crossing:int64 note:string?",
        ),
        (
            "overturning_probability",
            "group_json:string criterion:string threshold:double vehicle_speed_kmh:double basic_wind_speed_mps:double n_runs:int64 n_overturning:int64 fraction:double wilson_lower:double wilson_upper:double fitted_probability:double?",
        ),
        (
            "fragility",
            "group_json:string criterion:string threshold:double vehicle_speed_kmh:double status:string n_runs:int64 n_overturning:int64 median_basic_wind_speed_mps:double? log_std:double? se_log_median:double? se_log_std:double? basic_wind_speed_p01_mps:double? basic_wind_speed_p05_mps:double? basic_wind_speed_p50_mps:double? log_likelihood:double? note:string?",
        ),
        (
            "paper_comparison",
            "model:string claim_id:string source:string statement:string paper_value:double? wvbi_value:double? tolerance:string status:string reproduced:bool? measure_value:double? reference_value:double? n_values:int64 criterion:string? why:string",
        ),
        (
            "replication_ladder",
            "rung_index:int64 rung:string setting:string paper_setting:string wvbi_setting:string criterion:string ladder_rung:int64 claim_id:string status:string value:double? reproduced:bool? why:string",
        ),
        (
            "wind_management",
            "group_json:string vehicle_class:string lane:string direction:string vehicle_speed_kmh:double threshold:double probability:double status:string fit_status:string n_runs:int64 n_overturning:int64 basic_wind_speed_mps:double? basic_wind_speed_lower_mps:double? basic_wind_speed_upper_mps:double? anemometer_wind_mps:double? anemometer_wind_lower_mps:double? anemometer_wind_upper_mps:double? anemometer_statistic:string anemometer_height_m:double lowest_simulated_wind_mps:double highest_simulated_wind_mps:double driver_comfort_limit_class:string driver_comfort_wind_mps:double? driver_comfort_status:string pedestrian_comfort_wind_mps:double? pedestrian_comfort_status:string note:string?",
        ),
        (
            "wind_management_points",
            "group_json:string vehicle_class:string lane:string direction:string vehicle_speed_kmh:double threshold:double basic_wind_speed_mps:double anemometer_wind_mps:double n_runs:int64 n_overturning:int64 fraction:double? wilson_lower:double? wilson_upper:double? fitted_probability:double? n_comfort_runs:int64 driver_total_rms_mps2:double? driver_comfort_class:string? driver_comfort_class_rank:int64? n_deck_runs:int64 pedestrian_ratio_to_irwin:double? irwin_multiplier:double",
        ),
        (
            "wind_restrictions",
            "group:string classes:string line:int64 bound:string from_wind_mps:double? max_speed_kmh:double? governed_by:string governing:string text:string",
        ),
        (
            "identified_modes",
            "record:string log_path:string duration_s:double sample_rate_hz:double mode:int64 frequency_hz:double frequency_sd_hz:double damping_ratio:double damping_ratio_sd:double poles:int64 lowest_order:int64 mpc:double fdd_frequency_hz:double? fdd_mac:double? model_mode:int64? model_kind:string? model_frequency_hz:double? model_damping_ratio:double? model_mac:double? channel:string shape:double shape_imag:double model_shape:double?",
        ),
        (
            "stabilization",
            "record:string model_order:int64 frequency_hz:double damping_ratio:double mpc:double physical:bool frequency_change:double? damping_change:double? mac_previous:double? stable:bool",
        ),
        (
            "setup_modes",
            "record:string mode:int64 setup:int64 setup_record:string setup_log_path:string setup_duration_s:double setup_mode:int64 frequency_hz:double frequency_sd_hz:double damping_ratio:double damping_ratio_sd:double reference_mac:double scale:double scale_imag:double channel:string reference:bool shape:double shape_imag:double",
        ),
        (
            "inputs",
            "input:string file:string declared_in:string nominal:double? status:string? distribution:string? range_low:double? range_high:double? swept:bool source:string?",
        ),
        (
            "sensitivity",
            "measure:string input:string method:string mu:double? mu_star:double? mu_star_low:double? mu_star_high:double? sigma:double? s1:double? s1_low:double? s1_high:double? st:double? st_low:double? st_high:double? used:int64 note:string",
        ),
        (
            "design_outputs",
            "measure:string design_point:int64 value:double? inputs_json:string claim_id:string? reproduced:bool? note:string",
        ),
        (
            "critical_search",
            "group_json:string vehicle_speed_kmh:double seed:uint64 criterion:string threshold:double status:string critical_basic_wind_speed_mps:double? lower_basic_wind_speed_mps:double? upper_basic_wind_speed_mps:double? criterion_at_lower:double? criterion_at_upper:double? tolerance_mps:double n_runs:int64 points_json:string note:string",
        ),
        (
            "annual_risk",
            "group:string vehicle_class:string lane:string direction:string band:string line:int64? text:string from_wind_mps:double? to_wind_mps:double? from_basic_wind_speed_mps:double to_basic_wind_speed_mps:double? max_speed_kmh:double? closed:bool hours_per_year:double crossings_per_year:double crossings_diverted_per_year:double overturnings_unrestricted_per_year:double overturnings_unrestricted_lower:double overturnings_unrestricted_upper:double overturnings_restricted_per_year:double overturnings_restricted_lower:double overturnings_restricted_upper:double share_beyond_simulated:double skew_rule:string note:string?",
        ),
        (
            "annual_hours",
            "group:string classes:string wind_mps:double statistic:string basic_wind_speed_mps:double hours_above_per_year:double crossings_above_per_year:double overturnings_if_closed_above_per_year:double overturnings_lower:double overturnings_upper:double",
        ),
    ];
    let tables = table::all_tables();
    assert_eq!(tables.len(), golden.len());
    for ((name, cols), (gname, gcols)) in tables.iter().zip(golden) {
        assert_eq!(name, gname);
        let got: Vec<String> = cols
            .iter()
            .map(|c| {
                format!(
                    "{}:{}{}",
                    c.name,
                    c.ty.name(),
                    if c.nullable { "?" } else { "" }
                )
            })
            .collect();
        assert_eq!(got.join(" "), *gcols, "table `{name}` changed");
    }
}

#[test]
fn written_file_has_schema_and_versions() {
    let dir = tempfile::tempdir().unwrap();
    let rows = vec![ComfortRow {
        run_id: "r".into(),
        location: "seat".into(),
        axis: "vertical".into(),
        weighting: "Wk".into(),
        weighting_method: "filter".into(),
        weighted_rms_mps2: 0.5,
        mtvv_mps2: 0.6,
        vdv_mps175: 1.0,
        crest_factor: 1.41,
        peak_mps2: 0.7,
        unweighted_peak_mps2: 1.0,
        comfort_class: "a little uncomfortable".into(),
        comfort_class_rank: 1,
        additional_methods_advised: false,
        duration_s: 10.0,
        sample_rate_hz: 200.0,
    }];
    let path = table::write_table(dir.path(), &rows).unwrap();
    assert_eq!(path, dir.path().join("tables/comfort.parquet"));
    assert!(!dir.path().join("tables/comfort.parquet.tmp").exists());
    let back = table::read_table(&path).unwrap();
    assert_eq!(back.metadata["wvbi.table"], "comfort");
    assert_eq!(
        back.metadata["wvbi.table_schema_version"],
        table::TABLE_SCHEMA_VERSION
    );
    assert_eq!(back.metadata["wvbi.program_version"], wvbi::PROGRAM_VERSION);
    let batch = &back.batches[0];
    assert_eq!(
        batch.schema().fields(),
        table::arrow_schema::<ComfortRow>().fields()
    );
    assert_eq!(
        batch.columns(),
        ComfortRow::to_batch(&rows).unwrap().columns()
    );
    // An empty table is still a valid file with its schema.
    let empty: Vec<ComfortRow> = Vec::new();
    let p = table::write_table(dir.path(), &empty).unwrap();
    let back = table::read_table(&p).unwrap();
    let n: usize = back.batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(n, 0);
}

#[test]
fn rows_read_back_and_parts_concatenate() {
    use wvbi::table::CriticalWindRow;
    let dir = tempfile::tempdir().unwrap();
    let row = |v: f64, c: Option<f64>| CriticalWindRow {
        group_json: "{}".into(),
        vehicle_speed_kmh: v,
        threshold: 1.0,
        axle: "any".into(),
        criterion: "raw".into(),
        lowpass_hz: None,
        min_duration_s: 0.0,
        zone: "path".into(),
        seed: Some(0),
        statistic: "seed".into(),
        critical_basic_wind_speed_mps: c,
        lower_basic_wind_speed_mps: Some(20.0),
        upper_basic_wind_speed_mps: None,
        ltr_at_lower: None,
        ltr_at_upper: Some(1.2),
        n_runs: 4,
        n_seeds: 1,
        n_no_crossing: i64::from(c.is_none()),
        note: c.is_none().then(|| "no crossing".to_string()),
    };
    let a = vec![row(60.0, Some(22.5)), row(70.0, None)];
    let b = vec![row(80.0, Some(18.0))];
    let (pa, pb) = (dir.path().join("a.parquet"), dir.path().join("b.parquet"));
    table::write_table_to(&pa, &a).unwrap();
    table::write_table_to(&pb, &b).unwrap();
    assert_eq!(table::read_rows::<CriticalWindRow>(&pa).unwrap(), a);
    let all = dir.path().join("all.parquet");
    let none = table::FileContext::none();
    let n = table::concat_parts::<CriticalWindRow>(&[pa.clone(), pb.clone()], &all, &none).unwrap();
    assert_eq!(n, 3);
    let mut want = a.clone();
    want.extend(b.clone());
    assert_eq!(table::read_rows::<CriticalWindRow>(&all).unwrap(), want);
    // Same parts, same bytes.
    let again = dir.path().join("again.parquet");
    table::concat_parts::<CriticalWindRow>(&[pa, pb], &again, &none).unwrap();
    assert_eq!(std::fs::read(&all).unwrap(), std::fs::read(&again).unwrap());
    // A table of another type is refused by name.
    let e = table::read_rows::<ComfortRow>(&all).unwrap_err();
    assert!(e.to_string().contains("column `run_id`"), "{e}");
}

/// The parameter block: typed columns after the table's own, the same in every part (types from
/// the whole block, not one run), read back by pyarrow-compatible Arrow as declared, listed in
/// `wvbi.parameter_columns`, with the provenance entries.
#[test]
fn parts_carry_the_parameter_block_and_provenance() {
    use std::collections::BTreeMap;
    use wvbi::table::{FileContext, ParameterBlock, ParameterValue, SafetyRow};
    let dir = tempfile::tempdir().unwrap();
    let params = |u: ParameterValue, class: &str| -> BTreeMap<String, ParameterValue> {
        [
            ("basic_wind_speed_mps".to_string(), u),
            ("vehicle_speed_kmh".to_string(), ParameterValue::Float(80.0)),
            ("seed".to_string(), ParameterValue::UInt(u64::MAX)),
            ("solver".to_string(), ParameterValue::Text("modal".into())),
            (
                "road.spectrum.class".to_string(),
                ParameterValue::Text(class.into()),
            ),
            ("simulation.hht_alpha".to_string(), ParameterValue::Int(0)),
        ]
        .into_iter()
        .collect()
    };
    let mut b = params(ParameterValue::Float(20.0), "A");
    b.insert("simulation.hht_alpha".into(), ParameterValue::Float(-0.05));
    let block = ParameterBlock::new(
        "run_id",
        [
            ("r1".to_string(), params(ParameterValue::Float(0.0), "A")),
            ("r2".to_string(), b),
        ],
    )
    .unwrap();
    let ctx = FileContext {
        parameters: block,
        provenance: [("wvbi.pipeline".to_string(), "quick".to_string())]
            .into_iter()
            .collect(),
    };
    let row = |run: &str| SafetyRow {
        run_id: run.into(),
        axle: "rear".into(),
        ltr_max: 0.5,
        ltr_min: -0.1,
        time_of_max_s: 1.0,
        x_of_max_m: None,
        ltr_window_x_m: None,
        ltr_window_mean: None,
        ltr_high_from_m: None,
        ltr_high_to_m: None,
        lift_off: false,
        lift_off_events: 0,
        first_lift_off_s: None,
        longest_lift_off_s: None,
        x_of_longest_lift_off_m: None,
        judged: true,
        criterion_ltr: 0.5,
        criterion_time_s: 1.0,
        criterion_x_m: None,
        criterion_lowpass_hz: Some(2.0),
        criterion_min_duration_s: 0.0,
        criterion_zone: "path".into(),
        criterion_zone_from_m: None,
        criterion_zone_to_m: None,
    };
    let (p1, p2) = (dir.path().join("1.parquet"), dir.path().join("2.parquet"));
    table::write_part_to(&p1, &[row("r1")], &ctx).unwrap();
    table::write_part_to(&p2, &[row("r2"), row("r2")], &ctx).unwrap();
    let all = dir.path().join("safety.parquet");
    assert_eq!(
        table::concat_parts::<SafetyRow>(&[p1, p2], &all, &ctx).unwrap(),
        3
    );
    let back = table::read_table(&all).unwrap();
    assert_eq!(back.metadata["wvbi.pipeline"], "quick");
    assert_eq!(
        back.metadata["wvbi.parameter_columns"],
        r#"["basic_wind_speed_mps","vehicle_speed_kmh","seed","solver","road.spectrum.class","simulation.hht_alpha"]"#
    );
    let batch = &back.batches[0];
    let own = SafetyRow::columns().len();
    let types: Vec<String> = batch.schema().fields()[own..]
        .iter()
        .map(|f| format!("{}:{}", f.name(), f.data_type()))
        .collect();
    assert_eq!(
        types,
        [
            "basic_wind_speed_mps:Float64",
            "vehicle_speed_kmh:Float64",
            "seed:UInt64",
            "solver:Utf8",
            "road.spectrum.class:Utf8",
            "simulation.hht_alpha:Float64"
        ]
    );
    use arrow_array::cast::AsArray;
    let u = batch
        .column_by_name("basic_wind_speed_mps")
        .unwrap()
        .as_primitive::<arrow_array::types::Float64Type>();
    assert_eq!(u.values().to_vec(), [0.0, 20.0, 20.0]);
    let seed = batch
        .column_by_name("seed")
        .unwrap()
        .as_primitive::<arrow_array::types::UInt64Type>();
    assert_eq!(seed.value(0), u64::MAX);
    let alpha = batch
        .column_by_name("simulation.hht_alpha")
        .unwrap()
        .as_primitive::<arrow_array::types::Float64Type>();
    assert_eq!(alpha.values().to_vec(), [0.0, -0.05, -0.05]);
    // The rows read back typed, the block ignored.
    assert_eq!(table::read_rows::<SafetyRow>(&all).unwrap().len(), 3);
}

/// The block's column order and types follow the rule (schemas/README.md): the four run facts
/// first with their fixed types, then the others by name, each typed from its values.
#[test]
fn parameter_columns_follow_the_rule() {
    use wvbi::table::{ColumnType, ParameterBlock, ParameterValue::*, TableError};
    let entry = |key: &str, params: Vec<(&str, wvbi::table::ParameterValue)>| {
        (
            key.to_string(),
            params
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect::<std::collections::BTreeMap<_, _>>(),
        )
    };
    let b = ParameterBlock::new(
        "run_id",
        [
            entry(
                "a",
                vec![
                    ("road.spectrum.class", Text("A".into())),
                    ("seed", Int(0)),
                    ("vehicle_speed_kmh", Float(80.0)),
                    ("basic_wind_speed_mps", Int(20)),
                    ("simulation.hht_alpha", Int(0)),
                    ("solver", Text("modal".into())),
                ],
            ),
            entry(
                "b",
                vec![("simulation.hht_alpha", Float(-0.05)), ("flag", Bool(true))],
            ),
        ],
    )
    .unwrap();
    let got: Vec<(&str, ColumnType)> = b
        .columns()
        .iter()
        .map(|c| (c.name.as_str(), c.ty))
        .collect();
    assert_eq!(
        got,
        [
            ("basic_wind_speed_mps", ColumnType::Float64),
            ("vehicle_speed_kmh", ColumnType::Float64),
            ("seed", ColumnType::UInt64),
            ("solver", ColumnType::String),
            ("flag", ColumnType::Bool),
            ("road.spectrum.class", ColumnType::String),
            ("simulation.hht_alpha", ColumnType::Float64),
        ]
    );
    // A seed that is no unsigned integer is a typed error naming it.
    let e =
        ParameterBlock::new("run_id", [entry("r1", vec![("seed", Text("x".into()))])]).unwrap_err();
    assert!(
        matches!(e, TableError::Parameter { ref parameter, .. } if parameter == "seed"),
        "{e}"
    );
    // Text (a log's metadata) is typed by what it reads.
    use wvbi::table::ParameterValue;
    assert_eq!(ParameterValue::from_text("3"), Int(3));
    assert_eq!(ParameterValue::from_text("2.5"), Float(2.5));
    assert_eq!(ParameterValue::from_text("true"), Bool(true));
    assert_eq!(ParameterValue::from_text("B"), Text("B".into()));
}
