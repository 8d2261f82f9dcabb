//! Reading Parquet files: a table's record batches (a run's small part read whole, a sweep
//! table streamed), its rows, its columns by name, and whether a file has a complete footer.

use std::fs::File;
use std::path::Path;

use arrow_array::{BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray, UInt64Array};

use super::{Table, TableError, nullable_values};

/// Whether a file is a Parquet file with a complete footer (a torn file is not).
pub fn is_readable(path: &Path) -> bool {
    use parquet::file::reader::SerializedFileReader;
    match ParquetSource::open(path) {
        Ok(ParquetSource::Memory(b)) => SerializedFileReader::new(b).is_ok(),
        Ok(ParquetSource::File(f)) => SerializedFileReader::new(f).is_ok(),
        Err(_) => false,
    }
}

/// Files up to this size are read into memory whole by [`ParquetSource::open`].
const READ_WHOLE_BYTES: u64 = 8 << 20;

/// A Parquet file for a reader: a small one (a run's part) read whole, in one call, instead of
/// a read per column chunk through a duplicated handle (aggregate reads 7 parts per run, and
/// checks their footers first); a large one (a sweep table) streamed from the file.
enum ParquetSource {
    Memory(bytes::Bytes),
    File(File),
}

impl ParquetSource {
    fn open(path: &Path) -> std::io::Result<ParquetSource> {
        let file = File::open(path)?;
        let len = file.metadata()?.len();
        if len > READ_WHOLE_BYTES {
            return Ok(ParquetSource::File(file));
        }
        let mut bytes = Vec::with_capacity(len as usize);
        std::io::Read::read_to_end(&mut &file, &mut bytes)?;
        Ok(ParquetSource::Memory(bytes::Bytes::from(bytes)))
    }
}

/// The record batches of a Parquet file, read lazily.
pub fn batches(
    path: &Path,
) -> Result<impl Iterator<Item = Result<RecordBatch, TableError>> + use<>, TableError> {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let source = ParquetSource::open(path).map_err(|source| TableError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let owned = path.to_path_buf();
    let reader = match source {
        ParquetSource::Memory(b) => {
            ParquetRecordBatchReaderBuilder::try_new(b).and_then(|b| b.build())
        }
        ParquetSource::File(f) => {
            ParquetRecordBatchReaderBuilder::try_new(f).and_then(|b| b.build())
        }
    }
    .map_err(|source| TableError::Parquet {
        path: owned.clone(),
        source,
    })?;
    Ok(reader.map(move |b| {
        b.map_err(|source| TableError::Arrow {
            table: owned.display().to_string(),
            source,
        })
    }))
}

/// The rows of a table file that `keep` accepts (decoded one record batch at a time).
pub fn read_rows_where<T: Table>(
    path: &Path,
    mut keep: impl FnMut(&T) -> bool,
) -> Result<Vec<T>, TableError> {
    let mut out = Vec::new();
    for batch in batches(path)? {
        out.extend(T::from_batch(&batch?)?.into_iter().filter(|r| keep(r)));
    }
    Ok(out)
}

/// Every row of a table file.
pub fn read_rows<T: Table>(path: &Path) -> Result<Vec<T>, TableError> {
    read_rows_where(path, |_| true)
}

/// A table read back: its Arrow schema, key-value metadata and rows (for tests and tools).
#[derive(Debug)]
pub struct ReadTable {
    /// The record batches.
    pub batches: Vec<RecordBatch>,
    /// The key-value metadata.
    pub metadata: std::collections::BTreeMap<String, String>,
}

/// Reads a Parquet file.
pub fn read_table(path: &Path) -> Result<ReadTable, TableError> {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let pq = |source| TableError::Parquet {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(|source| TableError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(pq)?;
    let metadata = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    let reader = builder.build().map_err(pq)?;
    let mut batches = Vec::new();
    for b in reader {
        batches.push(b.map_err(|source| TableError::Arrow {
            table: path.display().to_string(),
            source,
        })?);
    }
    Ok(ReadTable { batches, metadata })
}

/// One cell of a table read by column name ([`read_columns`]): integers and doubles as numbers.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A null.
    Null,
    /// Text.
    Text(String),
    /// A double or an integer.
    Number(f64),
    /// A boolean.
    Bool(bool),
}

/// The named columns of a table file, column by column (`out[k][row]` is column `names[k]`), for
/// readers that pick columns by name at run time (the paper's claims). A name the file lacks is
/// a [`TableError::Column`]; a column of another type than the five is one too.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<Cell>>, TableError> {
    let mut out: Vec<Vec<Cell>> = vec![Vec::new(); names.len()];
    for batch in batches(path)? {
        let batch = batch?;
        for (k, name) in names.iter().enumerate() {
            let column_error = || TableError::Column {
                table: path.display().to_string(),
                column: name.to_string(),
                expected: "a string, double, integer or boolean column",
            };
            let a = batch.column_by_name(name).ok_or_else(column_error)?;
            let cells = None
                .or_else(|| {
                    nullable_values::<StringArray, _>(a, |a, i| Cell::Text(a.value(i).into()))
                })
                .or_else(|| nullable_values::<Float64Array, _>(a, |a, i| Cell::Number(a.value(i))))
                .or_else(|| {
                    nullable_values::<Int64Array, _>(a, |a, i| Cell::Number(a.value(i) as f64))
                })
                .or_else(|| {
                    nullable_values::<UInt64Array, _>(a, |a, i| Cell::Number(a.value(i) as f64))
                })
                .or_else(|| nullable_values::<BooleanArray, _>(a, |a, i| Cell::Bool(a.value(i))))
                .ok_or_else(column_error)?;
            out[k].extend(cells.into_iter().map(|c| c.unwrap_or(Cell::Null)));
        }
    }
    Ok(out)
}
