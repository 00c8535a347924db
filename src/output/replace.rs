//! Replacing rows of a table without a reader ever seeing both versions: the table's
//! next state is built beside it in `OUT/.staging/` — untouched parts hard-linked, parts
//! that change rewritten (rows dropped, cases relabelled or re-indexed, the cases table
//! brought to the study's columns), new parts added — and then swapped in with one
//! `renameat2(RENAME_EXCHANGE)` of the two directories. A reader that lists the table
//! sees the old parts or the new ones, never a duplicate `case_id`. Used by
//! `run --retry` (a retried case's rows replaced by its new run's) and by extending a
//! run (the cases renumbered to the new study; cases it no longer has moved to
//! `OUT/retired/TABLE/`). The caller holds the directory's exclusive lock.

use std::collections::{HashMap, HashSet};
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use arrow_array::builder::StringDictionaryBuilder;
use arrow_array::types::Int32Type;
use arrow_array::{
    ArrayRef, BooleanArray, Int64Array, RecordBatch, RecordBatchReader, new_null_array,
};
use arrow_schema::{Schema, SchemaRef};
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use super::parquet::{Groups, parts, write_part};
use super::read::{numeric, text};
use super::schema::{CASE_ID, cases};

/// What changes in one table.
#[derive(Default)]
pub struct Change<'a> {
    /// Rows of these cases leave the table.
    pub drop: HashSet<String>,
    /// … into this directory (`retired_name`: the part's name and a hash of the retired
    /// case ids), or are deleted when `None`.
    pub keep_dropped_in: Option<&'a Path>,
    /// New labels by case id (a case missing here keeps its label).
    pub relabel: Option<&'a HashMap<String, String>>,
    /// New indices by case id (the cases table).
    pub reindex: Option<&'a HashMap<String, i64>>,
    /// The columns every part must have, in order (the cases table of the new study:
    /// a column it lacks is added as nulls, one the study no longer has is dropped).
    pub schema: Option<SchemaRef>,
    /// New parts: (file name, rows).
    pub add: Vec<(String, RecordBatch)>,
}

fn io(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// A part's case ids, labels and indices (the cases table) row by row, and its schema.
type Keys = (Vec<String>, Vec<String>, Option<Vec<f64>>, SchemaRef);

/// The keys of a part (those columns only, and its schema).
fn keys_of(path: &Path) -> std::io::Result<Keys> {
    let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(path)?).map_err(io)?;
    let schema = builder.schema().clone();
    let names = [CASE_ID, cases::LABEL, cases::INDEX];
    let mask = ProjectionMask::columns(builder.parquet_schema(), names);
    let (mut ids, mut labels, mut index) = (Vec::new(), Vec::new(), None::<Vec<f64>>);
    for batch in builder.with_projection(mask).build().map_err(io)? {
        let batch = batch.map_err(io)?;
        let column = |name| batch.column_by_name(name).map(|c| c.as_ref());
        ids.extend(column(CASE_ID).and_then(text).unwrap_or_default());
        labels.extend(column(cases::LABEL).and_then(text).unwrap_or_default());
        if let Some(i) = column(cases::INDEX).and_then(numeric) {
            index.get_or_insert_with(Vec::new).extend(i);
        }
    }
    Ok((ids, labels, index, schema))
}

/// Whether `change` touches a part with these keys.
fn touches(change: &Change, keys: &Keys) -> bool {
    let (ids, labels, index, schema) = keys;
    let same_fields = |want: &Schema| {
        want.fields().len() == schema.fields().len()
            && want
                .fields()
                .iter()
                .zip(schema.fields())
                .all(|(a, b)| a.name() == b.name() && a.data_type() == b.data_type())
    };
    ids.iter().enumerate().any(|(row, id)| {
        change.drop.contains(id)
            || change
                .relabel
                .and_then(|m| m.get(id))
                .is_some_and(|l| *l != labels[row])
            || change
                .reindex
                .and_then(|m| m.get(id))
                .zip(index.as_ref())
                .is_some_and(|(i, index)| *i as f64 != index[row])
    }) || change.schema.as_ref().is_some_and(|s| !same_fields(s))
}

/// The whole part as one batch, with its metadata.
fn read_part(path: &Path) -> std::io::Result<RecordBatch> {
    let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(path)?)
        .map_err(io)?
        .build()
        .map_err(io)?;
    let schema = reader.schema();
    let batches: Vec<RecordBatch> = reader.collect::<Result<_, _>>().map_err(io)?;
    arrow_select::concat::concat_batches(&schema, &batches).map_err(io)
}

/// The rows of `batch` where `mask` holds.
fn rows_where(batch: &RecordBatch, mask: Vec<bool>) -> std::io::Result<RecordBatch> {
    arrow_select::filter::filter_record_batch(batch, &BooleanArray::from(mask)).map_err(io)
}

/// `batch` with `change`'s labels, indices and columns.
fn rewritten(batch: &RecordBatch, change: &Change) -> std::io::Result<RecordBatch> {
    let ids = batch
        .column_by_name(CASE_ID)
        .and_then(|c| text(c.as_ref()))
        .unwrap_or_default();
    let mut columns: HashMap<String, ArrayRef> = batch
        .schema()
        .fields()
        .iter()
        .zip(batch.columns())
        .map(|(f, c)| (f.name().clone(), Arc::clone(c)))
        .collect();
    if let (Some(map), Some(old)) = (change.relabel, batch.column_by_name(cases::LABEL)) {
        let old = text(old.as_ref()).unwrap_or_default();
        let mut b = StringDictionaryBuilder::<Int32Type>::new();
        for (id, label) in ids.iter().zip(&old) {
            b.append_value(map.get(id).unwrap_or(label));
        }
        columns.insert(cases::LABEL.into(), Arc::new(b.finish()));
    }
    if let (Some(map), Some(old)) = (change.reindex, batch.column_by_name(cases::INDEX)) {
        let old = numeric(old.as_ref()).unwrap_or_default();
        let index: Int64Array = ids
            .iter()
            .zip(&old)
            .map(|(id, i)| Some(map.get(id).copied().unwrap_or(*i as i64)))
            .collect();
        columns.insert(cases::INDEX.into(), Arc::new(index));
    }
    let metadata = batch.schema().metadata().clone();
    let schema = change.schema.clone().unwrap_or_else(|| batch.schema());
    let arrays: Vec<ArrayRef> = schema
        .fields()
        .iter()
        .map(|f| {
            columns
                .get(f.name())
                .cloned()
                .unwrap_or_else(|| new_null_array(f.data_type(), batch.num_rows()))
        })
        .collect();
    let schema = Arc::new(Schema::new_with_metadata(schema.fields().clone(), metadata));
    RecordBatch::try_new(schema, arrays).map_err(io)
}

/// Applies `change` to `OUT/<table_name>`; `prefix` names this process's staged files
/// (the shard's part prefix). The caller holds the exclusive lock.
pub fn apply(root: &Path, table_name: &str, prefix: &str, change: Change) -> std::io::Result<()> {
    let dir = root.join(table_name);
    let staging = root.join(".staging");
    std::fs::create_dir_all(&staging)?;
    let swap = staging.join(format!("{prefix}{table_name}.swap"));
    if swap.exists() {
        std::fs::remove_dir_all(&swap)?; // left by a crash: rebuilt from the table
    }
    std::fs::create_dir_all(&swap)?;
    let groups = Groups::of_table(table_name);
    for part in parts(&dir)? {
        let name = part
            .file_name()
            .expect("a part file")
            .to_string_lossy()
            .to_string();
        let keys = keys_of(&part)?;
        if !touches(&change, &keys) {
            if std::fs::hard_link(&part, swap.join(&name)).is_err() {
                std::fs::copy(&part, swap.join(&name))?;
            }
            continue;
        }
        let all = read_part(&part)?;
        let dropped: Vec<bool> = keys.0.iter().map(|id| change.drop.contains(id)).collect();
        if let Some(keep) = change.keep_dropped_in.filter(|_| dropped.contains(&true)) {
            let ids = keys
                .0
                .iter()
                .zip(&dropped)
                .filter(|(_, d)| **d)
                .map(|(id, _)| id);
            let kept_as = keep.join(retired_name(&name, ids));
            // Already there: a crash after it was written and before the swap.
            if !kept_as.exists() {
                std::fs::create_dir_all(keep)?;
                let rows = rows_where(&all, dropped.clone())?;
                let file = kept_as.file_name().expect("a name").to_string_lossy();
                write_part(&rows, &staging, keep, &file, groups)?;
            }
        }
        let kept = rows_where(&all, dropped.iter().map(|d| !d).collect())?;
        if kept.num_rows() > 0 {
            write_part(&rewritten(&kept, &change)?, &staging, &swap, &name, groups)?;
        }
    }
    for (name, rows) in &change.add {
        write_part(rows, &staging, &swap, name, groups)?;
    }
    exchange(&swap, &dir)?;
    std::fs::remove_dir_all(&swap)?;
    File::open(root)?.sync_all()
}

/// The name of the rows of the cases `ids` retired from the part `name`:
/// `STEM-HASH.parquet`, the hash of their case ids. A part retired from twice keeps both
/// sets, and retiring the same rows again (after a crash) finds them already there.
fn retired_name<'a>(name: &str, ids: impl Iterator<Item = &'a String>) -> String {
    let stem = name.strip_suffix(".parquet").unwrap_or(name);
    let mut ids: Vec<&String> = ids.collect();
    ids.sort();
    ids.dedup();
    let text: Vec<&str> = ids.iter().map(|s| s.as_str()).collect();
    let hash = blake3::hash(text.join("\n").as_bytes()).to_hex();
    format!("{stem}-{}.parquet", &hash[..12])
}

/// Swaps two directories atomically (Linux `renameat2(RENAME_EXCHANGE)`); where the file
/// system cannot, three renames (a reader may then find the table missing for an instant,
/// never doubled).
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).map_err(io);
        let (ca, cb) = (c(a)?, c(b)?);
        // SAFETY: two valid NUL-terminated paths; renameat2 only reads them.
        let r = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                ca.as_ptr(),
                libc::AT_FDCWD,
                cb.as_ptr(),
                libc::RENAME_EXCHANGE,
            )
        };
        if r == 0 {
            return Ok(());
        }
        let e = std::io::Error::last_os_error();
        if !matches!(e.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS)) {
            return Err(e);
        }
    }
    let aside = a.with_extension("aside");
    std::fs::rename(b, &aside)?;
    std::fs::rename(a, b)?;
    std::fs::rename(&aside, a)
}
