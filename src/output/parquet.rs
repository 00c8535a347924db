//! Parquet part files: written to `OUT/.staging/`, fsynced, then renamed into their table
//! directory, so a reader never sees a partial file; zstd, statistics on (and row groups
//! sized for) case-wise reads; and the list of a table's parts (read back by `read`).

use std::fs::File;
use std::path::Path;

use arrow_array::RecordBatch;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};

/// Rows per row group: a case's series (1,000 rows at the defaults) fits in a few groups.
pub const ROW_GROUP_ROWS: usize = 8192;

/// Writes `batch` as `dir/name` through `staging`, atomically.
pub fn write_part(
    batch: &RecordBatch,
    staging: &Path,
    dir: &Path,
    name: &str,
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
        let file = File::create(&staged)?;
        let mut writer = ArrowWriter::try_new(file.try_clone()?, batch.schema(), Some(props))
            .map_err(std::io::Error::other)?;
        writer.write(batch).map_err(std::io::Error::other)?;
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
