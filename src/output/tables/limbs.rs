//! The `limbs` table: per case and limb, the axial force, buckling margin, stress and
//! yield-margin extremes with their times, and the first yield.

use std::collections::HashMap;

use arrow_array::RecordBatch;
use arrow_schema::{DataType, Field};

use super::{Table, f64_field, key_fields};
use crate::case::result::CaseResult;
use crate::output::schema::limbs;
use crate::study::ResolvedCase;
use crate::study::value::Value;

/// The limbs table: per case and limb, force extremes and buckling margin.
pub fn limbs_batch(
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let mut fields = key_fields().to_vec();
    fields.push(Field::new(limbs::LIMB, DataType::Int32, false));
    for name in limbs::EXTREMES {
        fields.push(f64_field(name, false));
    }
    fields.push(f64_field(limbs::FIRST_YIELD_TIME_S, true));
    let mut t = Table::new(fields);
    for (case, r) in rows {
        let yield_strength = case.material.map_or(f64::NAN, |m| m.yield_strength);
        for (i, l) in r.record.limbs.iter().enumerate() {
            let values = [
                Value::Text(case.case_id.clone()),
                Value::Text(case.label.clone()),
                Value::Integer(i as i64 + 1),
                Value::Real(l.max_tension_n),
                Value::Real(l.max_tension_time_s),
                Value::Real(l.max_compression_n),
                Value::Real(l.max_compression_time_s),
                Value::Real(l.min_buckling_margin),
                Value::Real(l.min_buckling_margin_time_s),
                Value::Real(l.max_stress_pa),
                Value::Real(l.max_stress_time_s),
                Value::Real(l.max_shear_stress_pa),
                Value::Real(l.max_shear_stress_time_s),
                Value::Real(l.max_equivalent_stress_pa),
                Value::Real(l.max_equivalent_stress_time_s),
                Value::Real(l.min_yield_margin(yield_strength)),
                Value::Real(l.max_equivalent_stress_time_s),
            ];
            for (column, value) in t.columns.iter_mut().zip(values) {
                column.push(Some(value));
            }
            let last = t.columns.len() - 1;
            t.columns[last].push(l.first_yield_time_s.map(Value::Real));
        }
    }
    t.finish(metadata)
}
