//! Reading a run's tables back: every part file of a table directory concatenated into
//! named columns (numbers as f64, strings and dictionaries as text, booleans), for
//! `figures`, `check` and `analyze`.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::types::Int32Type;
use arrow_array::{
    Array, BooleanArray, DictionaryArray, Float32Array, Float64Array, Int32Array, Int64Array,
    StringArray,
};
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use super::parquet::parts;
use super::schema::{CASE_ID, cases};

/// One column of a table read back.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Any numeric column (nulls as NaN).
    Number(Vec<f64>),
    /// Strings and string dictionaries (nulls as "").
    Text(Vec<String>),
    /// Booleans (nulls as `None`).
    Bool(Vec<Option<bool>>),
}

/// A table: its columns by name, all of the same length.
#[derive(Debug, Clone, Default)]
pub struct Table {
    pub columns: BTreeMap<String, Column>,
    pub rows: usize,
}

/// Why a table cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not a readable Parquet file: {why}")]
    Parquet { path: PathBuf, why: String },
    #[error("{path}: column `{column}` is missing or has another type")]
    Column { path: PathBuf, column: String },
}

/// A numeric Arrow column as f64 (nulls as NaN); `None` for other types.
pub fn numeric(column: &dyn Array) -> Option<Vec<f64>> {
    let any = column.as_any();
    let cell = |i: usize, v: f64| if column.is_null(i) { f64::NAN } else { v };
    let n = column.len();
    if let Some(a) = any.downcast_ref::<Float64Array>() {
        return Some((0..n).map(|i| cell(i, a.value(i))).collect());
    }
    if let Some(a) = any.downcast_ref::<Float32Array>() {
        return Some((0..n).map(|i| cell(i, a.value(i) as f64)).collect());
    }
    if let Some(a) = any.downcast_ref::<Int64Array>() {
        return Some((0..n).map(|i| cell(i, a.value(i) as f64)).collect());
    }
    any.downcast_ref::<Int32Array>()
        .map(|a| (0..n).map(|i| cell(i, a.value(i) as f64)).collect())
}

/// A string or string-dictionary column as text (nulls as ""); `None` for other types.
pub fn text(column: &dyn Array) -> Option<Vec<String>> {
    let any = column.as_any();
    if let Some(a) = any.downcast_ref::<StringArray>() {
        return Some(
            (0..a.len())
                .map(|i| if a.is_null(i) { "" } else { a.value(i) }.to_string())
                .collect(),
        );
    }
    let d = any.downcast_ref::<DictionaryArray<Int32Type>>()?;
    let values = d.values().as_any().downcast_ref::<StringArray>()?;
    Some(
        (0..d.len())
            .map(|i| d.key(i).map_or("", |k| values.value(k)).to_string())
            .collect(),
    )
}

fn convert(column: &dyn Array) -> Option<Column> {
    if let Some(v) = numeric(column) {
        return Some(Column::Number(v));
    }
    if let Some(v) = text(column) {
        return Some(Column::Text(v));
    }
    let b = column.as_any().downcast_ref::<BooleanArray>()?;
    Some(Column::Bool(
        (0..b.len())
            .map(|i| (!b.is_null(i)).then(|| b.value(i)))
            .collect(),
    ))
}

fn extend(into: &mut Column, from: Column) -> bool {
    match (into, from) {
        (Column::Number(a), Column::Number(b)) => a.extend(b),
        (Column::Text(a), Column::Text(b)) => a.extend(b),
        (Column::Bool(a), Column::Bool(b)) => a.extend(b),
        _ => return false,
    }
    true
}

/// One Parquet file as a table (columns of unsupported types are skipped).
pub fn read_file(path: &Path) -> Result<Table, ReadError> {
    read_file_columns(path, None)
}

/// One Parquet file as a table of the named columns only (`None`: every column); the
/// others are not decoded.
fn read_file_columns(path: &Path, only: Option<&[&str]>) -> Result<Table, ReadError> {
    let file = File::open(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let parquet = |why: String| ReadError::Parquet {
        path: path.to_path_buf(),
        why,
    };
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| match only {
            None => b.build(),
            Some(names) => {
                let mask = ProjectionMask::columns(b.parquet_schema(), names.iter().copied());
                b.with_projection(mask).build()
            }
        })
        .map_err(|e| parquet(e.to_string()))?;
    let mut table = Table::default();
    for batch in reader {
        let batch = batch.map_err(|e| parquet(e.to_string()))?;
        let schema = batch.schema();
        for (field, column) in schema.fields().iter().zip(batch.columns()) {
            let Some(values) = convert(column.as_ref()) else {
                continue;
            };
            match table.columns.get_mut(field.name()) {
                Some(existing) => {
                    if !extend(existing, values) {
                        return Err(parquet(format!("column `{}` changes type", field.name())));
                    }
                }
                None => {
                    table.columns.insert(field.name().clone(), values);
                }
            }
        }
        table.rows += batch.num_rows();
    }
    Ok(table)
}

/// `case_id → status` of every row of the cases table in `dir` (what `--resume` skips and
/// `status` counts), reading those two columns only.
pub fn case_statuses(dir: &Path) -> Result<HashMap<String, String>, ReadError> {
    let table = read_table_columns(dir, Some(&[CASE_ID, cases::STATUS]))?;
    if table.rows == 0 {
        return Ok(HashMap::new());
    }
    let missing = |column: &str| ReadError::Column {
        path: dir.to_path_buf(),
        column: column.into(),
    };
    let ids = table.texts(CASE_ID).ok_or_else(|| missing(CASE_ID))?;
    let statuses = table
        .texts(cases::STATUS)
        .ok_or_else(|| missing(cases::STATUS))?;
    Ok(ids.iter().cloned().zip(statuses.iter().cloned()).collect())
}

/// Every part file of a table directory, concatenated in file-name order.
pub fn read_table(dir: &Path) -> Result<Table, ReadError> {
    read_table_columns(dir, None)
}

/// The same, of the named columns only (`None`: every column).
pub fn read_table_columns(dir: &Path, only: Option<&[&str]>) -> Result<Table, ReadError> {
    let files = parts(dir).map_err(|source| ReadError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut table = Table::default();
    for path in files {
        let part = read_file_columns(&path, only)?;
        if table.rows == 0 {
            table = part;
            continue;
        }
        for (name, values) in part.columns {
            let ok = table
                .columns
                .get_mut(&name)
                .is_some_and(|existing| extend(existing, values));
            if !ok {
                return Err(ReadError::Column { path, column: name });
            }
        }
        table.rows += part.rows;
    }
    Ok(table)
}

impl Table {
    pub fn numbers(&self, name: &str) -> Option<&[f64]> {
        match self.columns.get(name)? {
            Column::Number(v) => Some(v),
            _ => None,
        }
    }

    pub fn texts(&self, name: &str) -> Option<&[String]> {
        match self.columns.get(name)? {
            Column::Text(v) => Some(v),
            _ => None,
        }
    }

    pub fn bools(&self, name: &str) -> Option<&[Option<bool>]> {
        match self.columns.get(name)? {
            Column::Bool(v) => Some(v),
            _ => None,
        }
    }

    /// The rows whose `column` equals `value`, in table order.
    pub fn rows_where(&self, column: &str, value: &str) -> Vec<usize> {
        self.texts(column).map_or_else(Vec::new, |v| {
            (0..v.len()).filter(|&i| v[i] == value).collect()
        })
    }

    /// The table with its rows in ascending order of the numeric `column` (ties and NaN
    /// keep their order); unchanged when there is no such column.
    pub fn sorted_by(self, column: &str) -> Table {
        let Some(keys) = self.numbers(column) else {
            return self;
        };
        let mut order: Vec<usize> = (0..self.rows).collect();
        order.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
        let pick = |c: &Column| match c {
            Column::Number(v) => Column::Number(order.iter().map(|&i| v[i]).collect()),
            Column::Text(v) => Column::Text(order.iter().map(|&i| v[i].clone()).collect()),
            Column::Bool(v) => Column::Bool(order.iter().map(|&i| v[i]).collect()),
        };
        Table {
            columns: self
                .columns
                .iter()
                .map(|(k, c)| (k.clone(), pick(c)))
                .collect(),
            rows: self.rows,
        }
    }
}
