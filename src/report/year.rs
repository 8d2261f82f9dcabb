//! The operator's year page (`report/year.html`, linked from index.html) when the folder has the
//! tables `annual_risk` and `annual_hours` (`[year]`, or `wvbi year`): what the year stands on
//! (the climate's and the traffic's status, from the tables' metadata), the hours a year per
//! restriction line, the expected overturnings per decade per class, lane and direction with and
//! without the restrictions, and per group the curve a threshold is chosen on (`year_<group>`:
//! the expected overturnings a year if the group were closed above a wind, with its 95 %
//! interval, and the hours a year above that wind).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::chart::{Chart, Series};
use super::{ReportError, escape, line};
use crate::table::{self, AnnualHoursRow, AnnualRiskRow};

/// The page's file name.
pub const PAGE: &str = "year.html";

/// The key-value metadata the year's tables carry about their inputs.
pub const CLIMATE_STATUS_KEY: &str = "wvbi.year.climate";
/// See [`CLIMATE_STATUS_KEY`].
pub const TRAFFIC_STATUS_KEY: &str = "wvbi.year.traffic";

/// A number for the page: 0, whole above 100, three decimals down to 0.01, else scientific
/// (an event a millennium is 1e-3 a year, not 0.000).
fn sig(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 100.0 {
        format!("{x:.0}")
    } else if x.abs() >= 0.01 {
        format!("{x:.3}")
    } else {
        format!("{x:.2e}")
    }
}

/// Writes the page and its figures when `tables` holds the year's tables; the files written.
pub fn page(
    tables: &Path,
    out: &Path,
    formats: &[String],
) -> Result<Option<Vec<PathBuf>>, ReportError> {
    let risk_path = tables.join("annual_risk.parquet");
    if !risk_path.exists() {
        return Ok(None);
    }
    let meta = table::read_table(&risk_path)?.metadata;
    let risk: Vec<AnnualRiskRow> = table::read_rows(&risk_path)?;
    let hours: Vec<AnnualHoursRow> = table::read_rows(&tables.join("annual_hours.parquet"))?;
    let statistic = hours.first().map_or("", |h| h.statistic.as_str());
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>The operator's year</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:auto}}img{{max-width:100%;border:1px solid #ddd}}table{{border-collapse:collapse}}td,th{{border:1px solid #ddd;padding:4px;vertical-align:top}}</style>\n</head>\n<body>\n<h1>The operator's year</h1>\n<p><a href=\"index.html\">the report</a>. Hours a year per restriction line and expected overturnings (the stated criterion) from the study's fragility curves, the site's wind climate and its traffic (<code>[year]</code>, pipelines/README.md; tables <code>annual_risk</code>, <code>annual_hours</code>). Winds are the anemometer's reading ({}).</p>\n<h2>What it stands on</h2>\n<ul><li>climate: {}</li><li>traffic: {}</li><li>skew rule: {}</li></ul>\n<p>Intervals are 95 % from the fragility fits' and the climate's standard errors; a representative climate's tail hours carry a further factor-2 uncertainty, and the Weibull bulk does not describe storms.</p>\n",
        escape(statistic),
        escape(meta.get(CLIMATE_STATUS_KEY).map_or("", String::as_str)),
        escape(meta.get(TRAFFIC_STATUS_KEY).map_or("", String::as_str)),
        escape(risk.first().map_or("", |r| r.skew_rule.as_str())),
    );
    html.push_str(&lines_table(&risk));
    html.push_str(&classes_table(&risk));
    let mut files = Vec::new();
    let mut groups: Vec<&str> = hours.iter().map(|h| h.group.as_str()).collect();
    groups.dedup();
    html.push_str("<h2>Choosing a threshold</h2>\n");
    for g in groups {
        let at: Vec<&AnnualHoursRow> = hours.iter().filter(|h| h.group == g).collect();
        let per_decade = |f: fn(&AnnualHoursRow) -> f64| {
            at.iter()
                .map(|h| (h.wind_mps, 10.0 * f(h)))
                .filter(|p| p.1 > 0.0)
                .collect::<Vec<_>>()
        };
        let mut series: Vec<Series> = vec![
            line(
                "overturnings per decade if closed above".into(),
                per_decade(|h| h.overturnings_if_closed_above_per_year),
                true,
            ),
            line(
                "95 % lower".into(),
                per_decade(|h| h.overturnings_lower),
                true,
            ),
            line(
                "95 % upper".into(),
                per_decade(|h| h.overturnings_upper),
                true,
            ),
            line(
                "hours a year above".into(),
                at.iter()
                    .map(|h| (h.wind_mps, h.hours_above_per_year))
                    .filter(|p| p.1 > 0.0)
                    .collect(),
                true,
            ),
        ];
        series.retain(|s| !s.points.is_empty());
        let stem = format!(
            "year_{}",
            g.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
        );
        let chart = Chart {
            title: format!("{g}: risk against the closure threshold"),
            x_label: format!("anemometer wind, {statistic} (m/s)"),
            y_label: "overturnings per decade; hours a year".into(),
            x_log: false,
            y_log: true,
            series,
        };
        files.extend(chart.write(out, &stem, formats)?);
        let img = super::image_format(formats);
        html.push_str(&format!(
            "<figure id=\"{0}\"><img src=\"{0}.{img}\" alt=\"{1}\"><figcaption>{1} ({2}): the expected overturnings per decade if the group is closed above the wind on the x axis and drives unrestricted below it, with its 95 % interval, and the hours a year the closure would last.</figcaption></figure>\n",
            escape(&stem),
            escape(g),
            escape(&at[0].classes)
        ));
    }
    html.push_str("</body>\n</html>\n");
    files.push(super::write_page(&out.join(PAGE), &html)?);
    Ok(Some(files))
}

/// Hours a year per line of each group (the same for every class of the group).
fn lines_table(risk: &[AnnualRiskRow]) -> String {
    let mut h = String::from(
        "<h2>Hours a year per restriction line</h2>\n<table>\n<tr><th>group</th><th>line</th><th>anemometer wind (m/s)</th><th>hours a year</th><th>crossings diverted a year</th><th>overturnings per decade, without / with the line</th></tr>\n",
    );
    let mut by: BTreeMap<(&str, i64), (&AnnualRiskRow, f64, f64, f64)> = BTreeMap::new();
    for r in risk.iter().filter(|r| r.band != "year") {
        let key = (r.group.as_str(), r.line.unwrap_or(-1));
        let e = by.entry(key).or_insert((r, 0.0, 0.0, 0.0));
        e.1 += r.crossings_diverted_per_year;
        e.2 += r.overturnings_unrestricted_per_year;
        e.3 += r.overturnings_restricted_per_year;
    }
    for ((group, _), (r, diverted, free, held)) in by {
        let winds = match (r.from_wind_mps, r.to_wind_mps) {
            (None, Some(t)) => format!("below {t}"),
            (Some(f), Some(t)) => format!("{f} to {t}"),
            (Some(f), None) => format!("above {f}"),
            (None, None) => "every wind".into(),
        };
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{winds}</td><td>{}</td><td>{}</td><td>{} / {}</td></tr>\n",
            escape(group),
            escape(&r.text),
            sig(r.hours_per_year),
            sig(diverted),
            sig(10.0 * free),
            sig(10.0 * held)
        ));
    }
    h.push_str("</table>\n");
    h
}

/// The whole year per class, lane and direction, with intervals.
fn classes_table(risk: &[AnnualRiskRow]) -> String {
    let mut h = String::from(
        "<h2>Expected overturnings per decade</h2>\n<table>\n<tr><th>class</th><th>lane</th><th>direction</th><th>crossings a year</th><th>without restrictions [95 %]</th><th>with the plan [95 %]</th><th>share from winds above the simulated</th><th>note</th></tr>\n",
    );
    let (mut free, mut held) = (0.0, 0.0);
    for r in risk.iter().filter(|r| r.band == "year") {
        free += r.overturnings_unrestricted_per_year;
        held += r.overturnings_restricted_per_year;
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} [{}, {}]</td><td>{} [{}, {}]</td><td>{:.2}</td><td>{}</td></tr>\n",
            escape(&r.vehicle_class),
            escape(&r.lane),
            escape(&r.direction),
            sig(r.crossings_per_year),
            sig(10.0 * r.overturnings_unrestricted_per_year),
            sig(10.0 * r.overturnings_unrestricted_lower),
            sig(10.0 * r.overturnings_unrestricted_upper),
            sig(10.0 * r.overturnings_restricted_per_year),
            sig(10.0 * r.overturnings_restricted_lower),
            sig(10.0 * r.overturnings_restricted_upper),
            r.share_beyond_simulated,
            escape(r.note.as_deref().unwrap_or(""))
        ));
    }
    h.push_str(&format!(
        "<tr><th colspan=\"4\">all (expected values add; intervals do not)</th><th>{}</th><th>{}</th><th></th><th></th></tr>\n</table>\n",
        sig(10.0 * free),
        sig(10.0 * held)
    ));
    h
}
