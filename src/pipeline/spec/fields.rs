//! Where a pipeline's fields come from, for its errors: `--set` overrides ([`Override`]: parsed as
//! a TOML key path and value, applied to the document before validation) and [`Fields`], which
//! points an error at the `--set` that wrote the field, else at its place in the file.

use std::path::PathBuf;

use crate::config::{ConfigError, SourceFile};
use crate::pipeline::error::PipelineError;

/// A `--set key=value` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The argument as given.
    pub arg: String,
    /// The key path (literal keys: `sweep."road.spectrum.class"` is two keys).
    pub keys: Vec<String>,
    /// The value.
    pub value: toml::Value,
}

impl Override {
    /// Parses `key=value`: the key in TOML key syntax (dotted, quoted parts allowed), the value
    /// a TOML value, or else taken as a string (`--set simulation.solver=direct`).
    pub fn parse(arg: &str) -> Result<Override, PipelineError> {
        let bad = |message: String| PipelineError::Override {
            arg: arg.to_string(),
            message,
        };
        let Some((key, value)) = arg.split_once('=') else {
            return Err(bad("expected KEY=VALUE".into()));
        };
        let (key, value) = (key.trim(), value.trim());
        if key.is_empty() {
            return Err(bad("the key is empty".into()));
        }
        let doc: toml::Table = match toml::from_str(&format!("{key} = {value}\n")) {
            Ok(t) => t,
            Err(_) => {
                let quoted = toml::Value::String(value.to_string()).to_string();
                toml::from_str(&format!("{key} = {quoted}\n")).map_err(|e| {
                    bad(format!(
                        "the key is not a TOML key path: {}",
                        e.message().trim()
                    ))
                })?
            }
        };
        // Unwrap the nested tables of the dotted key down to the value.
        let mut keys = Vec::new();
        let mut table = &doc;
        loop {
            let (k, v) = table.iter().next().expect("one key was parsed");
            keys.push(k.clone());
            match v {
                toml::Value::Table(t) if keys.len() < key_depth(key) => table = t,
                v => {
                    return Ok(Override {
                        arg: arg.to_string(),
                        keys,
                        value: v.clone(),
                    });
                }
            }
        }
    }

    pub(crate) fn apply(&self, doc: &mut toml::Table) -> Result<(), PipelineError> {
        let mut table = doc;
        for (i, k) in self.keys.iter().enumerate() {
            if i + 1 == self.keys.len() {
                table.insert(k.clone(), self.value.clone());
                return Ok(());
            }
            let entry = table
                .entry(k.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            table = match entry {
                toml::Value::Table(t) => t,
                other => {
                    return Err(PipelineError::Override {
                        arg: self.arg.clone(),
                        message: format!(
                            "`{}` is a {}, not a table",
                            self.keys[..=i].join("."),
                            other.type_str()
                        ),
                    });
                }
            };
        }
        Ok(())
    }

    /// Whether a field path (`simulation.solver`, `sweep`) lies under this override.
    fn covers(&self, field: &str) -> bool {
        let joined = self.keys.join(".");
        field == joined
            || field.starts_with(&format!("{joined}."))
            || field.starts_with(&format!("{joined}["))
            || joined.starts_with(&format!("{field}."))
    }
}

/// The number of keys of a TOML key path (dots outside quotes + 1).
fn key_depth(key: &str) -> usize {
    let mut depth = 1;
    let mut quote: Option<char> = None;
    for c in key.chars() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '.') => depth += 1,
            _ => {}
        }
    }
    depth
}

/// Where the fields of a pipeline come from, for its errors: the file, and the `--set`
/// overrides that may have written a field.
pub(crate) struct Fields<'a> {
    pub(crate) src: &'a SourceFile,
    pub(crate) overrides: &'a [Override],
}

impl Fields<'_> {
    /// An error in `field` (a dotted path).
    pub fn at(&self, field: &str, message: String) -> PipelineError {
        field_error(self.src, self.overrides, field, &message)
    }

    /// An error in the field of `keys` (keys that may hold dots, quoted in the message).
    pub fn at_keys(&self, keys: &[&str], message: String) -> PipelineError {
        let field = keys.join(".");
        if self.overrides.iter().any(|o| o.covers(&field)) {
            return field_error(self.src, self.overrides, &field, &message);
        }
        PipelineError::Config(ConfigError::Field {
            path: self.src.path.clone(),
            location: self.src.locate_keys(keys),
            field: if keys.len() > 1 {
                format!("{}.\"{}\"", keys[0], keys[1..].join("\".\""))
            } else {
                field
            },
            message,
        })
    }
}

/// A field error in the pipeline: attributed to the `--set` that wrote the field, else located
/// in the file.
pub(crate) fn field_error(
    src: &SourceFile,
    overrides: &[Override],
    field: &str,
    message: &str,
) -> PipelineError {
    if let Some(o) = overrides.iter().rev().find(|o| o.covers(field)) {
        return PipelineError::Config(ConfigError::Field {
            path: PathBuf::from(format!("--set {}", o.arg)),
            location: None,
            field: field.to_string(),
            message: message.to_string(),
        });
    }
    // An unknown field is located at its key when it can be found.
    if let Some(name) = message
        .strip_prefix("unknown field `")
        .and_then(|r| r.split('`').next())
    {
        let full = if field.is_empty() {
            name.to_string()
        } else {
            format!("{field}.{name}")
        };
        if let Some(loc) = src.locate(&full) {
            return PipelineError::Config(ConfigError::Field {
                path: src.path.clone(),
                location: Some(loc),
                field: field.to_string(),
                message: message.to_string(),
            });
        }
    }
    PipelineError::Config(src.error_at(field, message))
}
