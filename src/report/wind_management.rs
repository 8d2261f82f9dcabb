//! The wind management page (`report/wind_management.html`, linked from index.html) when the
//! folder has the plan's tables (`[analysis.wind_management]`): the restriction lines
//! (`wind_restrictions`), one figure per class (`wm_<class>`: the probability of overturning
//! against the anemometer wind per speed limit, for the lane, direction and other parameters
//! that govern, i.e. reach the level at the lowest wind; observed fractions over seeds as
//! markers, the fitted fragility curve as a line, the level dashed), the plan's table
//! (`wind_management`) and the comfort at the plan's winds (`wind_management_points`: the
//! driver's worst class over lanes, directions and other parameters, and the deck's worst ratio
//! to Irwin's curve).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::chart::{Chart, Series};
use super::{ReportError, escape, line, reference};
use crate::table::{self, WindManagementPointRow, WindManagementRow, WindRestrictionRow};

/// The page's file name.
pub const PAGE: &str = "wind_management.html";

fn status_order(r: &WindManagementRow) -> (u8, f64) {
    match (r.status.as_str(), r.anemometer_wind_mps) {
        ("below_range", _) => (0, 0.0),
        (_, Some(w)) => (1, w),
        _ => (2, 0.0),
    }
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.1}"))
}

/// The other parameters of a group (not the class, lane and direction), as text.
fn others(group_json: &str) -> String {
    let facts = ["vehicle", "simulation.lane", "simulation.direction"];
    match serde_json::from_str(group_json) {
        Ok(serde_json::Value::Object(m)) => m
            .iter()
            .filter(|(k, _)| !facts.contains(&k.as_str()))
            .map(|(k, v)| format!("{k} = {}", v.as_str().unwrap_or_default()))
            .collect::<Vec<_>>()
            .join(", "),
        _ => String::new(),
    }
}

/// Writes the page and its figures when the folder has the plan's tables; the files written.
pub(super) fn page(
    tables: &Path,
    out: &Path,
    formats: &[String],
) -> Result<Option<Vec<PathBuf>>, ReportError> {
    let path = tables.join("wind_management.parquet");
    if !path.exists() {
        return Ok(None);
    }
    let rows: Vec<WindManagementRow> = table::read_rows(&path)?;
    let points: Vec<WindManagementPointRow> =
        table::read_rows(&tables.join("wind_management_points.parquet"))?;
    let lines: Vec<WindRestrictionRow> =
        table::read_rows(&tables.join("wind_restrictions.parquet"))?;
    let Some(first) = rows.first() else {
        return Ok(None);
    };
    let (p, statistic, height) = (
        first.probability,
        first.anemometer_statistic.clone(),
        first.anemometer_height_m,
    );
    let mut classes: Vec<String> = Vec::new();
    for r in &rows {
        if !classes.contains(&r.vehicle_class) {
            classes.push(r.vehicle_class.clone());
        }
    }
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Wind management plan</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:auto}}img{{max-width:100%;border:1px solid #ddd}}table{{border-collapse:collapse}}td,th{{border:1px solid #ddd;padding:4px;vertical-align:top}}</style>\n</head>\n<body>\n<h1>Wind management plan</h1>\n<p><a href=\"index.html\">the report</a>. Winds are the anemometer's reading ({}, {height} m above the ground); a speed limit ends where the probability of overturning (the stated criterion, LTR threshold {}) reaches {p}, or where the driver's comfort sets a lower limit; the rule is <code>[analysis.wind_management]</code> (pipelines/README.md). Tables: <code>../tables/wind_management.parquet</code>, <code>wind_management_points</code>, <code>wind_restrictions</code>.</p>\n<h2>Restrictions</h2>\n<ul>\n",
        escape(&statistic),
        first.threshold
    );
    for l in &lines {
        html.push_str(&format!(
            "<li>{}{}</li>\n",
            escape(&l.text),
            if l.governing.is_empty() {
                String::new()
            } else {
                format!(
                    " <small>(set by {}: {})</small>",
                    escape(&l.governed_by),
                    escape(&l.governing)
                )
            }
        ));
    }
    html.push_str("</ul>\n<h2>Probability of overturning per class</h2>\n");
    let mut files = Vec::new();
    for class in &classes {
        let mut speeds: Vec<f64> = rows
            .iter()
            .filter(|r| &r.vehicle_class == class)
            .map(|r| r.vehicle_speed_kmh)
            .collect();
        speeds.sort_by(|a, b| b.total_cmp(a));
        speeds.dedup();
        let mut series = Vec::new();
        let mut top: f64 = 0.0;
        let mut governing = Vec::new();
        for v in &speeds {
            let Some(g) = rows
                .iter()
                .filter(|r| &r.vehicle_class == class && r.vehicle_speed_kmh == *v)
                .min_by(|a, b| {
                    let (ka, kb) = (status_order(a), status_order(b));
                    ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
                })
            else {
                continue;
            };
            governing.push(format!(
                "{v} km/h: {}, {}{}",
                g.lane,
                g.direction,
                match others(&g.group_json) {
                    o if o.is_empty() => String::new(),
                    o => format!(", {o}"),
                }
            ));
            let at: Vec<&WindManagementPointRow> = points
                .iter()
                .filter(|q| q.group_json == g.group_json && q.vehicle_speed_kmh == *v)
                .collect();
            top = at.iter().map(|q| q.anemometer_wind_mps).fold(top, f64::max);
            let mut observed = line(
                format!("{v} km/h, observed"),
                at.iter()
                    .filter_map(|q| q.fraction.map(|f| (q.anemometer_wind_mps, f)))
                    .collect(),
                true,
            );
            observed.markers = true;
            series.push(observed);
            series.push(line(
                format!("{v} km/h, lognormal fit"),
                at.iter()
                    .filter_map(|q| q.fitted_probability.map(|f| (q.anemometer_wind_mps, f)))
                    .collect(),
                true,
            ));
        }
        series.push(reference(
            format!("P = {p}"),
            vec![(0.0, p), (top.max(1.0), p)],
        ));
        let stem = format!("wm_{class}");
        let chart = Chart {
            title: format!("{class}: probability of overturning"),
            x_label: format!("anemometer wind, {statistic} (m/s)"),
            y_label: "probability".into(),
            x_log: false,
            y_log: false,
            series: series
                .into_iter()
                .filter(|s: &Series| !s.points.is_empty() || s.reference)
                .collect(),
        };
        files.extend(chart.write(out, &stem, formats)?);
        let img = super::image_format(formats);
        html.push_str(&format!(
            "<figure id=\"{0}\"><img src=\"{0}.{img}\" alt=\"{1}\"><figcaption>{1}: the fraction of seeds overturning (markers) and the fitted lognormal curve (lines, at the simulated winds) against the anemometer wind, per speed limit, for the combination that reaches {p} first ({2}); the dashed line is the level.</figcaption></figure>\n",
            escape(&stem),
            escape(class),
            escape(&governing.join("; "))
        ));
    }
    html.push_str(&plan_table(&rows));
    html.push_str(&comfort_table(&points, &classes));
    html.push_str("</body>\n</html>\n");
    files.push(super::write_page(&out.join(PAGE), &html)?);
    Ok(Some(files))
}

fn plan_table(rows: &[WindManagementRow]) -> String {
    let mut h = String::from(
        "<h2>The plan's table</h2>\n<table>\n<tr><th>class</th><th>lane</th><th>direction</th><th>other</th><th>speed limit (km/h)</th><th>status</th><th>anemometer wind at the level (m/s)</th><th>95 % interval</th><th>U_b (m/s)</th><th>driver comfort limit</th><th>pedestrian comfort (Irwin)</th><th>note</th></tr>\n",
    );
    for r in rows {
        let comfort = |status: &str, w: Option<f64>| match w {
            Some(w) => format!("{w:.1} m/s"),
            None => status.replace('_', " "),
        };
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} - {}</td><td>{}</td><td>{} ({})</td><td>{}</td><td>{}</td></tr>\n",
            escape(&r.vehicle_class),
            escape(&r.lane),
            escape(&r.direction),
            escape(&others(&r.group_json)),
            r.vehicle_speed_kmh,
            escape(&r.status),
            fmt(r.anemometer_wind_mps),
            fmt(r.anemometer_wind_lower_mps),
            fmt(r.anemometer_wind_upper_mps),
            fmt(r.basic_wind_speed_mps),
            comfort(&r.driver_comfort_status, r.driver_comfort_wind_mps),
            escape(&r.driver_comfort_limit_class),
            comfort(&r.pedestrian_comfort_status, r.pedestrian_comfort_wind_mps),
            escape(r.note.as_deref().unwrap_or(""))
        ));
    }
    h.push_str("</table>\n");
    h
}

/// A comfort table cell: the driver's worst (rank, class) and the deck's worst Irwin ratio.
type ComfortCell = (Option<(i64, String)>, Option<f64>);

/// Per class and speed limit, at each simulated wind: the driver's worst class over the
/// class's lanes, directions and other parameters, and the deck's worst ratio to Irwin's curve.
fn comfort_table(points: &[WindManagementPointRow], classes: &[String]) -> String {
    let mut winds: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.basic_wind_speed_mps, p.anemometer_wind_mps))
        .collect();
    winds.sort_by(|a, b| a.0.total_cmp(&b.0));
    winds.dedup_by(|a, b| a.0 == b.0);
    let mut h = String::from(
        "<h2>Comfort at the plan's winds</h2>\n<p>Per class and speed limit, the driver's ISO 2631-1 class (the seat's total value, the mean over the seeds that do not overturn; the worst lane, direction and other parameter) and, after the slash, the deck's pedestrian comfort: the worst ratio of a control point's third-octave rms to Irwin's curve (above 1: beyond it). '-': no comfort value (every run overturned or failed).</p>\n<table>\n<tr><th>class</th><th>speed (km/h)</th>",
    );
    for (_, w) in &winds {
        h.push_str(&format!("<th>{w:.1} m/s</th>"));
    }
    h.push_str("</tr>\n");
    for class in classes {
        let mut cells: BTreeMap<(u64, u64), ComfortCell> = BTreeMap::new();
        for p in points.iter().filter(|p| &p.vehicle_class == class) {
            let key = (
                (-p.vehicle_speed_kmh).to_bits(),
                p.basic_wind_speed_mps.to_bits(),
            );
            let e = cells.entry(key).or_default();
            if let (Some(rank), Some(c)) = (p.driver_comfort_class_rank, &p.driver_comfort_class)
                && e.0.as_ref().is_none_or(|(r, _)| rank > *r)
            {
                e.0 = Some((rank, c.clone()));
            }
            if let Some(r) = p.pedestrian_ratio_to_irwin {
                e.1 = Some(e.1.map_or(r, |x: f64| x.max(r)));
            }
        }
        let mut speeds: Vec<f64> = points
            .iter()
            .filter(|p| &p.vehicle_class == class)
            .map(|p| p.vehicle_speed_kmh)
            .collect();
        speeds.sort_by(|a, b| b.total_cmp(a));
        speeds.dedup();
        for v in speeds {
            h.push_str(&format!("<tr><td>{}</td><td>{v}</td>", escape(class)));
            for (u, _) in &winds {
                let (driver, deck) = cells
                    .get(&((-v).to_bits(), u.to_bits()))
                    .cloned()
                    .unwrap_or_default();
                h.push_str(&format!(
                    "<td>{} / {}</td>",
                    driver.map_or("-".into(), |d| escape(&d.1)),
                    deck.map_or("-".into(), |r| format!("{r:.2}"))
                ));
            }
            h.push_str("</tr>\n");
        }
    }
    h.push_str("</table>\n");
    h
}
