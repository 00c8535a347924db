//! Newmark integration with time units (MODEL.md §8, paper §3 Steps 1–8): the matrices are
//! frozen and K* = K_T + a0 M + a1 C is factorised once per unit; each step solves the
//! nonlinear residual by modified Newton on that factorisation from the predictor,
//! switching to full Newton after 8 solves and giving up after 30. Linear systems take
//! one solve per step. The workspace is allocated once and reused; a step allocates nothing.

use std::time::Instant;

pub use super::constants::NewmarkConstants;
use super::factor::LltError;
use super::matrix::Pattern;
pub use super::outcome::{NoObserver, Observer, Outcome};
use super::refactorise::{Moment, Refactorisation, refactorisation};
use super::rider::Rider;
use super::settings::{Initial, NewmarkSettings};
use super::statics::static_start;
use super::stats::IntegrationStats;
use super::step::{assemble_unit, linear_step, nonlinear_step, update_kinematics};
use super::system::System;
pub use super::workspace::{State, Workspace};

/// The structure of a system, as a shareable pattern.
pub fn pattern_of(system: &impl System) -> Pattern {
    Pattern::from_entries(system.n_dof(), system.structure())
}

/// Integrates `system` from t = 0 over `settings.steps` steps.
pub fn integrate<S: System, O: Observer<S>>(
    system: &mut S,
    settings: &NewmarkSettings,
    ws: &mut Workspace,
    observer: &mut O,
) -> (Outcome, IntegrationStats) {
    integrate_with_riders(system, settings, ws, observer, None, &mut [])
}

/// Runs an integration, recording its wall time in its statistics.
fn timed(run: impl FnOnce(&mut IntegrationStats) -> Outcome) -> (Outcome, IntegrationStats) {
    let started = Instant::now();
    let mut stats = IntegrationStats::default();
    let outcome = run(&mut stats);
    stats.wall_time_s = started.elapsed().as_secs_f64();
    (outcome, stats)
}

/// Integrates `system` and propagates `tangents` through the linearised step (MODEL.md §9).
pub fn integrate_with_tangents<S: System, O: Observer<S>>(
    system: &mut S,
    settings: &NewmarkSettings,
    ws: &mut Workspace,
    observer: &mut O,
    given: Option<(&[f64], &[f64])>,
    tangents: &mut super::tangent::Tangents,
) -> (Outcome, IntegrationStats) {
    integrate_with_riders(system, settings, ws, observer, given, &mut [tangents])
}

/// Integrates `system` with what rides along it, from `given` (q, q̇) or the settings'
/// initial state.
pub fn integrate_with_riders<S: System, O: Observer<S>>(
    system: &mut S,
    settings: &NewmarkSettings,
    ws: &mut Workspace,
    observer: &mut O,
    given: Option<(&[f64], &[f64])>,
    riders: &mut [&mut dyn Rider<S>],
) -> (Outcome, IntegrationStats) {
    timed(|stats| run(system, settings, ws, observer, stats, given, riders))
}

/// Integrates `system` from the given (q, q̇) at t = 0 instead of `settings.initial`
/// (q̈(0) follows from the equation of motion): free vibration.
pub fn integrate_from<S: System, O: Observer<S>>(
    system: &mut S,
    settings: &NewmarkSettings,
    ws: &mut Workspace,
    observer: &mut O,
    q0: &[f64],
    v0: &[f64],
) -> (Outcome, IntegrationStats) {
    let given = Some((q0, v0));
    integrate_with_riders(system, settings, ws, observer, given, &mut [])
}

fn run<S: System, O: Observer<S>>(
    system: &mut S,
    settings: &NewmarkSettings,
    ws: &mut Workspace,
    observer: &mut O,
    stats: &mut IntegrationStats,
    given: Option<(&[f64], &[f64])>,
    riders: &mut [&mut dyn Rider<S>],
) -> Outcome {
    let k = NewmarkConstants::new(settings.dt, settings.gamma, settings.beta);
    match start(system, settings, ws, observer, stats, given, riders, &k) {
        Err(outcome) => return outcome,
        Ok(true) => return Outcome::Completed,
        Ok(false) => {}
    }
    let nonlinear = system.nonlinear();
    for step in 0..settings.steps {
        let t_next = (step + 1) as f64 * settings.dt;
        if let Some(reason) = unit_due(settings, step) {
            assemble_unit_from_state(system, ws, &k, step as f64 * settings.dt);
            match ws.factor.factorise(&ws.effective) {
                Ok(kind) => stats.count_fallback(kind),
                Err(e) => return unit_failed(step, settings, e),
            }
            stats.count_refactorisation(reason);
        }
        system.load(t_next, &mut ws.load);
        // One rider's right-hand side (the first tangent vector's) rides on the step's Q*
        // product and its first solve on the step's first solve (two columns each).
        let mut pending = riders.iter_mut().find_map(|r| r.prepare(&k));
        let solves = if nonlinear {
            match nonlinear_step(system, ws, &k, settings.dt, stats, t_next, pending.as_mut()) {
                Ok(solves) => solves,
                Err(outcome) => return outcome,
            }
        } else {
            linear_step(ws, &k, pending.as_mut());
            if let Err(outcome) = linear_finite(ws, t_next) {
                return outcome;
            }
            1
        };
        if end_step(
            system, ws, &k, riders, stats, solves, step, t_next, observer,
        ) {
            break;
        }
    }
    Outcome::Completed
}

/// The initial state (MODEL.md §8) into `ws.state`: the settings' start or `given`,
/// q̈(0) = M⁻¹ (Q(0) − f_int(q0) − C q̇0); the riders started and the observer told.
/// `Ok(true)` when the observer stops the integration here.
#[allow(clippy::too_many_arguments)]
pub(super) fn start<S: System, O: Observer<S>>(
    system: &mut S,
    settings: &NewmarkSettings,
    ws: &mut Workspace,
    observer: &mut O,
    stats: &mut IntegrationStats,
    given: Option<(&[f64], &[f64])>,
    riders: &mut [&mut dyn Rider<S>],
    k: &NewmarkConstants,
) -> Result<bool, Outcome> {
    let n = system.n_dof();
    for s in [&mut ws.state, &mut ws.next] {
        s.q.fill(0.0);
        s.v.fill(0.0);
        s.a.fill(0.0);
    }
    assemble_unit(system, ws, 0.0, k);
    system.load(0.0, &mut ws.load);
    if let Some((q0, v0)) = given {
        ws.state.q.copy_from_slice(q0);
        ws.state.v.copy_from_slice(v0);
    } else if settings.initial == Initial::Static {
        static_start(system, ws, stats)?;
    }
    system.internal_force(&ws.state.q, &mut ws.force);
    ws.damping.mul(&ws.state.v, &mut ws.work);
    for i in 0..n {
        ws.state.a[i] = ws.load[i] - ws.force[i] - ws.work[i];
    }
    match ws.factor.factorise(&ws.mass) {
        Ok(kind) => stats.count_fallback(kind),
        Err(e) => {
            return Err(Outcome::Failed {
                message: format!("mass matrix: {e}"),
            });
        }
    }
    stats.factorisations_initial += 1;
    ws.factor.solve(&mut ws.state.a);
    for rider in riders.iter_mut() {
        rider.start(system, ws); // while the factorisation holds M
    }
    observer.initial(&ws.state, system);
    Ok(observer.stop())
}

/// Whether step `step` (from 0) starts a time unit, and so refactorises K*.
pub(super) fn unit_due(settings: &NewmarkSettings, step: u64) -> Option<Refactorisation> {
    refactorisation(Moment::StepStart {
        step,
        steps_per_unit: settings.steps_per_unit,
    })
}

/// A time unit's matrices frozen at `t`, K* at the current state.
pub(super) fn assemble_unit_from_state<S: System>(
    system: &mut S,
    ws: &mut Workspace,
    k: &NewmarkConstants,
    t: f64,
) {
    ws.next.q.copy_from_slice(&ws.state.q);
    assemble_unit(system, ws, t, k);
}

/// The outcome of a time unit whose K* could not be factorised.
pub(super) fn unit_failed(step: u64, settings: &NewmarkSettings, e: LltError) -> Outcome {
    Outcome::Failed {
        message: format!("time unit at t = {} s: {e}", step as f64 * settings.dt),
    }
}

/// A linear step's displacement is finite, else its divergence.
pub(super) fn linear_finite(ws: &Workspace, t: f64) -> Result<(), Outcome> {
    if ws.next.q.iter().all(|x| x.is_finite()) {
        return Ok(());
    }
    Err(Outcome::Diverged {
        time: t,
        residual: f64::NAN,
        reason: "non-finite displacement".into(),
    })
}

/// Step 7 and the books of a converged step (`ws.next`): the riders stepped, the counts,
/// the state advanced and the observer told; whether the observer stops here.
#[allow(clippy::too_many_arguments)]
pub(super) fn end_step<S: System, O: Observer<S>>(
    system: &S,
    ws: &mut Workspace,
    k: &NewmarkConstants,
    riders: &mut [&mut dyn Rider<S>],
    stats: &mut IntegrationStats,
    solves: u32,
    step: u64,
    t_next: f64,
    observer: &mut O,
) -> bool {
    update_kinematics(ws, k);
    for rider in riders.iter_mut() {
        rider.step(system, ws, k, step + 1, t_next);
    }
    stats.steps += 1;
    stats.newton_solves += solves as u64;
    stats.max_solves_per_step = stats.max_solves_per_step.max(solves);
    std::mem::swap(&mut ws.state, &mut ws.next);
    observer.step(step + 1, t_next, &ws.state, system);
    observer.stop()
}
