//! The report stage: the paper's figures (9-15) from a sweep's Parquet tables, as PNG and SVG,
//! with an `index.html` listing them. Reads `DIR/tables/*.parquet` (the aggregate stage's) and
//! `DIR/plan.json` for the sweep's axes; fig. 15a (LTR along the deck, a time history) reads the
//! chosen run's log.
//!
//! | file | figure | source |
//! |---|---|---|
//! | `fig09a_sidewalk_peak_vertical` | peak vertical acceleration along the sidewalk per U_b, a_lim | `peak_envelope` (sidewalk) |
//! | `fig09b_third_octave_vertical_<C>` | third-octave rms at the control point, Irwin curves | `third_octave` |
//! | `fig10a_sidewalk_peak_lateral`, `fig10b_third_octave_lateral_<C>` | the same, lateral | |
//! | `fig11a_spectrum_vertical_<C>`, `fig11b_spectrum_lateral_<C>` | amplitude spectra at the control point | `spectra` |
//! | `fig12a_seat_peak_vertical`, `fig12b_seat_weighted_rms_vertical` | seat peak and Wk rms against vehicle speed per U_b | `comfort` |
//! | `fig12c_seat_third_octave_vertical_<V>kmh`, `fig12d_...` | seat third-octave at `seat_third_octave_speeds_kmh` (the paper's 60 and 120 km/h; each nearest swept speed once), FDP curve | `third_octave` |
//! | `fig13a`-`fig13d` | the same, lateral (Wd) | |
//! | `fig14a_seat_spectrum_vertical`, `fig14b_...lateral` | seat amplitude spectra | `spectra` |
//! | `fig15a_ltr_along_deck` | LTR per axle against the vehicle position, LTR = 1 | the run's log |
//! | `fig15b_critical_wind_curve` | critical basic wind speed against vehicle speed, stated and raw criteria | `critical_wind` |
//! | `fig15c_fragility_curves` | probability of reaching the threshold against U_b per vehicle speed: observed fractions over seeds, fitted lognormal CDF | `overturning_probability`, `fragility` |
//! | `fig15d_probabilistic_critical_wind` | the fragility curve's U_b at the chosen probability against vehicle speed, beside the single-seed curve | `critical_wind` |
//!
//! Pages beside the index when the folder has their tables: `year.html` ([`year`]: the
//! operator's year), `wind_management.html`
//! ([`wind_management`]) and `sensitivity.html` (the design's mu*-sigma and tornado charts per
//! measure: `sensitivity`).
//!
//! The slice drawn: the first value of every sweep axis other than the two speeds (the lowest
//! seed), the report's vehicle speed and wind speeds (nearest swept values).

pub mod chart;
pub mod claims;
pub mod comparison;
pub mod identify;
mod ladder;
mod safety;
mod seat;
mod sensitivity;
mod slice;
mod wind_management;
pub mod year;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::progress::{Progress, Stage};
use crate::table::{self, PeakEnvelopeRow, SpectrumRow, ThirdOctaveRow};
use chart::Chart;
pub use claims::{LADDER_KEY, LadderRung, ModelSpec};
use slice::{Figure, SliceRun, axis_title, line, load_slice, reference, wind_label};

/// Why the report could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A table could not be read.
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    /// A file.
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Plotting.
    #[error("figure `{figure}`: {message}")]
    Draw { figure: String, message: String },
    /// The claims file.
    #[error(transparent)]
    Claims(#[from] crate::config::ConfigError),
    /// The folder has no sweep tables.
    #[error("{}: {message}", dir.display())]
    Input { dir: PathBuf, message: String },
}

impl ReportError {
    fn draw(figure: &str, message: String) -> ReportError {
        ReportError::Draw {
            figure: figure.to_string(),
            message,
        }
    }
}

/// `report.ltr_run`: the run whose LTR along the deck is drawn (fig. 15a).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LtrRun {
    /// Basic wind speed, m/s (the nearest swept one).
    pub basic_wind_speed_mps: f64,
    /// Vehicle speed, km/h (the nearest swept one).
    pub vehicle_speed_kmh: f64,
}

/// `[report]`: which slices of the sweep the figures show.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReportSettings {
    /// The vehicle speed of the deck and seat-spectrum figures (9-11, 14), km/h (the nearest
    /// swept one).
    #[serde(default = "default_report_speed")]
    pub vehicle_speed_kmh: f64,
    /// The basic wind speeds drawn as curves, m/s (nearest swept ones; empty: up to five
    /// spread over the sweep). The no-wind baseline is always drawn when the sweep has it.
    #[serde(default)]
    pub basic_wind_speeds_mps: Vec<f64>,
    /// The control point of figs. 9b-11 (a `deck.control_points` name of the bridge file).
    #[serde(default = "default_control_point")]
    pub control_point: String,
    /// The run of fig. 15a (default: the strongest wind at `vehicle_speed_kmh`).
    pub ltr_run: Option<LtrRun>,
    /// The vehicle speeds of the seat third-octave figures (12c/12d, 13c/13d), km/h (the nearest
    /// swept ones; a speed whose nearest is already drawn is not drawn twice). The paper's are 60
    /// and 120 km/h.
    #[serde(default = "default_seat_third_octave_speeds")]
    pub seat_third_octave_speeds_kmh: Vec<f64>,
    /// Image formats: any of `png`, `svg`.
    #[serde(default = "default_formats")]
    pub formats: Vec<String>,
}

fn default_report_speed() -> f64 {
    100.0
}
fn default_seat_third_octave_speeds() -> Vec<f64> {
    vec![60.0, 120.0]
}
fn default_control_point() -> String {
    "C1".into()
}
fn default_formats() -> Vec<String> {
    vec!["png".into(), "svg".into()]
}

impl Default for ReportSettings {
    fn default() -> Self {
        ReportSettings {
            vehicle_speed_kmh: default_report_speed(),
            basic_wind_speeds_mps: Vec::new(),
            control_point: default_control_point(),
            ltr_run: None,
            seat_third_octave_speeds_kmh: default_seat_third_octave_speeds(),
            formats: default_formats(),
        }
    }
}

/// What the report wrote.
#[derive(Clone, Debug)]
pub struct ReportSummary {
    /// `DIR/report/index.html`.
    pub index: PathBuf,
    /// Every image file.
    pub files: Vec<PathBuf>,
    /// Things to know (a figure without data, ...).
    pub notes: Vec<String>,
}

/// What a folder's runs model: its pipeline's `[model]` and its replication ladder's rungs
/// (empty without `[ladder]`).
pub struct Study<'a> {
    pub model: &'a ModelSpec,
    pub ladder: &'a [LadderRung],
}

/// Draws the report of a sweep folder.
pub fn report(
    dir: &Path,
    axes: &[(String, Vec<String>)],
    s: &ReportSettings,
    study: &Study<'_>,
    progress: &dyn Progress,
) -> Result<ReportSummary, ReportError> {
    let tables = dir.join("tables");
    if !tables.join("runs.parquet").exists() {
        return Err(ReportError::Input {
            dir: dir.to_path_buf(),
            message: "no tables/runs.parquet: run the aggregate stage first (`wvbi aggregate DIR`)"
                .into(),
        });
    }
    let slice = load_slice(dir, axes, s)?;
    let ids_at_v: BTreeMap<String, f64> = slice
        .drawn_winds
        .iter()
        .filter_map(|u| slice.run(*u, slice.vehicle).map(|r| (r.run_id.clone(), *u)))
        .collect();
    let v_label = format!("V = {} km/h", slice.vehicle);
    let cp = s.control_point.as_str();
    let mut figures: Vec<Figure> = Vec::new();
    let mut notes = Vec::new();

    // Figs. 9a, 10a: peak envelope along the sidewalk.
    let envelope: Vec<PeakEnvelopeRow> = table::read_rows_where(
        &tables.join("peak_envelope.parquet"),
        |r: &PeakEnvelopeRow| r.location == "sidewalk" && ids_at_v.contains_key(&r.run_id),
    )?;
    for (fig, axis) in [("fig09a", "vertical"), ("fig10a", "lateral")] {
        let mut series = Vec::new();
        let mut limit = None;
        for u in &slice.drawn_winds {
            let pts: Vec<(f64, f64)> = envelope
                .iter()
                .filter(|r| r.axis == axis && ids_at_v.get(&r.run_id) == Some(u))
                .filter_map(|r| {
                    limit = limit.or(r.limit_mps2);
                    r.x_m.map(|x| (x, r.peak_mps2))
                })
                .collect();
            series.push(line(wind_label(*u), pts, true));
        }
        let x_max = envelope.iter().filter_map(|r| r.x_m).fold(0.0, f64::max);
        if let Some(l) = limit {
            series.push(reference(
                format!("a_lim = {l:.2} m/s2"),
                vec![(0.0, l), (x_max, l)],
            ));
        }
        figures.push(Figure {
            stem: format!("{fig}_sidewalk_peak_{axis}"),
            caption: format!(
                "Peak {} acceleration along the sidewalk, {v_label}, per basic wind speed, against the peak limit a_lim (paper fig. {}).",
                axis_title(axis),
                if axis == "vertical" { "9a" } else { "10a" }
            ),
            chart: Chart {
                title: format!("Peak {axis} acceleration along the sidewalk, {v_label}"),
                x_label: "x along the deck (m)".into(),
                y_label: format!("peak {axis} acceleration (m/s2)"),
                x_log: false,
                y_log: false,
                series,
            },
        });
    }
    progress.advance(Stage::Report, 2);

    // Third-octave rows: the control point at V and the seat at every speed.
    let all_ids: BTreeMap<&str, &SliceRun> =
        slice.runs.iter().map(|r| (r.run_id.as_str(), r)).collect();
    let third: Vec<ThirdOctaveRow> = table::read_rows_where(
        &tables.join("third_octave.parquet"),
        |r: &ThirdOctaveRow| {
            (r.location == cp && ids_at_v.contains_key(&r.run_id))
                || (r.location == "seat" && all_ids.contains_key(r.run_id.as_str()))
        },
    )?;
    for (fig, axis) in [("fig09b", "vertical"), ("fig10b", "lateral")] {
        figures.push(Figure {
            stem: format!("{fig}_third_octave_{axis}_{cp}"),
            caption: format!(
                "One-third-octave rms of the {} acceleration at {cp}, {v_label}, against the Irwin curves (paper fig. {}).",
                axis_title(axis),
                if axis == "vertical" { "9b" } else { "10b" }
            ),
            chart: slice::third_octave_chart(
                &third,
                &slice,
                (cp, axis, slice.vehicle),
                format!("Third-octave rms, {axis}, at {cp}, {v_label}"),
            ),
        });
    }
    progress.advance(Stage::Report, 2);

    // Spectra (figs. 11, 14).
    let spectra: Vec<SpectrumRow> =
        table::read_rows_where(&tables.join("spectra.parquet"), |r: &SpectrumRow| {
            r.spectrum == "amplitude"
                && (r.location == cp || r.location == "seat")
                && ids_at_v.contains_key(&r.run_id)
        })?;
    for (fig, axis) in [("fig11a", "vertical"), ("fig11b", "lateral")] {
        figures.push(Figure {
            stem: format!("{fig}_spectrum_{axis}_{cp}"),
            caption: format!(
                "Amplitude spectrum of the {} deck acceleration at {cp}, {v_label} (paper fig. {}).",
                axis_title(axis),
                &fig[3..]
            ),
            chart: slice::spectrum_chart(
                &spectra,
                &slice,
                &ids_at_v,
                (cp, axis),
                format!("Deck acceleration spectrum, {axis}, at {cp}, {v_label}"),
            ),
        });
    }
    progress.advance(Stage::Report, 2);

    for f in seat::figures(&tables, &slice, (&third, &spectra, &ids_at_v), s)? {
        figures.push(f);
    }
    progress.advance(Stage::Report, 10);

    figures.push(safety::ltr_figure(dir, &slice, s, &mut notes));
    progress.advance(Stage::Report, 1);

    // Figs. 15b-d: the critical wind curves (stated and raw criteria), fragility curves, the
    // probabilistic critical wind curve.
    for f in safety::figures(&tables)? {
        figures.push(f);
        progress.advance(Stage::Report, 1);
    }

    let out = dir.join("report");
    std::fs::create_dir_all(&out).map_err(|source| ReportError::Io {
        path: out.clone(),
        source,
    })?;
    let mut files = Vec::new();
    for f in &figures {
        if f.chart.series.iter().all(|s| s.points.is_empty()) {
            notes.push(format!("{}: no data in the tables for this figure", f.stem));
        } else {
            for series in f.chart.series.iter().filter(|s| s.points.is_empty()) {
                notes.push(format!(
                    "{}: the curve `{}` has no data in the tables",
                    f.stem, series.name
                ));
            }
        }
        files.extend(f.chart.write(&out, &f.stem, &s.formats)?);
    }
    // The paper, claim by claim: table `paper_comparison` and a section of the index.
    let shipped = comparison::shipped_claims()?;
    let claims = comparison::evaluate(dir, &shipped, &comparison::On::model(study.model))?;
    let ctx = table::FileContext {
        provenance: comparison::provenance(dir),
        ..table::FileContext::none()
    };
    table::write_table_with(dir, &claims, &ctx)?;
    let (yes, no, na) = comparison::counts(&claims);
    notes.push(format!(
        "paper_comparison: {yes} claims reproduced, {no} not reproduced, {na} not evaluable"
    ));
    // The replication ladder, when the folder's pipeline has one.
    let plan_link = if study.ladder.is_empty() {
        String::new()
    } else {
        let rows = comparison::ladder(dir, &shipped, study.ladder)?;
        table::write_table_with(dir, &rows, &ctx)?;
        files.push(ladder::page(&out, study.ladder, &rows)?);
        format!(
            "<p><a href=\"{}\">The replication ladder</a>: every claim from the paper's model to wvbi's, one modelling difference at a time.</p>\n",
            ladder::PAGE
        )
    };
    // The wind management plan's page, when the folder has its tables.
    let plan_link = match wind_management::page(&tables, &out, &s.formats)? {
        Some(written) => {
            files.extend(written);
            format!(
                "{plan_link}<p><a href=\"{}\">The wind management plan</a>: the restriction table, one figure per class, comfort at the plan's winds.</p>\n",
                wind_management::PAGE
            )
        }
        None => plan_link,
    };
    // The sensitivity page, when the folder has a design's tables.
    let plan_link = match sensitivity::page(&tables, &out, &s.formats)? {
        Some(written) => {
            files.extend(written);
            format!(
                "{plan_link}<p><a href=\"{}\">Sensitivity</a>: which declared input moves each measure of the design (mu*-sigma and tornado charts, the indices).</p>\n",
                sensitivity::PAGE
            )
        }
        None => plan_link,
    };
    // The operator's year, when the folder has its tables.
    let plan_link = match year::page(&tables, &out, &s.formats)? {
        Some(written) => {
            files.extend(written);
            format!(
                "{plan_link}<p><a href=\"{}\">The operator's year</a>: hours a year per restriction line, expected overturnings per decade with and without the plan, and the curve a threshold is chosen on.</p>\n",
                year::PAGE
            )
        }
        None => plan_link,
    };
    let html = index_html(
        &figures,
        &s.formats,
        &plan_link,
        &comparison::html_section(&claims),
    );
    let index = write_page(&out.join("index.html"), &html)?;
    Ok(ReportSummary {
        index,
        files,
        notes,
    })
}

/// The number of figures [`report`] draws (for progress).
pub const FIGURE_COUNT: u64 = 22;

/// Writes an HTML page atomically; its path.
/// The image format a page shows a figure in: PNG when it was drawn, else SVG.
fn image_format(formats: &[String]) -> &'static str {
    if formats.iter().any(|f| f == "png") {
        "png"
    } else {
        "svg"
    }
}

fn write_page(path: &Path, html: &str) -> Result<PathBuf, ReportError> {
    crate::config::write_atomic(path, html.as_bytes()).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(path.to_path_buf())
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn index_html(figures: &[Figure], formats: &[String], intro: &str, claims: &str) -> String {
    let mut h = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>wvbi report</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:auto}figure{margin:2em 0}img{max-width:100%;border:1px solid #ddd}table{border-collapse:collapse}td,th{border:1px solid #ddd;padding:4px;vertical-align:top}</style>\n</head>\n<body>\n<h1>wvbi report</h1>\n<p>Figures from the sweep tables in <code>../tables/</code> (the paper's figs. 9-15).</p>\n",
    );
    h.push_str(intro);
    h.push_str("<ul>\n");
    for f in figures {
        h.push_str(&format!(
            "<li><a href=\"#{0}\">{0}</a></li>\n",
            escape(&f.stem)
        ));
    }
    h.push_str("<li><a href=\"#paper_comparison\">the paper, claim by claim</a></li>\n</ul>\n");
    let img = image_format(formats);
    for f in figures {
        let stem = escape(&f.stem);
        h.push_str(&format!("<figure id=\"{stem}\">\n"));
        h.push_str(&format!(
            "<img src=\"{stem}.{img}\" alt=\"{}\">\n",
            escape(&f.chart.title)
        ));
        let links: Vec<String> = formats
            .iter()
            .map(|x| format!("<a href=\"{stem}.{x}\">{x}</a>"))
            .collect();
        h.push_str(&format!(
            "<figcaption>{} ({})</figcaption>\n</figure>\n",
            escape(&f.caption),
            links.join(", ")
        ));
    }
    h.push_str(claims);
    h.push_str("</body>\n</html>\n");
    h
}
