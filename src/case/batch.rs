//! Cases run W at a time in lockstep ([`crate::solve::lockstep`], issue 18 part 2): which
//! cases may share a batch (their batch key), and a batch from its cases to their results.
//! A case's numbers are bit for bit its run alone (tests/lockstep.rs, tests/sweep.rs), so
//! the grouping changes only the time. The tangent λ₁ rides a batch; cases with the twin
//! do not batch yet, nor do Duffing cases (one DOF: nothing to share), the dense solver or
//! cases with a wall-clock limit (`simulation.max_wall_time`, `run --case-timeout`).

use std::time::Instant;

use super::integrate::{self, CaseRun, Shared};
use super::result::CaseResult;
use super::{Asked, Ready, finish, run};
use crate::fem::system::MechanismSystem;
use crate::solve::lockstep::{self, Batch};
use crate::solve::newmark::Workspace;
use crate::solve::settings::{NewmarkSettings, Solver};
use crate::study::{ModelKind, ResolvedCase};

/// Cases with equal keys share a structure, a sequence of time units and a step count,
/// so they can run in one batch. `None`: the case runs alone.
pub fn batch_key(case: &ResolvedCase, asked: &Asked) -> Option<String> {
    let sim = &case.params.simulation;
    // A wall-clock limit runs alone: in a batch the case's clock would run for W cases.
    let alone = case.params.model != ModelKind::Mechanism
        || (asked.indicators.lyapunov.enabled && asked.indicators.lyapunov.twin)
        || sim.solver != Solver::Sparse
        || asked.time_limit_of(case).is_some();
    if alone {
        return None;
    }
    let m = &case.params.mechanism;
    Some(format!(
        "{:?} nonlinear={} elements={}+{}",
        NewmarkSettings::from_simulation(sim),
        sim.nonlinear,
        m.cylinder_elements,
        m.piston_elements
    ))
}

/// A worker's workspaces for its batches of W (kept from batch to batch).
#[derive(Default)]
pub struct LaneWorkspaces {
    workspaces: Vec<Option<Workspace>>,
}

/// Runs W cases of one batch key in lockstep into their results (in the order given).
/// When their structures turn out not to match, or a panic interrupts the batch, each
/// case runs alone instead (the same numbers).
pub fn run_batch<const W: usize>(
    cases: [&ResolvedCase; W],
    asked: Asked,
    lanes: &mut LaneWorkspaces,
    shared: &Shared,
) -> Vec<CaseResult> {
    let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        integrate_batch(cases, asked, lanes, shared)
    }));
    match attempt {
        Ok(Some(integrated)) => cases
            .iter()
            .zip(integrated)
            .map(|(case, (ready, run, prepared_s))| {
                // A case's wall time: its own preparation and indicators, and its share
                // of the batch's integration.
                let share = run.stats.wall_time_s;
                let mut result = finish(case, asked, ready.integrated(run), Instant::now());
                result.wall_time_s += prepared_s + share;
                result
            })
            .collect(),
        Ok(None) => {
            lanes.workspaces.resize_with(W, || None);
            let workspaces = lanes.workspaces.iter_mut();
            cases
                .iter()
                .zip(workspaces)
                .map(|(case, ws)| run(case, asked, ws, shared))
                .collect()
        }
        Err(_) => {
            // Each case alone: the same numbers, and a case that panics again is its own
            // failed row.
            lanes.workspaces.clear(); // they may be half-updated
            let mut workspace = None;
            cases
                .iter()
                .map(|case| run(case, asked, &mut workspace, shared))
                .collect()
        }
    }
}

/// The batch's integration: each case made ready and its system built, then W lanes in
/// lockstep. `None` when the cases cannot share a batch after all.
fn integrate_batch<const W: usize>(
    cases: [&ResolvedCase; W],
    asked: Asked,
    lanes: &mut LaneWorkspaces,
    shared: &Shared,
) -> Option<Vec<(Ready, CaseRun, f64)>> {
    let settings = NewmarkSettings::from_simulation(&cases[0].params.simulation);
    let mut prepared_s = [0.0; W];
    let mut ready: [Ready; W] = std::array::from_fn(|l| {
        let started = Instant::now();
        let ready = Ready::of(cases[l], asked, started);
        prepared_s[l] = started.elapsed().as_secs_f64();
        ready
    });
    let mut systems = Vec::with_capacity(W);
    for (case, r) in cases.iter().zip(ready.iter_mut()) {
        let system = integrate::mechanism_system(case, r.setup.take(), shared, &settings).ok()?;
        systems.push(system);
    }
    let mut systems: [MechanismSystem; W] = systems.try_into().ok()?;
    lanes.workspaces.resize_with(W, || None);
    let slots: &mut [Option<Workspace>; W] = (&mut lanes.workspaces[..W]).try_into().ok()?;
    for (ws, system) in slots.iter_mut().zip(&systems) {
        integrate::workspace_for(system, &settings, ws, &shared.symbolic);
    }
    let mut workspaces = slots
        .each_mut()
        .map(|w| w.as_mut().expect("set just above"));
    let mut batch = Batch::<W>::for_workspaces(workspaces.each_ref().map(|w| &**w))?;
    let (mut recorders, mut tangents) = (Vec::with_capacity(W), Vec::with_capacity(W));
    for r in ready.iter_mut() {
        recorders.push(&mut r.recorder);
        tangents.push(r.tangents.as_mut());
    }
    let results = lockstep::integrate_with_tangents(
        &mut batch,
        &settings,
        systems.each_mut(),
        workspaces.each_mut().map(|w| &mut **w),
        recorders.try_into().ok()?,
        tangents.try_into().ok()?,
    );
    let runs = results
        .into_iter()
        .zip(&systems)
        .map(|((outcome, stats), system)| CaseRun::of(outcome, stats, system));
    Some(
        ready
            .into_iter()
            .zip(runs)
            .zip(prepared_s)
            .map(|((r, run), s)| (r, run, s))
            .collect(),
    )
}
