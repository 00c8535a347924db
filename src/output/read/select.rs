//! Reading part of a table: the named columns only (a Parquet projection), and the rows of
//! some cases only. A row group whose `case_id` statistics (min, max) cannot hold a wanted
//! case is not read at all; in the others `case_id` is decoded first and the remaining
//! columns only for the kept rows (a row filter). The series writer gives each case row
//! groups of its own, so one case of a large run costs its own rows. `scan` hands the
//! table over batch by batch, so a reader keeps only what it draws.

use std::collections::BTreeSet;
use std::fs::File;
use std::ops::Bound;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{Array, BooleanArray, StringArray};
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::{ArrowPredicateFn, ParquetRecordBatchReaderBuilder, RowFilter};
use parquet::file::metadata::RowGroupMetaData;

use super::{ReadError, Table, table_of};
use crate::output::parquet::parts;
use crate::output::schema::CASE_ID;

/// The case ids to read (shared with the decoder's row filter).
pub type CaseSet = Arc<BTreeSet<String>>;

/// Whether row group `group` may hold a case of `cases`, by its `case_id` statistics
/// (true when it has none).
fn may_hold(group: &RowGroupMetaData, column: usize, cases: &BTreeSet<String>) -> bool {
    let Some(stats) = group.column(column).statistics() else {
        return true;
    };
    fn text(b: Option<&[u8]>) -> Option<&str> {
        b.and_then(|b| std::str::from_utf8(b).ok())
    }
    match (text(stats.min_bytes_opt()), text(stats.max_bytes_opt())) {
        (Some(min), Some(max)) => cases
            .range::<str, _>((Bound::Included(min), Bound::Included(max)))
            .next()
            .is_some(),
        _ => true,
    }
}

/// The kept rows of a batch of `case_id`s.
fn keep(ids: &dyn Array, cases: &BTreeSet<String>) -> BooleanArray {
    match ids.as_any().downcast_ref::<StringArray>() {
        Some(ids) => ids
            .iter()
            .map(|id| Some(id.is_some_and(|id| cases.contains(id))))
            .collect(),
        None => BooleanArray::from(vec![false; ids.len()]),
    }
}

/// Each batch of one Parquet file as a table, of the named columns (`None`: all) and the
/// rows of `cases` (`None`: all; a file without `case_id` has none of them).
pub(super) fn scan_file(
    path: &Path,
    only: Option<&[&str]>,
    cases: Option<&CaseSet>,
    each: &mut dyn FnMut(Table) -> Result<(), ReadError>,
) -> Result<(), ReadError> {
    let file = File::open(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let parquet = |why: String| ReadError::Parquet {
        path: path.to_path_buf(),
        why,
    };
    let mut builder =
        ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| parquet(e.to_string()))?;
    if let Some(names) = only {
        let mask = ProjectionMask::columns(builder.parquet_schema(), names.iter().copied());
        builder = builder.with_projection(mask);
    }
    if let Some(cases) = cases {
        let schema = builder.parquet_schema();
        let Some(column) = schema.columns().iter().position(|c| c.name() == CASE_ID) else {
            return Ok(());
        };
        let groups: Vec<usize> = (0..builder.metadata().num_row_groups())
            .filter(|&g| may_hold(builder.metadata().row_group(g), column, cases))
            .collect();
        if groups.is_empty() {
            return Ok(());
        }
        let wanted = Arc::clone(cases);
        let predicate = ArrowPredicateFn::new(ProjectionMask::leaves(schema, [column]), move |b| {
            Ok(keep(b.column(0).as_ref(), &wanted))
        });
        builder = builder
            .with_row_groups(groups)
            .with_row_filter(RowFilter::new(vec![Box::new(predicate)]));
    }
    let reader = builder.build().map_err(|e| parquet(e.to_string()))?;
    for batch in reader {
        let batch = batch.map_err(|e| parquet(e.to_string()))?;
        if batch.num_rows() > 0 {
            each(table_of(&batch))?;
        }
    }
    Ok(())
}

/// Each batch of every part file of a table directory (file-name order; or of one
/// Parquet file) as a table of the named columns and the rows of `cases`, with the file
/// it came from.
pub fn scan(
    dir: &Path,
    only: Option<&[&str]>,
    cases: Option<&CaseSet>,
    mut each: impl FnMut(Table, &Path) -> Result<(), ReadError>,
) -> Result<(), ReadError> {
    let files = if dir.is_file() {
        vec![dir.to_path_buf()]
    } else {
        parts(dir).map_err(|source| ReadError::Io {
            path: dir.to_path_buf(),
            source,
        })?
    };
    for path in files {
        scan_file(&path, only, cases, &mut |part| each(part, &path))?;
    }
    Ok(())
}
