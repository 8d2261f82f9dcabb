//! `wvbi inspect`: channels, metadata and attachments of an MCAP log.

use anyhow::Context;
use clap::Args as ClapArgs;
use serde_json::json;

use wvbi::log::LogReader;

/// Arguments of `wvbi inspect`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The MCAP log.
    pub input: std::path::PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

struct Row {
    topic: String,
    schema: String,
    schema_encoding: String,
    message_encoding: String,
    messages: u64,
    declared_rate_hz: Option<f64>,
    measured_rate_hz: Option<f64>,
    range_ns: Option<(u64, u64)>,
    units: String,
    entries: usize,
    metadata: std::collections::BTreeMap<String, String>,
}

fn units_of(channel: &wvbi::log::ChannelInfo) -> String {
    let metadata = &channel.metadata;
    if let Some(u) = metadata.get("unit") {
        return u.clone();
    }
    // Schema field order for wvbi channels, key order otherwise.
    let mut per_field: Vec<(usize, String)> = metadata
        .iter()
        .filter_map(|(k, v)| {
            k.strip_prefix("unit.").map(|f| {
                let order = channel
                    .wvbi_type()
                    .and_then(|t| t.fields().iter().position(|x| x.name == f))
                    .unwrap_or(usize::MAX);
                (order, format!("{f}: {v}"))
            })
        })
        .collect();
    per_field.sort_by_key(|(order, _)| *order);
    per_field
        .into_iter()
        .map(|(_, s)| s)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs `wvbi inspect`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let log = LogReader::open(&args.input)
        .with_context(|| format!("cannot inspect {}", args.input.display()))?;
    // Times are shown since the run's start: the log epoch of a wvbi log, else the Unix epoch.
    let epoch_ns = wvbi::analysis::extract::log_epoch_ns(&log);
    let since_s = |t: u64| (i128::from(t) - i128::from(epoch_ns)) as f64 * 1e-9;
    let mut rows = Vec::new();
    for c in log.channels() {
        let range_ns = log.time_range(&c.topic)?;
        let measured_rate_hz = match range_ns {
            Some((a, b)) if b > a && c.message_count > 1 => {
                Some((c.message_count - 1) as f64 / ((b - a) as f64 * 1e-9))
            }
            _ => None,
        };
        let entries = c
            .metadata
            .get("labels")
            .and_then(|l| serde_json::from_str::<Vec<String>>(l).ok())
            .map_or(0, |l| l.len());
        rows.push(Row {
            topic: c.topic.clone(),
            schema: c.schema_name.clone(),
            schema_encoding: c.schema_encoding.clone(),
            message_encoding: c.message_encoding.clone(),
            messages: c.message_count,
            declared_rate_hz: c
                .metadata
                .get("sample_rate_hz")
                .and_then(|r| r.parse().ok()),
            measured_rate_hz,
            range_ns,
            units: units_of(c),
            entries,
            metadata: c.metadata.clone(),
        });
    }
    if args.json {
        let channels: Vec<_> = rows
            .iter()
            .map(|r| {
                json!({
                    "topic": r.topic,
                    "schema": r.schema,
                    "schema_encoding": r.schema_encoding,
                    "message_encoding": r.message_encoding,
                    "message_count": r.messages,
                    "sample_rate_hz": r.declared_rate_hz,
                    "measured_rate_hz": r.measured_rate_hz,
                    "start_time_s": r.range_ns.map(|(a, _)| since_s(a)),
                    "end_time_s": r.range_ns.map(|(_, b)| since_s(b)),
                    "units": r.units,
                    "entries": r.entries,
                    "metadata": r.metadata,
                })
            })
            .collect();
        let out = json!({
            "path": args.input.display().to_string(),
            "indexed": log.is_indexed(),
            "truncated": log.truncation().map(|t| t.to_string()),
            "log_epoch_ns": epoch_ns,
            "channels": channels,
            "metadata": log.metadata().iter().map(|m| json!({"name": m.name, "entries": m.entries})).collect::<Vec<_>>(),
            "attachments": log.attachments().iter().map(|a| json!({
                "name": a.name, "media_type": a.media_type, "size_bytes": a.size, "log_time_ns": a.log_time,
            })).collect::<Vec<_>>(),
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    outln!("{}", args.input.display());
    if let Some(t) = log.truncation() {
        outln!("warning: {t}");
    }
    outln!("log epoch: {epoch_ns} ns since 1970-01-01T00:00:00Z (time_s below counts from it)");
    outln!("\nchannels ({}):", rows.len());
    let w = rows.iter().map(|r| r.topic.len()).max().unwrap_or(5).max(5);
    let ws = rows
        .iter()
        .map(|r| r.schema.len())
        .max()
        .unwrap_or(6)
        .max(6);
    outln!(
        "  {:<w$}  {:<ws$}  {:<14}  {:>9}  {:>10}  {:>19}  {:>7}  units",
        "topic",
        "schema",
        "encoding",
        "messages",
        "rate_hz",
        "time_s",
        "entries"
    );
    for r in &rows {
        let rate = match (r.declared_rate_hz, r.measured_rate_hz) {
            (Some(d), _) => format!("{d}"),
            (None, Some(m)) => format!("~{m:.4}"),
            (None, None) => "-".into(),
        };
        let range = r.range_ns.map_or("-".to_string(), |(a, b)| {
            format!("{:.3}..{:.3}", since_s(a), since_s(b))
        });
        outln!(
            "  {:<w$}  {:<ws$}  {:<14}  {:>9}  {:>10}  {:>19}  {:>7}  {}",
            r.topic,
            r.schema,
            format!("{}/{}", r.schema_encoding, r.message_encoding),
            r.messages,
            rate,
            range,
            r.entries,
            r.units
        );
        if let (Some(d), Some(m)) = (r.declared_rate_hz, r.measured_rate_hz)
            && ((m - d) / d).abs() > 0.01
        {
            outln!(
                "  {:<w$}  note: measured rate {m:.4} Hz differs from the declared {d} Hz",
                ""
            );
        }
    }
    outln!("\nmetadata ({}):", log.metadata().len());
    for m in log.metadata() {
        outln!("  {}", m.name);
        for (k, v) in &m.entries {
            outln!("    {k} = {v}");
        }
    }
    outln!("\nattachments ({}):", log.attachments().len());
    for a in log.attachments() {
        outln!("  {}  {}  {} bytes", a.name, a.media_type, a.size);
    }
    Ok(())
}
