//! The `cases` table: one row per case — every parameter, the material, status and
//! statistics, frequencies, extremes, validity, λ₁ with its status and error, and each
//! axis's series indicators.

use std::collections::HashMap;

use arrow_array::RecordBatch;
use arrow_schema::{DataType, Field};

use super::{Table, f64_field};
use crate::case::result::{CaseResult, Lyapunov, REPORTED_MODES, Status};
use crate::case::validity::Validity;
use crate::chaos::convergence::LleStatus;
use crate::chaos::dimension::kaplan_yorke;
use crate::output::columns::{column_name, column_type, dictionary, reals_list as reals};
use crate::output::schema::{AXES, CASE_ID, cases};
use crate::study::ModelKind;
use crate::study::ResolvedCase;
use crate::study::registry::{PARAMS, Param};
use crate::study::value::Value;

/// The spectral lines written per coordinate (strongest first).
const PEAKS: usize = 3;

/// The parameters with a column of their own, in order: the built-in table (less the
/// material overrides, whose columns are the material constants'), then `declared`.
fn parameter_columns(declared: &[&'static Param]) -> Vec<&'static Param> {
    PARAMS
        .iter()
        .filter(|p| !cases::MATERIAL.contains(&column_name(p).as_str()))
        .chain(declared.iter().copied())
        .collect()
}

/// The fields of the cases table, in order, with the columns of these declared
/// parameters.
pub fn case_fields(declared: &[&'static Param]) -> Vec<Field> {
    let mut f = vec![
        Field::new(cases::INDEX, DataType::Int64, false),
        Field::new(CASE_ID, DataType::Utf8, false),
        Field::new(cases::LABEL, dictionary(), false),
        Field::new(cases::MODEL, dictionary(), false),
    ];
    f.extend(
        parameter_columns(declared)
            .into_iter()
            .map(|p| Field::new(column_name(p), column_type(p), true)),
    );
    for name in cases::MATERIAL {
        f.push(f64_field(name, true));
    }
    f.push(Field::new(cases::STATUS, dictionary(), false));
    f.push(Field::new(cases::MESSAGE, DataType::Utf8, false));
    f.push(f64_field(cases::WALL_TIME_S, false));
    f.push(f64_field(cases::END_TIME_S, false));
    for name in cases::STATISTICS {
        f.push(Field::new(name, DataType::Int64, false));
    }
    f.push(f64_field(cases::MEAN_SOLVES_PER_STEP, false));
    f.push(Field::new(
        cases::MAX_SOLVES_PER_STEP,
        DataType::Int32,
        false,
    ));
    f.push(Field::new(cases::N_DOF, DataType::Int32, false));
    f.push(f64_field(cases::A_M_PER_S, true));
    f.push(f64_field(cases::A_K_S, true));
    for k in 1..=REPORTED_MODES {
        f.push(f64_field(&cases::frequency(k), true));
    }
    for axis in AXES {
        f.push(f64_field(&cases::max_abs(axis), true));
    }
    for axis in AXES {
        f.push(f64_field(&cases::rms(axis), true));
    }
    f.push(f64_field(cases::MAX_JOINT_DISPLACEMENT_RATIO, true));
    f.push(f64_field(cases::MAX_ROTATION_RAD, true));
    f.push(f64_field(cases::MIN_YIELD_MARGIN, true));
    f.push(Field::new(cases::YIELDED, DataType::Boolean, true));
    f.push(f64_field(cases::FIRST_YIELD_TIME_S, true));
    f.push(Field::new(cases::FIRST_YIELD_LIMB, DataType::Int64, true));
    f.push(Field::new(cases::VALID, DataType::Boolean, true));
    f.push(Field::new(cases::INVALID_REASON, DataType::Utf8, true));
    f.push(f64_field(cases::LLE_PER_S, true));
    f.push(Field::new(cases::LLE_CONVERGED, DataType::Boolean, true));
    f.push(f64_field(cases::LLE_WINDOW_S, true));
    f.push(f64_field(cases::LLE_TWIN_PER_S, true));
    f.push(f64_field(cases::LLE_SERIES_PER_S, true));
    f.push(Field::new(cases::LLE_STATUS, dictionary(), true));
    f.push(f64_field(cases::LLE_STDERR_PER_S, true));
    f.push(f64_field(cases::LLE_CI95_PER_S, true));
    f.push(Field::new(cases::LLE_BATCHES, DataType::Int64, true));
    f.push(f64_field(cases::LLE_TRANSIENT_S, true));
    f.push(f64_field(cases::LLE_TWIN_MINUS_TANGENT_PER_S, true));
    for axis in AXES {
        f.push(f64_field(&cases::k01(axis), true));
        f.push(f64_field(&cases::dominant_freq(axis), true));
        f.push(Field::new(cases::label(axis), dictionary(), true));
        f.push(Field::new(cases::sections(axis), DataType::Int64, true));
        f.push(Field::new(cases::period(axis), DataType::Int64, true));
        f.push(Field::new(cases::peak_freqs(axis), reals(), true));
        f.push(Field::new(cases::peak_shares(axis), reals(), true));
    }
    f.push(Field::new(cases::INDICATOR_NOTES, DataType::Utf8, true));
    f.push(Field::new(cases::LYAPUNOV_SPECTRUM_PER_S, reals(), true));
    f.push(f64_field(cases::LYAPUNOV_SUM_PER_S, true));
    f.push(f64_field(cases::KAPLAN_YORKE_DIMENSION, true));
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
    declared: &[&'static Param],
    rows: &[(&ResolvedCase, &CaseResult)],
    metadata: HashMap<String, String>,
) -> RecordBatch {
    let mut t = Table::new(case_fields(declared));
    let columns = parameter_columns(declared);
    for (case, r) in rows {
        let p = &case.params;
        let mech = p.model == ModelKind::Mechanism;
        let mut values: Vec<Option<Value>> = vec![
            Some(Value::Integer(case.index as i64)),
            Some(Value::Text(case.case_id.clone())),
            Some(Value::Text(case.label.clone())),
            Some(Value::Text(p.model.name().into())),
        ];
        for param in &columns {
            values.push(param.applies(p).then(|| param.get(p)));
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
            s.factorisations(),
            s.factorisations_newton,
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
        for axis in AXES {
            let c = r.coordinates.iter().find(|c| c.name == axis);
            let ind = c.and_then(|c| c.indicators.as_ref());
            values.push(ind.and_then(|i| i.k01).map(Value::Real));
            values.push(ind.and_then(|i| i.dominant_freq_hz).map(Value::Real));
            values.push(
                ind.and_then(|i| i.label)
                    .map(|l| Value::Text(l.name().into())),
            );
            values.push(c.map(|c| Value::Integer(c.section.len() as i64)));
            values.push(c.and_then(|c| c.period).map(|p| Value::Integer(p as i64)));
            let peaks = ind.and_then(|i| i.lines.as_ref());
            values.push(
                peaks.map(|l| Value::Reals(l.frequencies_hz.iter().take(PEAKS).copied().collect())),
            );
            values
                .push(peaks.map(|l| Value::Reals(l.shares.iter().take(PEAKS).copied().collect())));
        }
        let notes = indicator_notes(r);
        values.push((!notes.is_empty()).then(|| Value::Text(notes.join("; "))));
        let spectrum = lya.and_then(|l| l.spectrum.as_ref());
        values.push(spectrum.map(|s| Value::Reals(s.clone())));
        values.push(spectrum.map(|s| Value::Real(s.iter().sum())));
        values.push(spectrum.and_then(|s| kaplan_yorke(s)).map(Value::Real));
        for (column, value) in t.columns.iter_mut().zip(values) {
            column.push(value);
        }
    }
    t.finish(metadata)
}
