//! What the figures draw from: the slice of ok runs (the first value of every sweep axis but
//! the two speeds, the report's vehicle speed and wind speeds), the figure type, series
//! helpers, and the charts the deck's and the seat's figures share (third-octave bands,
//! amplitude spectra per drawn wind speed).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use super::chart::{Chart, Series};
use super::{ReportError, ReportSettings};
use crate::table::{self, RunParameterRow, RunRow, SpectrumRow, ThirdOctaveRow};

pub(super) const WIND: &str = "basic_wind_speed_mps";
pub(super) const VEHICLE: &str = "vehicle_speed_kmh";

/// One ok run of the slice.
#[derive(Clone, Debug)]
pub(super) struct SliceRun {
    pub(super) run_id: String,
    pub(super) wind_mps: f64,
    pub(super) vehicle_kmh: f64,
}

pub(super) struct Slice {
    pub(super) runs: Vec<SliceRun>,
    pub(super) winds: Vec<f64>,
    pub(super) vehicles: Vec<f64>,
    pub(super) vehicle: f64,
    pub(super) drawn_winds: Vec<f64>,
}

pub(super) fn nearest(values: &[f64], x: f64) -> Option<f64> {
    values
        .iter()
        .copied()
        .min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs()))
}

pub(super) fn wind_label(u: f64) -> String {
    if u == 0.0 {
        "no wind".into()
    } else {
        format!("U_b = {u} m/s")
    }
}

impl Slice {
    pub(super) fn run(&self, wind: f64, vehicle: f64) -> Option<&SliceRun> {
        self.runs
            .iter()
            .find(|r| r.wind_mps == wind && r.vehicle_kmh == vehicle)
    }
}

pub(super) fn load_slice(
    dir: &Path,
    axes: &[(String, Vec<String>)],
    s: &ReportSettings,
) -> Result<Slice, ReportError> {
    let tables = dir.join("tables");
    let runs: Vec<RunRow> = table::read_rows(&tables.join("runs.parquet"))?;
    let ok: BTreeSet<&str> = runs
        .iter()
        .filter(|r| r.status == "ok")
        .map(|r| r.run_id.as_str())
        .collect();
    let params: Vec<RunParameterRow> = table::read_rows(&tables.join("run_parameters.parquet"))?;
    let mut by_run: BTreeMap<&str, BTreeMap<&str, &str>> = BTreeMap::new();
    for p in &params {
        by_run
            .entry(p.run_id.as_str())
            .or_default()
            // The simulator writes strings as TOML (`"A"`), the plan as text (`A`).
            .insert(p.parameter.as_str(), p.value.trim_matches('"'));
    }
    // The first value of every other axis.
    let fixed: Vec<(&str, &str)> = axes
        .iter()
        .filter(|(k, v)| k != WIND && k != VEHICLE && !v.is_empty())
        .map(|(k, v)| (k.as_str(), v[0].as_str()))
        .collect();
    let mut slice = Vec::new();
    for (id, p) in &by_run {
        if !ok.contains(id) || !fixed.iter().all(|(k, v)| p.get(k) == Some(v)) {
            continue;
        }
        let num = |k: &str| p.get(k).and_then(|v| v.parse::<f64>().ok());
        if let (Some(u), Some(v)) = (num(WIND), num(VEHICLE)) {
            slice.push(SliceRun {
                run_id: id.to_string(),
                wind_mps: u,
                vehicle_kmh: v,
            });
        }
    }
    let mut winds: Vec<f64> = slice.iter().map(|r| r.wind_mps).collect();
    winds.sort_by(f64::total_cmp);
    winds.dedup();
    let mut vehicles: Vec<f64> = slice.iter().map(|r| r.vehicle_kmh).collect();
    vehicles.sort_by(f64::total_cmp);
    vehicles.dedup();
    let vehicle = nearest(&vehicles, s.vehicle_speed_kmh).unwrap_or(s.vehicle_speed_kmh);
    let windy: Vec<f64> = winds.iter().copied().filter(|u| *u > 0.0).collect();
    let mut drawn: Vec<f64> = if s.basic_wind_speeds_mps.is_empty() {
        let n = windy.len();
        let k = n.min(5);
        (0..k)
            .map(|i| windy[if k == 1 { n - 1 } else { i * (n - 1) / (k - 1) }])
            .collect()
    } else {
        s.basic_wind_speeds_mps
            .iter()
            .filter_map(|u| nearest(&windy, *u))
            .collect()
    };
    if winds.first() == Some(&0.0) {
        drawn.insert(0, 0.0);
    }
    drawn.sort_by(f64::total_cmp);
    drawn.dedup();
    Ok(Slice {
        runs: slice,
        winds,
        vehicles,
        vehicle,
        drawn_winds: drawn,
    })
}

pub(super) struct Figure {
    pub(super) stem: String,
    pub(super) caption: String,
    pub(super) chart: Chart,
}

pub(super) fn line(name: String, mut points: Vec<(f64, f64)>, sort: bool) -> Series {
    if sort {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Series {
        name,
        points,
        reference: false,
        markers: false,
    }
}

pub(super) fn reference(name: String, points: Vec<(f64, f64)>) -> Series {
    Series {
        name,
        points,
        reference: true,
        markers: false,
    }
}

pub(super) fn axis_title(axis: &str) -> &'static str {
    if axis == "vertical" {
        "vertical"
    } else {
        "lateral"
    }
}

/// The one-third-octave rms at `location` per drawn wind speed at `vehicle`, with the limit
/// curves of its rows.
pub(super) fn third_octave_chart(
    third: &[ThirdOctaveRow],
    slice: &Slice,
    (location, axis, vehicle): (&str, &str, f64),
    title: String,
) -> Chart {
    let ids: BTreeMap<&str, f64> = slice
        .drawn_winds
        .iter()
        .filter_map(|u| slice.run(*u, vehicle).map(|r| (r.run_id.as_str(), *u)))
        .collect();
    let rows: Vec<&ThirdOctaveRow> = third
        .iter()
        .filter(|r| r.location == location && r.axis == axis && ids.contains_key(r.run_id.as_str()))
        .collect();
    let first_curve = rows.iter().map(|r| r.limit_curve.clone()).next().flatten();
    let mut series = Vec::new();
    for u in &slice.drawn_winds {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| ids.get(r.run_id.as_str()) == Some(u) && r.limit_curve == first_curve)
            .map(|r| (r.band_center_hz, r.rms_mps2))
            .collect();
        let mut l = line(wind_label(*u), pts, true);
        l.markers = true;
        series.push(l);
    }
    let curves: BTreeSet<&str> = rows
        .iter()
        .filter_map(|r| r.limit_curve.as_deref())
        .collect();
    for c in curves {
        let mut pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.limit_curve.as_deref() == Some(c))
            .filter_map(|r| r.limit_mps2.map(|l| (r.band_center_hz, l)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts.dedup_by(|a, b| a.0 == b.0);
        series.push(reference(c.to_string(), pts));
    }
    Chart {
        title,
        x_label: "one-third-octave band centre frequency (Hz)".into(),
        y_label: format!("band rms {axis} acceleration (m/s2)"),
        x_log: true,
        y_log: true,
        series,
    }
}

/// The amplitude spectrum at `location` per drawn wind speed at the slice's vehicle speed.
pub(super) fn spectrum_chart(
    spectra: &[SpectrumRow],
    slice: &Slice,
    ids_at_v: &BTreeMap<String, f64>,
    (location, axis): (&str, &str),
    title: String,
) -> Chart {
    let series = slice
        .drawn_winds
        .iter()
        .map(|u| {
            let pts = spectra
                .iter()
                .filter(|r| {
                    r.location == location && r.axis == axis && ids_at_v.get(&r.run_id) == Some(u)
                })
                .filter_map(|r| r.amplitude_mps2.map(|a| (r.frequency_hz, a)))
                .collect();
            line(wind_label(*u), pts, true)
        })
        .collect();
    Chart {
        title,
        x_label: "frequency (Hz)".into(),
        y_label: format!("amplitude of the {axis} acceleration (m/s2)"),
        x_log: false,
        y_log: false,
        series,
    }
}
