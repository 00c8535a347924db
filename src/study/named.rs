//! The study's named tables: its materials (the built-in ones and `[materials.NAME]`) and
//! trajectories (the paper's and `[trajectories.NAME]`, with their declared parameters and
//! units), each checked where it is written.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::error::StudyError;
use super::schema::{self, RawStudy};
use super::source::{KeyPath, SourceMap};
use crate::mechanism::expression::{MAX_PARAMETERS, RESERVED, VALID_NAMES};
use crate::mechanism::presets::{self, Material, TrajectoryText};
use crate::mechanism::trajectory::{Declared, Trajectory, TrajectoryError};

pub(super) fn materials(
    source: &SourceMap,
    raw: &RawStudy,
) -> Result<BTreeMap<String, Material>, StudyError> {
    let mut out: BTreeMap<String, Material> = presets::MATERIALS
        .iter()
        .map(|(n, m)| (n.to_string(), *m))
        .collect();
    for (name, m) in &raw.materials {
        let at = KeyPath::default().key("materials").key(name);
        for (key, value, what) in [
            (
                "youngs_modulus",
                m.youngs_modulus,
                "Young's modulus E in Pa",
            ),
            ("shear_modulus", m.shear_modulus, "shear modulus G in Pa"),
            ("density", m.density, "density ρ in kg/m³"),
            (
                "yield_strength",
                m.yield_strength.unwrap_or(f64::NAN),
                "yield strength σ_y in Pa (e.g. 355e6 for S355 steel)",
            ),
        ] {
            if key == "yield_strength" && m.yield_strength.is_none() {
                return Err(StudyError::at(
                    source,
                    &at.clone(),
                    format!(
                        "material `{name}` has no yield_strength (the limbs' yield check needs it)"
                    ),
                )
                .valid(format!("a {what}, > 0")));
            }
            if !(value.is_finite() && value > 0.0) {
                return Err(StudyError::at(
                    source,
                    &at.clone().key(key),
                    format!("{value} is not a valid {key}"),
                )
                .valid(format!("a {what}, > 0")));
            }
        }
        out.insert(
            name.clone(),
            Material {
                youngs_modulus: m.youngs_modulus,
                shear_modulus: m.shear_modulus,
                density: m.density,
                yield_strength: m.yield_strength.unwrap_or(f64::NAN),
            },
        );
    }
    Ok(out)
}

pub(super) fn trajectories(
    source: &SourceMap,
    raw: &RawStudy,
) -> Result<BTreeMap<String, Arc<Trajectory>>, StudyError> {
    let mut out = BTreeMap::new();
    for (name, text) in presets::paper_trajectories() {
        let parsed = Trajectory::parse(name, &text).expect("built-in trajectories parse");
        out.insert(name.to_string(), Arc::new(parsed));
    }
    for (name, t) in &raw.trajectories {
        let zero = || "0".to_string();
        let text = TrajectoryText {
            x: t.x.text(),
            y: t.y.text(),
            z: t.z.text(),
            alpha: t.alpha.as_ref().map_or_else(zero, |e| e.text()),
            beta: t.beta.as_ref().map_or_else(zero, |e| e.text()),
        };
        let at = KeyPath::default().key("trajectories").key(name);
        let declared = declarations(source, &at, t)?;
        let names: Vec<String> = declared.iter().map(|d| d.name.clone()).collect();
        let parsed = Trajectory::declare(name, &text, declared).map_err(|e| {
            let parameter = |p: &str| at.clone().key("parameters").key(p);
            let (key, valid) = match &e {
                TrajectoryError::Component(component, _) => (
                    at.clone().key(component),
                    if names.is_empty() {
                        VALID_NAMES.to_string()
                    } else {
                        format!("{VALID_NAMES}, and the declared parameters {}", names.join(", "))
                    },
                ),
                TrajectoryError::Unused(p) => (parameter(p), "every declared parameter used by an expression (a parameter swept without effect would give cases of one motion), or not declared".to_string()),
                TrajectoryError::Reserved(p) | TrajectoryError::NotAName(p) => (parameter(p), format!("a name of letters, digits and _ starting with a letter, other than {}", RESERVED.join(", "))),
                TrajectoryError::NotFinite(p, _) => (parameter(p), "a finite default".to_string()),
                TrajectoryError::TooMany(_) => (at.clone().key("parameters"), format!("at most {MAX_PARAMETERS} parameters")),
            };
            let problem = match &e {
                // The key names the trajectory and component already.
                TrajectoryError::Component(..) => e.to_string(),
                _ => format!("trajectory \"{name}\": {e}"),
            };
            StudyError::at(source, &key, problem).valid(valid)
        })?;
        out.insert(name.clone(), Arc::new(parsed));
    }
    Ok(out)
}

/// A user trajectory's declared parameters: `parameters = { name = default }` with
/// optional `units = { name = "unit" }`.
fn declarations(
    source: &SourceMap,
    at: &KeyPath,
    t: &schema::RawTrajectory,
) -> Result<Vec<Declared>, StudyError> {
    let mut out = Vec::new();
    for (name, value) in t.parameters.iter().flatten() {
        let default = match value {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            other => {
                return Err(StudyError::at(
                    source,
                    &at.clone().key("parameters").key(name),
                    format!("{other} is not a number"),
                )
                .valid("a finite number: the parameter's default"));
            }
        };
        let unit = t.units.as_ref().and_then(|u| u.get(name)).cloned();
        out.push(Declared {
            name: name.clone(),
            default,
            unit: unit.unwrap_or_default(),
        });
    }
    for unit in t.units.iter().flat_map(|u| u.keys()) {
        if !out.iter().any(|d| &d.name == unit) {
            return Err(StudyError::at(
                source,
                &at.clone().key("units").key(unit),
                format!("a unit for `{unit}`, which `parameters` does not declare"),
            )
            .valid(format!(
                "units of declared parameters only: {}",
                out.iter()
                    .map(|d| d.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    Ok(out)
}
