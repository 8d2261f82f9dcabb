//! A measure: one number from a run folder's tables (the claims file's syntax, shared by the
//! paper comparison and the sensitivity analysis), validated against the tables' schemas and
//! evaluated over a folder's `tables/`.
//!
//! A measure: the ok runs (table `runs`, status `ok`) of a per-run table, narrowed by `runs`
//! (through `run_parameters`: `value_number` equal to the measure's within 1e-9 relative), the
//! rows whose `where` columns hold one of the `|`-separated values (numbers compared within
//! 1e-9 relative, text exactly), the measured column's values reduced by max, min or mean; a
//! null is left out, or with `nulls = "above"` counts as +infinity (a censored value above the
//! sweep). A table without `run_id` (an aggregate such as `critical_wind`) is measured over all
//! its rows, or with `runs` over the rows whose `group_json` holds those parameters (a
//! replication ladder's `ladder_rung`).
//!
//! [`MeasureReader::measure_by`] measures once per value of a run parameter (a design's
//! `design_point`): per-run tables by their runs' parameter, aggregate tables by the parameter's
//! value in their `group_json`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, SourceFile};
use crate::table::{self, Cell, ColumnDef, ColumnType, RunParameterRow, RunRow, Table, TableError};

/// A number from one sweep table.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Measure {
    pub table: String,
    /// A numeric column of the table.
    pub column: String,
    /// Row filters: column = value (alternatives separated by `|`; numbers for numeric columns).
    #[serde(default, rename = "where", skip_serializing_if = "BTreeMap::is_empty")]
    pub filter: BTreeMap<String, String>,
    /// Run parameters (through `run_parameters`): name = value.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub runs: BTreeMap<String, f64>,
    pub reduce: Reduce,
    /// What a null of the measured column means.
    #[serde(default)]
    pub nulls: Nulls,
}

/// What a null of the measured column means.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Nulls {
    /// Not a value: left out of the reduction.
    #[default]
    Skip,
    /// A censored value above the sweep (`critical_wind`: no crossing up to the top speed):
    /// counts as +infinity.
    Above,
}

/// How the selected values become one.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Reduce {
    Max,
    Min,
    Mean,
}

impl Reduce {
    /// The name as written.
    pub fn name(self) -> &'static str {
        match self {
            Reduce::Max => "max",
            Reduce::Min => "min",
            Reduce::Mean => "mean",
        }
    }

    /// The reduction of `values` (not empty).
    fn apply(self, values: &[f64]) -> f64 {
        match self {
            Reduce::Max => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Reduce::Min => values.iter().copied().fold(f64::INFINITY, f64::min),
            Reduce::Mean => values.iter().sum::<f64>() / values.len() as f64,
        }
    }
}

/// The tables a measure can name, with their columns.
pub type Tables = Vec<(&'static str, Vec<ColumnDef>)>;

/// Checks a measure against the tables' schemas: the table and columns exist, the measured
/// column is numeric, numeric filters are numbers, run parameters only on per-run tables. The
/// error is at `at` (`claim[3].measure`) in `source`.
pub fn check_measure(
    source: &SourceFile,
    tables: &Tables,
    at: &str,
    m: &Measure,
) -> Result<(), ConfigError> {
    let Some((_, columns)) = tables.iter().find(|(name, _)| *name == m.table) else {
        let names: Vec<&str> = tables.iter().map(|(n, _)| *n).collect();
        return Err(source.error_at(
            format!("{at}.table"),
            format!(
                "unknown table `{}`: expected one of {}",
                m.table,
                names.join(", ")
            ),
        ));
    };
    let column_type = |field: &str, name: &str| -> Result<ColumnType, ConfigError> {
        columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.ty)
            .ok_or_else(|| {
                let names: Vec<&str> = columns.iter().map(|c| c.name).collect();
                source.error_at(
                    field,
                    format!(
                        "table `{}` has no column `{name}`: expected one of {}",
                        m.table,
                        names.join(", ")
                    ),
                )
            })
    };
    let ty = column_type(&format!("{at}.column"), &m.column)?;
    if !matches!(ty, ColumnType::Float64 | ColumnType::Int64) {
        return Err(source.error_at(
            format!("{at}.column"),
            format!(
                "column `{}` of `{}` is {}: expected a numeric column",
                m.column,
                m.table,
                ty.name()
            ),
        ));
    }
    for (name, value) in &m.filter {
        let field = format!("{at}.where.{name}");
        let ty = column_type(&field, name)?;
        if matches!(ty, ColumnType::Float64 | ColumnType::Int64)
            && let Some(bad) = value.split('|').find(|v| v.trim().parse::<f64>().is_err())
        {
            return Err(source.error_at(
                field,
                format!("`{bad}` is not a number: column `{name}` is numeric"),
            ));
        }
    }
    if let Some(name) = m.runs.keys().next()
        && !columns
            .iter()
            .any(|c| c.name == "run_id" || c.name == "group_json")
    {
        return Err(source.error_at(
            format!("{at}.runs.{name}"),
            format!(
                "table `{}` has neither a `run_id` nor a `group_json` column: run parameters select the runs of a per-run table or the groups of an aggregate one",
                m.table
            ),
        ));
    }
    if let Some((name, v)) = m.runs.iter().find(|(_, v)| !v.is_finite()) {
        return Err(source.error_at(
            format!("{at}.runs.{name}"),
            format!("value {v}: expected a finite run parameter value"),
        ));
    }
    Ok(())
}

/// A measure's value over the folder.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// +infinity when every value is a censored null (`nulls = "above"`).
    pub value: f64,
    /// The values reduced.
    pub n_values: usize,
    /// How it was measured, for a reader.
    pub text: String,
}

/// The rows a measure selects: their values and the run (per-run tables) or `group_json`
/// (aggregate tables) of each.
struct Selection {
    values: Vec<f64>,
    owners: Vec<String>,
    skipped: usize,
    text: String,
    per_run: bool,
}

/// A run folder's tables, with the ok runs and the run parameters read once.
pub struct MeasureReader {
    tables: PathBuf,
    ok_runs: Option<Result<BTreeSet<String>, String>>,
    parameters: Option<Result<Vec<RunParameterRow>, String>>,
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// A number as a measure's text shows it: four decimals, trailing zeros dropped.
pub fn num(x: f64) -> String {
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

impl MeasureReader {
    /// The tables in `tables_dir` (a run folder's `tables/`).
    pub fn new(tables_dir: &Path) -> MeasureReader {
        MeasureReader {
            tables: tables_dir.to_path_buf(),
            ok_runs: None,
            parameters: None,
        }
    }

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

    /// The rows `m` selects (an `Err` inside: why the folder cannot give them).
    fn select(&mut self, m: &Measure) -> Result<Result<Selection, String>, TableError> {
        let path = self.path(&m.table);
        if !path.exists() {
            return Ok(Err(format!("table `{}` is absent in this folder", m.table)));
        }
        let columns_of = table::all_tables();
        let has = |column: &str| {
            columns_of
                .iter()
                .any(|(name, cols)| *name == m.table && cols.iter().any(|c| c.name == column))
        };
        let per_run = has("run_id");
        let owner_column = if per_run {
            Some("run_id")
        } else if has("group_json") {
            Some("group_json")
        } else {
            None
        };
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
        names.extend(owner_column);
        let columns = table::read_columns(&path, &names)?;
        let owner = |i: usize| match (owner_column, &columns[names.len() - 1][i]) {
            (Some(_), Cell::Text(t)) => Some(t.as_str()),
            _ => None,
        };
        let (mut values, mut owners, mut skipped) = (Vec::new(), Vec::new(), 0);
        // An aggregate table's rows by their group's parameters (a group without the parameter
        // is not selected).
        let in_group = |i: usize| {
            per_run
                || m.runs.iter().all(|(name, want)| {
                    owner(i)
                        .and_then(|g| group_value(g, name))
                        .is_some_and(|v| close(v, *want))
                })
        };
        for (i, measured) in columns[0].iter().enumerate() {
            if let Some((ids, _)) = &runs
                && !owner(i).is_some_and(|id| ids.contains(id))
            {
                continue;
            }
            if !in_group(i) {
                continue;
            }
            let keep = filters
                .iter()
                .enumerate()
                .all(|(k, (_, alts))| matches_any(&columns[k + 1][i], alts));
            if !keep {
                continue;
            }
            let value = match (measured, m.nulls) {
                (Cell::Number(x), _) => *x,
                (Cell::Null, Nulls::Above) => f64::INFINITY,
                _ => {
                    skipped += 1;
                    continue;
                }
            };
            values.push(value);
            owners.push(owner(i).unwrap_or_default().to_string());
        }
        let mut parts: Vec<String> = m.filter.iter().map(|(k, v)| format!("{k} = {v}")).collect();
        if let Some((_, text)) = &runs {
            parts.push(text.clone());
        } else {
            parts.extend(
                m.runs
                    .iter()
                    .map(|(k, v)| format!("groups with {k} = {}", num(*v))),
            );
        }
        Ok(Ok(Selection {
            values,
            owners,
            skipped,
            text: parts.join(", "),
            per_run,
        }))
    }

    /// `m` over the folder (an `Err` inside: why it is not evaluable here, with the reason).
    pub fn measure(&mut self, m: &Measure) -> Result<Result<Measured, String>, TableError> {
        let s = match self.select(m)? {
            Ok(s) => s,
            Err(e) => return Ok(Err(e)),
        };
        Ok(reduce(m, &s.values, s.skipped, &s.text))
    }

    /// `m` once per value of run parameter `by` (numeric), ascending; a value whose runs give
    /// no row is absent.
    pub fn measure_by(
        &mut self,
        m: &Measure,
        by: &str,
    ) -> Result<Result<Vec<(f64, Measured)>, String>, TableError> {
        let s = match self.select(m)? {
            Ok(s) => s,
            Err(e) => return Ok(Err(e)),
        };
        let key_of: BTreeMap<String, f64> = if s.per_run {
            let params = match self.parameters()? {
                Ok(p) => p,
                Err(e) => return Ok(Err(e)),
            };
            (params.iter())
                .filter(|p| p.parameter == by)
                .filter_map(|p| p.value_number.map(|v| (p.run_id.clone(), v)))
                .collect()
        } else {
            let mut keys = BTreeMap::new();
            for g in &s.owners {
                if let Some(v) = group_value(g, by) {
                    keys.insert(g.clone(), v);
                }
            }
            keys
        };
        let mut groups: BTreeMap<u64, (f64, Vec<f64>)> = BTreeMap::new();
        for (value, owner) in s.values.iter().zip(&s.owners) {
            let Some(&key) = key_of.get(owner) else {
                return Ok(Err(format!(
                    "a row of `{}` has no run parameter `{by}`",
                    m.table
                )));
            };
            let slot = groups.entry(key.to_bits()).or_insert((key, Vec::new()));
            slot.1.push(*value);
        }
        let mut out: Vec<(f64, Measured)> = Vec::with_capacity(groups.len());
        for (key, values) in groups.into_values() {
            let text = format!("{}, {by} = {}", s.text, num(key));
            if let Ok(measured) = reduce(m, &values, 0, &text) {
                out.push((key, measured));
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Ok(out))
    }
}

/// A parameter's numeric value in a `group_json` object of texts.
fn group_value(group_json: &str, by: &str) -> Option<f64> {
    let map: BTreeMap<String, String> = serde_json::from_str(group_json).ok()?;
    map.get(by)?.parse().ok()
}

/// The reduction of the selected values, with how it was measured.
fn reduce(
    m: &Measure,
    values: &[f64],
    skipped: usize,
    selection: &str,
) -> Result<Measured, String> {
    if values.is_empty() {
        return Err(if skipped > 0 {
            format!(
                "every selected value of `{}.{}` is null ({skipped} rows; {selection})",
                m.table, m.column
            )
        } else {
            format!("no row of `{}` matches {selection}", m.table)
        });
    }
    let value = m.reduce.apply(values);
    let censored = values.iter().filter(|v| v.is_infinite()).count();
    let mut text = format!(
        "{} of {}.{} over {} rows ({selection}) = {}",
        m.reduce.name(),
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
    Ok(Measured {
        value,
        n_values: values.len(),
        text,
    })
}

fn matches_any(cell: &Cell, alternatives: &[&str]) -> bool {
    alternatives.iter().any(|a| match cell {
        Cell::Text(t) => t == a,
        Cell::Number(x) => a.parse::<f64>().is_ok_and(|v| close(*x, v)),
        Cell::Bool(b) => a.parse::<bool>().is_ok_and(|v| v == *b),
        Cell::Null => false,
    })
}
