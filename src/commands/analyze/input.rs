//! The input of `analyze`: a CSV file, or a Parquet file or table directory of which only
//! the chosen case's rows are read (a kedsweep series holds many cases; one is analysed).

use std::collections::BTreeSet;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::output::parquet::parts;
use crate::output::read::{Column, read_table_where, scan};
use crate::output::schema::CASE_ID;

/// Numeric columns by name, in file order.
#[derive(Default)]
pub(super) struct Columns {
    pub names: Vec<String>,
    pub values: Vec<Vec<f64>>,
}

/// The column names of a Parquet file, in its order.
fn field_names(path: &Path) -> anyhow::Result<Vec<String>> {
    let file =
        File::open(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| anyhow::anyhow!("{}: not a readable Parquet file: {e}", path.display()))?;
    Ok(builder
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect())
}

/// The case ids in `path` (its `case_id` column only is decoded).
fn case_ids(path: &Path) -> anyhow::Result<BTreeSet<String>> {
    let mut ids = BTreeSet::new();
    scan(path, Some(&[CASE_ID]), None, |part, _| {
        if let Some(Column::Text(v)) = part.columns.get(CASE_ID) {
            ids.extend(v.iter().cloned());
        }
        Ok(())
    })?;
    Ok(ids)
}

/// The case id `key` names in the table at `path`: a case id, a label, or an index. A
/// run's table directory (`OUT/series`) is looked up in the run's `cases` table beside it
/// (one row per case, so a large series is not read for it); a lone file, in its own
/// `case_id` and `label` columns.
fn case_id_of(path: &Path, key: &str) -> anyhow::Result<String> {
    use crate::output::schema::{cases, table};
    let beside = path
        .parent()
        .map(|p| p.join(table::CASES))
        .filter(|c| c.is_dir() && path.is_dir());
    let (dir, columns) = match &beside {
        Some(c) => (c.as_path(), &[CASE_ID, cases::LABEL, cases::INDEX][..]),
        None => (path, &[CASE_ID, cases::LABEL][..]),
    };
    let t = crate::output::read::read_table_columns(dir, Some(columns))?;
    let (ids, labels) = (t.texts(CASE_ID).unwrap_or(&[]), t.texts(cases::LABEL));
    let named = crate::study::one_case::CaseKey::new(key);
    let row = (0..ids.len()).find(|&r| {
        let label = labels.map_or("", |l| l[r].as_str());
        named.names(
            &ids[r],
            label,
            t.numbers(cases::INDEX).map_or(f64::NAN, |i| i[r]),
        )
    });
    // Not found: the key as given, reported below as not in the table.
    Ok(row.map_or_else(|| key.to_string(), |r| ids[r].clone()))
}

/// The numeric columns of a Parquet file or table directory — of `case` when it holds a
/// `case_id` column (required when it holds several) — and the case read.
pub(super) fn read_parquet(
    path: &Path,
    case: Option<&str>,
) -> anyhow::Result<(Columns, Option<String>)> {
    let first = if path.is_dir() {
        let files =
            parts(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
        files.into_iter().next().ok_or_else(|| {
            anyhow::anyhow!("{}: no .parquet files in this directory", path.display())
        })?
    } else {
        path.to_path_buf()
    };
    let order = field_names(&first)?;
    let chosen = if !order.iter().any(|n| n == CASE_ID) {
        None
    } else if let Some(c) = case {
        Some(case_id_of(path, c)?)
    } else {
        let ids = case_ids(path)?;
        match ids.len() {
            0 | 1 => ids.into_iter().next(),
            n => {
                return Err(anyhow::anyhow!(
                    "{} holds {n} cases; choose one with --case, e.g. --case {}",
                    path.display(),
                    ids.iter().next().map(String::as_str).unwrap_or("")
                ));
            }
        }
    };
    let wanted = chosen.clone().map(|c| Arc::new(BTreeSet::from([c])));
    let table = read_table_where(path, None, wanted.as_ref())?;
    if let (Some(c), 0) = (&chosen, table.rows) {
        let ids = case_ids(path)?;
        return Err(anyhow::anyhow!(
            "--case {c}: not in {}; it holds {} cases, e.g. {}",
            path.display(),
            ids.len(),
            ids.iter()
                .take(5)
                .map(String::as_str)
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let mut out = Columns::default();
    for name in order {
        if let Some(Column::Number(values)) = table.columns.get(&name) {
            out.names.push(name);
            out.values.push(values.clone());
        }
    }
    Ok((out, chosen))
}

pub(super) fn read_csv(path: &Path) -> anyhow::Result<Columns> {
    let mut reader = csv::Reader::from_path(path)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); headers.len()];
    for (row, record) in reader.records().enumerate() {
        let record =
            record.map_err(|e| anyhow::anyhow!("{}: row {}: {e}", path.display(), row + 2))?;
        for (k, cell) in record.iter().enumerate().take(headers.len()) {
            cells[k].push(cell.trim().to_string());
        }
    }
    let mut out = Columns::default();
    for (name, column) in headers.into_iter().zip(cells) {
        let parsed: Option<Vec<f64>> = column
            .iter()
            .map(|c| {
                if c.is_empty() {
                    Some(f64::NAN)
                } else {
                    c.parse().ok()
                }
            })
            .collect();
        if let Some(values) = parsed {
            out.names.push(name);
            out.values.push(values);
        }
    }
    Ok(out)
}
