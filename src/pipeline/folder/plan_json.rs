//! `plan.json` written from a [`SweepPlan`] without holding it in memory.
//!
//! The bytes are those of `serde_json::to_string_pretty` of the whole plan file (format
//! `wvbi-plan/2`, unchanged: [`crate::pipeline::folder::plan_file::PlanFile`] reads it): the header serialised
//! once, then the runs in chunks serialised in parallel, each run pretty-printed alone and
//! indented to its depth (JSON strings hold no raw newline, so every newline of a run's text is
//! structural and takes the same four spaces). The chunks stream through sha256 and a
//! comparison with the file already in the folder ([`PlanJson::scan`]): a shard whose plan is
//! already there (the same bytes) writes nothing and reads no plan; else [`PlanJson::write`]
//! writes the file atomically.

use std::io::{Read, Write};
use std::path::Path;

use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::pipeline::error::PipelineError;
use crate::pipeline::folder::plan_file::{PLAN_FORMAT, RawRun};
use crate::pipeline::plan::SweepPlan;
use crate::pipeline::spec::settings::AnalysisSettings;
use crate::report::ReportSettings;

/// Runs per chunk serialised by one task.
const CHUNK_RUNS: usize = 512;
/// Chunks in memory at once.
const CHUNKS_AT_ONCE: usize = 16;

/// The header of `plan.json`: `PlanFile`'s fields in order, the runs empty.
#[derive(Serialize)]
struct Header<'a> {
    format: &'a str,
    pipeline: &'a str,
    thresholds: &'a [f64],
    analysis: &'a AnalysisSettings,
    limits_dir: Option<&'a str>,
    report: &'a ReportSettings,
    axes: Vec<(String, Vec<String>)>,
    runs: &'a [u8],
}

/// What follows the runs in `plan.json`: `PlanFile`'s last fields (with an empty runs' list to
/// cut at).
#[derive(Serialize)]
struct Tail<'a> {
    runs: &'a [u8],
    #[serde(skip_serializing_if = "Option::is_none")]
    wind_management: Option<&'a crate::pipeline::spec::wind_management::WindManagementPlan>,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    inputs: &'a [crate::pipeline::spec::uncertainty::DeclaredInput],
    #[serde(skip_serializing_if = "Option::is_none")]
    design: Option<&'a crate::pipeline::spec::design::RawDesign>,
    #[serde(skip_serializing_if = "Option::is_none")]
    critical_search: Option<&'a crate::pipeline::spec::search::RawSearch>,
    #[serde(skip_serializing_if = "Option::is_none")]
    year: Option<&'a crate::pipeline::spec::year::YearPlan>,
    #[serde(skip_serializing_if = "Option::is_none")]
    model: Option<&'a crate::report::ModelSpec>,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    ladder: &'a [crate::report::LadderRung],
}

/// The `plan.json` of a plan.
pub struct PlanJson<'a, 'p> {
    plan: &'a SweepPlan<'p>,
    /// The header up to the runs' list (`..."runs": `).
    head: String,
    /// After the runs' list: the fields that follow it and the closing brace.
    tail: String,
}

/// What [`PlanJson::scan`] found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Scan {
    /// The sha256 of the plan's `plan.json` (hex).
    pub sha256: String,
    /// Whether the folder's `plan.json` has exactly these bytes.
    pub unchanged: bool,
}

impl<'a, 'p> PlanJson<'a, 'p> {
    /// The plan file of `plan` (its analysis limits under `limits_dir`).
    pub fn new(plan: &'a SweepPlan<'p>, limits_dir: &str) -> PlanJson<'a, 'p> {
        let p = plan.pipeline();
        let header = Header {
            format: PLAN_FORMAT,
            pipeline: &p.name,
            thresholds: &p.thresholds,
            analysis: &p.analysis,
            limits_dir: Some(limits_dir),
            report: &p.report,
            axes: p
                .axes
                .iter()
                .map(|a| {
                    (
                        a.key.clone(),
                        a.values
                            .iter()
                            .map(crate::pipeline::parameter_text)
                            .collect(),
                    )
                })
                .collect(),
            runs: &[],
        };
        let text = serde_json::to_string_pretty(&header).expect("a plan header serialises");
        let head = text
            .strip_suffix("[]\n}")
            .expect("the runs are the header's last field")
            .to_string();
        let tail = serde_json::to_string_pretty(&Tail {
            runs: &[],
            wind_management: p.wind_management.as_ref(),
            inputs: &p.declared_inputs,
            design: p.design.as_ref().map(|d| &d.spec),
            critical_search: p.critical_search.as_ref(),
            year: p.year.as_ref(),
            model: p.model.as_ref(),
            ladder: &p.ladder,
        })
        .expect("a plan tail serialises");
        let tail = tail
            .strip_prefix("{\n  \"runs\": []")
            .expect("the runs are the tail's first field")
            .to_string();
        PlanJson { plan, head, tail }
    }

    /// Feeds the file's bytes, in order, to `sink`.
    fn stream(&self, mut sink: impl FnMut(&[u8]) -> std::io::Result<()>) -> std::io::Result<()> {
        use rayon::prelude::*;
        let n = self.plan.len();
        sink(self.head.as_bytes())?;
        if n == 0 {
            sink(b"[]")?;
            return sink(self.tail.as_bytes());
        }
        sink(b"[")?;
        let starts: Vec<usize> = (0..n).step_by(CHUNK_RUNS).collect();
        for block in starts.chunks(CHUNKS_AT_ONCE) {
            let texts: Vec<Vec<u8>> = block
                .par_iter()
                .map(|&start| self.chunk(start, (start + CHUNK_RUNS).min(n)))
                .collect();
            for t in &texts {
                sink(t)?;
            }
        }
        sink(b"\n  ]")?;
        sink(self.tail.as_bytes())
    }

    /// Runs `from..to` as they appear inside the runs' list.
    fn chunk(&self, from: usize, to: usize) -> Vec<u8> {
        let mut out = Vec::with_capacity((to - from) * 1024);
        let mut one = Vec::with_capacity(1024);
        for index in from..to {
            let p = self.plan;
            let run = RawRun {
                index,
                run_id: p.run_id(index),
                seed: p.seed(index).to_string(),
                config_sha256: p.config_sha256(index),
                parameters: p.parameter_texts(index),
                typed_parameters: p.typed_parameters(index),
            };
            one.clear();
            serde_json::to_writer_pretty(&mut one, &run).expect("a run serialises");
            out.extend_from_slice(if index == 0 { b"\n" } else { b",\n" });
            out.extend_from_slice(b"    ");
            for &b in &one {
                out.push(b);
                if b == b'\n' {
                    out.extend_from_slice(b"    ");
                }
            }
        }
        out
    }

    /// The sha256 of the file, and whether `path` already holds exactly its bytes (read as they
    /// are produced: nothing of either file is held).
    pub fn scan(&self, path: &Path) -> Result<Scan, PipelineError> {
        let mut sha = Sha256::new();
        let mut existing = std::fs::File::open(path).ok().map(std::io::BufReader::new);
        let mut same = existing.is_some();
        let mut buf = Vec::new();
        self.stream(|bytes| {
            sha.update(bytes);
            if same && let Some(file) = existing.as_mut() {
                buf.resize(bytes.len(), 0);
                same = file.read_exact(&mut buf).is_ok() && buf == bytes;
            }
            Ok(())
        })
        .expect("hashing does not fail");
        if same && let Some(file) = existing.as_mut() {
            // Nothing after the end.
            same = matches!(file.read(&mut [0u8; 1]), Ok(0));
        }
        Ok(Scan {
            sha256: crate::pipeline::plan::hex(&sha.finalize()),
            unchanged: same,
        })
    }

    /// Writes the file to `path` atomically (a temporary of this process, synced, renamed).
    pub fn write(&self, path: &Path) -> Result<(), PipelineError> {
        let io = |source| PipelineError::Io {
            path: path.to_path_buf(),
            source,
        };
        let dir = path.parent().expect("a file in a folder");
        std::fs::create_dir_all(dir).map_err(io)?;
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
        let result = (|| {
            let file = std::fs::File::create(&tmp)?;
            let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
            self.stream(|bytes| w.write_all(bytes))?;
            w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
            std::fs::rename(&tmp, path)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        result.map_err(io)
    }

    /// The whole file as text (tests, small plans).
    pub fn to_text(&self) -> String {
        let mut out = Vec::new();
        self.stream(|bytes| {
            out.extend_from_slice(bytes);
            Ok(())
        })
        .expect("a Vec takes bytes");
        String::from_utf8(out).expect("JSON is UTF-8")
    }
}
