//! The parameter block: the run parameters as typed columns beside a table's own columns, so that
//! a dashboard groups `comfort` by `vehicle_speed_kmh` without a join.
//!
//! The rule (`schemas/README.md`, "Parameter columns", documents it for readers):
//! - the block follows the table's own columns; its columns are the four run facts
//!   `basic_wind_speed_mps`, `vehicle_speed_kmh`, `seed`, `solver` (those known), then every
//!   other parameter under its own (dotted) name, by name;
//! - a column's type comes from its values: the two speeds are `double`, `seed` is `uint64`,
//!   `solver` is `string`; another parameter is `double`, `int64`, `bool` or `string` as its
//!   values are (integers mixed with floats are `double`, any other mix is `string`);
//! - every block column is nullable (a run that lacks the parameter has a null);
//! - the file's key-value metadata `wvbi.parameter_columns` lists the block's columns (a JSON list
//!   of names), so a reader can tell them from the table's own.
//!
//! A block is built once for a whole sweep (or a whole `analyze` call), so every part of a sweep
//! has the same columns and types, and looked up per row by a key column (`run_id`, or
//! `group_json` for `critical_wind`).

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray, UInt64Array,
};
use arrow_schema::{Field, Schema};

use super::{ColumnType, TableError};

/// The run facts every block starts with, in this order.
pub const LEADING_PARAMETERS: [(&str, ColumnType); 4] = [
    ("basic_wind_speed_mps", ColumnType::Float64),
    ("vehicle_speed_kmh", ColumnType::Float64),
    ("seed", ColumnType::UInt64),
    ("solver", ColumnType::String),
];

/// The key-value metadata key that lists the block's columns.
pub const PARAMETER_COLUMNS_KEY: &str = "wvbi.parameter_columns";

/// One parameter value.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ParameterValue {
    /// A float.
    Float(f64),
    /// A signed integer.
    Int(i64),
    /// An unsigned integer (`seed`).
    UInt(u64),
    /// A boolean.
    Bool(bool),
    /// Text (strings, and any value of another kind as its TOML text).
    Text(String),
}

impl ParameterValue {
    /// The value of a TOML value (arrays, tables and dates as their TOML text).
    pub fn from_toml(value: &toml::Value) -> ParameterValue {
        match value {
            toml::Value::Float(x) => ParameterValue::Float(*x),
            toml::Value::Integer(i) => ParameterValue::Int(*i),
            toml::Value::Boolean(b) => ParameterValue::Bool(*b),
            toml::Value::String(s) => ParameterValue::Text(s.clone()),
            other => ParameterValue::Text(other.to_string()),
        }
    }

    /// The value of a parameter known only as text (a log's metadata): an integer, a float or a
    /// boolean when the text is one, else the text.
    pub fn from_text(text: &str) -> ParameterValue {
        let t = text.trim();
        if let Ok(i) = t.parse::<i64>() {
            ParameterValue::Int(i)
        } else if let Ok(x) = t.parse::<f64>() {
            ParameterValue::Float(x)
        } else if let Ok(b) = t.parse::<bool>() {
            ParameterValue::Bool(b)
        } else {
            ParameterValue::Text(text.to_string())
        }
    }

    fn column_type(&self) -> ColumnType {
        match self {
            ParameterValue::Float(_) => ColumnType::Float64,
            ParameterValue::Int(_) => ColumnType::Int64,
            ParameterValue::UInt(_) => ColumnType::UInt64,
            ParameterValue::Bool(_) => ColumnType::Bool,
            ParameterValue::Text(_) => ColumnType::String,
        }
    }

    fn as_f64(&self) -> Option<f64> {
        match self {
            ParameterValue::Float(x) => Some(*x),
            ParameterValue::Int(i) => Some(*i as f64),
            ParameterValue::UInt(u) => Some(*u as f64),
            _ => None,
        }
    }

    fn as_u64(&self) -> Option<u64> {
        match self {
            ParameterValue::UInt(u) => Some(*u),
            ParameterValue::Int(i) => u64::try_from(*i).ok(),
            ParameterValue::Float(x) if x.fract() == 0.0 && *x >= 0.0 => Some(*x as u64),
            ParameterValue::Text(t) => t.trim().parse().ok(),
            _ => None,
        }
    }

    fn text(&self) -> String {
        match self {
            ParameterValue::Float(x) => x.to_string(),
            ParameterValue::Int(i) => i.to_string(),
            ParameterValue::UInt(u) => u.to_string(),
            ParameterValue::Bool(b) => b.to_string(),
            ParameterValue::Text(t) => t.clone(),
        }
    }
}

/// One column of a block.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParameterColumn {
    /// The parameter's name.
    pub name: String,
    /// Its type.
    pub ty: ColumnType,
}

/// The parameter columns of a set of runs (or groups), and each one's values.
#[derive(Clone, Debug, Default)]
pub struct ParameterBlock {
    key_column: &'static str,
    columns: Vec<ParameterColumn>,
    rows: HashMap<String, Vec<Option<ParameterValue>>>,
}

fn unify(a: ColumnType, b: ColumnType) -> ColumnType {
    use ColumnType::*;
    match (a, b) {
        (a, b) if a == b => a,
        (Float64, Int64) | (Int64, Float64) => Float64,
        _ => String,
    }
}

impl ParameterBlock {
    /// A block without columns (tables of logs without parameters).
    pub fn none() -> ParameterBlock {
        ParameterBlock::default()
    }

    /// The block of `entries` (key, parameters by name), looked up by `key_column`. The leading
    /// parameters get their fixed types; a value that does not fit one is an error.
    pub fn new(
        key_column: &'static str,
        entries: impl IntoIterator<Item = (String, BTreeMap<String, ParameterValue>)>,
    ) -> Result<ParameterBlock, TableError> {
        let entries: Vec<(String, BTreeMap<String, ParameterValue>)> =
            entries.into_iter().collect();
        let mut types: BTreeMap<&str, ColumnType> = BTreeMap::new();
        for (_, params) in &entries {
            for (name, value) in params {
                let ty = value.column_type();
                types
                    .entry(name.as_str())
                    .and_modify(|t| *t = unify(*t, ty))
                    .or_insert(ty);
            }
        }
        let mut columns: Vec<ParameterColumn> = LEADING_PARAMETERS
            .iter()
            .filter(|(name, _)| types.contains_key(name))
            .map(|(name, ty)| ParameterColumn {
                name: name.to_string(),
                ty: *ty,
            })
            .collect();
        columns.extend(
            types
                .iter()
                .filter(|(name, _)| !LEADING_PARAMETERS.iter().any(|(l, _)| l == *name))
                .map(|(name, ty)| ParameterColumn {
                    name: name.to_string(),
                    ty: *ty,
                }),
        );
        let mut rows = HashMap::with_capacity(entries.len());
        for (key, params) in entries {
            let mut values = Vec::with_capacity(columns.len());
            for c in &columns {
                let v = match params.get(&c.name) {
                    None => None,
                    Some(v) => Some(convert(v, c.ty).ok_or_else(|| TableError::Parameter {
                        key: key.clone(),
                        parameter: c.name.clone(),
                        value: v.text(),
                        expected: c.ty.name(),
                    })?),
                };
                values.push(v);
            }
            rows.insert(key, values);
        }
        Ok(ParameterBlock {
            key_column,
            columns,
            rows,
        })
    }

    /// The block of tables analysed from logs alone (no plan): each run's parameters as its
    /// log states them (text, typed by [`ParameterValue::from_text`]; `seed` unsigned, a value
    /// that does not fit a run fact's type left null), and its solver; a log without parameters
    /// adds nothing.
    pub fn from_text_rows(
        runs: &[super::RunRow],
        parameters: &[super::RunParameterRow],
    ) -> Result<ParameterBlock, TableError> {
        let mut by_run: BTreeMap<String, BTreeMap<String, ParameterValue>> = BTreeMap::new();
        for p in parameters {
            let value = ParameterValue::from_text(&p.value);
            // A foreign log's run fact that does not fit its fixed type (a seed `abc`) is left
            // null here; `run_parameters` keeps its text.
            let fits = LEADING_PARAMETERS
                .iter()
                .find(|(name, _)| *name == p.parameter)
                .is_none_or(|(_, ty)| convert(&value, *ty).is_some());
            if fits {
                by_run
                    .entry(p.run_id.clone())
                    .or_default()
                    .insert(p.parameter.clone(), value);
            }
        }
        for r in runs {
            if let Some(solver) = &r.solver {
                by_run
                    .entry(r.run_id.clone())
                    .or_default()
                    .insert("solver".into(), ParameterValue::Text(solver.clone()));
            }
        }
        ParameterBlock::new("run_id", by_run)
    }

    /// The block without the columns a table has as its own (`runs` has `solver`,
    /// `critical_wind` has `vehicle_speed_kmh` and `seed`): they are not repeated.
    pub fn without(&self, own: &[&str]) -> ParameterBlock {
        let keep: Vec<usize> = (0..self.columns.len())
            .filter(|&i| !own.contains(&self.columns[i].name.as_str()))
            .collect();
        ParameterBlock {
            key_column: self.key_column,
            columns: keep.iter().map(|&i| self.columns[i].clone()).collect(),
            rows: self
                .rows
                .iter()
                .map(|(k, v)| (k.clone(), keep.iter().map(|&i| v[i].clone()).collect()))
                .collect(),
        }
    }

    /// The block with the same columns and the row of `key` alone (a run's part needs no other
    /// row, and copying the block per table stays cheap however many runs it has).
    pub fn only(&self, key: &str) -> ParameterBlock {
        ParameterBlock {
            key_column: self.key_column,
            columns: self.columns.clone(),
            rows: self
                .rows
                .get_key_value(key)
                .map(|(k, v)| (k.clone(), v.clone()))
                .into_iter()
                .collect(),
        }
    }

    /// The columns, in order.
    pub fn columns(&self) -> &[ParameterColumn] {
        &self.columns
    }

    /// Whether the block has no columns.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// The block's Arrow fields (every one nullable).
    pub fn fields(&self) -> Vec<Field> {
        self.columns
            .iter()
            .map(|c| Field::new(&c.name, c.ty.arrow(), true))
            .collect()
    }

    /// `wvbi.parameter_columns`: the JSON list of the block's column names.
    pub fn metadata_value(&self) -> String {
        let names: Vec<&str> = self.columns.iter().map(|c| c.name.as_str()).collect();
        serde_json::to_string(&names).expect("strings serialise")
    }

    /// `schema` with the block's fields after its own (an error when a name is taken).
    pub fn extend_schema(&self, table: &str, schema: &Schema) -> Result<Schema, TableError> {
        let mut fields: Vec<Field> = schema.fields().iter().map(|f| f.as_ref().clone()).collect();
        for f in self.fields() {
            if fields.iter().any(|g| g.name() == f.name()) {
                return Err(TableError::ParameterName {
                    table: table.to_string(),
                    column: f.name().clone(),
                });
            }
            fields.push(f);
        }
        Ok(Schema::new(fields).with_metadata(schema.metadata().clone()))
    }

    /// The block's columns for the rows of `batch` (by its key column), appended, under
    /// `schema` (from [`ParameterBlock::extend_schema`]).
    pub fn extend_batch(
        &self,
        table: &str,
        batch: &RecordBatch,
        schema: Arc<Schema>,
    ) -> Result<RecordBatch, TableError> {
        let mut columns = batch.columns().to_vec();
        if !self.is_empty() {
            let keys = batch
                .column_by_name(self.key_column)
                .and_then(|a| a.as_any().downcast_ref::<StringArray>())
                .ok_or_else(|| TableError::Column {
                    table: table.to_string(),
                    column: self.key_column.to_string(),
                    expected: "string",
                })?;
            let row_values: Vec<Option<&Vec<Option<ParameterValue>>>> = (0..keys.len())
                .map(|i| self.rows.get(keys.value(i)))
                .collect();
            for (ci, c) in self.columns.iter().enumerate() {
                let value = |r: usize| row_values[r].and_then(|v| v[ci].as_ref());
                let n = row_values.len();
                let array: ArrayRef = match c.ty {
                    ColumnType::Float64 => Arc::new(
                        (0..n)
                            .map(|r| value(r).and_then(ParameterValue::as_f64))
                            .collect::<Float64Array>(),
                    ),
                    ColumnType::UInt64 => Arc::new(
                        (0..n)
                            .map(|r| value(r).and_then(ParameterValue::as_u64))
                            .collect::<UInt64Array>(),
                    ),
                    ColumnType::Int64 => Arc::new(
                        (0..n)
                            .map(|r| match value(r) {
                                Some(ParameterValue::Int(i)) => Some(*i),
                                _ => None,
                            })
                            .collect::<Int64Array>(),
                    ),
                    ColumnType::Bool => Arc::new(
                        (0..n)
                            .map(|r| match value(r) {
                                Some(ParameterValue::Bool(b)) => Some(*b),
                                _ => None,
                            })
                            .collect::<BooleanArray>(),
                    ),
                    ColumnType::String => Arc::new(
                        (0..n)
                            .map(|r| value(r).map(ParameterValue::text))
                            .collect::<StringArray>(),
                    ),
                };
                columns.push(array);
            }
        }
        RecordBatch::try_new(schema, columns).map_err(|source| TableError::Arrow {
            table: table.to_string(),
            source,
        })
    }
}

/// A value as a column of type `ty` (None when it does not fit).
fn convert(v: &ParameterValue, ty: ColumnType) -> Option<ParameterValue> {
    Some(match ty {
        ColumnType::Float64 => ParameterValue::Float(v.as_f64()?),
        ColumnType::UInt64 => ParameterValue::UInt(v.as_u64()?),
        ColumnType::Int64 => match v {
            ParameterValue::Int(i) => ParameterValue::Int(*i),
            _ => return None,
        },
        ColumnType::Bool => match v {
            ParameterValue::Bool(b) => ParameterValue::Bool(*b),
            _ => return None,
        },
        ColumnType::String => ParameterValue::Text(v.text()),
    })
}
