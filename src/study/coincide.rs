//! No silent collapse: two parameter sets of one study that give the same case id become
//! one case only when they are the same parameter set (the same case written twice, e.g.
//! by two overlapping grid blocks). When they differ — in a setting the case id leaves
//! out because it does not change the simulated physics (`simulation.solver`, the
//! validity limits), or in how the same physics is written (a material or trajectory
//! under another name, the same damping given two ways) — the study is refused with a
//! message naming the parameter, both values and both cases.

use super::case::ResolvedCase;
use super::error::StudyError;
use super::expand::Assignment;
use super::registry::{Identity, Registry};
use super::source::{KeyPath, SourceMap};

/// The first parameter whose value differs between two cases (path, value in `a`, in `b`).
fn first_difference(
    registry: &Registry,
    a: &ResolvedCase,
    b: &ResolvedCase,
) -> Option<(usize, String, String)> {
    registry.iter().find_map(|(i, p)| {
        if !(p.applies(&a.params) || p.applies(&b.params)) {
            return None;
        }
        let (va, vb) = (p.get(&a.params).canonical(), p.get(&b.params).canonical());
        (va != vb).then_some((i, va, vb))
    })
}

/// Where a case was written: the key of its assignment of `param`, else its first.
fn origin(assignments: &[Assignment], param: usize) -> Option<&KeyPath> {
    assignments
        .iter()
        .find(|a| a.param == param)
        .or(assignments.first())
        .map(|a| &a.origin)
}

/// Checks a case that has the id of an earlier one; `Ok` when they are the same
/// parameter set (the later is dropped), else the error, at the later one's key.
pub fn check(
    source: &SourceMap,
    registry: &Registry,
    (earlier, earlier_at): (&ResolvedCase, &[Assignment]),
    (later, later_at): (&ResolvedCase, &[Assignment]),
) -> Result<(), StudyError> {
    let Some((param, a, b)) = first_difference(registry, earlier, later) else {
        return Ok(());
    };
    let path = registry.param(param).path;
    let why = match registry.param(param).identity {
        Identity::Excluded | Identity::Limit => {
            "which does not enter the case id (it does not change the simulated physics)"
        }
        _ => "which give the same physics (the case id is the physics, not its spelling)",
    };
    let other = origin(earlier_at, param)
        .map_or("the base case".to_string(), |k| format!("the case at {k}"));
    let problem = format!(
        "this case and {other} would be one case (id {}): they differ only in {path} = {b} vs {a}, {why}",
        later.case_id
    );
    let valid = format!(
        "one value of {path} per study (run the others as studies of their own), or cases that differ in their physics"
    );
    Err(match origin(later_at, param) {
        Some(key) => StudyError::at(source, key, problem),
        None => StudyError::general(problem),
    }
    .valid(valid))
}
