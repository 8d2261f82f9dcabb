//! The paper's claims, measured: `paper_comparison` (each claim on the folder's model) and
//! `replication_ladder` (each claim on every rung from the paper's model to wvbi's). Column
//! documentation lives in `schemas/tables/<name>.md`.

use super::table;

table! {
    /// `paper_comparison`: the paper's quantitative claims (`data/paper/claims.toml`), each
    /// measured on the sweep's tables and judged with its pre-registered tolerance.
    PaperComparisonRow, "paper_comparison", parameters: false, {
        /// The model the claim was measured on (the pipeline's `[model] name`; `wvbi` when it states none).
        model: String,
        /// The claim's id.
        claim_id: String,
        /// The paper's figure or table.
        source: String,
        /// The paper's words.
        statement: String,
        /// The paper's number (null for a qualitative claim).
        paper_value: Option<f64>,
        /// wvbi's value: the measure, or measure / reference (null when not evaluable, or when every selected value is a censored null counted as above the sweep).
        wvbi_value: Option<f64>,
        /// The acceptance rule: `relative r` (abs(wvbi / paper - 1) <= r), `within [lo, hi]` or `at least v`.
        tolerance: String,
        /// `reproduced`, `not_reproduced` or `not_evaluable`.
        status: String,
        /// Whether the claim is reproduced (null when not evaluable).
        reproduced: Option<bool>,
        /// The measure alone (before the division by the reference; null when not evaluable or censored above the sweep).
        measure_value: Option<f64>,
        /// The reference, when the claim has one.
        reference_value: Option<f64>,
        /// Table values the measure reduced.
        n_values: i64,
        /// The overturning criterion the claim was judged on (`raw`, `stated`; null when the claim names none).
        criterion: Option<String>,
        /// What was compared (tables, selections, reductions), or why the claim is not evaluable.
        why: String,
    }
}

table! {
    /// `replication_ladder`: every claim on every rung of the ladder from the paper's model to
    /// wvbi's, one modelling difference switched per rung (`[ladder]`).
    ReplicationLadderRow, "replication_ladder", parameters: false, {
        /// The rung's position: 0 is the paper's model, each next switches one more difference.
        rung_index: i64,
        /// The rung: the difference it switches (rung 0: the base model's name).
        rung: String,
        /// The setting it switches: a sweep key, or `criterion` (empty at rung 0).
        setting: String,
        /// The setting's value in the paper's model, as text.
        paper_setting: String,
        /// Its value in wvbi's model, as text.
        wvbi_setting: String,
        /// The criterion the claims are judged on at this rung (`raw`, `stated`).
        criterion: String,
        /// The `ladder_rung` value of the runs measured.
        ladder_rung: i64,
        /// The claim's id.
        claim_id: String,
        /// `reproduced`, `not_reproduced` or `not_evaluable`.
        status: String,
        /// wvbi's value at this rung (as `paper_comparison.wvbi_value`).
        value: Option<f64>,
        /// Whether the claim is reproduced at this rung (null when not evaluable).
        reproduced: Option<bool>,
        /// What was compared, or why the claim is not evaluable.
        why: String,
    }
}
