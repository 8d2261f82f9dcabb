//! The operator's year's tables (issue 29): `annual_risk` and `annual_hours`. Column
//! documentation lives in `schemas/tables/<name>.md`.

use super::table;

table! {
    /// `annual_risk`: per vehicle class, lane, direction and wind band of the restriction lines
    /// (the winds below the first line, each line, and the whole year), the hours a year the band
    /// lasts, the crossings made or diverted in it, and the expected overturnings a year with and
    /// without the restriction, with 95 % intervals from the fragility and climate fits.
    AnnualRiskRow, "annual_risk", parameters: false, {
        /// The restriction group (a `groups` name, or the class label without a plan).
        group: String,
        /// The vehicle class.
        vehicle_class: String,
        /// The lane.
        lane: String,
        /// The direction of travel.
        direction: String,
        /// `below_first_line`, `line` or `year`.
        band: String,
        /// The line of `wind_restrictions` (null for the other bands).
        line: Option<i64>,
        /// The line's text, or what the band is.
        text: String,
        /// The anemometer wind from which the band lasts, m/s (null: from calm).
        from_wind_mps: Option<f64>,
        /// The anemometer wind up to which it lasts, m/s (null: no upper end).
        to_wind_mps: Option<f64>,
        /// The basic wind speed U_b (10-minute mean) from which the band lasts, m/s.
        from_basic_wind_speed_mps: f64,
        /// The U_b up to which it lasts, m/s (null: no upper end).
        to_basic_wind_speed_mps: Option<f64>,
        /// The speed limit in force, km/h (null: none, or closed).
        max_speed_kmh: Option<f64>,
        /// Whether the class is kept off the bridge in the band.
        closed: bool,
        /// Hours a year the band lasts.
        hours_per_year: f64,
        /// The class's crossings a year in this lane and direction during the band (made or diverted).
        crossings_per_year: f64,
        /// Of those, the crossings diverted by a closure.
        crossings_diverted_per_year: f64,
        /// Expected overturnings a year in the band without any restriction.
        overturnings_unrestricted_per_year: f64,
        /// Lower end of its 95 % interval.
        overturnings_unrestricted_lower: f64,
        /// Upper end of its 95 % interval.
        overturnings_unrestricted_upper: f64,
        /// Expected overturnings a year in the band with the restriction in force.
        overturnings_restricted_per_year: f64,
        /// Lower end of its 95 % interval.
        overturnings_restricted_lower: f64,
        /// Upper end of its 95 % interval.
        overturnings_restricted_upper: f64,
        /// The share of the unrestricted expectation from winds above the highest simulated U_b (the fragility curve extrapolated).
        share_beyond_simulated: f64,
        /// The skew rule (`nearest_simulated` or `normal_component`).
        skew_rule: String,
        /// What a reader should know.
        note: Option<String>,
    }
}

table! {
    /// `annual_hours`: per restriction group and anemometer wind, the hours a year above that
    /// wind and the expected overturnings a year of the group's classes if the group were closed
    /// above it: the curve a threshold is chosen on.
    AnnualHoursRow, "annual_hours", parameters: false, {
        /// The restriction group.
        group: String,
        /// Its classes, comma-separated.
        classes: String,
        /// The threshold: the anemometer wind, m/s (the U_b when the study has no anemometer).
        wind_mps: f64,
        /// What `wind_mps` is (`gust_3s`, `mean_10min`, `peak_en1991`, or `basic_wind_speed` without an anemometer).
        statistic: String,
        /// The U_b of that reading, m/s.
        basic_wind_speed_mps: f64,
        /// Hours a year above the threshold.
        hours_above_per_year: f64,
        /// The group's crossings a year above the threshold (diverted if closed there).
        crossings_above_per_year: f64,
        /// The group's expected overturnings a year if it is closed above the threshold (unrestricted below).
        overturnings_if_closed_above_per_year: f64,
        /// Lower end of its 95 % interval.
        overturnings_lower: f64,
        /// Upper end of its 95 % interval.
        overturnings_upper: f64,
    }
}
