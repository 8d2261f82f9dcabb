//! Layer 5, the sweep tables: [`aggregate`] streams the per-run parts of every planned run
//! into `DIR/tables/` and derives the rest from them: [`critical`] (the critical wind curve),
//! [`probability`] (overturning probability and fragility over seeds), [`wind_management`]
//! (the plan's points and winds), [`restriction`] (the operator's lines), [`inputs`] (what
//! the results stand on), [`search`] (the root-searched critical winds) [`sensitivity`] (which of them moves each measure of a design) and [`year`] (the operator's
//! year: hours of restriction and expected overturnings a year).

pub mod aggregate;
pub mod critical;
pub mod inputs;
pub mod probability;
pub mod restriction;
pub mod search;
pub mod sensitivity;
pub mod wind_management;
pub mod year;
