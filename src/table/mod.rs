//! Parquet tables for dashboards: the only module that depends on `arrow`/`parquet`.
//!
//! One file per table, `DIR/tables/<name>.parquet`, long format, units in column names, zstd,
//! the table name, the table schema version and the program version in the key-value metadata
//! (`wvbi.table`, `wvbi.table_schema_version`, `wvbi.program_version`). Every table is documented
//! in `schemas/tables/<name>.md`; a golden test compares those files with [`Table::columns`].
//! Writes are atomic (a temporary file in the same folder, then rename).
//!
//! # Design
//!
//! Moved from ARCHITECTURE.md, which is now a map.
//!
//! - One Parquet file per table (`DIR/tables/<name>.parquet`), zstd, dictionary encoding falling back
//!   to PLAIN (every reader: pyarrow, DuckDB, polars, pandas, fastparquet, Spark; no
//!   BYTE_STREAM_SPLIT, which fastparquet cannot decode), long format, units in column names;
//!   `wvbi.table`, `wvbi.table_schema_version` (2), `wvbi.program_version`,
//!   `wvbi.parameter_columns`, and in a sweep `wvbi.pipeline`, `wvbi.plan_sha256` in both the Arrow
//!   schema metadata and the file's key-value metadata.
//! - Rows are plain structs declared with the `table!` macro, which derives the column list and the
//!   record batch (`parameters: true`: the table carries the parameter block); `schemas/tables/*.md`
//!   documents them and `tests/table_schemas.rs` fails when the code and the documents (or the
//!   frozen version-2 column list) disagree.
//! - The parameter block (`table/parameters.rs`, rule in `schemas/README.md`): after a table's own
//!   columns, `basic_wind_speed_mps`, `vehicle_speed_kmh`, `seed` (uint64), `solver`, then every
//!   other sweep key by its dotted name, typed from its TOML values, nullable; built once per sweep
//!   from `plan.json` (`PlanFile::run_parameter_block`, `group_parameter_block` for
//!   `critical_wind`), so every part has the same columns; `wvbi analyze` without a plan types a
//!   log's text parameters by what they read (`ParameterBlock::from_text_rows`). A parameter that
//!   is a table's own column is not repeated. `FileContext` = block + provenance, passed to
//!   `write_table_with`, `write_part_to`, `concat_parts`.
//! - `runs` keeps run parameters as `parameters_json`, and `run_parameters` holds them in long format
//!   (a fixed schema whatever the sweep's parameters); `runs.run_seed` is the derived seed (uint64).
//! - Read back typed: `Table::from_batch`, `read_rows`, `read_rows_where` (one batch decoded at a
//!   time, the block ignored); `concat_parts` streams parts into one file; `write_part_to` skips the
//!   fsync (per-run parts; `is_readable` checks a footer). File key-value metadata is sorted by key
//!   (deterministic bytes). `critical_wind` is the aggregate stage's table.
//! - Encodings, measured on the 7 per-run tables of the quick pipeline's 8 logs (`wvbi analyze`,
//!   same rows): before (BYTE_STREAM_SPLIT doubles, no dictionary) 340,680 bytes, fastparquet fails
//!   on 6 of 7 ("Encoding 9"); after (PLAIN doubles without dictionary, dictionary for the rest, the
//!   parameter block added) 367,566 bytes (+7.9 %; `spectra` 284,308 -> 304,554), every reader
//!   opens all 7. pyarrow re-encoding of the same rows: BSS 339,502, PLAIN doubles 355,187,
//!   dictionary doubles 447,677 bytes (why doubles have no dictionary). Read time of all 7 (median
//!   of 15, pyarrow / polars; load average 19 on 2 cores): before 32-365 / 9-23 ms, after 37-245 /
//!   6-28 ms: no difference above the noise of the shared machine.

mod annual;
mod comparison;
pub mod measure;
mod parameters;
mod read;
mod rows;

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{
    ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::properties::WriterProperties;

pub use annual::{AnnualHoursRow, AnnualRiskRow};
pub use comparison::{PaperComparisonRow, ReplicationLadderRow};
pub use parameters::{
    LEADING_PARAMETERS, PARAMETER_COLUMNS_KEY, ParameterBlock, ParameterColumn, ParameterValue,
};
pub use read::{
    Cell, ReadTable, batches, is_readable, read_columns, read_rows, read_rows_where, read_table,
};
pub use rows::{
    ComfortRow, CriticalSearchRow, CriticalWindRow, DesignOutputRow, FragilityRow,
    IdentifiedModeRow, InputRow, ModeRow, OverturningProbabilityRow, PeakEnvelopeRow,
    RunParameterRow, RunRow, SafetyRow, SensitivityRow, SetupModeRow, SpectrumRow,
    StabilizationRow, ThirdOctaveRow, WindManagementPointRow, WindManagementRow,
    WindRestrictionRow,
};

/// The table schema version: bumped when a column is added, removed, renamed or retyped.
pub const TABLE_SCHEMA_VERSION: &str = "3";

/// Why a table could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// File system.
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Parquet.
    #[error("{}: parquet", path.display())]
    Parquet {
        path: PathBuf,
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// A column read back is missing or of another type.
    #[error(
        "table `{table}`: column `{column}` is missing or not {expected} (without nulls when not nullable)"
    )]
    Column {
        table: String,
        column: String,
        expected: &'static str,
    },
    /// A parameter value does not fit its column's type.
    #[error("run parameters of `{key}`: `{parameter}` = `{value}`: expected {expected}")]
    Parameter {
        key: String,
        parameter: String,
        value: String,
        expected: &'static str,
    },
    /// A parameter has the name of one of the table's own columns.
    #[error(
        "table `{table}`: the run parameter `{column}` has the name of one of the table's columns"
    )]
    ParameterName { table: String, column: String },
    /// Arrow.
    #[error("table `{table}`: arrow")]
    Arrow {
        table: String,
        #[source]
        source: arrow_schema::ArrowError,
    },
}

/// The column types tables use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnType {
    /// UTF-8 text (Arrow Utf8; pyarrow `string`, DuckDB `VARCHAR`).
    String,
    /// IEEE double (pyarrow `double`, DuckDB `DOUBLE`).
    Float64,
    /// 64-bit signed integer (pyarrow `int64`, DuckDB `BIGINT`).
    Int64,
    /// 64-bit unsigned integer (pyarrow `uint64`, DuckDB `UBIGINT`; seeds).
    UInt64,
    /// Boolean (pyarrow `bool`, DuckDB `BOOLEAN`).
    Bool,
}

impl ColumnType {
    /// The name used in `schemas/tables/*.md` (pyarrow's).
    pub fn name(self) -> &'static str {
        match self {
            ColumnType::String => "string",
            ColumnType::Float64 => "double",
            ColumnType::Int64 => "int64",
            ColumnType::UInt64 => "uint64",
            ColumnType::Bool => "bool",
        }
    }

    fn arrow(self) -> DataType {
        match self {
            ColumnType::String => DataType::Utf8,
            ColumnType::Float64 => DataType::Float64,
            ColumnType::Int64 => DataType::Int64,
            ColumnType::UInt64 => DataType::UInt64,
            ColumnType::Bool => DataType::Boolean,
        }
    }
}

/// One column of a table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColumnDef {
    /// Its name (with the unit).
    pub name: &'static str,
    /// Its type.
    pub ty: ColumnType,
    /// Whether it may be null.
    pub nullable: bool,
}

/// A value type a row field may have.
pub trait ColumnValue: Clone {
    /// The column type.
    const TYPE: ColumnType;
    /// Whether the column is nullable.
    const NULLABLE: bool;
    /// The Arrow array of a column.
    fn array(values: Vec<Self>) -> ArrayRef;
    /// The values of a column read back (None when the array has another type, or nulls in a
    /// non-nullable column).
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>>;
}

fn downcast<A: 'static>(array: &ArrayRef) -> Option<&A> {
    array.as_any().downcast_ref::<A>()
}

fn nullable_values<A, T>(array: &ArrayRef, get: impl Fn(&A, usize) -> T) -> Option<Vec<Option<T>>>
where
    A: arrow_array::Array + 'static,
{
    let a = downcast::<A>(array)?;
    Some(
        (0..a.len())
            .map(|i| if a.is_null(i) { None } else { Some(get(a, i)) })
            .collect(),
    )
}

fn required<T>(values: Option<Vec<Option<T>>>) -> Option<Vec<T>> {
    values?.into_iter().collect()
}

impl ColumnValue for String {
    const TYPE: ColumnType = ColumnType::String;
    const NULLABLE: bool = false;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(StringArray::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        required(nullable_values::<StringArray, _>(array, |a, i| {
            a.value(i).to_string()
        }))
    }
}

impl ColumnValue for Option<String> {
    const TYPE: ColumnType = ColumnType::String;
    const NULLABLE: bool = true;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(StringArray::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        nullable_values::<StringArray, _>(array, |a, i| a.value(i).to_string())
    }
}

impl ColumnValue for f64 {
    const TYPE: ColumnType = ColumnType::Float64;
    const NULLABLE: bool = false;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(Float64Array::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        required(nullable_values::<Float64Array, _>(array, |a, i| a.value(i)))
    }
}

impl ColumnValue for Option<f64> {
    const TYPE: ColumnType = ColumnType::Float64;
    const NULLABLE: bool = true;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(Float64Array::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        nullable_values::<Float64Array, _>(array, |a, i| a.value(i))
    }
}

impl ColumnValue for i64 {
    const TYPE: ColumnType = ColumnType::Int64;
    const NULLABLE: bool = false;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(Int64Array::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        required(nullable_values::<Int64Array, _>(array, |a, i| a.value(i)))
    }
}

impl ColumnValue for Option<i64> {
    const TYPE: ColumnType = ColumnType::Int64;
    const NULLABLE: bool = true;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(Int64Array::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        nullable_values::<Int64Array, _>(array, |a, i| a.value(i))
    }
}

impl ColumnValue for u64 {
    const TYPE: ColumnType = ColumnType::UInt64;
    const NULLABLE: bool = false;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(UInt64Array::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        required(nullable_values::<UInt64Array, _>(array, |a, i| a.value(i)))
    }
}

impl ColumnValue for Option<u64> {
    const TYPE: ColumnType = ColumnType::UInt64;
    const NULLABLE: bool = true;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(UInt64Array::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        nullable_values::<UInt64Array, _>(array, |a, i| a.value(i))
    }
}

impl ColumnValue for bool {
    const TYPE: ColumnType = ColumnType::Bool;
    const NULLABLE: bool = false;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(BooleanArray::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        required(nullable_values::<BooleanArray, _>(array, |a, i| a.value(i)))
    }
}

impl ColumnValue for Option<bool> {
    const TYPE: ColumnType = ColumnType::Bool;
    const NULLABLE: bool = true;
    fn array(values: Vec<Self>) -> ArrayRef {
        Arc::new(BooleanArray::from(values))
    }
    fn from_array(array: &ArrayRef) -> Option<Vec<Self>> {
        nullable_values::<BooleanArray, _>(array, |a, i| a.value(i))
    }
}

/// A table: a row type with its name and columns.
pub trait Table: Sized {
    /// The table name (file stem).
    const NAME: &'static str;
    /// Whether the table's files carry the parameter block after their own columns.
    const PARAMETERS: bool;
    /// The columns, in order.
    fn columns() -> Vec<ColumnDef>;
    /// The rows as an Arrow record batch.
    fn to_batch(rows: &[Self]) -> Result<RecordBatch, TableError>;
    /// The rows of a record batch read back (columns by name; a missing or mistyped column is
    /// an error naming it).
    fn from_batch(batch: &RecordBatch) -> Result<Vec<Self>, TableError>;
}

/// The Arrow schema of a table, with the wvbi key-value metadata (which the Parquet writer also
/// stores as the file's key-value metadata).
pub fn arrow_schema<T: Table>() -> Schema {
    let fields: Vec<Field> = T::columns()
        .iter()
        .map(|c| Field::new(c.name, c.ty.arrow(), c.nullable))
        .collect();
    Schema::new(fields).with_metadata(
        [
            ("wvbi.table".to_string(), T::NAME.to_string()),
            (
                "wvbi.table_schema_version".to_string(),
                TABLE_SCHEMA_VERSION.to_string(),
            ),
            (
                "wvbi.program_version".to_string(),
                crate::PROGRAM_VERSION.to_string(),
            ),
        ]
        .into_iter()
        .collect::<std::collections::HashMap<String, String>>(),
    )
}

/// Builds a table type: a row struct, its columns and its record batch.
macro_rules! table {
    (
        $(#[$meta:meta])*
        $row:ident, $name:literal, parameters: $params:literal, {
            $( $(#[$cmeta:meta])* $col:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq)]
        pub struct $row {
            $( $(#[$cmeta])* pub $col: $ty, )*
        }

        impl $crate::table::Table for $row {
            const NAME: &'static str = $name;
            const PARAMETERS: bool = $params;

            fn columns() -> Vec<$crate::table::ColumnDef> {
                vec![$( $crate::table::ColumnDef {
                    name: stringify!($col),
                    ty: <$ty as $crate::table::ColumnValue>::TYPE,
                    nullable: <$ty as $crate::table::ColumnValue>::NULLABLE,
                }, )*]
            }

            fn to_batch(rows: &[Self]) -> Result<arrow_array::RecordBatch, $crate::table::TableError> {
                let schema = std::sync::Arc::new($crate::table::arrow_schema::<Self>());
                let columns: Vec<arrow_array::ArrayRef> = vec![$(
                    <$ty as $crate::table::ColumnValue>::array(
                        rows.iter().map(|r| r.$col.clone()).collect(),
                    ),
                )*];
                arrow_array::RecordBatch::try_new(schema, columns).map_err(|source| {
                    $crate::table::TableError::Arrow { table: $name.to_string(), source }
                })
            }

            fn from_batch(batch: &arrow_array::RecordBatch) -> Result<Vec<Self>, $crate::table::TableError> {
                $(
                    let $col: Vec<$ty> = batch
                        .column_by_name(stringify!($col))
                        .and_then(<$ty as $crate::table::ColumnValue>::from_array)
                        .ok_or_else(|| $crate::table::TableError::Column {
                            table: $name.to_string(),
                            column: stringify!($col).to_string(),
                            expected: <$ty as $crate::table::ColumnValue>::TYPE.name(),
                        })?;
                    let mut $col = $col.into_iter();
                )*
                Ok((0..batch.num_rows())
                    .map(|_| $row {
                        $( $col: $col.next().expect("a column per row"), )*
                    })
                    .collect())
            }
        }
    };
}
pub(crate) use table;

/// What a table file carries besides its rows: the parameter block (in the tables that carry
/// one: [`Table::PARAMETERS`]) and provenance entries for the key-value metadata
/// (`wvbi.pipeline`, `wvbi.plan_sha256`).
#[derive(Clone, Debug, Default)]
pub struct FileContext {
    /// The parameter columns and their values per run (or group).
    pub parameters: ParameterBlock,
    /// Extra key-value metadata, by key.
    pub provenance: BTreeMap<String, String>,
}

impl FileContext {
    /// No parameters, no provenance (what [`write_table`] writes).
    pub fn none() -> FileContext {
        FileContext::default()
    }
}

/// The schema of table `T`'s files under `ctx`: its own columns, then the parameter block (when
/// `T` carries one), with the wvbi key-value metadata and the provenance.
pub fn file_schema<T: Table>(ctx: &FileContext) -> Result<Schema, TableError> {
    let base = arrow_schema::<T>();
    let mut metadata = base.metadata().clone();
    metadata.extend(ctx.provenance.clone());
    // A table without a block lists none (`[]`).
    let block = if T::PARAMETERS {
        own_block::<T>(&ctx.parameters)
    } else {
        ParameterBlock::none()
    };
    metadata.insert(PARAMETER_COLUMNS_KEY.to_string(), block.metadata_value());
    block.extend_schema(T::NAME, &base.with_metadata(metadata))
}

/// The block as table `T` carries it: without the parameters that are its own columns.
fn own_block<T: Table>(block: &ParameterBlock) -> ParameterBlock {
    let own: Vec<&str> = T::columns().iter().map(|c| c.name).collect();
    block.without(&own)
}

/// The path of a table under an output folder: `DIR/tables/<name>.parquet`.
pub fn table_path(out_dir: &Path, name: &str) -> PathBuf {
    out_dir.join("tables").join(format!("{name}.parquet"))
}

/// Writes a table to `DIR/tables/<name>.parquet` atomically, without parameters or provenance;
/// returns the path.
pub fn write_table<T: Table>(out_dir: &Path, rows: &[T]) -> Result<PathBuf, TableError> {
    write_table_with(out_dir, rows, &FileContext::none())
}

/// As [`write_table`], with a parameter block and provenance.
pub fn write_table_with<T: Table>(
    out_dir: &Path,
    rows: &[T],
    ctx: &FileContext,
) -> Result<PathBuf, TableError> {
    let path = table_path(out_dir, T::NAME);
    write_rows::<T>(&path, rows, ctx, FileKind::Table)?;
    Ok(path)
}

/// As [`write_table`], into a [`SyncBatch`](crate::config::SyncBatch): the file is written to
/// its temporary now, synced and renamed with the batch's other files by its `persist`.
pub fn write_table_into<T: Table>(
    batch: &crate::config::SyncBatch,
    out_dir: &Path,
    rows: &[T],
) -> Result<PathBuf, TableError> {
    let path = table_path(out_dir, T::NAME);
    write_rows::<T>(&path, rows, &FileContext::none(), FileKind::Batch(batch))?;
    Ok(path)
}

/// Writes a table to a given file atomically (a part of a partitioned table, for example).
pub fn write_table_to<T: Table>(path: &Path, rows: &[T]) -> Result<(), TableError> {
    write_table_to_with(path, rows, &FileContext::none())
}

/// As [`write_table_to`], with a parameter block and provenance.
pub fn write_table_to_with<T: Table>(
    path: &Path,
    rows: &[T],
    ctx: &FileContext,
) -> Result<(), TableError> {
    write_rows::<T>(path, rows, ctx, FileKind::Table)
}

/// As [`write_table_to`] with a context, for a run's part ([`FileKind::Part`]): without
/// syncing the file to the disk before the rename, atomic for the process (a kill at any
/// moment leaves the old file or the new one, never a partial one), not against a machine
/// crash, where the file may come back empty or torn; the pipeline writes its thousands of
/// per-run parts this way and checks a part's footer ([`is_readable`]) before it trusts it.
pub fn write_part_to<T: Table>(
    path: &Path,
    rows: &[T],
    ctx: &FileContext,
) -> Result<(), TableError> {
    write_rows::<T>(path, rows, ctx, FileKind::Part)
}

/// How a Parquet file is written.
#[derive(Clone, Copy, Debug)]
enum FileKind<'a> {
    /// A table someone reads: zstd, synced to the disk before the rename.
    Table,
    /// A run's part, an intermediate file of a few rows that aggregate reads once:
    /// uncompressed (a zstd context per column chunk, on writing and on reading, costs more
    /// than the bytes saved: 100,000 runs' parts are 7 million column chunks) and not synced.
    /// Its rows are the table's; the sweep tables made from parts have the same bytes.
    Part,
    /// A table (zstd) written into a batch, which syncs and renames it with its other files.
    Batch(&'a crate::config::SyncBatch),
}

fn write_rows<T: Table>(
    path: &Path,
    rows: &[T],
    ctx: &FileContext,
    kind: FileKind<'_>,
) -> Result<(), TableError> {
    let schema = Arc::new(file_schema::<T>(ctx)?);
    let batch = T::to_batch(rows)?;
    let batch = if T::PARAMETERS {
        own_block::<T>(&ctx.parameters).extend_batch(T::NAME, &batch, schema.clone())?
    } else {
        RecordBatch::try_new(schema.clone(), batch.columns().to_vec()).map_err(|source| {
            TableError::Arrow {
                table: T::NAME.to_string(),
                source,
            }
        })?
    };
    write_atomically(path, schema, kind, |writer, tmp| {
        writer.write(&batch).map_err(|source| TableError::Parquet {
            path: tmp.to_path_buf(),
            source,
        })?;
        Ok(rows.len())
    })
    .map(|_| ())
}

/// Concatenates parts of table `T` (files written by [`write_part_to`] with the same context,
/// read in the order given) into one file, atomically, streaming (one record batch in memory at
/// a time); returns the number of rows. The bytes depend only on the parts' content and order
/// and the context.
pub fn concat_parts<T: Table>(
    parts: &[PathBuf],
    path: &Path,
    ctx: &FileContext,
) -> Result<usize, TableError> {
    concat_with::<T>(parts, path, ctx, |batch, schema| {
        RecordBatch::try_new(schema, batch.columns().to_vec()).map_err(|source| TableError::Arrow {
            table: T::NAME.to_string(),
            source,
        })
    })
}

/// As [`concat_parts`], from parts written without a parameter block
/// ([`FileContext::none`]): each batch gets the block of `ctx` as it is copied (`wvbi analyze`
/// streams its logs' rows into such parts and knows the block's columns only at the end).
pub fn concat_bare_parts<T: Table>(
    parts: &[PathBuf],
    path: &Path,
    ctx: &FileContext,
) -> Result<usize, TableError> {
    let block = own_block::<T>(&ctx.parameters);
    concat_with::<T>(parts, path, ctx, |batch, schema| {
        if T::PARAMETERS {
            block.extend_batch(T::NAME, &batch, schema)
        } else {
            RecordBatch::try_new(schema, batch.columns().to_vec()).map_err(|source| {
                TableError::Arrow {
                    table: T::NAME.to_string(),
                    source,
                }
            })
        }
    })
}

fn concat_with<T: Table>(
    parts: &[PathBuf],
    path: &Path,
    ctx: &FileContext,
    convert: impl Fn(RecordBatch, Arc<Schema>) -> Result<RecordBatch, TableError>,
) -> Result<usize, TableError> {
    let schema = Arc::new(file_schema::<T>(ctx)?);
    write_atomically(path, schema.clone(), FileKind::Table, |writer, tmp| {
        let mut rows = 0;
        for part in parts {
            for batch in batches(part)? {
                let batch = convert(batch?, schema.clone()).map_err(|e| match e {
                    TableError::Arrow { source, .. } => TableError::Arrow {
                        table: format!("{} ({})", T::NAME, part.display()),
                        source,
                    },
                    other => other,
                })?;
                rows += batch.num_rows();
                writer.write(&batch).map_err(|source| TableError::Parquet {
                    path: tmp.to_path_buf(),
                    source,
                })?;
            }
        }
        Ok(rows)
    })
}

/// The writer properties of a table: zstd level 3 (a part: uncompressed), the schema's key-value metadata (sorted),
/// and encodings every reader knows (`schemas/README.md`, "Readers"): PLAIN doubles without a
/// dictionary (full-mantissa values: a dictionary only adds a page), dictionary encoding for
/// the other columns (falling back to PLAIN); data page v1, Parquet format 1.0 logical types.
/// No BYTE_STREAM_SPLIT: fastparquet cannot decode it ("Encoding 9").
fn writer_properties(schema: &Schema, kind: FileKind<'_>) -> WriterProperties {
    let mut props = WriterProperties::builder()
        .set_compression(match kind {
            FileKind::Table | FileKind::Batch(_) => {
                Compression::ZSTD(ZstdLevel::try_new(3).expect("zstd level 3"))
            }
            FileKind::Part => Compression::UNCOMPRESSED,
        })
        // The same keys as the Arrow schema's, as the file's own key-value metadata too (the
        // Arrow schema's metadata only lives inside the ARROW:schema entry).
        // Sorted by key: the schema's map has no order, the file's bytes must have one.
        .set_key_value_metadata(Some(
            schema
                .metadata()
                .iter()
                .collect::<BTreeMap<_, _>>()
                .into_iter()
                .map(|(k, v)| parquet::file::metadata::KeyValue::new(k.clone(), v.clone()))
                .collect(),
        ));
    for f in schema.fields() {
        if f.data_type() == &DataType::Float64 {
            let col = parquet::schema::types::ColumnPath::new(vec![f.name().clone()]);
            props = props.set_column_dictionary_enabled(col, false);
        }
    }
    props.build()
}

/// Opens `path.tmp`, lets `fill` write batches, closes, syncs (a table) and renames, or hands
/// the temporary to its batch (which syncs and renames it); removes the temporary on error.
fn write_atomically(
    path: &Path,
    schema: Arc<Schema>,
    kind: FileKind<'_>,
    fill: impl FnOnce(&mut ArrowWriter<&File>, &Path) -> Result<usize, TableError>,
) -> Result<usize, TableError> {
    let io = |source| TableError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io)?;
    }
    let props = writer_properties(&schema, kind);
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    let tmp = path.with_file_name(name);
    let pq = |source| TableError::Parquet {
        path: tmp.clone(),
        source,
    };
    let result = (|| {
        let file = File::create(&tmp).map_err(io)?;
        let mut writer = ArrowWriter::try_new(&file, schema, Some(props)).map_err(pq)?;
        let rows = fill(&mut writer, &tmp)?;
        // Always close (it writes the footer) and propagate its error.
        writer.close().map_err(pq)?;
        if let FileKind::Table = kind {
            file.sync_all().map_err(io)?;
        }
        Ok((rows, file))
    })();
    match result {
        Ok((rows, file)) => {
            match kind {
                FileKind::Batch(batch) => batch.add(file, tmp, path.to_path_buf()),
                _ => std::fs::rename(&tmp, path).map_err(io)?,
            }
            Ok(rows)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// The tables `wvbi aggregate` writes only for a pipeline with `[analysis.wind_management]`.
pub const WIND_MANAGEMENT_TABLES: [&str; 3] = [
    WindManagementRow::NAME,
    WindManagementPointRow::NAME,
    WindRestrictionRow::NAME,
];

/// The tables `wvbi aggregate` (and `wvbi year`) writes only for a pipeline with `[year]`.
pub const YEAR_TABLES: [&str; 2] = [AnnualRiskRow::NAME, AnnualHoursRow::NAME];

/// The table `wvbi report` writes only for a pipeline with `[ladder]`.
pub const LADDER_TABLES: [&str; 1] = [ReplicationLadderRow::NAME];

/// The tables `wvbi aggregate` writes only for a pipeline with a `[design]` and measures.
pub const DESIGN_TABLES: [&str; 2] = [SensitivityRow::NAME, DesignOutputRow::NAME];

/// The table `wvbi aggregate` writes only for a pipeline with `[critical_search]`.
pub const SEARCH_TABLES: [&str; 1] = [CriticalSearchRow::NAME];

/// Every table's name and columns, in a fixed order (docs, golden tests).
pub fn all_tables() -> Vec<(&'static str, Vec<ColumnDef>)> {
    vec![
        (RunRow::NAME, RunRow::columns()),
        (RunParameterRow::NAME, RunParameterRow::columns()),
        (ComfortRow::NAME, ComfortRow::columns()),
        (ThirdOctaveRow::NAME, ThirdOctaveRow::columns()),
        (PeakEnvelopeRow::NAME, PeakEnvelopeRow::columns()),
        (SpectrumRow::NAME, SpectrumRow::columns()),
        (SafetyRow::NAME, SafetyRow::columns()),
        (ModeRow::NAME, ModeRow::columns()),
        (CriticalWindRow::NAME, CriticalWindRow::columns()),
        (
            OverturningProbabilityRow::NAME,
            OverturningProbabilityRow::columns(),
        ),
        (FragilityRow::NAME, FragilityRow::columns()),
        (PaperComparisonRow::NAME, PaperComparisonRow::columns()),
        (ReplicationLadderRow::NAME, ReplicationLadderRow::columns()),
        (WindManagementRow::NAME, WindManagementRow::columns()),
        (
            WindManagementPointRow::NAME,
            WindManagementPointRow::columns(),
        ),
        (WindRestrictionRow::NAME, WindRestrictionRow::columns()),
        (IdentifiedModeRow::NAME, IdentifiedModeRow::columns()),
        (StabilizationRow::NAME, StabilizationRow::columns()),
        (SetupModeRow::NAME, SetupModeRow::columns()),
        (InputRow::NAME, InputRow::columns()),
        (SensitivityRow::NAME, SensitivityRow::columns()),
        (DesignOutputRow::NAME, DesignOutputRow::columns()),
        (CriticalSearchRow::NAME, CriticalSearchRow::columns()),
        (AnnualRiskRow::NAME, AnnualRiskRow::columns()),
        (AnnualHoursRow::NAME, AnnualHoursRow::columns()),
    ]
}
