//! The paper's claims (`data/paper/claims.toml`, issue 11 part 7): read and validated against
//! the sweep tables' schemas, so that a claim naming an unknown table or column is an error
//! naming the claim's field, the value and what exists. Pure: the caller reads the file.
//!
//! The evaluator (each measure over a run folder's tables, the `paper_comparison` table and its
//! index.html section) is `report/comparison.rs`. The file's tolerances are pre-registered (see
//! its header).

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, SourceFile};
pub use crate::table::measure::{Measure, Nulls, Reduce};
use crate::table::measure::{Tables, check_measure};
use crate::table::{self, Table};

/// The file: `[[claim]]` entries.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClaimsFile {
    pub claim: Vec<Claim>,
}

/// One quantitative statement of the paper.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    pub id: String,
    /// The figure or table of the paper.
    pub source: String,
    /// The paper's words.
    pub statement: String,
    /// The paper's number (absent for a qualitative claim).
    pub paper_value: Option<f64>,
    pub measure: Measure,
    /// When present, the wvbi value is measure / reference.
    pub reference: Option<Measure>,
    pub accept: Accept,
    /// What a measure that finds no row in a table the folder has means.
    #[serde(default)]
    pub absent: Absent,
    /// The overturning criterion the claim is judged on, for a measure of a table with a
    /// `criterion` column (`critical_wind`, `fragility`, ...): `raw` (eq. 15, the max |LTR|),
    /// `stated` (`[analysis.safety]`) or `model` (the folder's model's, [`ModelSpec`]).
    pub criterion: Option<String>,
}

impl Claim {
    /// `m` (the claim's measure or reference) judged on the claim's criterion, `model` resolved
    /// to `model_criterion`: a `criterion` filter on the table's rows.
    pub fn judged(&self, m: &Measure, model_criterion: &str) -> Measure {
        let mut m = m.clone();
        if let Some(c) = &self.criterion {
            let c = if c == "model" { model_criterion } else { c };
            m.filter.insert("criterion".into(), c.to_string());
        }
        m
    }
}

/// The criteria a claim may name.
pub const CRITERIA: [&str; 3] = ["raw", "stated", "model"];

/// The model a folder's runs were simulated with, as its pipeline states it (`[model]`): a
/// name for the comparison's rows and the overturning criterion its claims are judged on.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// `paper` (the paper's model as it describes it), `engineering` (wvbi's), ...
    pub name: String,
    /// `raw` (the paper's eq. 15: the LTR of the unfiltered tyre loads, whole path) or `stated`
    /// (`[analysis.safety]`).
    #[serde(default = "default_criterion")]
    pub criterion: String,
    /// One line on what it is.
    #[serde(default)]
    pub description: String,
}

fn default_criterion() -> String {
    "stated".into()
}

impl Default for ModelSpec {
    /// A pipeline that states no model: wvbi's defaults, judged on the stated criterion.
    fn default() -> Self {
        ModelSpec {
            name: "wvbi".into(),
            criterion: default_criterion(),
            description: String::new(),
        }
    }
}

impl ModelSpec {
    /// The field (under `model`) and what is wrong.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.name.trim().is_empty() {
            return Err(("model.name".into(), "expected a non-empty name".into()));
        }
        if !["raw", "stated"].contains(&self.criterion.as_str()) {
            return Err((
                "model.criterion".into(),
                format!("`{}`: expected `raw` or `stated`", self.criterion),
            ));
        }
        Ok(())
    }
}

/// The sweep axis of a replication ladder: its value is the rung's run configuration.
pub const LADDER_KEY: &str = "ladder_rung";

/// One rung of a replication ladder (`[ladder]`, `pipeline::spec::ladder`): the model with every
/// difference up to this one switched from the paper's to wvbi's.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct LadderRung {
    /// The difference's name (rung 0: the base model's name).
    pub name: String,
    /// The setting it switches (a sweep key, or `criterion`; rung 0: empty).
    pub setting: String,
    /// Its value in the paper's model and in wvbi's, as text.
    pub paper_value: String,
    pub wvbi_value: String,
    /// The criterion the claims are judged on at this rung.
    pub criterion: String,
    /// The `ladder_rung` value whose runs this rung's claims are measured on.
    pub axis_value: i64,
    /// Where the paper's value comes from (its line numbers), and wvbi's.
    pub source: String,
}

/// What a claim whose measure finds no row (its table present) is.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Absent {
    /// Not evaluable on this folder (the default: another sweep may have the rows).
    #[default]
    NotEvaluable,
    /// Not reproduced: the rows are the model's answer (a target mode no computed mode pairs
    /// with is a mode the model does not have).
    NotReproduced,
}

/// The acceptance rule: exactly one field.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Accept {
    /// |wvbi / paper - 1| <= relative.
    pub relative: Option<f64>,
    /// lo <= wvbi <= hi.
    pub within: Option<[f64; 2]>,
    /// wvbi >= at_least.
    pub at_least: Option<f64>,
}

impl ClaimsFile {
    /// Reads and validates a claims file: unique ids, tables and columns that exist (the
    /// measured column numeric, filter values of the column's type), one acceptance rule with
    /// sane bounds, a paper value where the rule needs one.
    pub fn from_source(source: &SourceFile) -> Result<ClaimsFile, ConfigError> {
        let file: ClaimsFile = source.parse()?;
        // Every table but the comparison itself (written from these claims).
        let tables: Tables = table::all_tables()
            .into_iter()
            .filter(|(name, _)| *name != table::PaperComparisonRow::NAME)
            .collect();
        for (i, claim) in file.claim.iter().enumerate() {
            let at = |field: &str| format!("claim[{i}].{field}");
            if file.claim[..i].iter().any(|c| c.id == claim.id) {
                return Err(source.error_at(
                    at("id"),
                    format!("`{}` is used twice: expected unique claim ids", claim.id),
                ));
            }
            check_measure(source, &tables, &at("measure"), &claim.measure)?;
            if claim.reference.is_some() && claim.measure.nulls == Nulls::Above {
                return Err(source.error_at(
                    at("measure.nulls"),
                    "`above` with a reference: a ratio of a censored value has no number",
                ));
            }
            if let Some(r) = &claim.reference {
                check_measure(source, &tables, &at("reference"), r)?;
            }
            check_accept(source, &at("accept"), claim)?;
            if let Some(c) = &claim.criterion {
                check_criterion(source, &tables, &at("criterion"), c, claim)?;
            }
        }
        Ok(file)
    }
}

/// A claim's criterion: a known one, and a measure (and reference) that can be judged on it.
fn check_criterion(
    source: &SourceFile,
    tables: &Tables,
    at: &str,
    criterion: &str,
    claim: &Claim,
) -> Result<(), ConfigError> {
    if !CRITERIA.contains(&criterion) {
        return Err(source.error_at(
            at,
            format!(
                "`{criterion}`: expected one of {} (the folder's criteria, or its model's)",
                CRITERIA.join(", ")
            ),
        ));
    }
    for m in std::iter::once(&claim.measure).chain(&claim.reference) {
        let has = tables
            .iter()
            .any(|(name, cols)| *name == m.table && cols.iter().any(|c| c.name == "criterion"));
        if !has {
            return Err(source.error_at(
                at,
                format!(
                    "`{criterion}`: table `{}` has no `criterion` column, so its rows cannot be judged on a criterion",
                    m.table
                ),
            ));
        }
        if m.filter.contains_key("criterion") {
            return Err(source.error_at(
                at,
                format!(
                    "`{criterion}` and a `where.criterion` filter on `{}`: give one",
                    m.table
                ),
            ));
        }
    }
    Ok(())
}

fn check_accept(source: &SourceFile, at: &str, claim: &Claim) -> Result<(), ConfigError> {
    let a = &claim.accept;
    let given = [
        a.relative.is_some(),
        a.within.is_some(),
        a.at_least.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(source.error_at(
            at,
            "expected exactly one of `relative`, `within` and `at_least`",
        ));
    }
    if let Some(r) = a.relative {
        if !(r.is_finite() && r > 0.0) {
            return Err(source.error_at(
                format!("{at}.relative"),
                format!("value {r}: expected a positive relative tolerance"),
            ));
        }
        if !claim.paper_value.is_some_and(|p| p.is_finite() && p != 0.0) {
            return Err(source.error_at(
                format!("{at}.relative"),
                "a relative tolerance needs a finite, non-zero `paper_value`",
            ));
        }
    }
    if let Some([lo, hi]) = a.within
        && !(lo.is_finite() && hi.is_finite() && lo <= hi)
    {
        return Err(source.error_at(
            format!("{at}.within"),
            format!("[{lo}, {hi}]: expected finite bounds, the lower first"),
        ));
    }
    if let Some(v) = a.at_least
        && !v.is_finite()
    {
        return Err(source.error_at(
            format!("{at}.at_least"),
            format!("value {v}: expected a finite bound"),
        ));
    }
    Ok(())
}
