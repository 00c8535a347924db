//! Reading a run's tables back: the part files of a table directory concatenated into
//! named columns (numbers as f64, strings and dictionaries as text, booleans, lists of reals), for
//! `figures`, `check`, `analyze` and `map` — only the columns asked for, and (`select`)
//! only the rows of the cases asked for, or batch by batch.

mod select;

pub use select::{CaseSet, scan};

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use arrow_array::RecordBatch;
use arrow_array::types::Int32Type;
use arrow_array::{
    Array, BooleanArray, DictionaryArray, Float32Array, Float64Array, Int32Array, Int64Array,
    ListArray, StringArray,
};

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
    /// Lists of reals (spectra, spectral peaks; nulls as `None`).
    Lists(Vec<Option<Vec<f64>>>),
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
    if let Some(l) = column.as_any().downcast_ref::<ListArray>() {
        return Some(Column::Lists(
            (0..l.len())
                .map(|i| {
                    (!l.is_null(i))
                        .then(|| numeric(l.value(i).as_ref()))
                        .flatten()
                })
                .collect(),
        ));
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
        (Column::Lists(a), Column::Lists(b)) => a.extend(b),
        _ => return false,
    }
    true
}

/// One record batch as a table (columns of unsupported types are skipped).
fn table_of(batch: &RecordBatch) -> Table {
    let schema = batch.schema();
    let mut table = Table {
        columns: BTreeMap::new(),
        rows: batch.num_rows(),
    };
    for (field, column) in schema.fields().iter().zip(batch.columns()) {
        if let Some(values) = convert(column.as_ref()) {
            table.columns.insert(field.name().clone(), values);
        }
    }
    table
}

/// One Parquet file as a table (columns of unsupported types are skipped).
pub fn read_file(path: &Path) -> Result<Table, ReadError> {
    let mut table = Table::default();
    select::scan_file(path, None, None, &mut |part| table.append(part, path))?;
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
    read_table_where(dir, only, None)
}

/// The named columns (`None`: every column) of the rows of the given cases (`None`:
/// every case), concatenated in file-name order; memory is what is read, and a case's
/// rows are found from the row groups' statistics (`select`).
pub fn read_table_where(
    dir: &Path,
    only: Option<&[&str]>,
    cases: Option<&CaseSet>,
) -> Result<Table, ReadError> {
    let mut table = Table::default();
    select::scan(dir, only, cases, |part, path| table.append(part, path))?;
    Ok(table)
}

impl Table {
    /// Appends the rows of `part` (the same columns; `path` names it in the error).
    fn append(&mut self, part: Table, path: &Path) -> Result<(), ReadError> {
        if self.rows == 0 && self.columns.is_empty() {
            *self = part;
            return Ok(());
        }
        for (name, values) in part.columns {
            let ok = self
                .columns
                .get_mut(&name)
                .is_some_and(|existing| extend(existing, values));
            if !ok {
                return Err(ReadError::Column {
                    path: path.to_path_buf(),
                    column: name,
                });
            }
        }
        self.rows += part.rows;
        Ok(())
    }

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

    pub fn lists(&self, name: &str) -> Option<&[Option<Vec<f64>>]> {
        match self.columns.get(name)? {
            Column::Lists(v) => Some(v),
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
            Column::Lists(v) => Column::Lists(order.iter().map(|&i| v[i].clone()).collect()),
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
