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

/// The frozen column list of version 2 (version 1 before the safety criterion, the lift-off
/// columns and the probability tables): a change here is a schema change.
#[test]
fn golden_columns_of_schema_version_2() {
    assert_eq!(table::TABLE_SCHEMA_VERSION, "2");
    let golden: &[(&str, &str)] = &[
        (
            "runs",
            "run_id:string log_path:string log_sha256:string? log_bytes:int64? status:string error:string? notes:string? truncated:bool seed:string? solver:string? log_program_version:string? config_sha256:string? parameters_json:string analysis_program_version:string",
        ),
        (
            "run_parameters",
            "run_id:string parameter:string value:string value_number:double?",
        ),
        (
            "comfort",
            "run_id:string location:string axis:string weighting:string weighting_method:string weighted_rms_mps2:double mtvv_mps2:double vdv_mps175:double crest_factor:double peak_mps2:double unweighted_peak_mps2:double comfort_class:string additional_methods_advised:bool duration_s:double sample_rate_hz:double",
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
            "run_id:string axle:string ltr_max:double ltr_min:double time_of_max_s:double x_of_max_m:double? lift_off:bool lift_off_events:int64 first_lift_off_s:double? longest_lift_off_s:double? x_of_longest_lift_off_m:double? judged:bool criterion_ltr:double criterion_time_s:double criterion_x_m:double? criterion_lowpass_hz:double? criterion_min_duration_s:double criterion_zone:string criterion_zone_from_m:double? criterion_zone_to_m:double?",
        ),
        (
            "critical_wind",
            "group_json:string vehicle_speed_kmh:double threshold:double axle:string criterion:string lowpass_hz:double? min_duration_s:double zone:string seed:string? statistic:string critical_basic_wind_speed_mps:double? lower_basic_wind_speed_mps:double? upper_basic_wind_speed_mps:double? ltr_at_lower:double? ltr_at_upper:double? n_runs:int64 n_seeds:int64 n_no_crossing:int64 note:string?",
        ),
        (
            "overturning_probability",
            "group_json:string criterion:string threshold:double vehicle_speed_kmh:double basic_wind_speed_mps:double n_runs:int64 n_overturning:int64 fraction:double wilson_lower:double wilson_upper:double fitted_probability:double?",
        ),
        (
            "fragility",
            "group_json:string criterion:string threshold:double vehicle_speed_kmh:double status:string n_runs:int64 n_overturning:int64 median_basic_wind_speed_mps:double? log_std:double? se_log_median:double? se_log_std:double? basic_wind_speed_p01_mps:double? basic_wind_speed_p05_mps:double? basic_wind_speed_p50_mps:double? log_likelihood:double? note:string?",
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
        seed: Some("0".into()),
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
    let n = table::concat_parts::<CriticalWindRow>(&[pa.clone(), pb.clone()], &all).unwrap();
    assert_eq!(n, 3);
    let mut want = a.clone();
    want.extend(b.clone());
    assert_eq!(table::read_rows::<CriticalWindRow>(&all).unwrap(), want);
    // Same parts, same bytes.
    let again = dir.path().join("again.parquet");
    table::concat_parts::<CriticalWindRow>(&[pa, pb], &again).unwrap();
    assert_eq!(std::fs::read(&all).unwrap(), std::fs::read(&again).unwrap());
    // A table of another type is refused by name.
    let e = table::read_rows::<ComfortRow>(&all).unwrap_err();
    assert!(e.to_string().contains("column `run_id`"), "{e}");
}
