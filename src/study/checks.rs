//! The checks a resolved case passes before it is accepted: damping keys that mean
//! something in the damping mode and trajectory parameters in a case of their trajectory,
//! timing (a whole number of steps per time unit, at least one step), a number of steps
//! counted before any is evaluated, and gravity with a direction. Each error is at the
//! key that wrote the value.

use super::error::StudyError;
use super::expand::Assignment;
use super::params::{CaseParams, ModelKind};
use super::registry::{self, PARAMS};
use super::source::{KeyPath, SourceMap};
use crate::fem::damping::DampingMode;

fn assigned(param: usize, assignments: &[Assignment]) -> Option<KeyPath> {
    assignments
        .iter()
        .rev()
        .find(|a| a.param == param)
        .map(|a| a.origin.clone())
}

/// Where a built-in parameter's value of this case was written: its grid/case/sample
/// entry, else its key outside the grids.
pub(super) fn origin(param: usize, assignments: &[Assignment]) -> KeyPath {
    assigned(param, assignments).unwrap_or_else(|| KeyPath::parse(PARAMS[param].toml_path))
}

/// A damping parameter written where the damping mode in effect ignores it is an error
/// at the key that wrote it, with the mode to set instead.
pub(super) fn means_something(
    source: &SourceMap,
    at: &KeyPath,
    param: &registry::Param,
    params: &CaseParams,
) -> Result<(), StudyError> {
    if let Some(trajectory) = param.declared_by() {
        if trajectory != params.mechanism.trajectory {
            return Err(StudyError::at(
                source,
                at,
                format!(
                    "`{}` has no effect on a case whose trajectory is \"{}\"",
                    param.path, params.mechanism.trajectory
                ),
            )
            .valid(format!(
                "set it only in cases of trajectory \"{trajectory}\" (e.g. a [[grid]] block with trajectory = \"{trajectory}\")"
            )));
        }
    }
    match param.damping {
        Some(use_) if !param.applies_in(params.damping.mode) => {
            let mode = registry::damping_mode_name(params.damping.mode);
            Err(StudyError::at(
                source,
                at,
                format!(
                    "`{}` has no effect with damping.mode = \"{mode}\"",
                    param.path
                ),
            )
            .valid(use_.hint))
        }
        _ => Ok(()),
    }
}

pub(super) fn timing(
    source: &SourceMap,
    p: &CaseParams,
    assignments: &[Assignment],
) -> Result<(), StudyError> {
    let sim = &p.simulation;
    let ratio = sim.time_unit / sim.dt;
    if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > 1e-9 * ratio.max(1.0) {
        let (unit, dt) = (
            registry::index_of("simulation.time_unit"),
            registry::index_of("simulation.dt"),
        );
        let at = assigned(unit, assignments)
            .or_else(|| assigned(dt, assignments))
            .unwrap_or_else(|| origin(unit, assignments));
        return Err(StudyError::at(
            source,
            &at,
            format!(
                "time_unit = {} s is not a whole multiple of dt = {} s ({ratio} steps)",
                sim.time_unit, sim.dt
            ),
        )
        .valid(format!(
            "a whole multiple of dt, e.g. {} s",
            round_12(sim.dt * ratio.round().max(1.0))
        )));
    }
    if sim.duration < sim.dt {
        return Err(StudyError::at(
            source,
            &origin(registry::index_of("simulation.duration"), assignments),
            format!(
                "duration = {} s is shorter than one step dt = {} s",
                sim.duration, sim.dt
            ),
        )
        .valid("a duration ≥ dt"));
    }
    if p.model == ModelKind::Mechanism
        && p.damping.mode == DampingMode::Rayleigh
        && p.damping.frequency_a_hz == p.damping.frequency_b_hz
    {
        return Err(StudyError::at(
            source,
            &origin(registry::index_of("damping.frequency_b_hz"), assignments),
            "the two Rayleigh frequencies are equal",
        )
        .valid("two different frequencies in Hz"));
    }
    Ok(())
}

/// The number of steps is counted before any step time is evaluated: a duration of 1e9 s
/// is refused at once instead of validated for hours.
pub(super) fn steps(
    source: &SourceMap,
    p: &CaseParams,
    assignments: &[Assignment],
    max_steps: u64,
) -> Result<(), StudyError> {
    let sim = &p.simulation;
    let steps = sim.duration / sim.dt;
    if steps > max_steps as f64 {
        return Err(StudyError::at(
            source,
            &origin(registry::index_of("simulation.duration"), assignments),
            format!(
                "duration = {} s at dt = {} s is {steps:.3e} time steps, more than the limit of {max_steps} per case",
                sim.duration, sim.dt
            ),
        )
        .valid(format!(
            "a duration ≤ {} s at this dt, or --max-steps {} to allow it",
            round_12(max_steps as f64 * sim.dt),
            steps.ceil()
        )));
    }
    Ok(())
}

/// A gravity magnitude needs a direction.
pub(super) fn gravity(
    source: &SourceMap,
    p: &CaseParams,
    assignments: &[Assignment],
) -> Result<(), StudyError> {
    let sim = &p.simulation;
    match sim.gravity_magnitude {
        Some(g) if g > 0.0 && sim.gravity.iter().all(|x| *x == 0.0) => Err(StudyError::at(
            source,
            &origin(
                registry::index_of("simulation.gravity_magnitude"),
                assignments,
            ),
            format!(
                "gravity_magnitude = {g} m/s² has no direction: simulation.gravity is {:?}",
                sim.gravity
            ),
        )
        .valid("a non-zero simulation.gravity giving the direction, e.g. [-1, 0, 0]")),
        _ => Ok(()),
    }
}

/// `x` rounded to 12 significant digits, for messages without float noise.
pub(super) fn round_12(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}
