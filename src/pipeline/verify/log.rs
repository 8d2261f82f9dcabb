//! `wvbi verify`: a log against a re-simulation of the configuration it embeds (`run.toml`).
//!
//! Identical bytes is the claim; when the bytes differ, [`compare_logs`] says where first: the
//! run metadata, the embedded configuration, the channel list, or the first channel (in the
//! log's channel order) whose messages differ, with the message index, its log time and the
//! value that differs.

use std::path::Path;

use crate::config::SourceFile;
use crate::log::LogReader;
use crate::pipeline::error::PipelineError;
use crate::simulate::{RunConfig, simulate_run};

/// Where two logs first differ.
#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    /// The channel's topic (none when the difference is not in a channel's messages).
    pub topic: Option<String>,
    /// The log time of the first differing message, ns.
    pub time_ns: Option<u64>,
    /// What differs, one line.
    pub message: String,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// The result of a verification.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// The re-simulated log has the same bytes.
    Identical {
        /// The log's size.
        bytes: u64,
    },
    /// It does not.
    Differs(Difference),
    /// The log is of an older schema version than this wvbi writes: its bytes cannot be made
    /// again here (the layout of its chunks, its codec level or its rounding changed by design).
    OlderVersion {
        /// The log's `log_schema_version`.
        log_version: u32,
        /// The writer's `program_version`.
        writer: String,
    },
}

impl Verdict {
    /// The sentence a user reads for an [`Verdict::OlderVersion`] log.
    pub fn older_version_text(log_version: u32, writer: &str) -> String {
        format!(
            "log schema version {log_version} (written by wvbi {writer}) cannot be re-simulated \
             byte for byte by wvbi {}, which writes version {} (schemas/README.md says what \
             changed); verify it with wvbi {writer}, or inspect and analyse it here",
            crate::PROGRAM_VERSION,
            crate::log::LOG_SCHEMA_VERSION
        )
    }
}

/// Re-simulates the run of `log` from its embedded configuration (into a temporary folder
/// beside nothing of the user's) and compares.
pub fn verify_log(log: &Path) -> Result<Verdict, PipelineError> {
    let reader = LogReader::open(log)?;
    if let Some(Ok(record)) = reader.run_record() {
        let version = crate::log::check_log_schema_version(&record.log_schema_version)
            .expect("the reader refuses the versions it does not read");
        if version < crate::log::LOG_SCHEMA_VERSION {
            return Ok(Verdict::OlderVersion {
                log_version: version,
                writer: record.program_version,
            });
        }
    }
    let Some(text) = reader.resolved_config()? else {
        return Err(PipelineError::Output {
            dir: log.to_path_buf(),
            message: "the log has no `run.toml` attachment: it cannot be re-simulated".into(),
        });
    };
    let name = format!("{} (run.toml)", log.display());
    let config = RunConfig::from_source(&SourceFile::from_text(name, text))?;
    let tmp = tempdir(log)?;
    let again = tmp.join(
        log.file_name()
            .map(|n| n.to_os_string())
            .unwrap_or_else(|| "run.mcap".into()),
    );
    let result = simulate_run(&config, &again)
        .map_err(PipelineError::from)
        .and_then(|_| compare_logs(log, &again));
    let _ = std::fs::remove_dir_all(&tmp);
    match result? {
        None => Ok(Verdict::Identical {
            bytes: std::fs::metadata(log)
                .map(|m| m.len())
                .map_err(|source| PipelineError::Io {
                    path: log.to_path_buf(),
                    source,
                })?,
        }),
        Some(d) => Ok(Verdict::Differs(d)),
    }
}

fn tempdir(log: &Path) -> Result<std::path::PathBuf, PipelineError> {
    let base = std::env::temp_dir();
    let dir = base.join(format!(
        "wvbi-verify-{}-{}",
        std::process::id(),
        &crate::log::run::sha256_hex(log.display().to_string().as_bytes())[..8]
    ));
    std::fs::create_dir_all(&dir).map_err(|source| PipelineError::Io {
        path: dir.clone(),
        source,
    })?;
    Ok(dir)
}

fn differ(message: String) -> Option<Difference> {
    Some(Difference {
        topic: None,
        time_ns: None,
        message,
    })
}

/// Compares two logs: none when their bytes are equal, else the first difference.
pub fn compare_logs(a: &Path, b: &Path) -> Result<Option<Difference>, PipelineError> {
    let read = |p: &Path| {
        std::fs::read(p).map_err(|source| PipelineError::Io {
            path: p.to_path_buf(),
            source,
        })
    };
    let (ba, bb) = (read(a)?, read(b)?);
    if ba == bb {
        return Ok(None);
    }
    let ra = LogReader::from_bytes(a.to_path_buf(), ba.clone())?;
    let rb = LogReader::from_bytes(b.to_path_buf(), bb.clone())?;
    let meta = |r: &LogReader| {
        r.metadata()
            .iter()
            .map(|m| (m.name.clone(), m.entries.clone()))
            .collect::<Vec<_>>()
    };
    let (ma, mb) = (meta(&ra), meta(&rb));
    if ma != mb {
        for (x, y) in ma.iter().zip(&mb) {
            if x != y {
                let key =
                    x.1.iter()
                        .find(|(k, v)| y.1.get(*k) != Some(v))
                        .map(|(k, v)| {
                            format!(
                                "key `{k}`: `{v}` vs `{}`",
                                y.1.get(k).map(String::as_str).unwrap_or("(absent)")
                            )
                        })
                        .unwrap_or_else(|| "keys differ".into());
                return Ok(differ(format!("metadata record `{}`: {key}", x.0)));
            }
        }
        return Ok(differ(format!(
            "metadata records: {} vs {}",
            ma.len(),
            mb.len()
        )));
    }
    if ra.resolved_config()? != rb.resolved_config()? {
        return Ok(differ("the embedded run.toml differs".into()));
    }
    let topics = |r: &LogReader| {
        r.channels()
            .iter()
            .map(|c| c.topic.clone())
            .collect::<Vec<_>>()
    };
    let (ta, tb) = (topics(&ra), topics(&rb));
    if ta != tb {
        return Ok(differ(format!(
            "channels differ: [{}] vs [{}]",
            ta.join(", "),
            tb.join(", ")
        )));
    }
    for topic in &ta {
        let ca = ra.read_channel(topic)?;
        let cb = rb.read_channel(topic)?;
        if ca.spec != cb.spec {
            return Ok(Some(Difference {
                topic: Some(topic.clone()),
                time_ns: None,
                message: format!(
                    "channel `{topic}`: its description (rate, labels, positions, units) differs"
                ),
            }));
        }
        let n = ca.len().min(cb.len());
        for i in 0..n {
            let (wa, wb) = (
                &ca.values[i * ca.width..(i + 1) * ca.width],
                &cb.values[i * cb.width..(i + 1) * cb.width],
            );
            let value = wa
                .iter()
                .zip(wb)
                .position(|(x, y)| x.to_bits() != y.to_bits());
            if ca.time_ns[i] != cb.time_ns[i] || value.is_some() || wa.len() != wb.len() {
                let what = match value {
                    Some(j) => format!(
                        "value {j} ({}) is {:e} vs {:e}",
                        describe_value(&ca.spec, j),
                        wa[j],
                        wb[j]
                    ),
                    None if ca.time_ns[i] != cb.time_ns[i] => {
                        format!("log time {} ns vs {} ns", ca.time_ns[i], cb.time_ns[i])
                    }
                    None => format!("{} values vs {}", wa.len(), wb.len()),
                };
                return Ok(Some(Difference {
                    topic: Some(topic.clone()),
                    time_ns: Some(ca.time_ns[i]),
                    message: format!(
                        "channel `{topic}`, message {i} at t = {:.6} s: {what}",
                        ca.time_ns[i] as f64 * 1e-9
                    ),
                }));
            }
        }
        if ca.len() != cb.len() {
            let at = ca.time_ns.get(n).or(cb.time_ns.get(n)).copied();
            return Ok(Some(Difference {
                topic: Some(topic.clone()),
                time_ns: at,
                message: format!(
                    "channel `{topic}`: {} messages vs {} (the first {n} are equal)",
                    ca.len(),
                    cb.len()
                ),
            }));
        }
    }
    let offset = ba
        .iter()
        .zip(&bb)
        .position(|(x, y)| x != y)
        .unwrap_or(ba.len().min(bb.len()));
    Ok(differ(format!(
        "every message, the metadata and the configuration are equal, but the files differ from byte {offset} ({} vs {} bytes): the container's layout (chunks, compression, summary) differs",
        ba.len(),
        bb.len()
    )))
}

fn describe_value(spec: &crate::log::ChannelSpec, index: usize) -> String {
    let fields = spec.message.fields();
    let entries = spec.labels.len().max(1);
    let mut at = 0;
    for f in fields {
        let width = if f.per_entry { entries } else { 1 };
        if index < at + width {
            return if f.per_entry {
                let e = index - at;
                format!(
                    "field `{}`, entry {e} `{}`",
                    f.name,
                    spec.labels.get(e).map(String::as_str).unwrap_or("")
                )
            } else {
                format!("field `{}`", f.name)
            };
        }
        at += width;
    }
    format!("index {index}")
}
