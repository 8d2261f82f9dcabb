//! Run logs: MCAP files with `ros2msg` schemas and CDR messages. The only module that depends on
//! `mcap`.
//!
//! - [`schema`]: wvbi's message types (`schemas/wvbi_msgs/msg/*.msg`, embedded in every log).
//! - [`cdr`]: hand-written little-endian CDR for them.
//! - [`registry`]: the reserved channels (topic, type, units) and the channel metadata keys.
//! - [`run`]: the `wvbi.run` metadata record and the `run.toml` attachment.
//! - [`writer`]: [`RunLogWriter`]: create, add channels, write time steps, finish.
//! - [`reader`]: [`LogReader`]: indexed reads of selected channels, metadata and attachments
//!   from the summary, recovery of a truncated log.
//! - [`ros2msg`]: a decoder for any `ros2msg` schema (measured logs), to JSON values.
//!
//! One message per time step per channel, log time = simulation time in ns, many signals per
//! message (arrays over labelled entries).

pub mod cdr;
pub mod epoch;
pub mod example;
pub mod reader;
pub mod registry;
pub mod ros2msg;
pub mod run;
pub mod schema;
pub mod writer;

use std::path::PathBuf;

pub use epoch::{DEFAULT_LOG_EPOCH_UTC, LogEpoch};
pub use reader::{AttachmentInfo, ChannelData, ChannelInfo, LogReader, MetadataRecord, Truncation};
pub use registry::{ChannelSpec, RESERVED, Reserved, ReservedChannel};
pub use run::{RunMetadata, RunRecord};
pub use schema::{LOG_SCHEMA_VERSION, MessageType};
pub use writer::{ChannelId, RunLogWriter, UnsyncedLog, WriterOptions, WrittenLog};

/// The log time of time step `step` at `rate_hz`, ns (rounded to the nearest ns), so that every
/// stage stamps its messages the same way.
pub fn step_time_ns(step: u64, rate_hz: f64) -> u64 {
    (step as f64 * 1e9 / rate_hz).round() as u64
}

/// Why a log could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// A file could not be read, written or renamed.
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The MCAP library refused an operation.
    #[error("{}: MCAP", path.display())]
    Mcap {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    /// The file is not an MCAP file.
    #[error("{} is not an MCAP file: {message}", path.display())]
    NotMcap { path: PathBuf, message: String },
    /// The file is MCAP but damaged.
    #[error("{} is a damaged MCAP file: {message}", path.display())]
    Corrupt { path: PathBuf, message: String },
    /// A channel spec is inconsistent, or a write does not fit its channel.
    #[error("channel `{topic}`: {message}")]
    BadChannel { topic: String, message: String },
    /// A topic asked for is not in the log.
    #[error("{}: no channel `{topic}` (the log has: {})", path.display(), if available.is_empty() { "no channels".to_string() } else { available.join(", ") })]
    MissingChannel {
        path: PathBuf,
        topic: String,
        available: Vec<String>,
    },
    /// A message does not decode with its channel's schema.
    #[error("channel `{topic}`, message at {log_time_ns} ns: {message}")]
    BadMessage {
        topic: String,
        log_time_ns: u64,
        message: String,
    },
    /// The `wvbi.run` record is incomplete.
    #[error("run metadata: {message}")]
    BadRunMetadata { message: String },
}

impl LogError {
    /// Whether the file system failed (a full disk, a read-only folder), as opposed to the log's
    /// content: the run itself is not at fault and can be written again once the disk allows.
    pub fn is_io(&self) -> bool {
        matches!(
            self,
            LogError::Io { .. }
                | LogError::Mcap {
                    source: mcap::McapError::Io(_),
                    ..
                }
        )
    }
}
