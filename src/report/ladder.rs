//! The replication ladder's page (`report/ladder.html`, linked from index.html) when the
//! folder's pipeline has `[ladder]`: the rung x claim matrix of table `replication_ladder`, each
//! cell the claim's value on that rung and whether it is reproduced, and the rungs' settings
//! with their sources.

use std::path::{Path, PathBuf};

use super::{LadderRung, ReportError, escape, write_page};
use crate::table::ReplicationLadderRow;
use crate::table::measure::num;

/// The page's file name in `report/`.
pub const PAGE: &str = "ladder.html";

/// Writes the page; its path.
pub fn page(
    out: &Path,
    rungs: &[LadderRung],
    rows: &[ReplicationLadderRow],
) -> Result<PathBuf, ReportError> {
    let mut claims: Vec<&str> = Vec::new();
    for r in rows {
        if !claims.contains(&r.claim_id.as_str()) {
            claims.push(&r.claim_id);
        }
    }
    let mut h = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>The replication ladder</title>\n<style>body{font-family:sans-serif;margin:1em}table{border-collapse:collapse}td,th{border:1px solid #ddd;padding:4px;vertical-align:top;font-size:90%}td.reproduced{background:#e6f4e6}td.not_reproduced{background:#f8e1e1}td.not_evaluable{background:#eee}th.claim{writing-mode:vertical-rl;transform:rotate(180deg)}</style>\n</head>\n<body>\n<h1>The replication ladder</h1>\n<p><a href=\"index.html\">the report</a>. Rung 0 is the paper's model as the paper describes it; each next rung switches one more modelling difference to wvbi's, so a claim that changes between two rungs changes with that difference alone (on this folder's one realisation of the wind and the road: a change smaller than the seed-to-seed spread is not a finding). Each cell: the claim's value on the rung's runs, judged with the claims file's pre-registered rule (green reproduced, red not, grey not evaluable). Table <code>../tables/replication_ladder.parquet</code> has every value and what was compared.</p>\n<table>\n<tr><th>rung</th><th>switches</th><th>criterion</th>",
    );
    for c in &claims {
        h.push_str(&format!("<th class=\"claim\">{}</th>", escape(c)));
    }
    h.push_str("<th>reproduced</th></tr>\n");
    for (i, rung) in rungs.iter().enumerate() {
        let on_rung: Vec<&ReplicationLadderRow> =
            rows.iter().filter(|r| r.rung_index == i as i64).collect();
        let switched = if rung.setting.is_empty() {
            "(the paper's model)".to_string()
        } else {
            format!(
                "<code>{}</code>: {} &rarr; {}",
                escape(&rung.setting),
                escape(&rung.paper_value),
                escape(&rung.wvbi_value)
            )
        };
        h.push_str(&format!(
            "<tr><td><b>{i}</b> {}</td><td>{switched}</td><td>{}</td>",
            escape(&rung.name),
            escape(&rung.criterion)
        ));
        for c in &claims {
            match on_rung.iter().find(|r| r.claim_id == *c) {
                Some(r) => {
                    let mark = match r.reproduced {
                        Some(true) => "&#10003;",
                        Some(false) => "&#10007;",
                        None => "&ndash;",
                    };
                    let value = r
                        .value
                        .map_or_else(String::new, |v| format!("<br>{}", num(v)));
                    h.push_str(&format!(
                        "<td class=\"{}\" title=\"{}\">{mark}{value}</td>",
                        escape(&r.status),
                        escape(&r.why)
                    ));
                }
                None => h.push_str("<td></td>"),
            }
        }
        let yes = on_rung
            .iter()
            .filter(|r| r.reproduced == Some(true))
            .count();
        h.push_str(&format!("<td>{yes} of {}</td></tr>\n", on_rung.len()));
    }
    h.push_str("</table>\n<h2>The rungs</h2>\n<ol start=\"0\">\n");
    for rung in rungs {
        h.push_str(&format!(
            "<li><b>{}</b>{}: {}</li>\n",
            escape(&rung.name),
            if rung.setting.is_empty() {
                String::new()
            } else {
                format!(" (<code>{}</code>)", escape(&rung.setting))
            },
            escape(&rung.source)
        ));
    }
    h.push_str("</ol>\n</body>\n</html>\n");
    write_page(&out.join(PAGE), &h)
}
