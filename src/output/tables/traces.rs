//! The long-format tables of a run: `series` (the platform's elastic state every
//! `output.every` steps), `sections` (the points of the study's Poincaré sections) and
//! `lyapunov` (the running tangent λ₁ at each counted renormalisation).

use std::collections::HashMap;

use arrow_array::RecordBatch;
use arrow_schema::{DataType, Field};

use super::{Table, f64_field, key_fields};
use crate::case::record::VELOCITY_OFFSET;
use crate::case::result::CaseResult;
use crate::output::columns::{dictionary, reals_list};
use crate::output::schema::{T_S, lyapunov, sections, series};
use crate::study::ModelKind;
use crate::study::ResolvedCase;
use crate::study::value::Value;

/// Whether the model records state column `k` of `series::STATE` (Duffing: x and vx).
fn recorded(model: ModelKind) -> impl Fn(usize) -> bool {
    move |k| model == ModelKind::Mechanism || k == 0 || k == VELOCITY_OFFSET
}

/// The sections table: the points of the study's Poincaré sections per case (default: the
/// velocity-zero sections of x, y, z; the Duffing model: its stroboscopic section), each
/// with the section's own coordinate (`value`, `velocity`) and then every recorded
/// coordinate at the point's time under the series' names (`x_m` … `wz_rad_s`).
pub fn sections_batch(
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let mut fields = key_fields().to_vec();
    fields.extend([
        Field::new(sections::SECTION, dictionary(), false),
        Field::new(sections::K, DataType::Int64, false),
        f64_field(T_S, false),
        f64_field(sections::VALUE, false),
        f64_field(sections::VELOCITY, false),
    ]);
    fields.extend(series::STATE.iter().map(|n| f64_field(n, true)));
    let mut t = Table::new(fields);
    for (case, r) in rows {
        let present = recorded(case.params.model);
        for section in &r.sections {
            for (k, (p, state)) in section.points.iter().zip(&section.states).enumerate() {
                let values = [
                    Value::Text(case.case_id.clone()),
                    Value::Text(case.label.clone()),
                    Value::Text(section.name.clone()),
                    Value::Integer(k as i64),
                    Value::Real(p.t),
                    Value::Real(p.x),
                    Value::Real(p.v),
                ];
                let (key, rest) = t.columns.split_at_mut(values.len());
                for (column, value) in key.iter_mut().zip(values) {
                    column.push(Some(value));
                }
                for (k, (column, &v)) in rest.iter_mut().zip(state).enumerate() {
                    column.push(present(k).then_some(Value::Real(v)));
                }
            }
        }
    }
    t.finish(metadata)
}

/// The lyapunov table: the running tangent-method λ₁ at each counted renormalisation.
pub fn lyapunov_batch(
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let mut fields = key_fields().to_vec();
    fields.extend([
        f64_field(T_S, false),
        f64_field(lyapunov::LLE_PER_S, false),
        Field::new(lyapunov::SPECTRUM_PER_S, reals_list(), true),
    ]);
    let mut t = Table::new(fields);
    for (case, r) in rows {
        let Some(l) = &r.lyapunov else { continue };
        for (i, &(time, value)) in l.running.iter().enumerate() {
            let values = [
                Some(Value::Text(case.case_id.clone())),
                Some(Value::Text(case.label.clone())),
                Some(Value::Real(time)),
                Some(Value::Real(value)),
                l.running_spectrum.get(i).map(|s| Value::Reals(s.clone())),
            ];
            for (column, value) in t.columns.iter_mut().zip(values) {
                column.push(value);
            }
        }
    }
    t.finish(metadata)
}

/// The series table: one row per case and sample.
pub fn series_batch(
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let mut fields = key_fields().to_vec();
    fields.push(f64_field(T_S, false));
    fields.extend(series::STATE.iter().map(|n| f64_field(n, true)));
    let mut t = Table::new(fields);
    for (case, r) in rows {
        let present = recorded(case.params.model);
        let series = r.record.series();
        for row in series.rows() {
            t.columns[0].push(Some(Value::Text(case.case_id.clone())));
            t.columns[1].push(Some(Value::Text(case.label.clone())));
            t.columns[2].push(Some(Value::Real(row[0])));
            for k in 0..series::STATE.len() {
                t.columns[3 + k].push(present(k).then(|| Value::Real(row[1 + k])));
            }
        }
    }
    t.finish(metadata)
}
