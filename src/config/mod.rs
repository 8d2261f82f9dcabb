//! Reading configuration files (bridges, vehicles, pipelines, wind and road settings).
//!
//! One mechanism for every TOML file wvbi reads, so that every error looks the same: the file, the
//! line and column, the field path (`members[3].section`), the value and what was expected.
//!
//! Parsing is two steps, in the style of ripgrep's flags: the raw, serde-derived form with
//! `deny_unknown_fields` (this module reports its errors), then a validated form built by the
//! owning module, whose cross-check errors are located in the file with [`SourceFile::error_at`].

pub mod field_path;
pub mod uncertainty;

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

pub use field_path::{FieldPath, Segment};
use toml::de::{DeTable, DeValue};

/// A configuration file's text with the name it is reported under.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The path as the user gave it (or a pseudo-name such as `<embedded quick.toml>`).
    pub path: PathBuf,
    /// The whole text.
    pub text: String,
}

/// A location in a configuration file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
}

/// Why a configuration file was refused.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read at all.
    #[error("cannot read {}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file was read but a field is wrong (syntax, type, unknown field, failed cross-check).
    #[error("{}", FieldDisplay(self))]
    Field {
        /// The file.
        path: PathBuf,
        /// Where in the file, when it could be located.
        location: Option<Location>,
        /// The field path, e.g. `members[3].section`; empty for the document itself.
        field: String,
        /// What is wrong: the value found and what was expected.
        message: String,
    },
}

struct FieldDisplay<'a>(&'a ConfigError);

impl fmt::Display for FieldDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ConfigError::Field {
            path,
            location,
            field,
            message,
        } = self.0
        else {
            unreachable!("FieldDisplay is only built for ConfigError::Field");
        };
        write!(f, "{}", path.display())?;
        if let Some(loc) = location {
            write!(f, ":{}:{}", loc.line, loc.column)?;
        }
        if !field.is_empty() {
            write!(f, ": field `{field}`")?;
        }
        write!(f, ": {message}")
    }
}

impl ConfigError {
    /// The field path the error names (empty for the document or a read error).
    pub fn field(&self) -> &str {
        match self {
            ConfigError::Read { .. } => "",
            ConfigError::Field { field, .. } => field,
        }
    }
}

impl SourceFile {
    /// Reads a file from disk.
    pub fn read(path: impl AsRef<Path>) -> Result<SourceFile, ConfigError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(SourceFile {
            path: path.to_path_buf(),
            text,
        })
    }

    /// A file held in memory (embedded defaults, tests).
    pub fn from_text(name: impl Into<PathBuf>, text: impl Into<String>) -> SourceFile {
        SourceFile {
            path: name.into(),
            text: text.into(),
        }
    }

    /// Deserialises the raw form `T`. Unknown fields are errors when `T` says
    /// `#[serde(deny_unknown_fields)]` (every wvbi configuration type does).
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, ConfigError> {
        let deserializer = toml::de::Deserializer::parse(&self.text)
            .map_err(|e| self.toml_error(&e, String::new()))?;
        serde_path_to_error::deserialize(deserializer).map_err(|e| {
            let field = e.path().to_string();
            let field = if field == "." { String::new() } else { field };
            self.toml_error(e.inner(), field)
        })
    }

    fn toml_error(&self, error: &toml::de::Error, field: String) -> ConfigError {
        let location = error.span().map(|span| self.location_of(span.start));
        ConfigError::Field {
            path: self.path.clone(),
            location,
            field,
            message: error.message().trim().to_string(),
        }
    }

    /// The 1-based line and column of a byte offset.
    pub fn location_of(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        Location { line, column }
    }

    /// The location of a field path (`members[3].section`, `deck.control_points[0]`) in the file:
    /// the value's span when the field is there, else the deepest parent that is.
    pub fn locate(&self, field: &str) -> Option<Location> {
        let doc = DeTable::parse(&self.text).ok()?;
        let mut span = doc.span();
        let mut value: Option<&DeValue<'_>> = None;
        let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
        let path = FieldPath::parse(field).ok();
        for segment in path.iter().flat_map(FieldPath::segments) {
            let next = match (segment, table, value) {
                (Segment::Key(key), Some(t), _) => t
                    .iter()
                    .find(|(k, _)| k.get_ref().as_ref() == key.as_str())
                    .map(|(_, v)| v),
                (Segment::Index(i), _, Some(DeValue::Array(a))) => a.get(*i),
                _ => None,
            };
            let Some(next) = next else { break };
            span = next.span();
            value = Some(next.get_ref());
            table = next.get_ref().as_table();
        }
        Some(self.location_of(span.start))
    }

    /// The location of a value reached by literal keys (keys may contain dots, e.g. the sweep
    /// axis `sweep."road.spectrum.class"`): the deepest key present.
    pub fn locate_keys(&self, keys: &[&str]) -> Option<Location> {
        let doc = DeTable::parse(&self.text).ok()?;
        let mut span = doc.span();
        let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
        for (i, key) in keys.iter().enumerate() {
            let Some(t) = table else { break };
            let Some((k, v)) = t.iter().find(|(k, _)| k.get_ref().as_ref() == *key) else {
                break;
            };
            // The last key itself (its line), a parent by its value (its table).
            span = if i + 1 == keys.len() {
                k.span()
            } else {
                v.span()
            };
            table = v.get_ref().as_table();
        }
        Some(self.location_of(span.start))
    }

    /// A cross-check error at a field: located in the file when the field path can be found.
    pub fn error_at(&self, field: impl Into<String>, message: impl Into<String>) -> ConfigError {
        let field = field.into();
        ConfigError::Field {
            path: self.path.clone(),
            location: self.locate(&field),
            field,
            message: message.into(),
        }
    }
}

/// Writes a file atomically: a temporary file in the same folder, synced, then renamed over the
/// target, so a crash never leaves a file that looks complete.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_streamed(path, false, |w| w.write_all(bytes)).map(|_| ())
}

/// [`write_atomic`] for content too large to hold: `fill` streams it into the buffered
/// temporary. With `keep_same`, a target that already holds the same bytes is left untouched
/// (its modification time too) and the temporary removed. Returns whether the target was
/// written.
pub fn write_atomic_streamed(
    path: &Path,
    keep_same: bool,
    fill: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> std::io::Result<bool> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    let result = (|| {
        let mut writer = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        fill(&mut writer)?;
        let file = writer
            .into_inner()
            .map_err(std::io::IntoInnerError::into_error)?;
        if keep_same && same_content(&tmp, path)? {
            std::fs::remove_file(&tmp)?;
            return Ok(false);
        }
        file.sync_all()?;
        std::fs::rename(&tmp, path)?;
        Ok(true)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Files written to their temporaries and not yet synced: [`SyncBatch::persist`] syncs them
/// all at once (one thread each, so that their waits on the disk overlap instead of adding up)
/// and then renames each over its target, so each file stays atomic as with [`write_atomic`].
/// A batch dropped without `persist` removes its temporaries.
#[derive(Debug, Default)]
pub struct SyncBatch {
    files: std::sync::Mutex<Vec<(std::fs::File, PathBuf, PathBuf)>>,
}

impl SyncBatch {
    /// Writes `bytes` to the temporary of `path` (in the same folder), unsynced.
    pub fn write(&self, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
        let tmp = temporary(path);
        let written = std::fs::File::create(&tmp).and_then(|mut f| {
            std::io::Write::write_all(&mut f, bytes)?;
            Ok(f)
        });
        match written {
            Ok(file) => {
                self.add(file, tmp, path.to_path_buf());
                Ok(())
            }
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(e)
            }
        }
    }

    /// Adds a temporary already written (`file`, its handle) that becomes `path`.
    pub fn add(&self, file: std::fs::File, tmp: PathBuf, path: PathBuf) {
        let mut files = self.files.lock().unwrap_or_else(|e| e.into_inner());
        files.push((file, tmp, path));
    }

    /// Syncs every file (side by side), then renames each synced one over its target in the
    /// order added; the first error is returned (with its target), its temporary removed.
    pub fn persist(self) -> Result<(), (PathBuf, std::io::Error)> {
        let files = std::mem::take(&mut *self.files.lock().unwrap_or_else(|e| e.into_inner()));
        let synced: Vec<std::io::Result<()>> = std::thread::scope(|scope| {
            let syncs: Vec<_> = (files.iter())
                .map(|(file, _, _)| scope.spawn(|| file.sync_all()))
                .collect();
            (syncs.into_iter())
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(std::io::Error::other("sync")))
                })
                .collect()
        });
        let mut first = None;
        for ((_, tmp, path), sync) in files.into_iter().zip(synced) {
            match sync.and_then(|()| std::fs::rename(&tmp, &path)) {
                Ok(()) => {}
                Err(e) => {
                    let _ = std::fs::remove_file(&tmp);
                    first.get_or_insert((path, e));
                }
            }
        }
        first.map_or(Ok(()), Err)
    }
}

impl Drop for SyncBatch {
    fn drop(&mut self) {
        let files = self.files.get_mut().unwrap_or_else(|e| e.into_inner());
        for (_, tmp, _) in files.drain(..) {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// The temporary of `path`: hidden, in the same folder, named by the process.
fn temporary(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp.{}", std::process::id()))
}

/// Whether two files hold the same bytes (false when `b` does not exist), read in blocks.
fn same_content(a: &Path, b: &Path) -> std::io::Result<bool> {
    use std::io::Read;
    let (Ok(fa), Ok(fb)) = (std::fs::File::open(a), std::fs::File::open(b)) else {
        return Ok(false);
    };
    if fa.metadata()?.len() != fb.metadata()?.len() {
        return Ok(false);
    }
    let (mut ra, mut rb) = (std::io::BufReader::new(fa), std::io::BufReader::new(fb));
    let (mut ba, mut bb) = (vec![0u8; 1 << 16], vec![0u8; 1 << 16]);
    loop {
        let n = ra.read(&mut ba)?;
        if n == 0 {
            return Ok(true);
        }
        rb.read_exact(&mut bb[..n])?;
        if ba[..n] != bb[..n] {
            return Ok(false);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Raw {
        name: String,
        #[serde(default)]
        items: Vec<Item>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Item {
        length_m: f64,
    }

    #[test]
    fn unknown_field_names_path_line_and_column() {
        let src = SourceFile::from_text(
            "t.toml",
            "name = \"a\"\n\n[[items]]\nlength_m = 1.0\n\n[[items]]\nlenght_m = 2.0\n",
        );
        let err = src.parse::<Raw>().unwrap_err();
        let text = err.to_string();
        assert!(text.starts_with("t.toml:7:1"), "{text}");
        assert!(text.contains("items[1]"), "{text}");
        assert!(text.contains("lenght_m"), "{text}");
    }

    #[test]
    fn wrong_type_names_the_field() {
        let src = SourceFile::from_text("t.toml", "name = \"a\"\n[[items]]\nlength_m = \"long\"\n");
        let err = src.parse::<Raw>().unwrap_err();
        let text = err.to_string();
        assert!(text.contains("t.toml:3:12"), "{text}");
        assert!(text.contains("items[0].length_m"), "{text}");
    }

    #[test]
    fn syntax_error_is_located() {
        let src = SourceFile::from_text("t.toml", "name = \"a\"\nitems = [\n");
        let text = src.parse::<Raw>().unwrap_err().to_string();
        assert!(text.starts_with("t.toml:"), "{text}");
    }

    #[test]
    fn cross_check_errors_are_located() {
        let src = SourceFile::from_text(
            "t.toml",
            "name = \"a\"\n[[items]]\nlength_m = 1.0\n[[items]]\nlength_m = -2.0\n",
        );
        let err = src.error_at("items[1].length_m", "value -2 must be positive");
        assert_eq!(
            err.to_string(),
            "t.toml:5:12: field `items[1].length_m`: value -2 must be positive"
        );
        // A path that is not in the file falls back to its deepest present parent.
        let err = src.error_at("items[1].width_m", "missing");
        assert!(err.to_string().starts_with("t.toml:4:1"), "{err}");
    }
}
