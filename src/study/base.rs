//! The study's base parameters: MODEL.md's defaults overlaid with the values its sections
//! write outside the grids (every value checked where it is written, damping keys against
//! the damping mode in effect).

use super::checks;
use super::error::StudyError;
use super::params::{CaseParams, ModelKind};
use super::registry;
use super::schema::RawStudy;
use super::source::{KeyPath, SourceMap};
use super::value::Value;

/// `(toml path, value)` for every field a mirror section sets.
macro_rules! written {
    ($out:ident, $section:literal, $raw:expr, [$($field:ident),* $(,)?]) => {
        if let Some(raw) = &$raw {
            $( if let Some(v) = &raw.$field {
                $out.push((concat!($section, ".", stringify!($field)), Value::from(v.clone())));
            } )*
        }
    };
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Real(x)
    }
}
impl From<i64> for Value {
    fn from(i: i64) -> Self {
        Value::Integer(i)
    }
}
impl From<bool> for Value {
    fn from(b: bool) -> Self {
        Value::Bool(b)
    }
}
impl From<String> for Value {
    fn from(s: String) -> Self {
        Value::Text(s)
    }
}
impl From<Vec<f64>> for Value {
    fn from(v: Vec<f64>) -> Self {
        Value::Reals(v)
    }
}
impl From<[[f64; 3]; 3]> for Value {
    fn from(m: [[f64; 3]; 3]) -> Self {
        Value::Reals(m.iter().flatten().copied().collect())
    }
}

/// MODEL.md defaults overlaid with the study's sections, each value checked where written.
pub(super) fn base_params(
    source: &SourceMap,
    registry: &registry::Registry,
    raw: &RawStudy,
    model: ModelKind,
) -> Result<CaseParams, StudyError> {
    let mut w: Vec<(&'static str, Value)> = Vec::new();
    written!(
        w,
        "mechanism",
        raw.mechanism,
        [
            trajectory,
            trajectory_time_scale,
            trajectory_amplitude,
            material,
            youngs_modulus,
            shear_modulus,
            density,
            yield_strength,
            base_radius_upu,
            base_radius_ups,
            platform_radius,
            base_angles_deg,
            platform_angles_deg,
            cylinder_length,
            piston_length,
            diameter,
            piston_diameter,
            cylinder_elements,
            piston_elements,
            platform_mass,
            platform_inertia,
            validity_limit,
            rotation_limit
        ]
    );
    written!(
        w,
        "duffing",
        raw.duffing,
        [
            mass,
            damping,
            linear_stiffness,
            cubic_stiffness,
            forcing_amplitude,
            forcing_frequency,
            initial_displacement,
            initial_velocity
        ]
    );
    written!(
        w,
        "simulation",
        raw.simulation,
        [
            duration,
            dt,
            time_unit,
            newmark_gamma,
            newmark_beta,
            initial,
            nonlinear,
            gravity,
            gravity_magnitude,
            solver,
            stop_on_yield,
            max_wall_time
        ]
    );
    written!(
        w,
        "damping",
        raw.damping,
        [
            mode,
            ratio,
            frequency_a_hz,
            frequency_b_hz,
            a_m,
            a_k,
            f_min_hz
        ]
    );
    // Coefficients given without a mode mean the coefficient mode.
    if let Some(d) = &raw.damping {
        if d.mode.is_none() && (d.a_m.is_some() || d.a_k.is_some()) {
            w.insert(0, ("damping.mode", Value::Text("coefficients".into())));
        }
    }
    let mut params = CaseParams::defaults_for(model);
    for (path, value) in w {
        let param = &registry::PARAMS[registry::index_of(path)];
        let at = KeyPath::parse(path);
        let value = param.admits(&value).map_err(|refused| {
            let err = StudyError::at(
                source,
                &at,
                format!("{value} is not a valid `{}`", param.path),
            )
            .valid(refused.valid);
            match (&value, param.check) {
                (Value::Text(s), registry::Check::OneOf(words)) => {
                    err.suggest(s, words.iter().copied())
                }
                _ => err,
            }
        })?;
        param.set(&mut params, value);
    }
    // Declared trajectory parameters set in [mechanism]: trajectories.NAME.PARAMETER = x.
    if let Some(table) = raw.mechanism.as_ref().and_then(|m| m.trajectories.as_ref()) {
        let at = KeyPath::default().key("mechanism").key("trajectories");
        for (name, value, key) in super::axis::flatten(table, &at) {
            let path = format!("trajectories.{name}");
            let Some((_, param)) = registry.find(&path) else {
                return Err(StudyError::at(source, &key, format!("unknown parameter `{path}`"))
                    .valid("trajectories.NAME.PARAMETER for a parameter that [trajectories.NAME] declares in its `parameters`")
                    .suggest(&path, registry.declared().iter().map(|p| p.path)));
            };
            let admitted = Value::from_toml(&value)
                .and_then(|v| param.admits(&v).ok())
                .ok_or_else(|| {
                    StudyError::at(source, &key, format!("{value} is not a valid `{path}`"))
                        .valid(param.valid_text())
                })?;
            param.set(&mut params, admitted);
        }
    }
    // Damping keys written in the file must mean something in the damping mode in effect.
    for (path, _) in raw_damping_keys(raw) {
        let param = &registry::PARAMS[registry::index_of(path)];
        checks::means_something(source, &KeyPath::parse(path), param, &params)?;
    }
    Ok(params)
}

fn raw_damping_keys(raw: &RawStudy) -> Vec<(&'static str, Value)> {
    let mut w = Vec::new();
    written!(
        w,
        "damping",
        raw.damping,
        [ratio, frequency_a_hz, frequency_b_hz, a_m, a_k, f_min_hz]
    );
    w
}
