//! The five tables of a run as Arrow record batches with fixed schemas (names from
//! `output::schema`): `cases` (one row per case: every parameter, status, statistics,
//! frequencies, extremes, indicators), the long-format `series`, `sections` and `lyapunov`
//! (`traces`), and `limbs` (per case and limb: force and stress extremes with their
//! times). Here: the provenance metadata and the column builders they share.

mod cases;
mod limbs;
mod traces;

pub use cases::{case_fields, cases_batch};
pub use limbs::limbs_batch;
pub use traces::{lyapunov_batch, sections_batch, series_batch};

use std::collections::HashMap;
use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, Int32Builder, Int64Builder, ListBuilder, StringBuilder,
    StringDictionaryBuilder,
};
use arrow_array::types::Int32Type;
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};

use super::schema::{self, CASE_ID};
use crate::study::value::Value;

/// Version of the table layouts; bumped when a column changes.
pub const SCHEMA_VERSION: &str = "7";

/// Provenance written into every file (Arrow schema and Parquet key-value metadata).
pub fn metadata(
    table: &str,
    study_hash: &str,
    study_name: &str,
    provenance: &crate::output::provenance::Provenance,
) -> HashMap<String, String> {
    let mut map = HashMap::from([
        (
            "kedsweep_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
        (
            "kedsweep_schema_version".to_string(),
            SCHEMA_VERSION.to_string(),
        ),
        ("kedsweep_table".to_string(), table.to_string()),
        ("study_hash".to_string(), study_hash.to_string()),
        ("study_name".to_string(), study_name.to_string()),
    ]);
    map.extend(provenance.metadata());
    // When this part's batch was written (its run's end is in OUT/runs/).
    map.insert(
        "kedsweep_written_unix_s".into(),
        crate::output::provenance::now_unix_s().to_string(),
    );
    map
}

/// A column being filled.
enum Column {
    F64(Float64Builder),
    I32(Int32Builder),
    I64(Int64Builder),
    Bool(BooleanBuilder),
    Str(StringBuilder),
    Dict(StringDictionaryBuilder<Int32Type>),
    List(ListBuilder<Float64Builder>),
}

impl Column {
    fn new(t: &DataType) -> Self {
        match t {
            DataType::Float64 => Column::F64(Float64Builder::new()),
            DataType::Int32 => Column::I32(Int32Builder::new()),
            DataType::Int64 => Column::I64(Int64Builder::new()),
            DataType::Boolean => Column::Bool(BooleanBuilder::new()),
            DataType::Utf8 => Column::Str(StringBuilder::new()),
            DataType::Dictionary(_, _) => Column::Dict(StringDictionaryBuilder::new()),
            _ => Column::List(ListBuilder::new(Float64Builder::new())),
        }
    }

    fn push(&mut self, value: Option<Value>) {
        match (self, value) {
            (Column::F64(b), Some(Value::Real(x))) => b.append_value(x),
            (Column::F64(b), Some(Value::Integer(i))) => b.append_value(i as f64),
            (Column::I32(b), Some(Value::Integer(i))) => b.append_value(i as i32),
            (Column::I64(b), Some(Value::Integer(i))) => b.append_value(i),
            (Column::Bool(b), Some(Value::Bool(v))) => b.append_value(v),
            (Column::Str(b), Some(Value::Text(s))) => b.append_value(s),
            (Column::Dict(b), Some(Value::Text(s))) => {
                b.append_value(s);
            }
            (Column::List(b), Some(Value::Reals(v))) => {
                b.values().append_slice(&v);
                b.append(true);
            }
            (Column::F64(b), _) => b.append_null(),
            (Column::I32(b), _) => b.append_null(),
            (Column::I64(b), _) => b.append_null(),
            (Column::Bool(b), _) => b.append_null(),
            (Column::Str(b), _) => b.append_null(),
            (Column::Dict(b), _) => b.append_null(),
            (Column::List(b), _) => b.append(false),
        }
    }

    fn finish(self) -> ArrayRef {
        match self {
            Column::F64(mut b) => Arc::new(b.finish()),
            Column::I32(mut b) => Arc::new(b.finish()),
            Column::I64(mut b) => Arc::new(b.finish()),
            Column::Bool(mut b) => Arc::new(b.finish()),
            Column::Str(mut b) => Arc::new(b.finish()),
            Column::Dict(mut b) => Arc::new(b.finish()),
            Column::List(mut b) => Arc::new(b.finish()),
        }
    }
}

/// A table under construction: named, typed columns filled row by row.
struct Table {
    fields: Vec<Field>,
    columns: Vec<Column>,
}

impl Table {
    fn new(fields: Vec<Field>) -> Self {
        let columns = fields.iter().map(|f| Column::new(f.data_type())).collect();
        Table { fields, columns }
    }

    fn finish(self, metadata: HashMap<String, String>) -> RecordBatch {
        let schema = Arc::new(Schema::new_with_metadata(self.fields, metadata));
        let arrays = self.columns.into_iter().map(Column::finish).collect();
        RecordBatch::try_new(schema, arrays).expect("columns match the schema")
    }
}

/// The key every per-case table starts with: `case_id`, then the case's `label`
/// (dictionary-encoded), so that one table plots alone without a join.
fn key_fields() -> [Field; 2] {
    [
        Field::new(CASE_ID, DataType::Utf8, false),
        Field::new(schema::cases::LABEL, super::columns::dictionary(), false),
    ]
}

fn f64_field(name: &str, nullable: bool) -> Field {
    Field::new(name, DataType::Float64, nullable)
}
