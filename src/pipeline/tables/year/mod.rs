//! The operator's year at aggregate (issue 29; the integrals in `crate::climate`): the study's
//! fragility curves (table `fragility`, the stated criterion at the first threshold; without a
//! finite fit the observed fractions of `overturning_probability`, held conservatively), the
//! restriction lines of `wind_restrictions` when the study has a wind management plan, the
//! climate and the traffic of `[year]` -> tables `annual_risk` and `annual_hours`.
//!
//! Each class, lane and direction of the traffic meets each climate sector: the sector's wind is
//! carried to a simulated configuration by the skew rule (`spec::year::SkewRule`); the bands of
//! the restriction lines are the anemometer thresholds converted to U_b (the plan's anemometer);
//! in a band a speed limit S makes a class drive at min(v, S), a closure diverts it. The 95 %
//! intervals come from `interval_draws` joint draws of every fragility fit's (ln theta, beta)
//! and every sector's (A, k) from their standard errors (seeded: stream `year-draw-<d>` of the
//! pipeline seed), each draw computing every row, so totals and parts stay consistent.
//!
//! Files: [`curves`] (the study's curves by configuration and speed, and the skew rule),
//! [`bands`] (the restriction lines as bands of U_b), [`compute`] (the year for one
//! realisation of the fits' and the climate's parameters), [`rows`] (the tables, their
//! intervals, the files).

mod bands;
mod compute;
mod curves;
mod rows;

pub use compute::YearSources;
pub use rows::{write_year, year_rows};
