//! A group's restriction lines as bands of the basic wind speed.

use crate::table::WindRestrictionRow;

/// What a band does to a class.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Regime {
    /// No restriction.
    Free,
    /// At most this speed, km/h.
    Limit(f64),
    /// Kept off the bridge.
    Closed,
}

/// A wind band of a group: below its first line, or one of its lines.
#[derive(Clone, Debug)]
pub(super) struct Band {
    pub(super) kind: &'static str,
    pub(super) line: Option<i64>,
    pub(super) text: String,
    pub(super) from_wind_mps: Option<f64>,
    pub(super) to_wind_mps: Option<f64>,
    pub(super) lo_mps: f64,
    pub(super) hi_mps: f64,
    pub(super) regime: Regime,
}

/// The bands of a group's restriction lines (`lines` in order), the thresholds converted to U_b.
pub(super) fn bands(
    lines: &[&WindRestrictionRow],
    to_basic: &dyn Fn(f64) -> Result<f64, String>,
) -> Result<Vec<Band>, String> {
    let active: Vec<&&WindRestrictionRow> = lines
        .iter()
        .filter(|l| l.bound != "none" && l.from_wind_mps.is_some())
        .collect();
    let from = |l: &WindRestrictionRow| -> Result<f64, String> {
        let w = l.from_wind_mps.unwrap_or(0.0);
        if w <= 0.0 { Ok(0.0) } else { to_basic(w) }
    };
    let first_wind = active.first().and_then(|l| l.from_wind_mps);
    let mut out = vec![Band {
        kind: "below_first_line",
        line: None,
        text: match first_wind {
            Some(w) => format!("no restriction in force (below {w} m/s)"),
            None => "no restriction in force".into(),
        },
        from_wind_mps: None,
        to_wind_mps: first_wind,
        lo_mps: 0.0,
        hi_mps: match active.first() {
            Some(l) => from(l)?,
            None => f64::INFINITY,
        },
        regime: Regime::Free,
    }];
    for (i, l) in active.iter().enumerate() {
        let next = active.get(i + 1);
        out.push(Band {
            kind: "line",
            line: Some(l.line),
            text: l.text.clone(),
            from_wind_mps: l.from_wind_mps,
            to_wind_mps: next.and_then(|n| n.from_wind_mps),
            lo_mps: from(l)?,
            hi_mps: match next {
                Some(n) => from(n)?,
                None => f64::INFINITY,
            },
            regime: match l.max_speed_kmh {
                Some(v) => Regime::Limit(v),
                None => Regime::Closed,
            },
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bands of a plan's lines: below the first, then each line to the next; a closure.
    #[test]
    fn restriction_lines_become_bands_in_the_basic_wind() {
        let line = |i: i64, from: f64, speed: Option<f64>| WindRestrictionRow {
            group: "g".into(),
            classes: "truck".into(),
            line: i,
            bound: "above".into(),
            from_wind_mps: Some(from),
            max_speed_kmh: speed,
            governed_by: "safety".into(),
            governing: String::new(),
            text: format!("line {i}"),
        };
        let (a, b) = (line(0, 14.0, Some(80.0)), line(1, 21.0, None));
        let half = |w: f64| Ok(0.5 * w);
        let bands = bands(&[&a, &b], &half).unwrap();
        assert_eq!(bands.len(), 3);
        assert_eq!((bands[0].lo_mps, bands[0].hi_mps), (0.0, 7.0));
        assert_eq!(
            (bands[1].lo_mps, bands[1].hi_mps, bands[1].regime),
            (7.0, 10.5, Regime::Limit(80.0))
        );
        assert_eq!((bands[2].lo_mps, bands[2].regime), (10.5, Regime::Closed));
        assert!(bands[2].hi_mps.is_infinite());
    }
}
