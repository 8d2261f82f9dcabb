//! The paper, claim by claim (issue 11 part 7): each claim of a claims file
//! ([`super::claims`], the shipped one is `data/paper/claims.toml`) measured on a run folder's
//! tables and judged with its pre-registered rule, as rows of table `paper_comparison` and a
//! section of `index.html`.
//!
//! A measure: the ok runs (table `runs`, status `ok`) of a per-run table, narrowed by `runs`
//! (through `run_parameters`: `value_number` equal to the claim's within 1e-9 relative), the
//! rows whose `where` columns hold one of the `|`-separated values (numbers compared within
//! 1e-9 relative, text exactly), the measured column's values reduced by max, min or mean; a
//! null is left out, or with `nulls = "above"` counts as +infinity (a censored value above the
//! sweep). With a reference the wvbi value is measure / reference. A claim whose table, run
//! parameter, swept value or rows are absent from the folder is `not_evaluable`, with the
//! reason; nothing is ever adjusted to make a claim pass.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::claims::{Accept, Claim, ClaimsFile, Measure, Nulls, Reduce};
use crate::config::{ConfigError, SourceFile};
use crate::table::{self, Cell, PaperComparisonRow, RunParameterRow, RunRow, Table, TableError};

/// The shipped claims file, embedded (the report works anywhere).
pub const SHIPPED_CLAIMS: &str = include_str!("../../data/paper/claims.toml");
/// Its path in the repository (for error locations).
pub const SHIPPED_CLAIMS_PATH: &str = "data/paper/claims.toml";

/// The shipped claims, validated.
pub fn shipped_claims() -> Result<ClaimsFile, ConfigError> {
    ClaimsFile::from_source(&SourceFile::from_text(SHIPPED_CLAIMS_PATH, SHIPPED_CLAIMS))
}

/// A measure's value over the folder.
struct Measured {
    /// +infinity when every value is a censored null (`nulls = "above"`).
    value: f64,
    n_values: usize,
    text: String,
}

/// The run folder's tables, with the ok runs and the run parameters read once.
struct Folder {
    tables: PathBuf,
    ok_runs: Option<Result<BTreeSet<String>, String>>,
    parameters: Option<Result<Vec<RunParameterRow>, String>>,
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// A number as the comparison shows it: four decimals, trailing zeros dropped.
fn num(x: f64) -> String {
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

impl Folder {
    fn path(&self, name: &str) -> PathBuf {
        self.tables.join(format!("{name}.parquet"))
    }

    fn ok_runs(&mut self) -> Result<Result<&BTreeSet<String>, String>, TableError> {
        if self.ok_runs.is_none() {
            let path = self.path(RunRow::NAME);
            self.ok_runs = Some(if path.exists() {
                let rows: Vec<RunRow> = table::read_rows(&path)?;
                Ok(rows
                    .into_iter()
                    .filter(|r| r.status == "ok")
                    .map(|r| r.run_id)
                    .collect())
            } else {
                Err("table `runs` is absent in this folder".into())
            });
        }
        Ok(self
            .ok_runs
            .as_ref()
            .expect("set above")
            .as_ref()
            .map_err(Clone::clone))
    }

    fn parameters(&mut self) -> Result<Result<&[RunParameterRow], String>, TableError> {
        if self.parameters.is_none() {
            let path = self.path(RunParameterRow::NAME);
            self.parameters = Some(if path.exists() {
                Ok(table::read_rows(&path)?)
            } else {
                Err("table `run_parameters` is absent in this folder".into())
            });
        }
        Ok(self
            .parameters
            .as_ref()
            .expect("set above")
            .as_ref()
            .map(Vec::as_slice)
            .map_err(Clone::clone))
    }

    /// The ok runs the measure's `runs` select, with a description.
    fn runs(
        &mut self,
        m: &Measure,
    ) -> Result<Result<(BTreeSet<String>, String), String>, TableError> {
        let mut ids = match self.ok_runs()? {
            Ok(ids) => ids.clone(),
            Err(e) => return Ok(Err(e)),
        };
        let mut said = Vec::new();
        if !m.runs.is_empty() {
            let params = match self.parameters()? {
                Ok(p) => p,
                Err(e) => return Ok(Err(e)),
            };
            for (name, want) in &m.runs {
                let values: Vec<(&str, f64)> = params
                    .iter()
                    .filter(|p| &p.parameter == name)
                    .filter_map(|p| p.value_number.map(|v| (p.run_id.as_str(), v)))
                    .collect();
                if values.is_empty() {
                    return Ok(Err(format!("no run has the numeric parameter `{name}`")));
                }
                let at: BTreeSet<String> = values
                    .iter()
                    .filter(|(_, v)| close(*v, *want))
                    .map(|(id, _)| id.to_string())
                    .collect();
                if at.is_empty() {
                    let mut swept: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
                    swept.sort_by(f64::total_cmp);
                    swept.dedup();
                    let shown: Vec<String> = swept.iter().take(12).map(|v| num(*v)).collect();
                    return Ok(Err(format!(
                        "`{name}` = {} is not swept in this folder (swept: {}{})",
                        num(*want),
                        shown.join(", "),
                        if swept.len() > 12 { ", ..." } else { "" }
                    )));
                }
                ids.retain(|id| at.contains(id));
                said.push(format!("{name} = {}", num(*want)));
            }
        }
        if ids.is_empty() {
            let what = if said.is_empty() {
                String::new()
            } else {
                format!(" with {}", said.join(", "))
            };
            return Ok(Err(format!("no ok run{what}")));
        }
        let text = if said.is_empty() {
            format!("{} ok runs", ids.len())
        } else {
            format!("{} ok runs with {}", ids.len(), said.join(", "))
        };
        Ok(Ok((ids, text)))
    }

    fn measure(&mut self, m: &Measure) -> Result<Result<Measured, String>, TableError> {
        let path = self.path(&m.table);
        if !path.exists() {
            return Ok(Err(format!("table `{}` is absent in this folder", m.table)));
        }
        let per_run = table::all_tables()
            .iter()
            .any(|(name, cols)| *name == m.table && cols.iter().any(|c| c.name == "run_id"));
        let runs = if per_run {
            match self.runs(m)? {
                Ok(r) => Some(r),
                Err(e) => return Ok(Err(e)),
            }
        } else {
            None
        };
        let filters: Vec<(&String, Vec<&str>)> = m
            .filter
            .iter()
            .map(|(k, v)| (k, v.split('|').map(str::trim).collect()))
            .collect();
        let mut names: Vec<&str> = vec![m.column.as_str()];
        names.extend(filters.iter().map(|(k, _)| k.as_str()));
        if per_run {
            names.push("run_id");
        }
        let columns = table::read_columns(&path, &names)?;
        let rows = columns.first().map_or(0, Vec::len);
        // Column k of row i.
        let cell = |k: usize, i: usize| &columns[k][i];
        let mut values = Vec::new();
        let mut skipped = 0;
        for i in 0..rows {
            if let Some((ids, _)) = &runs
                && !matches!(cell(names.len() - 1, i), Cell::Text(id) if ids.contains(id))
            {
                continue;
            }
            let keep = filters
                .iter()
                .enumerate()
                .all(|(k, (_, alts))| matches_any(cell(k + 1, i), alts));
            if !keep {
                continue;
            }
            match (cell(0, i), m.nulls) {
                (Cell::Number(x), _) => values.push(*x),
                (Cell::Null, Nulls::Above) => values.push(f64::INFINITY),
                _ => skipped += 1,
            }
        }
        let selection = {
            let mut parts: Vec<String> =
                m.filter.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            if let Some((_, text)) = &runs {
                parts.push(text.clone());
            }
            parts.join(", ")
        };
        if values.is_empty() {
            return Ok(Err(if skipped > 0 {
                format!(
                    "every selected value of `{}.{}` is null ({skipped} rows; {selection})",
                    m.table, m.column
                )
            } else {
                format!("no row of `{}` matches {selection}", m.table)
            }));
        }
        let value = match m.reduce {
            Reduce::Max => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Reduce::Min => values.iter().copied().fold(f64::INFINITY, f64::min),
            Reduce::Mean => values.iter().sum::<f64>() / values.len() as f64,
        };
        let reduce = match m.reduce {
            Reduce::Max => "max",
            Reduce::Min => "min",
            Reduce::Mean => "mean",
        };
        let censored = values.iter().filter(|v| v.is_infinite()).count();
        let mut text = format!(
            "{reduce} of {}.{} over {} rows ({selection}) = {}",
            m.table,
            m.column,
            values.len(),
            num(value)
        );
        if censored > 0 {
            text.push_str(&format!(" ({censored} nulls counted as above the sweep)"));
        }
        if skipped > 0 {
            text.push_str(&format!(" ({skipped} nulls left out)"));
        }
        Ok(Ok(Measured {
            value,
            n_values: values.len(),
            text,
        }))
    }
}

fn matches_any(cell: &Cell, alternatives: &[&str]) -> bool {
    alternatives.iter().any(|a| match cell {
        Cell::Text(t) => t == a,
        Cell::Number(x) => a.parse::<f64>().is_ok_and(|v| close(*x, v)),
        Cell::Bool(b) => a.parse::<bool>().is_ok_and(|v| v == *b),
        Cell::Null => false,
    })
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

/// Whether `value` passes the rule, with the comparison as text.
fn judge(claim: &Claim, value: f64) -> (bool, String) {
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

fn row(claim: &Claim) -> PaperComparisonRow {
    PaperComparisonRow {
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
        why: String::new(),
    }
}

/// Every claim of `claims` measured on the tables of run folder `dir` (`dir/tables`), in the
/// file's order. A table that exists but cannot be read is an error; a missing one makes its
/// claims not evaluable.
pub fn evaluate(dir: &Path, claims: &ClaimsFile) -> Result<Vec<PaperComparisonRow>, TableError> {
    let mut folder = Folder {
        tables: dir.join("tables"),
        ok_runs: None,
        parameters: None,
    };
    let mut out = Vec::new();
    for claim in &claims.claim {
        let mut r = row(claim);
        let measure = folder.measure(&claim.measure)?;
        let reference = match &claim.reference {
            Some(m) => Some(folder.measure(m)?),
            None => None,
        };
        let m = match measure {
            Ok(m) => m,
            Err(why) => {
                r.why = format!("not evaluable: {why}");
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
