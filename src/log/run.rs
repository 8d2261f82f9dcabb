//! The run's identity in its log: the `wvbi.run` metadata record (flat strings) and the resolved
//! configuration as the attachment `run.toml`.
//!
//! Keys of `wvbi.run`:
//!
//! | key | value |
//! |---|---|
//! | `run_id` | the run's id (content hash of its resolved configuration, chosen by the pipeline) |
//! | `seed` | the run's seed, decimal |
//! | `solver` | the integration scheme and coordinates, e.g. `hht-alpha/modal` |
//! | `program_version` | [`crate::PROGRAM_VERSION`] of the writer |
//! | `log_schema_version` | [`super::LOG_SCHEMA_VERSION`] |
//! | `config_sha256` | sha256 (hex) of the attachment `run.toml`, byte for byte |
//! | `log_epoch_ns` | the log time of simulation time 0, ns since the Unix epoch ([`super::epoch`]; absent in older logs: 0) |
//! | `param.<name>` | every sweep parameter, e.g. `param.basic_wind_speed_mps` = `20` |

use std::collections::BTreeMap;

use sha2::{Digest, Sha256};

use super::LogError;
use super::schema::LOG_SCHEMA_VERSION;

/// The name of the run metadata record.
pub const RUN_METADATA_NAME: &str = "wvbi.run";
/// The name of the resolved-configuration attachment.
pub const CONFIG_ATTACHMENT_NAME: &str = "run.toml";
/// Its media type.
pub const CONFIG_MEDIA_TYPE: &str = "application/toml";
/// The `wvbi.run` key of the log epoch.
pub const LOG_EPOCH_KEY: &str = "log_epoch_ns";
/// The prefix of sweep parameter keys in `wvbi.run`.
pub const PARAM_PREFIX: &str = "param.";

/// What the caller says about a run; the writer adds the versions and the configuration hash.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunMetadata {
    /// The run's id.
    pub run_id: String,
    /// The run's seed.
    pub seed: u64,
    /// The solver, e.g. `hht-alpha/modal`.
    pub solver: String,
    /// Every sweep parameter, name (with unit suffix, `basic_wind_speed_mps`) to value.
    pub parameters: BTreeMap<String, String>,
    /// The log time of simulation time 0, ns since the Unix epoch: the writer stamps every
    /// message `log_epoch_ns + time` (0 by default here; runs take `simulation.log_epoch_utc`).
    pub log_epoch_ns: u64,
}

/// The `wvbi.run` record as read back from a log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunRecord {
    /// What the writer was given.
    pub run: RunMetadata,
    /// The writer's program version.
    pub program_version: String,
    /// The log schema version.
    pub log_schema_version: String,
    /// sha256 of `run.toml`, hex.
    pub config_sha256: String,
    /// Keys this version does not know (kept, shown by inspect).
    pub other: BTreeMap<String, String>,
}

/// Lower-case hex sha256 of some bytes.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// The sha256 (lowercase hex) and length of everything `reader` yields, read a block at a
/// time: the same digest as [`sha256_hex`] of the whole, in the memory of one block.
pub fn sha256_hex_streamed(mut reader: impl std::io::Read) -> std::io::Result<(String, u64)> {
    let mut hasher = Sha256::new();
    let mut block = vec![0u8; 1 << 18];
    let mut len = 0u64;
    loop {
        match reader.read(&mut block) {
            Ok(0) => break,
            Ok(n) => {
                hasher.update(&block[..n]);
                len += n as u64;
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        }
    }
    Ok((hex(&hasher.finalize()), len))
}

fn hex(digest: &[u8]) -> String {
    let mut s = String::with_capacity(2 * digest.len());
    for b in digest {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

impl RunMetadata {
    /// The flat record written into the log, for a resolved configuration text.
    pub fn to_record(&self, resolved_config_toml: &str) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        for (k, v) in &self.parameters {
            m.insert(format!("{PARAM_PREFIX}{k}"), v.clone());
        }
        m.insert("run_id".into(), self.run_id.clone());
        m.insert("seed".into(), self.seed.to_string());
        m.insert("solver".into(), self.solver.clone());
        m.insert("program_version".into(), crate::PROGRAM_VERSION.into());
        m.insert("log_schema_version".into(), LOG_SCHEMA_VERSION.to_string());
        m.insert(LOG_EPOCH_KEY.into(), self.log_epoch_ns.to_string());
        m.insert(
            "config_sha256".into(),
            sha256_hex(resolved_config_toml.as_bytes()),
        );
        m
    }
}

impl RunRecord {
    /// Parses a `wvbi.run` record.
    pub fn from_record(record: &BTreeMap<String, String>) -> Result<RunRecord, LogError> {
        let mut rest = record.clone();
        let mut need = |key: &str| {
            rest.remove(key).ok_or_else(|| LogError::BadRunMetadata {
                message: format!("`{RUN_METADATA_NAME}` has no `{key}`"),
            })
        };
        let run_id = need("run_id")?;
        let seed_text = need("seed")?;
        let solver = need("solver")?;
        let program_version = need("program_version")?;
        let log_schema_version = need("log_schema_version")?;
        let config_sha256 = need("config_sha256")?;
        let seed = seed_text.parse().map_err(|_| LogError::BadRunMetadata {
            message: format!("seed `{seed_text}` is not an unsigned integer"),
        })?;
        let log_epoch_ns = match rest.remove(LOG_EPOCH_KEY) {
            None => 0,
            Some(text) => text.parse().map_err(|_| LogError::BadRunMetadata {
                message: format!(
                    "{LOG_EPOCH_KEY} `{text}` is not an unsigned integer (ns since the Unix epoch)"
                ),
            })?,
        };
        let mut parameters = BTreeMap::new();
        let mut other = BTreeMap::new();
        for (k, v) in rest {
            match k.strip_prefix(PARAM_PREFIX) {
                Some(name) => {
                    parameters.insert(name.to_string(), v);
                }
                None => {
                    other.insert(k, v);
                }
            }
        }
        Ok(RunRecord {
            run: RunMetadata {
                run_id,
                seed,
                solver,
                parameters,
                log_epoch_ns,
            },
            program_version,
            log_schema_version,
            config_sha256,
            other,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_streamed_is_the_whole_digest() {
        // FIPS 180-2's two-block message, and a message longer than one read block.
        let two = b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
        let (digest, len) = sha256_hex_streamed(&two[..]).unwrap();
        assert_eq!(
            digest,
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
        assert_eq!(len, two.len() as u64);
        let long: Vec<u8> = (0..700_001u32).map(|i| (i * 7 % 251) as u8).collect();
        assert_eq!(
            sha256_hex_streamed(&long[..]).unwrap(),
            (sha256_hex(&long), long.len() as u64)
        );
    }

    #[test]
    fn sha256_of_abc() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn record_round_trip() {
        let meta = RunMetadata {
            run_id: "r1".into(),
            seed: 42,
            solver: "hht-alpha/modal".into(),
            parameters: [("basic_wind_speed_mps".to_string(), "20".to_string())].into(),
            log_epoch_ns: 946_684_800_000_000_000,
        };
        let rec = RunRecord::from_record(&meta.to_record("a = 1\n")).unwrap();
        assert_eq!(rec.run, meta);
        assert_eq!(rec.config_sha256, sha256_hex(b"a = 1\n"));
        assert!(rec.other.is_empty());
    }
}
