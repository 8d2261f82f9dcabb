//! The `sensitivity` and `design_outputs` tables of a folder with a sampling design
//! (`spec::design`): each `[[design.measure]]` taken once per design point from the sweep
//! tables already written (`table::measure::MeasureReader::measure_by` over `design_point`),
//! then the Morris measures or the Sobol indices of every input (`crate::sensitivity`), with
//! 95 % bootstrap intervals from the design's seed.
//!
//! A point whose runs give no value (failed runs, no matching row, a censored critical wind) is
//! a non-finite output: Morris leaves out its trajectories (`used` counts the rest), Sobol
//! cannot estimate (the rows say why in `note`). A Latin hypercube has no estimator here: its
//! rows carry the outputs only (`design_outputs`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::RunFolder;
use crate::pipeline::spec::design::{DESIGN_KEY, Design, NamedMeasure, Structure, redraw};
use crate::sensitivity::{self, MorrisIndex, SobolIndex};
use crate::table::measure::MeasureReader;
use crate::table::{self, DesignOutputRow, ParameterBlock, SensitivityRow, Table};

/// Bootstrap resamples of every interval.
pub const BOOTSTRAP_RESAMPLES: usize = 1000;

/// Writes `sensitivity.parquet` and `design_outputs.parquet` into `tables_dir` when the plan
/// has a design with measures (the other sweep tables already there).
pub(crate) fn write_sensitivity(
    folder: &RunFolder,
    tables_dir: &Path,
) -> Result<Vec<PathBuf>, PipelineError> {
    let plan = folder.plan();
    let Some(spec) = &plan.design else {
        return Ok(Vec::new());
    };
    if spec.measures.is_empty() {
        return Ok(Vec::new());
    }
    let design = redraw(spec, &plan.inputs)
        .map_err(|(field, m)| PipelineError::Plan(format!("plan.json: {field}: {m}")))?;
    let mut reader = MeasureReader::new(tables_dir);
    let (mut indices, mut outputs) = (Vec::new(), Vec::new());
    let claims = crate::report::comparison::shipped_claims()?;
    for m in &spec.measures {
        let (values, notes) = measure_points(&mut reader, m, &design)?;
        let claim = (m.claim.as_ref()).and_then(|id| claims.claim.iter().find(|c| &c.id == id));
        for (j, (value, note)) in values.iter().zip(notes).enumerate() {
            let value = value.is_finite().then_some(*value);
            outputs.push(DesignOutputRow {
                measure: m.name.clone(),
                design_point: j as i64,
                value,
                inputs_json: inputs_json(&design, j),
                claim_id: claim.map(|c| c.id.clone()),
                reproduced: claim
                    .zip(value)
                    .map(|(c, v)| crate::report::comparison::judge(c, v).0),
                note,
            });
        }
        indices.extend(sensitivity_rows(&m.name, &design, &values));
    }
    let ctx = folder.file_context(ParameterBlock::none());
    let mut written = Vec::new();
    let path = tables_dir.join(format!("{}.parquet", SensitivityRow::NAME));
    table::write_table_to_with(&path, &indices, &ctx)?;
    written.push(path);
    let path = tables_dir.join(format!("{}.parquet", DesignOutputRow::NAME));
    table::write_table_to_with(&path, &outputs, &ctx)?;
    written.push(path);
    Ok(written)
}

/// The measure at every design point (NaN where the point gives none), with how each was
/// measured or why it is missing.
fn measure_points(
    reader: &mut MeasureReader,
    m: &NamedMeasure,
    design: &Design,
) -> Result<(Vec<f64>, Vec<String>), PipelineError> {
    let (mut values, mut notes) = by_point(reader, m.measure(), design)?;
    if let Some(reference) = &m.reference {
        let (below, texts) = by_point(reader, reference, design)?;
        for j in 0..design.len() {
            if values[j].is_finite() {
                values[j] = if below[j].is_finite() && below[j] != 0.0 {
                    values[j] / below[j]
                } else {
                    f64::NAN
                };
                notes[j] = format!("{}; divided by the reference: {}", notes[j], texts[j]);
            }
        }
    }
    Ok((values, notes))
}

/// One measure at every design point (NaN where none), with how each was measured.
fn by_point(
    reader: &mut MeasureReader,
    measure: &crate::table::measure::Measure,
    design: &Design,
) -> Result<(Vec<f64>, Vec<String>), PipelineError> {
    let n = design.len();
    let mut values = vec![f64::NAN; n];
    let mut notes = vec![String::new(); n];
    match reader.measure_by(measure, DESIGN_KEY)? {
        Err(why) => notes.iter_mut().for_each(|note| note.clone_from(&why)),
        Ok(points) => {
            let by_point: BTreeMap<usize, _> = (points.into_iter())
                .filter(|(key, _)| *key >= 0.0 && key.fract() == 0.0)
                .map(|(key, measured)| (key as usize, measured))
                .collect();
            for j in 0..n {
                match by_point.get(&j) {
                    Some(measured) => {
                        values[j] = measured.value;
                        notes[j].clone_from(&measured.text);
                    }
                    None => notes[j] = "no ok run of this point gives a value".into(),
                }
            }
        }
    }
    Ok((values, notes))
}

/// `{"input": value, ...}` of design point `j`.
fn inputs_json(design: &Design, j: usize) -> String {
    let map: serde_json::Map<String, serde_json::Value> = (design.inputs.iter().enumerate())
        .map(|(i, input)| (input.key.clone(), serde_json::json!(design.value(j, i))))
        .collect();
    serde_json::Value::Object(map).to_string()
}

/// A row with every index null.
fn empty_row(measure: &str, input: &str, design: &Design, note: String) -> SensitivityRow {
    SensitivityRow {
        measure: measure.into(),
        input: input.into(),
        method: design.method.name().into(),
        mu: None,
        mu_star: None,
        mu_star_low: None,
        mu_star_high: None,
        sigma: None,
        s1: None,
        s1_low: None,
        s1_high: None,
        st: None,
        st_low: None,
        st_high: None,
        used: 0,
        note,
    }
}

/// The rows of one measure: one per input.
fn sensitivity_rows(measure: &str, design: &Design, values: &[f64]) -> Vec<SensitivityRow> {
    let rows = |note: &str| -> Vec<SensitivityRow> {
        (design.inputs.iter())
            .map(|i| empty_row(measure, &i.key, design, note.to_string()))
            .collect()
    };
    match &design.structure {
        Structure::Points => {
            rows("a Latin hypercube has no estimator here: its outputs are in design_outputs")
        }
        Structure::Morris(m) => {
            match sensitivity::morris_indices(m, values, BOOTSTRAP_RESAMPLES, design.seed) {
                Err(e) => rows(&e.to_string()),
                Ok(indices) => (design.inputs.iter().zip(indices))
                    .map(|(i, x)| {
                        let row = empty_row(measure, &i.key, design, String::new());
                        morris_row(row, &x, m.delta / PROBABILITY_STEP)
                    })
                    .collect(),
            }
        }
        Structure::Sobol(s) => {
            match sensitivity::sobol_indices(s, values, BOOTSTRAP_RESAMPLES, design.seed) {
                Err(e) => rows(&e.to_string()),
                Ok(indices) => (design.inputs.iter().zip(indices))
                    .map(|(i, x)| {
                        sobol_row(empty_row(measure, &i.key, design, String::new()), &x, s.n)
                    })
                    .collect(),
            }
        }
    }
}

/// The probability a Morris step moves its input by (`sensitivity::level_to_probability`: the
/// grid step `Delta = p / (2 (p - 1))` spans `p / 2` levels, half the strata).
const PROBABILITY_STEP: f64 = 0.5;

/// A Morris row, its effects turned from per unit of the grid coordinate `u` (the estimator's)
/// to per unit of probability: a step moves `u` by `Delta` and the probability by 0.5, so
/// `dy / dp = (dy / du) du_per_dp` with `du_per_dp = Delta / 0.5`.
fn morris_row(row: SensitivityRow, x: &MorrisIndex, du_per_dp: f64) -> SensitivityRow {
    let per_probability = |e: f64| e * du_per_dp;
    SensitivityRow {
        mu: Some(per_probability(x.mu)),
        mu_star: Some(per_probability(x.mu_star)),
        mu_star_low: Some(per_probability(x.mu_star_low)),
        mu_star_high: Some(per_probability(x.mu_star_high)),
        sigma: Some(per_probability(x.sigma)),
        used: x.used as i64,
        ..row
    }
}

fn sobol_row(row: SensitivityRow, x: &SobolIndex, n: usize) -> SensitivityRow {
    SensitivityRow {
        s1: Some(x.s1),
        s1_low: Some(x.s1_low),
        s1_high: Some(x.s1_high),
        st: Some(x.st),
        st_low: Some(x.st_low),
        st_high: Some(x.st_high),
        used: n as i64,
        ..row
    }
}
