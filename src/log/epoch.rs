//! The absolute epoch of a run log: the UTC instant its simulation time 0 is stamped at.
//!
//! MCAP log times are nanoseconds since the Unix epoch; viewers (Foxglove, the Python reader)
//! show them as dates. A run's messages are stamped `epoch + simulation time`, with the epoch a
//! setting of the run (`simulation.log_epoch_utc`, default [`DEFAULT_LOG_EPOCH_UTC`]), so the
//! same configuration gives the same bytes every time, and the log records it (`wvbi.run` key
//! `log_epoch_ns`) so readers get the simulation time back exactly.
//!
//! Text form: RFC 3339 in UTC, `YYYY-MM-DDTHH:MM:SS[.fraction]Z` (up to 9 fraction digits),
//! years 1970 to 2200.

use std::fmt;

use serde::{Deserialize, Serialize};

/// The default epoch (a fixed instant, so that logs stay byte-identical across runs).
pub const DEFAULT_LOG_EPOCH_UTC: &str = "2000-01-01T00:00:00Z";

/// The latest year an epoch may be in (keeps `epoch + run duration` far inside `u64` ns).
const LAST_YEAR: i64 = 2200;

/// A validated log epoch: its text and its nanoseconds since the Unix epoch.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct LogEpoch {
    text: String,
    unix_ns: u64,
}

impl LogEpoch {
    /// Parses the RFC 3339 UTC text (see the module documentation).
    pub fn parse(text: &str) -> Result<LogEpoch, String> {
        parse_utc_ns(text).map(|unix_ns| LogEpoch {
            text: text.to_string(),
            unix_ns,
        })
    }

    /// Nanoseconds since 1970-01-01T00:00:00Z.
    pub fn unix_ns(&self) -> u64 {
        self.unix_ns
    }

    /// The text it was given as.
    pub fn as_str(&self) -> &str {
        &self.text
    }
}

impl Default for LogEpoch {
    fn default() -> Self {
        LogEpoch::parse(DEFAULT_LOG_EPOCH_UTC).expect("the default epoch parses")
    }
}

impl fmt::Display for LogEpoch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl TryFrom<String> for LogEpoch {
    type Error = String;
    fn try_from(text: String) -> Result<Self, Self::Error> {
        LogEpoch::parse(&text)
    }
}

impl From<LogEpoch> for String {
    fn from(e: LogEpoch) -> String {
        e.text
    }
}

/// Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant's `days_from_civil`).
fn days_from_civil(year: i64, month: i64, day: i64) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (month + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

fn days_in_month(year: i64, month: i64) -> i64 {
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    match month {
        2 if leap => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// RFC 3339 UTC text to nanoseconds since the Unix epoch.
pub fn parse_utc_ns(text: &str) -> Result<u64, String> {
    let expected = || {
        format!(
            "`{text}` is not a UTC time like `{DEFAULT_LOG_EPOCH_UTC}` (RFC 3339, `YYYY-MM-DDTHH:MM:SS[.fraction]Z`, years 1970 to {LAST_YEAR})"
        )
    };
    let b = text.as_bytes();
    let ok_shape = b.len() >= 20
        && b[4] == b'-'
        && b[7] == b'-'
        && matches!(b[10], b'T' | b't')
        && b[13] == b':'
        && b[16] == b':'
        && matches!(b[b.len() - 1], b'Z' | b'z');
    if !ok_shape || !text.is_ascii() {
        return Err(expected());
    }
    let num = |range: std::ops::Range<usize>| -> Result<i64, String> {
        let s = &text[range];
        if s.bytes().all(|c| c.is_ascii_digit()) {
            s.parse().map_err(|_| expected())
        } else {
            Err(expected())
        }
    };
    let (year, month, day) = (num(0..4)?, num(5..7)?, num(8..10)?);
    let (hour, minute, second) = (num(11..13)?, num(14..16)?, num(17..19)?);
    let fraction = &text[19..text.len() - 1];
    let mut nanos = 0i64;
    if !fraction.is_empty() {
        let digits = fraction.strip_prefix('.').ok_or_else(expected)?;
        if digits.is_empty() || digits.len() > 9 || !digits.bytes().all(|c| c.is_ascii_digit()) {
            return Err(expected());
        }
        nanos = format!("{digits:0<9}").parse().map_err(|_| expected())?;
    }
    if !(1970..=LAST_YEAR).contains(&year)
        || !(1..=12).contains(&month)
        || !(1..=days_in_month(year, month)).contains(&day)
        || hour > 23
        || minute > 59
        || second > 59
    {
        return Err(expected());
    }
    let seconds = days_from_civil(year, month, day) * 86_400 + hour * 3600 + minute * 60 + second;
    Ok(seconds as u64 * 1_000_000_000 + nanos as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_instants() {
        // Unix times from the POSIX definition (days * 86400 + seconds of the day).
        assert_eq!(parse_utc_ns("1970-01-01T00:00:00Z"), Ok(0));
        assert_eq!(
            parse_utc_ns("2000-01-01T00:00:00Z"),
            Ok(946_684_800_000_000_000)
        );
        assert_eq!(
            parse_utc_ns("2024-02-29T12:34:56.5Z"),
            Ok(1_709_210_096_500_000_000)
        );
        assert_eq!(
            parse_utc_ns("2001-09-09T01:46:40.000000001Z"),
            Ok(1_000_000_000_000_000_001)
        );
    }

    #[test]
    fn bad_texts_are_refused() {
        for bad in [
            "",
            "2000-01-01",
            "2000-01-01T00:00:00",
            "2000-01-01T00:00:00+01:00",
            "2023-02-29T00:00:00Z",
            "1969-12-31T23:59:59Z",
            "2000-13-01T00:00:00Z",
            "2000-01-01T24:00:00Z",
            "2000-01-01T00:00:00.Z",
            "2000-01-01T00:00:00.1234567890Z",
            "2000-01-01T00:00:00,5Z",
            "+200-01-01T00:00:00Z",
            "2000-01-01T00:00:0éZ",
        ] {
            let e = parse_utc_ns(bad).unwrap_err();
            assert!(e.contains("RFC 3339"), "{bad}: {e}");
        }
    }
}
