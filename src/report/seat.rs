//! The driver's seat's figures (paper figs. 12-14): peak and weighted rms against the vehicle
//! speed per basic wind speed, third-octave bands at the seat speeds against the
//! fatigue-decreased proficiency curve, amplitude spectra.

use std::collections::BTreeMap;
use std::path::Path;

use super::ReportError;
use super::ReportSettings;
use super::chart::Chart;
use super::slice::{
    Figure, Slice, SliceRun, line, nearest, spectrum_chart, third_octave_chart, wind_label,
};
use crate::table::{self, ComfortRow, SpectrumRow, ThirdOctaveRow};

/// Figs. 12a-f, 13a-f and 14a-b, from the tables in `tables`.
pub(super) fn figures(
    tables: &Path,
    slice: &Slice,
    (third, spectra, ids_at_v): (&[ThirdOctaveRow], &[SpectrumRow], &BTreeMap<String, f64>),
    s: &ReportSettings,
) -> Result<Vec<Figure>, ReportError> {
    let all_ids: BTreeMap<&str, &SliceRun> =
        slice.runs.iter().map(|r| (r.run_id.as_str(), r)).collect();
    let v_label = format!("V = {} km/h", slice.vehicle);
    let mut figures = Vec::new();
    // Seat: peak and weighted rms against vehicle speed (figs. 12a-b, 13a-b), third-octave at
    // the seat third-octave speeds (12c-d, 13c-d: the paper's 60 and 120 km/h).
    let comfort: Vec<ComfortRow> =
        table::read_rows_where(&tables.join("comfort.parquet"), |r: &ComfortRow| {
            r.location == "seat" && all_ids.contains_key(r.run_id.as_str())
        })?;
    let mut seat_speeds: Vec<f64> = Vec::new();
    for v in &s.seat_third_octave_speeds_kmh {
        if let Some(n) = nearest(&slice.vehicles, *v)
            && !seat_speeds.contains(&n)
        {
            seat_speeds.push(n);
        }
    }
    for (fig, axis) in [("fig12", "vertical"), ("fig13", "lateral")] {
        for (sub, what) in [("a", "peak"), ("b", "weighted_rms")] {
            let series = slice
                .drawn_winds
                .iter()
                .map(|u| {
                    let pts = comfort
                        .iter()
                        .filter(|r| r.axis == axis)
                        .filter_map(|r| {
                            let run = all_ids.get(r.run_id.as_str())?;
                            (run.wind_mps == *u).then(|| {
                                let y = if what == "peak" {
                                    r.unweighted_peak_mps2
                                } else {
                                    r.weighted_rms_mps2
                                };
                                (run.vehicle_kmh, y)
                            })
                        })
                        .collect();
                    let mut l = line(wind_label(*u), pts, true);
                    l.markers = true;
                    l
                })
                .collect();
            let weighting = if axis == "vertical" { "Wk" } else { "Wd" };
            let (title, y_label) = if what == "peak" {
                (
                    format!("Peak {axis} acceleration at the driver's seat"),
                    format!("peak {axis} seat acceleration (m/s2)"),
                )
            } else {
                (
                    format!("{weighting}-weighted rms {axis} acceleration at the driver's seat"),
                    format!(
                        "weighted rms a_w{} (m/s2)",
                        if axis == "vertical" { "k" } else { "d" }
                    ),
                )
            };
            figures.push(Figure {
                stem: format!("{fig}{sub}_seat_{what}_{axis}"),
                caption: format!(
                    "{title} against the vehicle speed, per basic wind speed (paper fig. {}{sub}).",
                    &fig[3..]
                ),
                chart: Chart {
                    title,
                    x_label: "vehicle speed (km/h)".into(),
                    y_label,
                    x_log: false,
                    y_log: false,
                    series,
                },
            });
        }
        for (sub, vehicle) in ["c", "d", "e", "f"]
            .into_iter()
            .zip(seat_speeds.iter().copied())
        {
            figures.push(Figure {
                stem: format!("{fig}{sub}_seat_third_octave_{axis}_{vehicle}kmh"),
                caption: format!(
                    "One-third-octave rms of the {axis} seat acceleration at V = {vehicle} km/h against the ISO 2631 fatigue-decreased proficiency curve (paper fig. {}{sub}).",
                    &fig[3..]
                ),
                chart: third_octave_chart(
                    third,
                    slice,
                    ("seat", axis, vehicle),
                    format!("Seat third-octave rms, {axis}, V = {vehicle} km/h"),
                ),
            });
        }
    }
    for (fig, axis) in [("fig14a", "vertical"), ("fig14b", "lateral")] {
        figures.push(Figure {
            stem: format!("{fig}_seat_spectrum_{axis}"),
            caption: format!(
                "Amplitude spectrum of the {axis} acceleration at the driver's seat, {v_label} (paper fig. {}).",
                &fig[3..]
            ),
            chart: spectrum_chart(
                spectra,
                slice,
                ids_at_v,
                ("seat", axis),
                format!("Seat acceleration spectrum, {axis}, {v_label}"),
            ),
        });
    }
    Ok(figures)
}
