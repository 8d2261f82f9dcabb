//! The two tables from the nominal realisation and the draws, and their files.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::bands::{Band, Regime};
use super::compute::{Year, YearSources, build};
use crate::climate::{HOURS_PER_YEAR, interval_95};
use crate::pipeline::error::PipelineError;
use crate::table::{
    self, AnnualHoursRow, AnnualRiskRow, FragilityRow, OverturningProbabilityRow, Table,
    WindRestrictionRow,
};

/// The two tables' rows.
pub fn year_rows(
    src: &YearSources<'_>,
) -> Result<(Vec<AnnualRiskRow>, Vec<AnnualHoursRow>), PipelineError> {
    let failed = |message: String| PipelineError::Output {
        dir: src.tables_dir.to_path_buf(),
        message: format!("the operator's year: {message}"),
    };
    for name in [FragilityRow::NAME, OverturningProbabilityRow::NAME] {
        let path = src.tables_dir.join(format!("{name}.parquet"));
        if !path.exists() {
            return Err(failed(format!(
                "{} is missing: the year is computed from an aggregated study (`wvbi aggregate DIR`)",
                path.display()
            )));
        }
    }
    let threshold = src.plan.thresholds[0];
    let fragility: Vec<FragilityRow> = table::read_rows_where(
        &src.tables_dir.join("fragility.parquet"),
        |r: &FragilityRow| r.criterion == "stated" && r.threshold == threshold,
    )?;
    let probability: Vec<OverturningProbabilityRow> = table::read_rows_where(
        &src.tables_dir.join("overturning_probability.parquet"),
        |r: &OverturningProbabilityRow| r.criterion == "stated" && r.threshold == threshold,
    )?;
    let restrictions_path = src.tables_dir.join("wind_restrictions.parquet");
    let restrictions: Vec<WindRestrictionRow> = if restrictions_path.exists() {
        table::read_rows(&restrictions_path)?
    } else {
        Vec::new()
    };
    let year = build(src, &fragility, &probability, &restrictions).map_err(failed)?;
    let draws = src.year.interval_draws;
    let all: Vec<Vec<f64>> = (0..=draws)
        .into_par_iter()
        .map(|d| year.quantities(d))
        .collect();
    let interval = |i: usize| -> (f64, f64) {
        if draws == 0 {
            return (all[0][i], all[0][i]);
        }
        let mut v: Vec<f64> = all[1..].iter().map(|q| q[i]).collect();
        interval_95(&mut v)
    };
    Ok((
        risk_rows(&year, &all[0], &interval),
        hours_rows(&year, &all[0], &interval, src),
    ))
}

pub(super) fn risk_rows(
    year: &Year<'_>,
    nominal: &[f64],
    interval: &dyn Fn(usize) -> (f64, f64),
) -> Vec<AnnualRiskRow> {
    let highest = year.highest_basic_mps;
    let r0 = year.realisation(0);
    let mut rows = Vec::new();
    let mut i = 0;
    for e in &year.exposures {
        let share = |lo: f64, hi: f64| {
            let all = year.rates(&r0, e, lo, hi, Regime::Free).0;
            let beyond = year.rates(&r0, e, lo.max(highest), hi, Regime::Free).0;
            if all > 0.0 { beyond / all } else { 0.0 }
        };
        let row = |band: &Band, hours: f64, diverted: f64, i: usize| {
            let ((fl, fu), (hl, hu)) = (interval(i), interval(i + 1));
            AnnualRiskRow {
                group: e.group.clone(),
                vehicle_class: e.class.clone(),
                lane: e.lane.clone(),
                direction: e.direction.clone(),
                band: band.kind.to_string(),
                line: band.line,
                text: band.text.clone(),
                from_wind_mps: band.from_wind_mps,
                to_wind_mps: band.to_wind_mps,
                from_basic_wind_speed_mps: band.lo_mps,
                to_basic_wind_speed_mps: band.hi_mps.is_finite().then_some(band.hi_mps),
                max_speed_kmh: match band.regime {
                    Regime::Limit(v) => Some(v),
                    _ => None,
                },
                closed: band.regime == Regime::Closed,
                hours_per_year: hours,
                crossings_per_year: e.crossings_per_year * hours / HOURS_PER_YEAR,
                crossings_diverted_per_year: diverted,
                overturnings_unrestricted_per_year: nominal[i],
                overturnings_unrestricted_lower: fl,
                overturnings_unrestricted_upper: fu,
                overturnings_restricted_per_year: nominal[i + 1],
                overturnings_restricted_lower: hl,
                overturnings_restricted_upper: hu,
                share_beyond_simulated: share(band.lo_mps, band.hi_mps),
                skew_rule: year.plan.skew_rule.name().to_string(),
                note: e.note.clone(),
            }
        };
        let mut diverted_year = 0.0;
        for b in &e.bands {
            let hours = year.hours(b.lo_mps, b.hi_mps);
            let diverted = if b.regime == Regime::Closed {
                e.crossings_per_year * hours / HOURS_PER_YEAR
            } else {
                0.0
            };
            diverted_year += diverted;
            rows.push(row(b, hours, diverted, i));
            i += 2;
        }
        let whole = Band {
            kind: "year",
            line: None,
            text: "the whole year".into(),
            from_wind_mps: None,
            to_wind_mps: None,
            lo_mps: 0.0,
            hi_mps: f64::INFINITY,
            regime: Regime::Free,
        };
        let mut y = row(&whole, HOURS_PER_YEAR, diverted_year, i);
        y.closed = false;
        rows.push(y);
        i += 2;
    }
    rows
}

pub(super) fn hours_rows(
    year: &Year<'_>,
    nominal: &[f64],
    interval: &dyn Fn(usize) -> (f64, f64),
    src: &YearSources<'_>,
) -> Vec<AnnualHoursRow> {
    let statistic = match &src.plan.wind_management {
        Some(wm) => wm.statistic.name(),
        None => "basic_wind_speed".to_string(),
    };
    let mut i: usize = year.exposures.iter().map(|e| 2 * (e.bands.len() + 1)).sum();
    let mut rows = Vec::new();
    for (group, classes, thresholds) in &year.groups {
        let crossings: f64 = (year.exposures.iter())
            .filter(|e| classes.contains(&e.class))
            .map(|e| e.crossings_per_year)
            .sum();
        for &(wind, basic) in thresholds {
            let hours = year.climate.hours_above(basic);
            let (lo, hi) = interval(i);
            rows.push(AnnualHoursRow {
                group: group.clone(),
                classes: classes.join(", "),
                wind_mps: wind,
                statistic: statistic.clone(),
                basic_wind_speed_mps: basic,
                hours_above_per_year: hours,
                crossings_above_per_year: crossings * hours / HOURS_PER_YEAR,
                overturnings_if_closed_above_per_year: nominal[i],
                overturnings_lower: lo,
                overturnings_upper: hi,
            });
            i += 1;
        }
    }
    rows
}

/// Computes the year and writes `annual_risk` and `annual_hours` into `out_dir`.
pub fn write_year(
    src: &YearSources<'_>,
    out_dir: &Path,
    plan_sha256: &str,
) -> Result<Vec<PathBuf>, PipelineError> {
    let (risk, hours) = year_rows(src)?;
    let mut files = src
        .plan
        .file_context(plan_sha256, crate::table::ParameterBlock::none());
    let (c, t) = (&src.year.climate, &src.year.traffic);
    files.provenance.insert(
        crate::report::year::CLIMATE_STATUS_KEY.into(),
        format!("{} ({})", c.status, c.source),
    );
    files.provenance.insert(
        crate::report::year::TRAFFIC_STATUS_KEY.into(),
        format!("{} ({})", t.status, t.source),
    );
    let mut out = Vec::new();
    let path = out_dir.join(format!("{}.parquet", AnnualRiskRow::NAME));
    table::write_table_to_with(&path, &risk, &files)?;
    out.push(path);
    let path = out_dir.join(format!("{}.parquet", AnnualHoursRow::NAME));
    table::write_table_to_with(&path, &hours, &files)?;
    out.push(path);
    Ok(out)
}
