//! The paper, claim by claim (issue 11 part 7): each claim of a claims file
//! ([`super::claims`], the shipped one is `data/paper/claims.toml`) measured on a run folder's
//! tables and judged with its pre-registered rule, as rows of table `paper_comparison` and a
//! section of `index.html`.
//!
//! A measure is `crate::table::measure`'s (the same syntax measures a sensitivity study). With
//! a reference the wvbi value is measure / reference. A claim whose table, run parameter, swept
//! value or rows are absent from the folder is `not_evaluable`, with the
//! reason (rows absent from a table the folder has: `not_reproduced` when the claim says
//! `absent = "not_reproduced"`); nothing is ever adjusted to make a claim pass.

use std::collections::BTreeMap;
use std::path::Path;

use super::claims::{Absent, Accept, Claim, ClaimsFile, LADDER_KEY, LadderRung, ModelSpec};
use crate::config::{ConfigError, SourceFile};
use crate::table::measure::{Measure, MeasureReader, num};
use crate::table::{self, PaperComparisonRow, ReplicationLadderRow, TableError};

/// The shipped claims file, embedded (the report works anywhere).
pub const SHIPPED_CLAIMS: &str = include_str!("../../data/paper/claims.toml");
/// Its path in the repository (for error locations).
pub const SHIPPED_CLAIMS_PATH: &str = "data/paper/claims.toml";

/// The shipped claims, validated.
pub fn shipped_claims() -> Result<ClaimsFile, ConfigError> {
    ClaimsFile::from_source(&SourceFile::from_text(SHIPPED_CLAIMS_PATH, SHIPPED_CLAIMS))
}

/// The acceptance rule as text.
pub fn tolerance_text(a: &Accept) -> String {
    match (a.relative, a.within, a.at_least) {
        (Some(r), _, _) => format!("relative {}", num(r)),
        (_, Some([lo, hi]), _) => format!("within [{}, {}]", num(lo), num(hi)),
        (_, _, Some(v)) => format!("at least {}", num(v)),
        _ => "none".into(),
    }
}

/// Whether `value` passes the claim's rule, with the comparison as text.
pub fn judge(claim: &Claim, value: f64) -> (bool, String) {
    let a = &claim.accept;
    if let (Some(r), Some(p)) = (a.relative, claim.paper_value) {
        if !value.is_finite() {
            return (
                false,
                format!(
                    "{} is not a finite ratio to the paper's {}",
                    num(value),
                    num(p)
                ),
            );
        }
        let dev = (value / p - 1.0).abs();
        let ok = dev <= r;
        return (
            ok,
            format!(
                "abs({} / {} - 1) = {} {} {}",
                num(value),
                num(p),
                num(dev),
                if ok { "<=" } else { ">" },
                num(r)
            ),
        );
    }
    if let Some([lo, hi]) = a.within {
        let ok = lo <= value && value <= hi;
        let verb = if ok { "is within" } else { "is outside" };
        return (
            ok,
            format!("{} {verb} [{}, {}]", num(value), num(lo), num(hi)),
        );
    }
    if let Some(v) = a.at_least {
        let ok = value >= v;
        return (
            ok,
            format!("{} {} {}", num(value), if ok { ">=" } else { "<" }, num(v)),
        );
    }
    (false, "no acceptance rule".into())
}

fn row(claim: &Claim, on: &On<'_>) -> PaperComparisonRow {
    PaperComparisonRow {
        model: on.model.to_string(),
        claim_id: claim.id.clone(),
        source: claim.source.clone(),
        statement: claim.statement.clone(),
        paper_value: claim.paper_value,
        wvbi_value: None,
        tolerance: tolerance_text(&claim.accept),
        status: "not_evaluable".into(),
        reproduced: None,
        measure_value: None,
        reference_value: None,
        n_values: 0,
        criterion: claim.criterion.as_ref().map(|_| on.criterion.to_string()),
        why: String::new(),
    }
}

/// What the claims are measured on: a model's name and criterion, and the runs of a ladder
/// rung (empty: every run).
pub struct On<'a> {
    pub model: &'a str,
    /// The criterion a claim naming `model` is judged on.
    pub criterion: &'a str,
    /// Run parameters every measure is narrowed to (`ladder_rung`).
    pub runs: BTreeMap<String, f64>,
}

impl<'a> On<'a> {
    /// Every run of a folder of `model`.
    pub fn model(model: &'a ModelSpec) -> On<'a> {
        On {
            model: &model.name,
            criterion: &model.criterion,
            runs: BTreeMap::new(),
        }
    }

    /// A measure of `claim` narrowed to these runs and judged on the claim's criterion.
    fn narrow(&self, claim: &Claim, m: &Measure) -> Measure {
        let mut m = claim.judged(m, self.criterion);
        m.runs.extend(self.runs.clone());
        m
    }
}

/// Every claim of `claims` measured on the tables of run folder `dir` (`dir/tables`), in the
/// file's order. A table that exists but cannot be read is an error; a missing one makes its
/// claims not evaluable.
pub fn evaluate(
    dir: &Path,
    claims: &ClaimsFile,
    on: &On<'_>,
) -> Result<Vec<PaperComparisonRow>, TableError> {
    let mut folder = MeasureReader::new(&dir.join("tables"));
    let mut out = Vec::new();
    for claim in &claims.claim {
        let mut r = row(claim, on);
        let measure = folder.measure(&on.narrow(claim, &claim.measure))?;
        let reference = match &claim.reference {
            Some(m) => Some(folder.measure(&on.narrow(claim, m))?),
            None => None,
        };
        let m = match measure {
            Ok(m) => m,
            Err(why) => {
                let present = table::table_path(dir, &claim.measure.table).is_file();
                if present && claim.absent == Absent::NotReproduced {
                    r.status = "not_reproduced".into();
                    r.reproduced = Some(false);
                    r.why = format!(
                        "no value: {why} (the claim's `absent` counts that as not reproduced)"
                    );
                } else {
                    r.why = format!("not evaluable: {why}");
                }
                out.push(r);
                continue;
            }
        };
        r.measure_value = m.value.is_finite().then_some(m.value);
        r.n_values = m.n_values as i64;
        let (value, mut why) = match reference {
            None => (m.value, m.text),
            Some(Err(e)) => {
                r.why = format!("not evaluable: reference: {e}");
                out.push(r);
                continue;
            }
            Some(Ok(reference)) => {
                r.reference_value = Some(reference.value);
                r.n_values += reference.n_values as i64;
                if reference.value == 0.0 {
                    r.why = format!("not evaluable: the reference is 0 ({})", reference.text);
                    out.push(r);
                    continue;
                }
                (
                    m.value / reference.value,
                    format!("{}; divided by the reference: {}", m.text, reference.text),
                )
            }
        };
        let (ok, comparison) = judge(claim, value);
        why.push_str(&format!("; {comparison}"));
        r.wvbi_value = value.is_finite().then_some(value);
        r.reproduced = Some(ok);
        r.status = if ok { "reproduced" } else { "not_reproduced" }.into();
        r.why = why;
        out.push(r);
    }
    Ok(out)
}

/// Every claim on every rung of a ladder (`rungs` in order, rung 0 the base model): the rung's
/// runs (`ladder_rung` = its axis value) judged on its criterion.
pub fn ladder(
    dir: &Path,
    claims: &ClaimsFile,
    rungs: &[LadderRung],
) -> Result<Vec<ReplicationLadderRow>, TableError> {
    let mut out = Vec::new();
    for (i, rung) in rungs.iter().enumerate() {
        let on = On {
            model: &rung.name,
            criterion: &rung.criterion,
            runs: [(LADDER_KEY.to_string(), rung.axis_value as f64)].into(),
        };
        for r in evaluate(dir, claims, &on)? {
            out.push(ReplicationLadderRow {
                rung_index: i as i64,
                rung: rung.name.clone(),
                setting: rung.setting.clone(),
                paper_setting: rung.paper_value.clone(),
                wvbi_setting: rung.wvbi_value.clone(),
                criterion: rung.criterion.clone(),
                ladder_rung: rung.axis_value,
                claim_id: r.claim_id,
                status: r.status,
                value: r.wvbi_value,
                reproduced: r.reproduced,
                why: r.why,
            });
        }
    }
    Ok(out)
}

/// Counts by status, for the report's notes: (reproduced, not reproduced, not evaluable).
pub fn counts(rows: &[PaperComparisonRow]) -> (usize, usize, usize) {
    let n = |s: &str| rows.iter().filter(|r| r.status == s).count();
    (n("reproduced"), n("not_reproduced"), n("not_evaluable"))
}

/// The provenance of the folder's tables (`wvbi.pipeline`, `wvbi.plan_sha256` of `runs`), for
/// the comparison's own file.
pub fn provenance(dir: &Path) -> BTreeMap<String, String> {
    let path = dir.join("tables").join("runs.parquet");
    table::read_table(&path)
        .map(|t| {
            t.metadata
                .into_iter()
                .filter(|(k, _)| k == "wvbi.pipeline" || k == "wvbi.plan_sha256")
                .collect()
        })
        .unwrap_or_default()
}

/// The index.html section: a table of the claims.
pub fn html_section(rows: &[PaperComparisonRow]) -> String {
    let esc = super::escape;
    let (yes, no, na) = counts(rows);
    let mut h = format!(
        "<h2 id=\"paper_comparison\">The paper, claim by claim</h2>\n<p>Each quantitative claim of the paper (<code>data/paper/claims.toml</code>, tolerances chosen before any comparison) measured on this folder's tables: {yes} reproduced, {no} not reproduced, {na} not evaluable here. Table <code>../tables/paper_comparison.parquet</code> has the measures.</p>\n<table>\n<tr><th>claim</th><th>paper</th><th>wvbi</th><th>tolerance</th><th>reproduced</th><th>why</th></tr>\n"
    );
    for r in rows {
        let value = |v: Option<f64>| v.map_or_else(|| "-".to_string(), num);
        let wvbi = match (r.wvbi_value, r.measure_value, r.reproduced) {
            (Some(v), _, _) => num(v),
            (None, None, Some(_)) => "above the sweep".into(),
            _ => "-".into(),
        };
        let verdict = match r.reproduced {
            Some(true) => "yes",
            Some(false) => "no",
            None => "not evaluable",
        };
        h.push_str(&format!(
            "<tr class=\"{}\"><td><b>{}</b> ({})<br>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{verdict}</td><td>{}</td></tr>\n",
            esc(&r.status),
            esc(&r.claim_id),
            esc(&r.source),
            esc(&r.statement),
            value(r.paper_value),
            esc(&wvbi),
            esc(&r.tolerance),
            esc(&r.why)
        ));
    }
    h.push_str("</table>\n");
    h
}
