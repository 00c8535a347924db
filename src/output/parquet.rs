//! Parquet part files: written to `OUT/.staging/`, fsynced, then renamed into their table
//! directory, so a reader never sees a partial file; zstd, statistics on, and row groups
//! laid out for case-wise reads (the series: one case per group); and the list of a
//! table's parts (read back by `read`).

use std::fs::File;
use std::path::Path;

use arrow_array::{Array, RecordBatch, StringArray};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};

use super::schema::CASE_ID;

/// Rows per row group: a case's series (1,000 rows at the defaults) fits in a few groups.
pub const ROW_GROUP_ROWS: usize = 8192;

/// The row-group layout of a part.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Groups {
    /// Row groups of up to [`ROW_GROUP_ROWS`] rows, whatever their cases.
    Rows,
    /// Each case's rows (contiguous in the batch) in row groups of their own, so that a
    /// reader of one case skips every other case's groups by their `case_id` statistics
    /// (the series: thousands of rows per case).
    ByCase,
}

impl Groups {
    /// The layout of a table's parts: the series by case, the others by rows.
    pub fn of_table(table: &str) -> Groups {
        if table == super::schema::table::SERIES {
            Groups::ByCase
        } else {
            Groups::Rows
        }
    }
}

/// The contiguous runs of equal `case_id` in a batch: (first row, rows).
fn case_runs(batch: &RecordBatch) -> Vec<(usize, usize)> {
    let ids = batch
        .column_by_name(CASE_ID)
        .and_then(|c| c.as_any().downcast_ref::<StringArray>());
    let Some(ids) = ids else {
        return vec![(0, batch.num_rows())];
    };
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for i in 0..ids.len() {
        match runs.last_mut() {
            Some((start, len)) if ids.value(*start) == ids.value(i) => *len += 1,
            _ => runs.push((i, 1)),
        }
    }
    runs
}

/// Writes `batch` as `dir/name` through `staging`, atomically, with row groups laid out
/// by `groups`.
pub fn write_part(
    batch: &RecordBatch,
    staging: &Path,
    dir: &Path,
    name: &str,
    groups: Groups,
) -> std::io::Result<()> {
    let staged = staging.join(name);
    let metadata: Vec<KeyValue> = batch
        .schema()
        .metadata()
        .iter()
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(
            ZstdLevel::try_new(3).map_err(std::io::Error::other)?,
        ))
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_statistics_enabled(EnabledStatistics::Page)
        .set_key_value_metadata(Some(metadata))
        .build();
    {
        // A finished sibling shard may have removed the empty staging directory.
        let file = File::create(&staged).or_else(|_| {
            std::fs::create_dir_all(staging)?;
            File::create(&staged)
        })?;
        let mut writer = ArrowWriter::try_new(file.try_clone()?, batch.schema(), Some(props))
            .map_err(std::io::Error::other)?;
        match groups {
            Groups::Rows => writer.write(batch).map_err(std::io::Error::other)?,
            Groups::ByCase => {
                for (start, len) in case_runs(batch) {
                    writer
                        .write(&batch.slice(start, len))
                        .map_err(std::io::Error::other)?;
                    writer.flush().map_err(std::io::Error::other)?;
                }
            }
        }
        writer.close().map_err(std::io::Error::other)?;
        file.sync_all()?;
    }
    std::fs::rename(&staged, dir.join(name))?;
    File::open(dir)?.sync_all()
}

/// The part files of a table directory, sorted by name.
pub fn parts(dir: &Path) -> std::io::Result<Vec<std::path::PathBuf>> {
    let mut out = Vec::new();
    if dir.is_dir() {
        for entry in std::fs::read_dir(dir)? {
            let path = entry?.path();
            if path.extension().is_some_and(|e| e == "parquet") {
                out.push(path);
            }
        }
    }
    out.sort();
    Ok(out)
}
