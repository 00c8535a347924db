//! One case: its parameters resolved over the study's base and checked, its stable id
//! (a hash of the physics it simulates, independent of how the study was written) and
//! its human label.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::Arc;

use super::checks::{self, origin, round_12};
use super::error::StudyError;
use super::expand::Assignment;
use super::identity::case_id;
use super::params::{CaseParams, ModelKind};
use super::registry::{self, PARAMS, Registry};
use super::source::{KeyPath, SourceMap};
use super::value::Value;
use crate::fem::model::MechanismInputs;
use crate::mechanism::geometry::Geometry;
use crate::mechanism::kinematics::stroke_violation;
use crate::mechanism::presets::Material;
use crate::mechanism::trajectory::Trajectory;

/// One case of a study, ready to simulate.
#[derive(Debug, Clone)]
pub struct ResolvedCase {
    /// Position in the study's expansion order, from 0.
    pub index: usize,
    /// 16 hex digits of a BLAKE3 hash of the canonical physics (see [`case_id`]).
    pub case_id: String,
    /// Human label, e.g. `eq21-steel-d0.020-m36.64`.
    pub label: String,
    pub params: CaseParams,
    /// The limb material (mechanism only).
    pub material: Option<Material>,
    /// The trajectory (mechanism only), shared by every case that uses it.
    pub trajectory: Option<Arc<Trajectory>>,
}

impl ResolvedCase {
    /// What this case's mechanism model is built from; `None` for a Duffing case.
    pub fn mechanism(&self) -> Option<MechanismInputs<'_>> {
        Some(MechanismInputs {
            mechanism: &self.params.mechanism,
            material: self.material?,
            trajectory: self.trajectory.clone()?,
            gravity: self.params.simulation.effective_gravity(),
            nonlinear: self.params.simulation.nonlinear,
        })
    }

    /// Every resolved parameter that applies to this case's model, by dotted path.
    /// The material's constants follow `material` as `material.youngs_modulus` (Pa),
    /// `material.shear_modulus` (Pa), `material.density` (kg/m³) and
    /// `material.yield_strength` (Pa); the trajectory's declared parameters follow
    /// `mechanism.trajectory_amplitude` as `trajectories.NAME.PARAMETER`.
    pub fn parameters(&self) -> Vec<(String, Value)> {
        let mut out: Vec<(String, Value)> = PARAMS
            .iter()
            .filter(|p| p.applies(&self.params))
            .map(|p| (p.path.to_string(), p.get(&self.params)))
            // An override not set (the material's constant follows below).
            .filter(|(_, v)| !matches!(v, Value::Real(x) if x.is_nan()))
            .collect();
        if let Some(t) = &self.trajectory {
            let at = out
                .iter()
                .position(|(p, _)| p == "mechanism.trajectory_amplitude")
                .map_or(out.len(), |i| i + 1);
            let declared = t.declared().iter().zip(t.values()).map(|(d, v)| {
                (
                    format!("trajectories.{}.{}", t.name, d.name),
                    Value::Real(*v),
                )
            });
            out.splice(at..at, declared);
        }
        if let Some(m) = &self.material {
            let at = out
                .iter()
                .position(|(p, _)| *p == "material")
                .map_or(out.len(), |i| i + 1);
            let constants = [
                ("material.youngs_modulus", Value::Real(m.youngs_modulus)),
                ("material.shear_modulus", Value::Real(m.shear_modulus)),
                ("material.density", Value::Real(m.density)),
                ("material.yield_strength", Value::Real(m.yield_strength)),
            ]
            .map(|(p, v)| (p.to_string(), v));
            out.splice(at..at, constants);
        }
        out
    }
}

/// What a case is checked against while it is resolved.
pub(super) struct Context<'a> {
    pub source: &'a SourceMap,
    pub registry: &'a Registry,
    /// The most time steps a case may take.
    pub max_steps: u64,
    pub base: &'a CaseParams,
    pub materials: &'a BTreeMap<String, Material>,
    pub trajectories: &'a BTreeMap<String, Arc<Trajectory>>,
    /// Fingerprints of the trajectories checked at every step time, by
    /// (trajectory binding, dt bits, duration bits).
    pub motions: HashMap<(String, u64, u64), String>,
    /// (motion fingerprint, geometry) pairs whose limb strokes were checked.
    pub strokes: HashSet<(String, String)>,
}

/// Applies the assignments over the base and checks the result.
pub(super) fn resolve(
    ctx: &mut Context,
    assignments: &[Assignment],
) -> Result<ResolvedCase, StudyError> {
    let source = ctx.source;
    let mut params = ctx.base.clone();
    for a in assignments {
        let param = ctx.registry.param(a.param);
        if !param.applies_to(params.model) {
            let owner = param.model.map_or("", |m| m.name());
            return Err(StudyError::at(
                source,
                &a.origin,
                format!(
                    "`{}` belongs to model \"{owner}\", but this study's model is \"{}\"",
                    param.path,
                    params.model.name()
                ),
            )
            .valid(format!("parameters of model \"{}\"", params.model.name())));
        }
        let value = param.admits(&a.value).map_err(|refused| {
            StudyError::at(
                source,
                &a.origin,
                format!("{} is not a valid `{}`", a.value, param.path),
            )
            .valid(refused.valid)
        })?;
        param.set(&mut params, value);
    }
    for a in assignments {
        checks::means_something(source, &a.origin, ctx.registry.param(a.param), &params)?;
    }
    checks::timing(source, &params, assignments)?;
    checks::steps(source, &params, assignments, ctx.max_steps)?;
    checks::gravity(source, &params, assignments)?;
    let (material, trajectory, motion) = match params.model {
        ModelKind::Duffing => (None, None, None),
        ModelKind::Mechanism => {
            let (material, trajectory, motion) = resolve_mechanism(ctx, &params, assignments)?;
            (Some(material), Some(trajectory), Some(motion))
        }
    };
    let case_id = case_id(&params, material.as_ref(), motion.as_deref());
    Ok(ResolvedCase {
        index: 0,
        case_id,
        label: String::new(),
        params,
        material,
        trajectory,
    })
}

fn resolve_mechanism(
    ctx: &mut Context,
    p: &CaseParams,
    assignments: &[Assignment],
) -> Result<(Material, Arc<Trajectory>, String), StudyError> {
    let source = ctx.source;
    let m = &p.mechanism;
    let material = m.material_override.apply(*named(
        ctx.materials,
        "material",
        &m.material,
        "materials",
        source,
        assignments,
    )?);
    let trajectory = bind(
        named(
            ctx.trajectories,
            "trajectory",
            &m.trajectory,
            "trajectories",
            source,
            assignments,
        )?,
        m,
    );
    let sim = &p.simulation;
    let key = (trajectory.key(), sim.dt.to_bits(), sim.duration.to_bits());
    let motion = match ctx.motions.get(&key) {
        Some(fingerprint) => fingerprint.clone(),
        None => {
            let times = (0..=sim.steps()).map(|n| n as f64 * sim.dt);
            let fingerprint = trajectory.fingerprint(times).map_err(|(t, component)| {
                let at = KeyPath::default().key("trajectories").key(&m.trajectory).key(component);
                StudyError::at(source, &at, format!(
                    "trajectory \"{}\": {component}(t) or its derivatives are not finite at t = {t} s",
                    m.trajectory
                )).valid("an expression finite with finite first and second derivatives over 0 ≤ t ≤ duration")
            })?;
            ctx.motions.insert(key, fingerprint.clone());
            fingerprint
        }
    };
    if let Some(i) = m.platform_inertia {
        // Symmetric, and positive definite by its leading minors.
        let symmetric = (i[1] - i[3]).abs() <= 1e-12 * i[0].abs().max(i[4].abs())
            && (i[2] - i[6]).abs() <= 1e-12 * i[0].abs().max(i[8].abs())
            && (i[5] - i[7]).abs() <= 1e-12 * i[4].abs().max(i[8].abs());
        let det = i[0] * (i[4] * i[8] - i[5] * i[7]) - i[1] * (i[3] * i[8] - i[5] * i[6])
            + i[2] * (i[3] * i[7] - i[4] * i[6]);
        if !symmetric || i[0] <= 0.0 || i[0] * i[4] - i[1] * i[3] <= 0.0 || det <= 0.0 {
            return Err(StudyError::at(
                source,
                &origin(registry::index_of("mechanism.platform_inertia"), assignments),
                format!("platform_inertia {:?} is not a symmetric positive definite inertia", i),
            )
            .valid("a symmetric positive definite 3×3 inertia in kg·m² about the platform's centre of mass"));
        }
    }
    let geometry = Geometry::new(m);
    let stroke_key = (motion.clone(), format!("{geometry:?}"));
    if !ctx.strokes.contains(&stroke_key) {
        let times = (0..=sim.steps()).map(|n| n as f64 * sim.dt);
        if let Some(v) = stroke_violation(&geometry, &trajectory, times) {
            let (lo, hi) = (round_12(v.allowed.0), round_12(v.allowed.1));
            // The case's own trajectory values, and the key of the last one written.
            let own: Vec<&Assignment> = assignments
                .iter()
                .filter(|a| {
                    let param = ctx.registry.param(a.param);
                    param.declared_by().is_some() || param.path.starts_with("mechanism.trajectory_")
                })
                .collect();
            let at = own.last().map_or_else(
                || origin(registry::index_of("trajectory"), assignments),
                |a| a.origin.clone(),
            );
            let with = if own.is_empty() {
                String::new()
            } else {
                let values: Vec<String> = own
                    .iter()
                    .map(|a| format!("{} = {}", ctx.registry.param(a.param).path, a.value))
                    .collect();
                format!(" with {}", values.join(", "))
            };
            return Err(StudyError::at(source, &at, format!(
                "trajectory \"{}\"{with} leaves the limb stroke: limb {} is {} m long at t = {} s",
                m.trajectory, v.limb, round_12(v.length), round_12(v.time)
            )).valid(format!(
                "a trajectory whose limb lengths stay within max(l_p, l_c) = {lo} m ≤ l ≤ l_c + l_p = {hi} m at every step time{}",
                if v.time > 0.0 {
                    // The step before the first outside is the last one inside.
                    format!(", or simulation.duration ≤ {} s (the longest that stays inside)", round_12(v.time - sim.dt))
                } else {
                    String::new()
                }
            )));
        }
        ctx.strokes.insert(stroke_key);
    }
    Ok((material, trajectory, motion))
}

/// The study's trajectory bound to this case's values of its declared parameters, time
/// scale and amplitude (the study's own when they are its defaults, so cases share it).
fn bind(named: &Arc<Trajectory>, m: &crate::mechanism::params::MechanismParams) -> Arc<Trajectory> {
    let values: Vec<f64> = named
        .declared()
        .iter()
        .map(|d| {
            let key = format!("{}.{}", m.trajectory, d.name);
            m.trajectory_parameters
                .get(&key)
                .copied()
                .unwrap_or(d.default)
        })
        .collect();
    let (s, a) = (m.trajectory_time_scale, m.trajectory_amplitude);
    if values.as_slice() == named.values() && s == 1.0 && a == 1.0 {
        return named.clone();
    }
    Arc::new(named.bind(values, s, a))
}

/// The study's entry `name` of a named table (materials, trajectories), or an error at
/// where the case's `param` was written, with the valid names and a suggestion.
fn named<'a, V>(
    map: &'a BTreeMap<String, V>,
    param: &str,
    name: &str,
    table: &str,
    source: &SourceMap,
    assignments: &[Assignment],
) -> Result<&'a V, StudyError> {
    map.get(name).ok_or_else(|| {
        StudyError::at(
            source,
            &origin(registry::index_of(param), assignments),
            format!("unknown {param} \"{name}\""),
        )
        .valid(format!(
            "one of {}, or a [{table}.{name}] table",
            names(map)
        ))
        .suggest(name, map.keys().map(String::as_str))
    })
}

fn names<V>(map: &BTreeMap<String, V>) -> String {
    map.keys()
        .map(|k| format!("\"{k}\""))
        .collect::<Vec<_>>()
        .join(", ")
}
