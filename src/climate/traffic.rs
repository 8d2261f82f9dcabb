//! A bridge's traffic as data (`[traffic]`): per vehicle class its annual average daily traffic,
//! its split over lanes and directions and its speeds, and the hourly profile of the day.

use serde::{Deserialize, Serialize};

use super::Problem;
use super::sectors::FREQUENCY_SUM_TOLERANCE;

/// A lane and direction's share of a class's traffic.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LaneShare {
    /// The lane (`simulation.lane`).
    pub lane: String,
    /// The direction of travel (`simulation.direction`).
    pub direction: String,
    /// The share of the class's crossings.
    pub share: f64,
}

/// A speed's share of a class's crossings.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpeedShare {
    /// The speed, km/h (one of the study's vehicle speeds).
    pub speed_kmh: f64,
    /// The share of the class's crossings at this speed.
    pub share: f64,
}

/// One vehicle class.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClassTraffic {
    /// The vehicle class label (a fleet file's `class`).
    pub class: String,
    /// Annual average daily traffic, crossings per day, both directions.
    pub aadt: f64,
    /// The split over lanes and directions (shares summing to 1).
    pub split: Vec<LaneShare>,
    /// The speeds driven without restriction (shares summing to 1).
    pub speeds: Vec<SpeedShare>,
}

/// `[traffic]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Traffic {
    /// `measured`, `representative` or `assumed`.
    pub status: String,
    /// Where the numbers come from.
    pub source: String,
    /// The share of a day's crossings in each of its 24 hours (sum 1).
    pub hourly_profile: Vec<f64>,
    /// The classes.
    pub classes: Vec<ClassTraffic>,
}

/// A file holding `[traffic]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrafficFile {
    /// The traffic.
    pub traffic: Traffic,
}

fn shares_sum_to_one(field: String, shares: impl Iterator<Item = f64>) -> Result<(), Problem> {
    let mut sum = 0.0;
    for (i, s) in shares.enumerate() {
        if !(s.is_finite() && (0.0..=1.0).contains(&s)) {
            return Err((
                format!("{field}[{i}]"),
                format!("{s}: expected a share in [0, 1]"),
            ));
        }
        sum += s;
    }
    if (sum - 1.0).abs() > FREQUENCY_SUM_TOLERANCE {
        return Err((
            field,
            format!(
                "the shares sum to {}: expected 1 (within {FREQUENCY_SUM_TOLERANCE})",
                super::sectors::shown_sum(sum)
            ),
        ));
    }
    Ok(())
}

impl Traffic {
    /// Checks the shares and counts (`field` is the table's path, `traffic`).
    pub fn validate(&self, field: &str) -> Result<(), Problem> {
        const STATUSES: [&str; 3] = ["measured", "representative", "assumed"];
        if !STATUSES.contains(&self.status.as_str()) {
            return Err((
                format!("{field}.status"),
                format!("\"{}\": expected one of {STATUSES:?}", self.status),
            ));
        }
        if self.hourly_profile.len() != 24 {
            return Err((
                format!("{field}.hourly_profile"),
                format!(
                    "{} values: expected 24, one per hour",
                    self.hourly_profile.len()
                ),
            ));
        }
        shares_sum_to_one(
            format!("{field}.hourly_profile"),
            self.hourly_profile.iter().copied(),
        )?;
        if self.classes.is_empty() {
            return Err((format!("{field}.classes"), "empty: expected a class".into()));
        }
        for (i, c) in self.classes.iter().enumerate() {
            let cf = format!("{field}.classes[{i}]");
            if self.classes[..i].iter().any(|o| o.class == c.class) {
                return Err((
                    format!("{cf}.class"),
                    format!("\"{}\" a second time", c.class),
                ));
            }
            if !(c.aadt.is_finite() && c.aadt >= 0.0) {
                return Err((
                    format!("{cf}.aadt"),
                    format!("{}: expected crossings per day >= 0", c.aadt),
                ));
            }
            shares_sum_to_one(format!("{cf}.split"), c.split.iter().map(|s| s.share))?;
            shares_sum_to_one(format!("{cf}.speeds"), c.speeds.iter().map(|s| s.share))?;
            if let Some((j, s)) = c
                .speeds
                .iter()
                .enumerate()
                .find(|(_, s)| !(s.speed_kmh.is_finite() && s.speed_kmh > 0.0))
            {
                return Err((
                    format!("{cf}.speeds[{j}].speed_kmh"),
                    format!("{}: expected a positive speed", s.speed_kmh),
                ));
            }
        }
        Ok(())
    }

    /// The crossings per year of a class in one lane and direction: 365 AADT share.
    pub fn crossings_per_year(class: &ClassTraffic, share: &LaneShare) -> f64 {
        DAYS_PER_YEAR * class.aadt * share.share
    }
}

/// Days in a (365-day) year.
pub const DAYS_PER_YEAR: f64 = 365.0;

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn traffic() -> Traffic {
        Traffic {
            status: "assumed".into(),
            source: "test".into(),
            hourly_profile: vec![1.0 / 24.0; 24],
            classes: vec![ClassTraffic {
                class: "truck".into(),
                aadt: 100.0,
                split: vec![LaneShare {
                    lane: "lane1".into(),
                    direction: "eastbound".into(),
                    share: 1.0,
                }],
                speeds: vec![SpeedShare {
                    speed_kmh: 80.0,
                    share: 1.0,
                }],
            }],
        }
    }

    #[test]
    fn bad_traffic_names_the_field() {
        traffic().validate("traffic").unwrap();
        let mut t = traffic();
        t.hourly_profile[3] = 0.5;
        assert_eq!(
            t.validate("traffic").unwrap_err().0,
            "traffic.hourly_profile"
        );
        let mut t = traffic();
        t.classes[0].split[0].share = 0.7;
        assert_eq!(
            t.validate("traffic").unwrap_err().0,
            "traffic.classes[0].split"
        );
        let mut t = traffic();
        t.classes[0].aadt = -1.0;
        assert_eq!(
            t.validate("traffic").unwrap_err().0,
            "traffic.classes[0].aadt"
        );
        let mut t = traffic();
        t.hourly_profile.pop();
        assert!(t.validate("traffic").unwrap_err().1.contains("expected 24"));
    }
}
