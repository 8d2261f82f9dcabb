//! The limit curves the analysis compares with: `data/limits/*.csv`, embedded at build time, each
//! replaceable by a file of the same name in a folder the user names (`--limits DIR`).

use std::path::Path;

use crate::signal::{LimitCurve, PeakLimits};

use super::AnalysisError;
use super::map::Axis;

/// The embedded curve files: (name, text).
pub const EMBEDDED: [(&str, &str); 7] = [
    (
        "iso2631_1978_fdp_1min_vertical",
        include_str!("../../data/limits/iso2631_1978_fdp_1min_vertical.csv"),
    ),
    (
        "iso2631_1978_fdp_1min_lateral",
        include_str!("../../data/limits/iso2631_1978_fdp_1min_lateral.csv"),
    ),
    (
        "iso2631_1978_reduced_comfort_1min_vertical",
        include_str!("../../data/limits/iso2631_1978_reduced_comfort_1min_vertical.csv"),
    ),
    (
        "iso2631_1978_reduced_comfort_1min_lateral",
        include_str!("../../data/limits/iso2631_1978_reduced_comfort_1min_lateral.csv"),
    ),
    (
        "iso2631_2_base_vertical",
        include_str!("../../data/limits/iso2631_2_base_vertical.csv"),
    ),
    (
        "iso2631_2_base_lateral",
        include_str!("../../data/limits/iso2631_2_base_lateral.csv"),
    ),
    (
        "deck_peak_limits",
        include_str!("../../data/limits/deck_peak_limits.csv"),
    ),
];

/// The deck curves' base names (the ISO 2631-2 base curve, vertical then lateral), which the
/// Irwin multipliers scale.
pub const DECK_CURVES: [&str; 2] = ["iso2631_2_base_vertical", "iso2631_2_base_lateral"];

/// The name of a deck curve at Irwin multiplier `m` (the `third_octave.limit_curve` value): the
/// base curve's own at 1, else the scaled curve's.
pub fn scaled_curve_name(base: &str, m: f64) -> String {
    if m == 1.0 {
        base.to_string()
    } else {
        LimitCurve::scaled_name(base, m)
    }
}

/// The curves and peak limits of one analysis.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Seat curves per axis (vertical, lateral): FDP 1 min and reduced comfort.
    pub seat_vertical: Vec<LimitCurve>,
    /// Seat curves, lateral and longitudinal.
    pub seat_lateral: Vec<LimitCurve>,
    /// Deck curves (ISO 2631-2 base x each Irwin multiplier), vertical.
    pub deck_vertical: Vec<LimitCurve>,
    /// Deck curves, lateral.
    pub deck_lateral: Vec<LimitCurve>,
    /// Peak limits of the deck.
    pub peaks: PeakLimits,
}

fn text(name: &str, dir: Option<&Path>) -> Result<String, AnalysisError> {
    if let Some(dir) = dir {
        let p = dir.join(format!("{name}.csv"));
        if p.exists() {
            return std::fs::read_to_string(&p)
                .map_err(|e| AnalysisError::Data(format!("{}: {e}", p.display())));
        }
    }
    EMBEDDED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| t.to_string())
        .ok_or_else(|| AnalysisError::Data(format!("no limit curve `{name}`")))
}

fn curve(name: &str, dir: Option<&Path>) -> Result<LimitCurve, AnalysisError> {
    LimitCurve::parse_csv(name, &text(name, dir)?)
        .map_err(|e| AnalysisError::Data(format!("limit curve: {e}")))
}

impl Limits {
    /// Loads the curves (from `dir` where it has a file of that name, else the embedded data).
    pub fn load(dir: Option<&Path>, irwin_multipliers: &[f64]) -> Result<Limits, AnalysisError> {
        let scaled = |base: LimitCurve| -> Vec<LimitCurve> {
            irwin_multipliers
                .iter()
                .map(|&m| {
                    if m == 1.0 {
                        base.clone()
                    } else {
                        base.scaled(m)
                    }
                })
                .collect()
        };
        let peaks = PeakLimits::parse_csv("deck_peak_limits", &text("deck_peak_limits", dir)?)
            .map_err(|e| AnalysisError::Data(format!("peak limits: {e}")))?;
        Ok(Limits {
            seat_vertical: vec![
                curve("iso2631_1978_fdp_1min_vertical", dir)?,
                curve("iso2631_1978_reduced_comfort_1min_vertical", dir)?,
            ],
            seat_lateral: vec![
                curve("iso2631_1978_fdp_1min_lateral", dir)?,
                curve("iso2631_1978_reduced_comfort_1min_lateral", dir)?,
            ],
            deck_vertical: scaled(curve(DECK_CURVES[0], dir)?),
            deck_lateral: scaled(curve(DECK_CURVES[1], dir)?),
            peaks,
        })
    }

    /// The band-rms curves of a signal kind and axis.
    pub fn curves(&self, seat: bool, axis: Axis) -> &[LimitCurve] {
        match (seat, axis) {
            (true, Axis::Vertical) => &self.seat_vertical,
            (true, _) => &self.seat_lateral,
            (false, Axis::Vertical) => &self.deck_vertical,
            (false, Axis::Lateral) => &self.deck_lateral,
            (false, Axis::Longitudinal) => &[],
        }
    }

    /// The deck peak limit of an axis: vertical needs f0 (0.5 sqrt(f0)); lateral is 0.8 m/s2
    /// whatever f0 (exponent 0).
    pub fn peak_limit(&self, axis: Axis, vertical_f0_hz: Option<f64>) -> Option<f64> {
        match axis {
            Axis::Vertical => vertical_f0_hz.and_then(|f0| self.peaks.limit_mps2("vertical", f0)),
            Axis::Lateral => self.peaks.limit_mps2("lateral", 1.0),
            Axis::Longitudinal => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_curves_parse() {
        let l = Limits::load(None, &[1.0, 60.0]).unwrap();
        assert_eq!(l.deck_vertical.len(), 2);
        assert!((l.peak_limit(Axis::Vertical, Some(2.586)).unwrap() - 0.804_052).abs() < 1e-5);
        assert_eq!(l.peak_limit(Axis::Lateral, None), Some(0.8));
        assert!((l.seat_vertical[0].at(5.0).unwrap() - 2.8).abs() < 1e-9);
    }
}
