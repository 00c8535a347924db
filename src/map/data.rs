//! `map --data`: each figure's plotted values as a Parquet file beside its PNG, written
//! row by row in bounded batches (a bifurcation diagram of a large run streams through)
//! to a temporary name and renamed into place when complete.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{BooleanBuilder, Float64Builder, ListBuilder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;

/// Rows kept before they are written as a batch.
const BATCH_ROWS: usize = 65_536;

/// The type of a data column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Text,
    Number,
    Bool,
    Numbers,
}

/// One value of a row.
#[derive(Debug, Clone, Copy)]
pub enum Cell<'a> {
    Text(&'a str),
    Number(f64),
    Bool(bool),
    Numbers(&'a [f64]),
}

enum Builder {
    Text(StringBuilder),
    Number(Float64Builder),
    Bool(BooleanBuilder),
    Numbers(ListBuilder<Float64Builder>),
}

impl Builder {
    fn new(kind: Kind) -> Builder {
        match kind {
            Kind::Text => Builder::Text(StringBuilder::new()),
            Kind::Number => Builder::Number(Float64Builder::new()),
            Kind::Bool => Builder::Bool(BooleanBuilder::new()),
            Kind::Numbers => Builder::Numbers(ListBuilder::new(Float64Builder::new())),
        }
    }

    fn push(&mut self, cell: Cell) {
        match (self, cell) {
            (Builder::Text(b), Cell::Text(s)) => b.append_value(s),
            (Builder::Number(b), Cell::Number(x)) => b.append_value(x),
            (Builder::Bool(b), Cell::Bool(x)) => b.append_value(x),
            (Builder::Numbers(b), Cell::Numbers(v)) => {
                b.values().append_slice(v);
                b.append(true);
            }
            _ => panic!("a data row's cell does not match its column's kind"),
        }
    }

    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::Text(b) => Arc::new(b.finish()),
            Builder::Number(b) => Arc::new(b.finish()),
            Builder::Bool(b) => Arc::new(b.finish()),
            Builder::Numbers(b) => Arc::new(b.finish()),
        }
    }
}

fn data_type(kind: Kind) -> DataType {
    match kind {
        Kind::Text => DataType::Utf8,
        Kind::Number => DataType::Float64,
        Kind::Bool => DataType::Boolean,
        Kind::Numbers => DataType::List(Arc::new(Field::new("item", DataType::Float64, true))),
    }
}

/// A data file being written.
pub struct DataFile {
    path: PathBuf,
    partial: PathBuf,
    schema: Arc<Schema>,
    writer: ArrowWriter<File>,
    builders: Vec<Builder>,
    rows: usize,
}

impl DataFile {
    /// Starts `path` with the named columns.
    pub fn create(path: &Path, columns: &[(&str, Kind)]) -> std::io::Result<DataFile> {
        let partial = path.with_extension("parquet.partial");
        let fields: Vec<Field> = columns
            .iter()
            .map(|(name, kind)| Field::new(*name, data_type(*kind), true))
            .collect();
        let schema = Arc::new(Schema::new(fields));
        let file = File::create(&partial)?;
        let writer =
            ArrowWriter::try_new(file, schema.clone(), None).map_err(std::io::Error::other)?;
        Ok(DataFile {
            path: path.to_path_buf(),
            partial,
            schema,
            writer,
            builders: columns.iter().map(|(_, k)| Builder::new(*k)).collect(),
            rows: 0,
        })
    }

    /// Where it is written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds a row (one cell per column, in order).
    pub fn push(&mut self, row: &[Cell]) -> std::io::Result<()> {
        for (b, cell) in self.builders.iter_mut().zip(row) {
            b.push(*cell);
        }
        self.rows += 1;
        if self.rows >= BATCH_ROWS {
            self.write()?;
        }
        Ok(())
    }

    fn write(&mut self) -> std::io::Result<()> {
        if self.rows == 0 {
            return Ok(());
        }
        let arrays = self.builders.iter_mut().map(Builder::finish).collect();
        let batch =
            RecordBatch::try_new(self.schema.clone(), arrays).map_err(std::io::Error::other)?;
        self.writer.write(&batch).map_err(std::io::Error::other)?;
        self.rows = 0;
        Ok(())
    }

    /// Writes the rest and renames the file into place.
    pub fn finish(mut self) -> std::io::Result<PathBuf> {
        self.write()?;
        self.writer.close().map_err(std::io::Error::other)?;
        std::fs::rename(&self.partial, &self.path)?;
        Ok(self.path)
    }
}
