//! The three tables of a run as Arrow record batches with fixed schemas: `cases` (one row
//! per case: every parameter, status, statistics, frequencies, extremes), `series` (long
//! format: the platform's elastic state every `output.every` steps) and `limbs` (per case
//! and limb: force extremes and buckling margin with their times).

use std::collections::HashMap;
use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, Int32Builder, Int64Builder, ListBuilder, StringBuilder,
    StringDictionaryBuilder,
};
use arrow_array::types::Int32Type;
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};

use super::columns::{column_name, column_type, dictionary};
use crate::case::result::{CaseResult, Lyapunov, REPORTED_MODES, Status};
use crate::case::validity::Validity;
use crate::chaos::convergence::LleStatus;
use crate::study::ResolvedCase;
use crate::study::params::ModelKind;
use crate::study::registry::{self, PARAMS};
use crate::study::value::Value;

/// Version of the table layouts; bumped when a column changes.
pub const SCHEMA_VERSION: &str = "3";

/// Provenance written into every file (Arrow schema and Parquet key-value metadata).
pub fn metadata(table: &str, study_hash: &str, study_name: &str) -> HashMap<String, String> {
    HashMap::from([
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
    ])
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

fn f64_field(name: &str, nullable: bool) -> Field {
    Field::new(name, DataType::Float64, nullable)
}

fn case_fields() -> Vec<Field> {
    let mut f = vec![
        Field::new("index", DataType::Int64, false),
        Field::new("case_id", DataType::Utf8, false),
        Field::new("label", dictionary(), false),
        Field::new("model", dictionary(), false),
    ];
    f.extend(
        PARAMS
            .iter()
            .map(|p| Field::new(column_name(p), column_type(p), true)),
    );
    for name in [
        "youngs_modulus_pa",
        "shear_modulus_pa",
        "density_kg_m3",
        "yield_strength_pa",
    ] {
        f.push(f64_field(name, true));
    }
    f.push(Field::new("status", dictionary(), false));
    f.push(Field::new("message", DataType::Utf8, false));
    f.push(f64_field("wall_time_s", false));
    f.push(f64_field("end_time_s", false));
    for name in [
        "steps",
        "time_units",
        "factorizations",
        "factorizations_newton",
        "ldlt_fallbacks",
        "lu_fallbacks",
        "newton_solves",
        "full_newton_steps",
    ] {
        f.push(Field::new(name, DataType::Int64, false));
    }
    f.push(f64_field("mean_solves_per_step", false));
    f.push(Field::new("max_solves_per_step", DataType::Int32, false));
    f.push(Field::new("n_dof", DataType::Int32, false));
    f.push(f64_field("a_m_per_s", true));
    f.push(f64_field("a_k_s", true));
    for k in 1..=REPORTED_MODES {
        f.push(f64_field(&format!("f{k}_hz"), true));
    }
    for axis in ["x", "y", "z"] {
        f.push(f64_field(&format!("max_abs_{axis}_m"), true));
    }
    for axis in ["x", "y", "z"] {
        f.push(f64_field(&format!("rms_{axis}_m"), true));
    }
    f.push(f64_field("max_joint_displacement_ratio", true));
    f.push(f64_field("max_rotation_rad", true));
    f.push(f64_field("min_yield_margin", true));
    f.push(Field::new("yielded", DataType::Boolean, true));
    f.push(f64_field("first_yield_time_s", true));
    f.push(Field::new("first_yield_limb", DataType::Int64, true));
    f.push(Field::new("valid", DataType::Boolean, true));
    f.push(Field::new("invalid_reason", DataType::Utf8, true));
    f.push(f64_field("lle_per_s", true));
    f.push(Field::new("lle_converged", DataType::Boolean, true));
    f.push(f64_field("lle_window_s", true));
    f.push(f64_field("lle_twin_per_s", true));
    f.push(f64_field("lle_series_per_s", true));
    f.push(Field::new("lle_status", dictionary(), true));
    f.push(f64_field("lle_stderr_per_s", true));
    f.push(f64_field("lle_ci95_per_s", true));
    f.push(Field::new("lle_batches", DataType::Int64, true));
    f.push(f64_field("lle_transient_s", true));
    f.push(f64_field("lle_twin_minus_tangent_per_s", true));
    for axis in ["x", "y", "z"] {
        f.push(f64_field(&format!("k01_{axis}"), true));
        f.push(f64_field(&format!("dominant_freq_{axis}_hz"), true));
        f.push(Field::new(format!("label_{axis}"), dictionary(), true));
        f.push(Field::new(
            format!("sections_{axis}"),
            DataType::Int64,
            true,
        ));
    }
    f.push(Field::new("indicator_notes", DataType::Utf8, true));
    f
}

/// Why indicator values of a case are empty or not converged: the tangent λ₁'s, then each
/// coordinate's ("x: k01: needs …").
fn indicator_notes(r: &CaseResult) -> Vec<String> {
    let mut notes: Vec<String> = r
        .lyapunov
        .iter()
        .filter_map(|l| l.note.as_ref().map(|n| format!("lle: {n}")))
        .collect();
    for c in &r.coordinates {
        match &c.indicators {
            Some(i) => notes.extend(i.notes.iter().map(|n| format!("{}: {n}", c.name))),
            None if r.status == Status::Ok => notes.push(format!(
                "{}: too few samples for any series indicator",
                c.name
            )),
            None => {}
        }
    }
    notes
}

/// The cases table of finished cases.
pub fn cases_batch(
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let mut t = Table::new(case_fields());
    for (case, r) in rows {
        let p = &case.params;
        let mech = p.model == ModelKind::Mechanism;
        let mut values: Vec<Option<Value>> = vec![
            Some(Value::Integer(case.index as i64)),
            Some(Value::Text(case.case_id.clone())),
            Some(Value::Text(case.label.clone())),
            Some(Value::Text(p.model.name().into())),
        ];
        for param in PARAMS {
            let applies = param.applies_to(p.model)
                && registry::damping_param_applies(param.path, p.damping.mode);
            values.push(applies.then(|| (param.get)(p)));
        }
        let real = |x: f64| Some(Value::Real(x));
        let m = case.material;
        values.push(m.map(|m| Value::Real(m.youngs_modulus)));
        values.push(m.map(|m| Value::Real(m.shear_modulus)));
        values.push(m.map(|m| Value::Real(m.density)));
        values.push(m.map(|m| Value::Real(m.yield_strength)));
        let s = &r.run.stats;
        values.push(Some(Value::Text(r.status.name().into())));
        values.push(Some(Value::Text(r.message.clone())));
        values.push(real(r.wall_time_s));
        values.push(real(r.record.end_time_s));
        for n in [
            s.steps,
            s.time_units,
            s.factorizations(),
            s.factorizations_newton,
            s.ldlt_fallbacks,
            s.lu_fallbacks,
            s.newton_solves,
            s.full_newton_steps,
        ] {
            values.push(Some(Value::Integer(n as i64)));
        }
        values.push(real(s.mean_solves_per_step()));
        values.push(Some(Value::Integer(s.max_solves_per_step as i64)));
        values.push(Some(Value::Integer(r.run.n_dof as i64)));
        let finite = |x: f64| x.is_finite().then_some(Value::Real(x));
        values.push(finite(r.run.a_m));
        values.push(finite(r.run.a_k));
        for k in 0..REPORTED_MODES {
            values.push(r.frequencies_hz.map(|f| Value::Real(f[k])));
        }
        let ran = r.record.recorded();
        let rms = r.record.rms();
        for (k, &m) in r.record.max_abs.iter().enumerate() {
            values.push((ran && (mech || k == 0)).then_some(Value::Real(m)));
        }
        for (k, &x) in rms.iter().enumerate() {
            values.push((ran && (mech || k == 0)).then_some(Value::Real(x)));
        }
        values.push((ran && mech).then_some(Value::Real(r.record.max_joint_displacement_ratio)));
        values.push((ran && mech).then_some(Value::Real(r.record.max_rotation_rad)));
        let validity = Validity::of(case, r);
        values.push((ran && mech).then_some(Value::Real(validity.min_yield_margin)));
        values.push((ran && mech).then_some(Value::Bool(validity.first_yield.is_some())));
        values.push(validity.first_yield.map(|(t, _)| Value::Real(t)));
        values.push(
            validity
                .first_yield
                .map(|(_, limb)| Value::Integer(limb as i64)),
        );
        values.push((ran && mech).then_some(Value::Bool(validity.valid(r.status))));
        values.push(
            (ran && mech && !validity.reasons.is_empty())
                .then(|| Value::Text(validity.reasons.join("; "))),
        );
        let lya = r.lyapunov.as_ref();
        values.push(lya.and_then(|l| l.lle_per_s).map(Value::Real));
        values.push(lya.and_then(Lyapunov::converged).map(Value::Bool));
        values.push(
            lya.filter(|l| l.window_s > 0.0)
                .map(|l| Value::Real(l.window_s)),
        );
        values.push(lya.and_then(|l| l.twin_per_s).map(Value::Real));
        let series_lle = r
            .coordinates
            .iter()
            .filter_map(|c| c.indicators.as_ref()?.lle.as_ref().map(|l| l.lle_per_s))
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
        values.push(series_lle.map(Value::Real));
        values.push(Some(Value::Text(
            lya.map_or(LleStatus::Off, |l| l.status).name().into(),
        )));
        let error = lya.and_then(|l| l.standard_error);
        values.push(error.map(|e| Value::Real(e.standard_error)));
        values.push(error.map(|e| Value::Real(e.half_width_95)));
        values.push(error.map(|e| Value::Integer(e.batches as i64)));
        values.push(lya.map(|l| Value::Real(l.transient_s)));
        values.push(
            lya.and_then(|l| Some(l.twin_per_s? - l.lle_per_s?))
                .map(Value::Real),
        );
        for axis in ["x", "y", "z"] {
            let c = r.coordinates.iter().find(|c| c.name == axis);
            let ind = c.and_then(|c| c.indicators.as_ref());
            values.push(ind.and_then(|i| i.k01).map(Value::Real));
            values.push(ind.and_then(|i| i.dominant_freq_hz).map(Value::Real));
            values.push(
                ind.and_then(|i| i.label)
                    .map(|l| Value::Text(l.name().into())),
            );
            values.push(c.map(|c| Value::Integer(c.section.len() as i64)));
        }
        let notes = indicator_notes(r);
        values.push((!notes.is_empty()).then(|| Value::Text(notes.join("; "))));
        for (column, value) in t.columns.iter_mut().zip(values) {
            column.push(value);
        }
    }
    t.finish(metadata)
}

/// The sections table: the points of the study's Poincaré sections per case (default: the
/// velocity-zero sections of x, y, z; the Duffing model: its stroboscopic section).
pub fn sections_batch(
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let fields = vec![
        Field::new("case_id", DataType::Utf8, false),
        Field::new("section", dictionary(), false),
        Field::new("k", DataType::Int64, false),
        f64_field("t_s", false),
        f64_field("value", false),
        f64_field("velocity", false),
    ];
    let mut t = Table::new(fields);
    for (case, r) in rows {
        for section in &r.sections {
            for (k, p) in section.points.iter().enumerate() {
                let values = [
                    Value::Text(case.case_id.clone()),
                    Value::Text(section.name.clone()),
                    Value::Integer(k as i64),
                    Value::Real(p.t),
                    Value::Real(p.x),
                    Value::Real(p.v),
                ];
                for (column, value) in t.columns.iter_mut().zip(values) {
                    column.push(Some(value));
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
    let fields = vec![
        Field::new("case_id", DataType::Utf8, false),
        f64_field("t_s", false),
        f64_field("lle_per_s", false),
    ];
    let mut t = Table::new(fields);
    for (case, r) in rows {
        for &(time, value) in r.lyapunov.iter().flat_map(|l| l.running.iter()) {
            let values = [
                Value::Text(case.case_id.clone()),
                Value::Real(time),
                Value::Real(value),
            ];
            for (column, value) in t.columns.iter_mut().zip(values) {
                column.push(Some(value));
            }
        }
    }
    t.finish(metadata)
}

/// Series columns after case_id and t_s.
pub const SERIES_NAMES: [&str; 12] = [
    "x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad", "vx_m_s", "vy_m_s", "vz_m_s", "wx_rad_s",
    "wy_rad_s", "wz_rad_s",
];

/// The series table: one row per case and sample.
pub fn series_batch(
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let mut fields = vec![
        Field::new("case_id", DataType::Utf8, false),
        f64_field("t_s", false),
    ];
    fields.extend(SERIES_NAMES.iter().map(|n| f64_field(n, true)));
    let mut t = Table::new(fields);
    for (case, r) in rows {
        let mech = case.params.model == ModelKind::Mechanism;
        let series = r.record.series();
        for row in series.rows() {
            t.columns[0].push(Some(Value::Text(case.case_id.clone())));
            t.columns[1].push(Some(Value::Real(row[0])));
            for k in 0..12 {
                // Duffing: x and vx only.
                let present = mech || k == 0 || k == 6;
                t.columns[2 + k].push(present.then(|| Value::Real(row[1 + k])));
            }
        }
    }
    t.finish(metadata)
}

/// The limbs table: per case and limb, force extremes and buckling margin.
pub fn limbs_batch(
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let mut fields = vec![
        Field::new("case_id", DataType::Utf8, false),
        Field::new("limb", DataType::Int32, false),
    ];
    for name in [
        "max_tension_n",
        "max_tension_time_s",
        "max_compression_n",
        "max_compression_time_s",
        "min_buckling_margin",
        "min_buckling_margin_time_s",
        "max_stress_pa",
        "max_stress_time_s",
        "max_shear_stress_pa",
        "max_shear_stress_time_s",
        "max_equivalent_stress_pa",
        "max_equivalent_stress_time_s",
        "min_yield_margin",
        "min_yield_margin_time_s",
    ] {
        fields.push(f64_field(name, false));
    }
    fields.push(f64_field("first_yield_time_s", true));
    let mut t = Table::new(fields);
    for (case, r) in rows {
        let yield_strength = case.material.map_or(f64::NAN, |m| m.yield_strength);
        for (i, l) in r.record.limbs.iter().enumerate() {
            let values = [
                Value::Text(case.case_id.clone()),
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
