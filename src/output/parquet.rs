//! Parquet part files: written to `OUT/.staging/`, fsynced, then renamed into their table
//! directory, so a reader never sees a partial file; zstd, statistics on (and row groups
//! sized for) case-wise reads; and read back for `--resume` and `status`.

use std::collections::HashMap;
use std::fs::File;
use std::path::Path;

use arrow_array::{Array, RecordBatch, StringArray};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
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

/// `case_id → status` of every row of the cases parts in `dir`.
pub fn read_case_statuses(dir: &Path) -> std::io::Result<HashMap<String, String>> {
    let mut out = HashMap::new();
    for path in parts(dir)? {
        let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(&path)?)
            .and_then(|b| b.build())
            .map_err(|e| std::io::Error::other(format!("{}: {e}", path.display())))?;
        for batch in reader {
            let batch =
                batch.map_err(|e| std::io::Error::other(format!("{}: {e}", path.display())))?;
            let ids = batch
                .column_by_name("case_id")
                .and_then(|c| c.as_any().downcast_ref::<StringArray>().cloned());
            let statuses = batch
                .column_by_name("status")
                .map(|c| arrow_cast_string(c.as_ref()));
            let (Some(ids), Some(statuses)) = (ids, statuses) else {
                return Err(std::io::Error::other(format!(
                    "{}: not a kedsweep cases table",
                    path.display()
                )));
            };
            for (i, status) in statuses.into_iter().enumerate() {
                out.insert(ids.value(i).to_string(), status);
            }
        }
    }
    Ok(out)
}

/// The values of a dictionary-encoded (or plain) string column.
fn arrow_cast_string(array: &dyn Array) -> Vec<String> {
    use arrow_array::DictionaryArray;
    use arrow_array::types::Int32Type;
    if let Some(d) = array.as_any().downcast_ref::<DictionaryArray<Int32Type>>() {
        let values = d.values().as_any().downcast_ref::<StringArray>().cloned();
        return (0..d.len())
            .map(|i| match (&values, d.key(i)) {
                (Some(v), Some(k)) => v.value(k).to_string(),
                _ => String::new(),
            })
            .collect();
    }
    match array.as_any().downcast_ref::<StringArray>() {
        Some(s) => (0..s.len()).map(|i| s.value(i).to_string()).collect(),
        None => vec![String::new(); array.len()],
    }
}
