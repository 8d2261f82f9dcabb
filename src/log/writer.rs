//! Writing a run log.
//!
//! ```no_run
//! use wvbi::log::{ChannelSpec, Reserved, RunLogWriter, RunMetadata};
//! # fn main() -> Result<(), wvbi::log::LogError> {
//! let meta = RunMetadata { run_id: "r1".into(), seed: 7, solver: "none".into(), ..Default::default() };
//! let mut log = RunLogWriter::create("run.mcap", &meta, "[wind]\nspeed_mps = 20\n")?;
//! let u = log.add_channel(
//!     ChannelSpec::reserved(Reserved::WindFieldU, 20.0, vec!["p0".into(), "p1".into()])
//!         .with_x_m(vec![0.0, 10.0]),
//! )?;
//! for step in 0..100u64 {
//!     log.write(u, step * 50_000_000, &[20.1, 19.8])?; // t = step / 20 Hz, in ns
//! }
//! log.finish()?; // renames run.mcap.tmp to run.mcap
//! # Ok(()) }
//! ```
//!
//! Layout: the `wvbi.run` metadata and the `run.toml` attachment first (so that a truncated log
//! still has them), then chunks (zstd by default, [`WriterOptions::zstd_level`]) that each hold
//! one channel's messages of one time window (1 s of simulation time by default). Windows follow
//! each other in time across channels: when a message falls past the open window, every channel
//! writes its buffered messages as its own chunk (in the order the channels were added) and the
//! next window opens. A log cut anywhere therefore keeps every channel up to about one window
//! before the cut, and reading one channel still decompresses only that channel's chunks. A
//! channel whose buffer reaches 4 MiB within a window writes it early. The summary carries every
//! index (chunk, message, metadata, attachment, statistics). zstd, when on, runs in the calling
//! thread.
//!
//! Log time = the run's epoch ([`RunMetadata::log_epoch_ns`], see [`super::epoch`]) + the time
//! given to [`RunLogWriter::write`] (simulation time); the `run.toml` attachment is stamped at
//! the epoch.
//!
//! An unfinished writer (an error, a panic, a drop without `finish`) leaves only
//! `NAME.mcap.tmp`, never `NAME.mcap`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;

use super::LogError;
use super::cdr;
use super::registry::ChannelSpec;
use super::run::{CONFIG_ATTACHMENT_NAME, CONFIG_MEDIA_TYPE, RUN_METADATA_NAME, RunMetadata};
use super::schema::{MESSAGE_ENCODING, MessageType, SCHEMA_ENCODING};

/// A channel of an open writer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ChannelId(usize);

/// Tuning of the writer; the defaults are what wvbi uses.
#[derive(Clone, Debug)]
pub struct WriterOptions {
    /// The time window whose messages each channel writes as one chunk, ns of simulation time
    /// (default 1 s).
    pub block_duration_ns: u64,
    /// Uncompressed bytes a channel buffers at most before it writes its block (default 4 MiB).
    pub block_bytes: usize,
    /// The zstd level of the chunks (default 1: level 3 saved 0.8 % of a run log's bytes for
    /// 40 % more compression time); `None` writes them uncompressed (every MCAP
    /// reader reads both).
    pub zstd_level: Option<u32>,
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions {
            block_duration_ns: 1_000_000_000,
            block_bytes: 4 << 20,
            zstd_level: Some(1),
        }
    }
}

struct ChannelState {
    spec: ChannelSpec,
    mcap_id: u16,
    entries: usize,
    width: usize,
    /// Encoded messages of the open block, back to back.
    buf: Vec<u8>,
    /// (log time, payload length) of each buffered message.
    pending: Vec<(u64, usize)>,
    sequence: u32,
    last_time_ns: Option<u64>,
    messages: u64,
}

/// What a finished log holds.
#[derive(Clone, Debug)]
pub struct WrittenLog {
    /// The final path.
    pub path: PathBuf,
    /// Messages per topic.
    pub messages: BTreeMap<String, u64>,
    /// File size, bytes.
    pub bytes: u64,
}

/// A run log being written; see the module documentation.
pub struct RunLogWriter {
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    path: PathBuf,
    tmp_path: PathBuf,
    options: WriterOptions,
    schema_ids: BTreeMap<&'static str, u16>,
    channels: Vec<ChannelState>,
    /// Added to every message's time: the log time of simulation time 0, ns.
    epoch_ns: u64,
    /// The end of the open time window (simulation time, ns), once a message was written.
    window_end_ns: Option<u64>,
}

/// The temporary path a log is written to before the rename.
pub fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

impl RunLogWriter {
    /// Creates `path` (through `path.tmp`) with the run's metadata and resolved configuration.
    pub fn create(
        path: impl AsRef<Path>,
        run: &RunMetadata,
        resolved_config_toml: &str,
    ) -> Result<RunLogWriter, LogError> {
        RunLogWriter::create_with_options(path, run, resolved_config_toml, WriterOptions::default())
    }

    /// [`RunLogWriter::create`] with options.
    pub fn create_with_options(
        path: impl AsRef<Path>,
        run: &RunMetadata,
        resolved_config_toml: &str,
        options: WriterOptions,
    ) -> Result<RunLogWriter, LogError> {
        let path = path.as_ref().to_path_buf();
        let tmp_path = temporary_path(&path);
        let io = |source| LogError::Io {
            path: tmp_path.clone(),
            source,
        };
        let file = File::create(&tmp_path).map_err(io)?;
        let mcap_err = |source| LogError::Mcap {
            path: tmp_path.clone(),
            source,
        };
        let mut mcap = mcap::WriteOptions::new()
            .compression(options.zstd_level.map(|_| mcap::Compression::Zstd))
            .compression_level(options.zstd_level.unwrap_or_default())
            // The sweep parallelises over runs: no zstd worker pool per writer.
            .compression_threads(0)
            // Blocks are flushed by hand; the threshold only splits a block over its cap.
            .chunk_size(Some(2 * options.block_bytes as u64 + (1 << 20)))
            .library(format!(
                "wvbi/{} {}",
                crate::PROGRAM_VERSION,
                mcap::LIBRARY_IDENTIFIER
            ))
            .create(BufWriter::with_capacity(1 << 20, file))
            .map_err(mcap_err)?;
        mcap.write_metadata(&mcap::records::Metadata {
            name: RUN_METADATA_NAME.into(),
            metadata: run.to_record(resolved_config_toml),
        })
        .map_err(mcap_err)?;
        mcap.attach(&mcap::Attachment {
            log_time: run.log_epoch_ns,
            create_time: run.log_epoch_ns,
            name: CONFIG_ATTACHMENT_NAME.into(),
            media_type: CONFIG_MEDIA_TYPE.into(),
            data: std::borrow::Cow::Borrowed(resolved_config_toml.as_bytes()),
        })
        .map_err(mcap_err)?;
        Ok(RunLogWriter {
            mcap: Some(mcap),
            path,
            tmp_path,
            options,
            schema_ids: BTreeMap::new(),
            channels: Vec::new(),
            epoch_ns: run.log_epoch_ns,
            window_end_ns: None,
        })
    }

    fn mcap_error(&self, source: mcap::McapError) -> LogError {
        LogError::Mcap {
            path: self.tmp_path.clone(),
            source,
        }
    }

    fn schema_id(&mut self, kind: MessageType) -> Result<u16, LogError> {
        if let Some(&id) = self.schema_ids.get(kind.schema_name()) {
            return Ok(id);
        }
        let mcap = self.mcap.as_mut().expect("writer is open until finish");
        let id = mcap
            .add_schema(
                kind.schema_name(),
                SCHEMA_ENCODING,
                kind.schema_text().as_bytes(),
            )
            .map_err(|e| LogError::Mcap {
                path: self.tmp_path.clone(),
                source: e,
            })?;
        self.schema_ids.insert(kind.schema_name(), id);
        Ok(id)
    }

    /// Declares a channel. Topics are unique within a log.
    pub fn add_channel(&mut self, spec: ChannelSpec) -> Result<ChannelId, LogError> {
        spec.validate()?;
        if self.channels.iter().any(|c| c.spec.topic == spec.topic) {
            return Err(LogError::BadChannel {
                topic: spec.topic,
                message: "this topic was already added to the log".into(),
            });
        }
        let schema_id = self.schema_id(spec.message)?;
        let metadata = spec.to_metadata();
        let mcap = self.mcap.as_mut().expect("writer is open until finish");
        let mcap_id = mcap
            .add_channel(schema_id, &spec.topic, MESSAGE_ENCODING, &metadata)
            .map_err(|e| LogError::Mcap {
                path: self.tmp_path.clone(),
                source: e,
            })?;
        let entries = spec.labels.len();
        self.channels.push(ChannelState {
            width: spec.width(),
            entries,
            spec,
            mcap_id,
            buf: Vec::new(),
            pending: Vec::new(),
            sequence: 0,
            last_time_ns: None,
            messages: 0,
        });
        Ok(ChannelId(self.channels.len() - 1))
    }

    /// The spec a channel was added with.
    pub fn spec(&self, id: ChannelId) -> &ChannelSpec {
        &self.channels[id.0].spec
    }

    /// Writes one time step of a channel: `values` laid out field by field (see
    /// [`super::schema`]), `time_ns` the simulation time (the log time is the epoch plus it).
    /// Times must increase per channel. Non-finite values are written as they are (the analysis
    /// reports them).
    pub fn write(&mut self, id: ChannelId, time_ns: u64, values: &[f64]) -> Result<(), LogError> {
        let Some(ch) = self.channels.get_mut(id.0) else {
            return Err(LogError::BadChannel {
                topic: format!("<channel id {}>", id.0),
                message: "not a channel of this writer".into(),
            });
        };
        if values.len() != ch.width {
            return Err(LogError::BadChannel {
                topic: ch.spec.topic.clone(),
                message: format!(
                    "a message takes {} values ({} with {} entries), got {}",
                    ch.width,
                    ch.spec.message.schema_name(),
                    ch.entries,
                    values.len()
                ),
            });
        }
        if let Some(last) = ch.last_time_ns
            && time_ns <= last
        {
            return Err(LogError::BadChannel {
                topic: ch.spec.topic.clone(),
                message: format!("time {time_ns} ns does not increase (last {last} ns)"),
            });
        }
        let Some(log_time) = self.epoch_ns.checked_add(time_ns) else {
            return Err(LogError::BadChannel {
                topic: ch.spec.topic.clone(),
                message: format!(
                    "time {time_ns} ns after the epoch {} ns is past the last log time MCAP can hold",
                    self.epoch_ns
                ),
            });
        };
        ch.last_time_ns = Some(time_ns);
        let window = self.options.block_duration_ns.max(1);
        let next_end = (time_ns / window).saturating_add(1).saturating_mul(window);
        match self.window_end_ns {
            Some(end) if time_ns >= end => {
                // The open window is over: every channel writes its part of it, in order.
                for i in 0..self.channels.len() {
                    self.flush_channel(i)?;
                }
                self.window_end_ns = Some(next_end);
            }
            None => self.window_end_ns = Some(next_end),
            Some(_) => {}
        }
        let ch = &mut self.channels[id.0];
        let before = ch.buf.len();
        cdr::encode(ch.spec.message, ch.entries, values, &mut ch.buf);
        ch.pending.push((log_time, ch.buf.len() - before));
        if ch.buf.len() >= self.options.block_bytes {
            self.flush_channel(id.0)?;
        }
        Ok(())
    }

    /// Writes the buffered block of one channel as its own chunk.
    fn flush_channel(&mut self, index: usize) -> Result<(), LogError> {
        let ch = &mut self.channels[index];
        if ch.pending.is_empty() {
            return Ok(());
        }
        let mcap = self.mcap.as_mut().expect("writer is open until finish");
        let mut at = 0;
        let result = (|| {
            for &(log_time, len) in &ch.pending {
                let header = MessageHeader {
                    channel_id: ch.mcap_id,
                    sequence: ch.sequence,
                    log_time,
                    publish_time: log_time,
                };
                mcap.write_to_known_channel(&header, &ch.buf[at..at + len])?;
                ch.sequence = ch.sequence.wrapping_add(1);
                ch.messages += 1;
                at += len;
            }
            mcap.flush()
        })();
        ch.pending.clear();
        ch.buf.clear();
        result.map_err(|e| self.mcap_error(e))
    }

    /// Writes every buffered block, the summary and the footer, syncs the file and renames it to
    /// its final name. The error of any step is returned (and the final name is not created).
    pub fn finish(self) -> Result<WrittenLog, LogError> {
        self.finish_unsynced()?.persist()
    }

    /// Writes every buffered block, the summary and the footer into the temporary file, and
    /// stops there: [`UnsyncedLog::persist_while`] then syncs and renames it while the caller
    /// reads it.
    pub fn finish_unsynced(mut self) -> Result<UnsyncedLog, LogError> {
        for i in 0..self.channels.len() {
            self.flush_channel(i)?;
        }
        let mut mcap = self.mcap.take().expect("writer is open until finish");
        mcap.finish().map_err(|e| self.mcap_error(e))?;
        let buf = mcap.into_inner();
        let file = buf.into_inner().map_err(|e| LogError::Io {
            path: self.tmp_path.clone(),
            source: e.into_error(),
        })?;
        let bytes = file.metadata().map_err(|source| LogError::Io {
            path: self.tmp_path.clone(),
            source,
        })?;
        Ok(UnsyncedLog {
            file,
            tmp_path: std::mem::take(&mut self.tmp_path),
            written: WrittenLog {
                path: std::mem::take(&mut self.path),
                messages: self
                    .channels
                    .iter()
                    .map(|c| (c.spec.topic.clone(), c.messages))
                    .collect(),
                bytes: bytes.len(),
            },
        })
    }
}

/// A log written in full to its temporary file (`NAME.mcap.tmp`) but neither synced nor at its
/// final name ([`RunLogWriter::finish_unsynced`]). Dropped, it leaves only the temporary file.
#[derive(Debug)]
pub struct UnsyncedLog {
    file: File,
    tmp_path: PathBuf,
    written: WrittenLog,
}

impl UnsyncedLog {
    /// The temporary file holding the log's bytes.
    pub fn temporary_path(&self) -> &Path {
        &self.tmp_path
    }

    /// Syncs the file and renames it to its final name ([`RunLogWriter::finish`]).
    pub fn persist(self) -> Result<WrittenLog, LogError> {
        let synced = self.file.sync_all();
        self.rename_after(synced)
    }

    /// Syncs the file on another thread while `work` runs on this one with the temporary path
    /// (to read the log back, say), then renames it to its final name: the disk's wait overlaps
    /// the work. The log is at its final name, durable, once this returns `Ok`.
    pub fn persist_while<R>(
        self,
        work: impl FnOnce(&Path) -> R,
    ) -> (Result<WrittenLog, LogError>, R) {
        let (synced, result) = std::thread::scope(|scope| {
            let sync = scope.spawn(|| self.file.sync_all());
            let result = work(&self.tmp_path);
            (sync.join().expect("fsync does not panic"), result)
        });
        (self.rename_after(synced), result)
    }

    /// The final name, once the sync succeeded.
    fn rename_after(self, synced: std::io::Result<()>) -> Result<WrittenLog, LogError> {
        let UnsyncedLog {
            file,
            tmp_path,
            written,
        } = self;
        synced.map_err(|source| LogError::Io {
            path: tmp_path.clone(),
            source,
        })?;
        drop(file);
        std::fs::rename(&tmp_path, &written.path).map_err(|source| LogError::Io {
            path: written.path.clone(),
            source,
        })?;
        Ok(written)
    }
}

impl Drop for RunLogWriter {
    fn drop(&mut self) {
        // Unfinished: flush what is buffered so that the temporary file holds as much as possible
        // for a post-mortem; mcap's own drop then writes its summary. The final name is never made.
        if self.mcap.is_some() {
            for i in 0..self.channels.len() {
                let _ = self.flush_channel(i);
            }
        }
    }
}
