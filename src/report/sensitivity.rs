//! The sensitivity page (`report/sensitivity.html`, linked from index.html) when the folder has
//! a design's `sensitivity` table: per measure, a mu*-sigma plot (`sens_<measure>_mu_sigma`:
//! each input a marker at its mean absolute elementary effect and their standard deviation,
//! with mu*'s bootstrap interval as a horizontal bar) and a tornado chart
//! (`sens_<measure>_tornado`: the inputs ranked by mu*, top first, each a bar from 0 to its
//! signed mean effect mu, the bar's y its rank), and the table of the indices; for a Sobol
//! design the tornado ranks the total indices with their intervals and the page lists S1 and ST.
//! The charts draw the top 10 inputs (their legends hold no more); the table lists every one.

use std::path::{Path, PathBuf};

use super::chart::{Chart, Series};
use super::{ReportError, escape};
use crate::table::{self, DesignOutputRow, SensitivityRow};

/// For a measure that is a paper claim (`[[design.measure]] claim`): the range its value takes
/// over the design's points, how many reproduce the claim by its rule, and the inputs that move
/// it most (mu*): the claim's explanation, measured.
fn claim_paragraph(outputs: &[DesignOutputRow], measure: &str, rows: &[&SensitivityRow]) -> String {
    let of: Vec<&DesignOutputRow> = outputs.iter().filter(|o| o.measure == measure).collect();
    let Some(claim) = of.iter().find_map(|o| o.claim_id.as_deref()) else {
        return String::new();
    };
    let values: Vec<f64> = of.iter().filter_map(|o| o.value).collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let yes: Vec<i64> = (of.iter())
        .filter(|o| o.reproduced == Some(true))
        .map(|o| o.design_point)
        .collect();
    let mut ranked: Vec<&&SensitivityRow> = rows.iter().filter(|r| r.mu_star.is_some()).collect();
    ranked.sort_by(|a, b| {
        b.mu_star
            .unwrap_or(0.0)
            .total_cmp(&a.mu_star.unwrap_or(0.0))
    });
    let top: Vec<String> = (ranked.iter().take(3))
        .map(|r| format!("{} (mu* {})", escape(&r.input), num(r.mu_star)))
        .collect();
    let reproduced = if yes.is_empty() {
        "no point inside the declared ranges reproduces it".to_string()
    } else {
        let shown: Vec<String> = yes.iter().take(8).map(i64::to_string).collect();
        format!(
            "{} reproduce it (design points {}{}; their inputs are in design_outputs: a combination to report, not a default)",
            yes.len(),
            shown.join(", "),
            if yes.len() > 8 { ", ..." } else { "" }
        )
    };
    format!(
        "<p><b>Claim <code>{}</code></b>: over {} design points its value spans {} to {}; {reproduced}. The inputs that move it most: {}.</p>\n",
        escape(claim),
        values.len(),
        num(Some(lo)),
        num(Some(hi)),
        if top.is_empty() {
            "none".to_string()
        } else {
            top.join(", ")
        }
    )
}

/// The page's file name.
pub const PAGE: &str = "sensitivity.html";

/// The inputs a chart draws (the top ones by mu* or ST; the page's table lists every input).
const CHARTED_INPUTS: usize = 10;

/// A file stem from a measure's name (letters, digits, `_`).
fn stem_part(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

fn point(name: String, points: Vec<(f64, f64)>) -> Series {
    Series {
        name,
        points,
        reference: false,
        markers: true,
    }
}

/// The ranking value of a row (mu* for Morris, ST for Sobol) with its interval.
fn rank_value(r: &SensitivityRow) -> Option<(f64, f64, f64)> {
    match (r.mu_star, r.st) {
        (Some(m), _) => Some((m, r.mu_star_low?, r.mu_star_high?)),
        (None, Some(st)) => Some((st, r.st_low?, r.st_high?)),
        _ => None,
    }
}

/// The measure's two charts.
fn charts(measure: &str, rows: &[&SensitivityRow]) -> (Chart, Chart) {
    let mut ranked: Vec<(&SensitivityRow, (f64, f64, f64))> = (rows.iter())
        .filter_map(|r| rank_value(r).map(|v| (*r, v)))
        .collect();
    ranked.sort_by(|a, b| b.1.0.total_cmp(&a.1.0));
    let morris = ranked.first().is_some_and(|(r, _)| r.mu_star.is_some());
    let mut scatter = Vec::new();
    let mut tornado = Vec::new();
    // The legend holds about a dozen entries: the top ones are drawn, the table lists all.
    let shown = ranked.len().min(CHARTED_INPUTS);
    for (i, (r, (value, low, high))) in ranked.iter().take(shown).enumerate() {
        let y = (shown - i) as f64;
        if morris {
            let sigma = r.sigma.unwrap_or(0.0);
            scatter.push(point(
                format!("{}: {}", i + 1, r.input),
                vec![(*low, sigma), (*value, sigma), (*high, sigma)],
            ));
            tornado.push(point(
                format!("{}: {} (mu)", i + 1, r.input),
                vec![(0.0, y), (r.mu.unwrap_or(0.0), y)],
            ));
        } else {
            scatter.push(point(
                format!("{}: {}", i + 1, r.input),
                vec![(r.s1.unwrap_or(0.0), *value)],
            ));
            tornado.push(point(
                format!("{}: {} (ST)", i + 1, r.input),
                vec![(*low, y), (*value, y), (*high, y)],
            ));
        }
    }
    let (sx, sy, tx) = if morris {
        (
            "mu* (mean |elementary effect|, measure units per unit probability)",
            "sigma (std of the elementary effects)",
            "mu (mean elementary effect, signed)",
        )
    } else {
        (
            "S1 (first-order index)",
            "ST (total index)",
            "ST with its 95 % interval",
        )
    };
    let of = if ranked.len() > shown {
        format!("the top {shown} of {} inputs", ranked.len())
    } else {
        "inputs".to_string()
    };
    let first = Chart {
        title: format!(
            "{measure}: {} ({of})",
            if morris { "mu* and sigma" } else { "S1 and ST" }
        ),
        x_label: sx.into(),
        y_label: sy.into(),
        x_log: false,
        y_log: false,
        series: scatter,
    };
    let second = Chart {
        title: format!("{measure}: {of} ranked (top = rank 1)"),
        x_label: tx.into(),
        y_label: "rank (n = first, 1 = last)".into(),
        x_log: false,
        y_log: false,
        series: tornado,
    };
    (first, second)
}

fn num(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.4}"))
}

/// Writes the page and its figures when `tables` has `sensitivity.parquet`.
pub(super) fn page(
    tables: &Path,
    out: &Path,
    formats: &[String],
) -> Result<Option<Vec<PathBuf>>, ReportError> {
    let path = tables.join(format!(
        "{}.parquet",
        <SensitivityRow as table::Table>::NAME
    ));
    if !path.exists() {
        return Ok(None);
    }
    let rows: Vec<SensitivityRow> = table::read_rows(&path)?;
    let outputs_path = tables.join(format!(
        "{}.parquet",
        <DesignOutputRow as table::Table>::NAME
    ));
    let outputs: Vec<DesignOutputRow> = if outputs_path.exists() {
        table::read_rows(&outputs_path)?
    } else {
        Vec::new()
    };
    let mut measures: Vec<&str> = Vec::new();
    for r in &rows {
        if !measures.contains(&r.measure.as_str()) {
            measures.push(&r.measure);
        }
    }
    let img = super::image_format(formats);
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Sensitivity</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:auto}img{max-width:100%;border:1px solid #ddd}table{border-collapse:collapse}td,th{border:1px solid #ddd;padding:4px;vertical-align:top}</style>\n</head>\n<body>\n<h1>Sensitivity: which input moves each measure</h1>\n<p><a href=\"index.html\">the report</a>. The design (<code>[design]</code>, pipelines/README.md) samples the declared inputs within their ranges (table <code>../tables/inputs.parquet</code>); each measure is taken once per design point (<code>../tables/design_outputs.parquet</code>) and weighed per input (<code>../tables/sensitivity.parquet</code>). Morris effects are changes of the measure per unit of the input's probability: mu* is the mean absolute change when the input moves across its whole declared range, sigma their spread (interactions, non-linearity); intervals are 95 % bootstrap.</p>\n",
    );
    let mut files = Vec::new();
    for measure in &measures {
        let of: Vec<&SensitivityRow> = rows.iter().filter(|r| r.measure == *measure).collect();
        html.push_str(&format!("<h2>{}</h2>\n", escape(measure)));
        let notes: Vec<&str> = (of.iter())
            .map(|r| r.note.as_str())
            .filter(|n| !n.is_empty())
            .collect();
        if let Some(note) = notes.first() {
            html.push_str(&format!("<p>No indices: {}</p>\n", escape(note)));
        }
        html.push_str(&claim_paragraph(&outputs, measure, &of));
        let (first, second) = charts(measure, &of);
        for (chart, kind, caption) in [
            (
                first,
                "mu_sigma",
                "each input at its mu* (marker; the bar is mu*'s 95 % interval) and sigma",
            ),
            (
                second,
                "tornado",
                "the inputs ranked by mu*, each a bar from 0 to its signed mean effect mu",
            ),
        ] {
            if chart.series.is_empty() {
                continue;
            }
            let stem = format!("sens_{}_{kind}", stem_part(measure));
            files.extend(chart.write(out, &stem, formats)?);
            html.push_str(&format!(
                "<figure id=\"{0}\"><img src=\"{0}.{img}\" alt=\"{1}\"><figcaption>{1}: {2}.</figcaption></figure>\n",
                escape(&stem),
                escape(measure),
                caption
            ));
        }
        html.push_str("<table>\n<tr><th>input</th><th>mu</th><th>mu*</th><th>mu* 95 %</th><th>sigma</th><th>S1</th><th>ST</th><th>used</th></tr>\n");
        let mut sorted = of.clone();
        sorted.sort_by(|a, b| {
            let key = |r: &SensitivityRow| rank_value(r).map_or(f64::NEG_INFINITY, |v| v.0);
            key(b).total_cmp(&key(a))
        });
        for r in sorted {
            html.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{} - {}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                escape(&r.input),
                num(r.mu),
                num(r.mu_star),
                num(r.mu_star_low),
                num(r.mu_star_high),
                num(r.sigma),
                num(r.s1),
                num(r.st),
                r.used
            ));
        }
        html.push_str("</table>\n");
    }
    html.push_str("</body>\n</html>\n");
    files.push(super::write_page(&out.join(PAGE), &html)?);
    Ok(Some(files))
}
