//! Newmark integration with time units (MODEL.md §8, paper §3 Steps 1–8): the matrices are
//! frozen and K* = K_T + a0 M + a1 C is factorised once per unit; each step solves the
//! nonlinear residual by modified Newton on that factorisation from the predictor,
//! switching to full Newton after 8 solves and giving up after 30. Linear systems take
//! one solve per step. The workspace is allocated once and reused; a step allocates nothing.

use std::time::Instant;

pub use super::constants::NewmarkConstants;
use super::factor::LltKind;
use super::matrix::{Pattern, SymMatrix};
use super::rider::{Pending, Rider};
use super::settings::{Initial, NewmarkSettings};
use super::statics::{StaticFailure, StaticProblem, StaticScratch, static_newton};
use super::stats::IntegrationStats;
use super::system::{Dynamic, System};
use super::vector::norm;
pub use super::workspace::{State, Workspace};

/// Sees the integration as it goes (outputs, indicators), with read access to the system
/// (its frozen configuration, e.g. for limb forces).
pub trait Observer<S: ?Sized> {
    /// The initial state at t = 0.
    fn initial(&mut self, _state: &State, _system: &S) {}
    /// The converged state after step `step` (1-based) at time `t`.
    fn step(&mut self, step: u64, t: f64, state: &State, system: &S);
    /// End the integration here (checked after the initial state and each step; the
    /// outcome is `Completed`,
    /// at an earlier time). The sweep's recorder asks it at a limb's first yield when
    /// `simulation.stop_on_yield`.
    fn stop(&self) -> bool {
        false
    }
}

/// An observer that records nothing.
pub struct NoObserver;

impl<S: ?Sized> Observer<S> for NoObserver {
    fn step(&mut self, _: u64, _: f64, _: &State, _: &S) {}
}

/// How an integration ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Completed,
    /// No convergence in 30 solves, or non-finite values: the time and last residual.
    Diverged {
        time: f64,
        residual: f64,
        reason: String,
    },
    /// The case could not start or a factorisation failed.
    Failed {
        message: String,
    },
    /// The static start found the tangent stiffness indefinite: the structure buckles
    /// under its own t = 0 load. The lowest eigenvalue of K_T and its eigenvector (unit
    /// norm), for the case layer to say which part buckles.
    Buckled {
        lowest_eigenvalue: f64,
        mode: Vec<f64>,
    },
}

/// The structure of a system, as a shareable pattern.
pub fn pattern_of(system: &impl System) -> Pattern {
    Pattern::from_entries(system.n_dof(), system.structure())
}

fn count(stats: &mut IntegrationStats, kind: LltKind) {
    match kind {
        LltKind::Llt => {}
        LltKind::Ldlt => stats.ldlt_fallbacks += 1,
        LltKind::Lu => stats.lu_fallbacks += 1,
    }
}

/// Why K* is factorised anew; each reason is counted in [`IntegrationStats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refactorisation {
    /// The first step of a time unit: the matrices are frozen anew.
    TimeUnit,
    /// Modified Newton took [`MODIFIED_SOLVES`] solves: full Newton from here on.
    FullNewton,
}

/// Where in a step the refactorise policy is asked.
#[derive(Debug, Clone, Copy)]
enum Moment {
    /// Before step `step` (from 0) of units of `steps_per_unit` steps.
    StepStart { step: u64, steps_per_unit: u64 },
    /// Before Newton solve `solves` (from 0) of a step.
    Solve { solves: u32 },
}

/// The refactorise policy in one place: a new factorisation at every time-unit start, and
/// one per solve once modified Newton has taken [`MODIFIED_SOLVES`] solves.
fn refactorisation(moment: Moment) -> Option<Refactorisation> {
    match moment {
        Moment::StepStart {
            step,
            steps_per_unit,
        } => (step % steps_per_unit == 0).then_some(Refactorisation::TimeUnit),
        Moment::Solve { solves } => {
            (solves >= MODIFIED_SOLVES).then_some(Refactorisation::FullNewton)
        }
    }
}

/// Counts a refactorisation by its reason.
fn count_refactorisation(stats: &mut IntegrationStats, reason: Refactorisation) {
    match reason {
        Refactorisation::TimeUnit => {
            stats.factorisations_unit += 1;
            stats.time_units += 1;
        }
        Refactorisation::FullNewton => stats.factorisations_newton += 1,
    }
}

/// Newton tolerance on the residual: ‖r‖ ≤ 1e−9 max(‖Q‖, ‖a0 M q‖, 1 N).
const RESIDUAL_TOLERANCE: f64 = 1e-9;
/// Newton tolerance on the update: ‖Δq‖ ≤ 1e−12 max(‖q‖, 1e−9 m).
const UPDATE_TOLERANCE: f64 = 1e-12;
/// Modified-Newton solves before the full-Newton fallback.
const MODIFIED_SOLVES: u32 = 8;
/// Solves after which a step has diverged.
const MAX_SOLVES: u32 = 30;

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

/// Freezes the unit at t and builds M, K_L, C = a_M M + a_K K_L, D = a0 M + a1 C and
/// K* at the current iterate `ws.next.q`.
fn assemble_unit<S: System>(system: &mut S, ws: &mut Workspace, t: f64, k: &NewmarkConstants) {
    system.begin_unit(t);
    ws.mass.clear();
    system.mass(&mut ws.mass);
    ws.linear.clear();
    system.linear_stiffness(&mut ws.linear);
    let (a_m, a_k) = system.rayleigh();
    ws.damping.assign_sum(a_m, &ws.mass, a_k, &ws.linear);
    ws.dynamic.assign_sum(k.a[0], &ws.mass, k.a[1], &ws.damping);
    ws.coefficients = Dynamic::new(k.a[0], k.a[1], (a_m, a_k));
    ws.rayleigh = (a_m, a_k);
    refresh_effective(system, ws);
}

/// K* = K_T(q) + D at the current iterate `ws.next.q` (K_T = K_L when linear), noted in
/// `ws.factored_at`.
fn refresh_effective<S: System>(system: &S, ws: &mut Workspace) {
    ws.factored_at.copy_from_slice(&ws.next.q);
    if system.nonlinear() {
        ws.tangent.clear();
        system.tangent(&ws.next.q, &mut ws.tangent);
        ws.effective.assign_sum(1.0, &ws.tangent, 1.0, &ws.dynamic);
    } else {
        ws.effective.assign_sum(1.0, &ws.linear, 1.0, &ws.dynamic);
    }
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
    let n = system.n_dof();
    let k = NewmarkConstants::new(settings.dt, settings.gamma, settings.beta);
    for s in [&mut ws.state, &mut ws.next] {
        s.q.fill(0.0);
        s.v.fill(0.0);
        s.a.fill(0.0);
    }
    // Initial state (MODEL.md §8).
    assemble_unit(system, ws, 0.0, &k);
    system.load(0.0, &mut ws.load);
    if let Some((q0, v0)) = given {
        ws.state.q.copy_from_slice(q0);
        ws.state.v.copy_from_slice(v0);
    } else if settings.initial == Initial::Static {
        if let Err(outcome) = static_start(system, ws, stats) {
            return outcome;
        }
    }
    // q̈(0) = M⁻¹ (Q(0) − f_int(q0) − C q̇0).
    system.internal_force(&ws.state.q, &mut ws.force);
    ws.damping.mul(&ws.state.v, &mut ws.work);
    for i in 0..n {
        ws.state.a[i] = ws.load[i] - ws.force[i] - ws.work[i];
    }
    match ws.factor.factorise(&ws.mass) {
        Ok(kind) => count(stats, kind),
        Err(e) => {
            return Outcome::Failed {
                message: format!("mass matrix: {e}"),
            };
        }
    }
    stats.factorisations_initial += 1;
    ws.factor.solve(&mut ws.state.a);
    for rider in riders.iter_mut() {
        rider.start(system, ws); // while the factorisation holds M
    }
    observer.initial(&ws.state, system);
    if observer.stop() {
        return Outcome::Completed;
    }

    let nonlinear = system.nonlinear();
    for step in 0..settings.steps {
        let t_next = (step + 1) as f64 * settings.dt;
        let start = Moment::StepStart {
            step,
            steps_per_unit: settings.steps_per_unit,
        };
        if let Some(reason) = refactorisation(start) {
            ws.next.q.copy_from_slice(&ws.state.q);
            assemble_unit(system, ws, step as f64 * settings.dt, &k);
            match ws.factor.factorise(&ws.effective) {
                Ok(kind) => count(stats, kind),
                Err(e) => {
                    return Outcome::Failed {
                        message: format!("time unit at t = {} s: {e}", step as f64 * settings.dt),
                    };
                }
            }
            count_refactorisation(stats, reason);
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
            if !ws.next.q.iter().all(|x| x.is_finite()) {
                return Outcome::Diverged {
                    time: t_next,
                    residual: f64::NAN,
                    reason: "non-finite displacement".into(),
                };
            }
            1
        };
        update_kinematics(ws, &k);
        for rider in riders.iter_mut() {
            rider.step(system, ws, &k, step + 1, t_next);
        }
        stats.steps += 1;
        stats.newton_solves += solves as u64;
        stats.max_solves_per_step = stats.max_solves_per_step.max(solves);
        std::mem::swap(&mut ws.state, &mut ws.next);
        observer.step(step + 1, t_next, &ws.state, system);
        if observer.stop() {
            break;
        }
    }
    Outcome::Completed
}

/// Steps 5–6 of a nonlinear step: Q* = Q + M(a0 q + a2 q̇ + a3 q̈) + C(a1 q + a4 q̇ + a5 q̈),
/// then modified Newton from the predictor q + dt q̇ + ½dt² q̈; returns the solves taken.
fn nonlinear_step<S: System>(
    system: &S,
    ws: &mut Workspace,
    k: &NewmarkConstants,
    h: f64,
    stats: &mut IntegrationStats,
    t: f64,
    mut pending: Option<&mut Pending>,
) -> Result<u32, Outcome> {
    let n = ws.state.q.len();
    let (q, v, acc) = (&ws.state.q, &ws.state.v, &ws.state.a);
    k.step5(q, v, acc, &mut ws.work, &mut ws.work2);
    match pending.as_deref_mut() {
        None => ws.mass.mul_two(
            &ws.work,
            &ws.damping,
            &ws.work2,
            &mut ws.residual,
            &mut ws.force,
        ),
        Some(tangent) => {
            // Lane 0 the step's M u, C w; lane 1 the tangent's.
            // (Every slice cut to n: the copies run without bounds checks.)
            let pairs = &mut ws.pairs;
            let (u, w, pu, pw) = (
                &ws.work[..n],
                &ws.work2[..n],
                &mut pairs.u[..n],
                &mut pairs.w[..n],
            );
            let (tu, tw) = (&tangent.u[..n], &tangent.w[..n]);
            for i in 0..n {
                pu[i] = [u[i], tu[i]];
                pw[i] = [w[i], tw[i]];
            }
            ws.mass.mul_two_paired(
                &pairs.u,
                &ws.damping,
                &pairs.w,
                &mut pairs.m_u,
                &mut pairs.c_w,
            );
            let (m_u, c_w) = (&pairs.m_u[..n], &pairs.c_w[..n]);
            let (inertia, damping) = (&mut ws.residual[..n], &mut ws.force[..n]);
            for i in 0..n {
                inertia[i] = m_u[i][0];
                damping[i] = c_w[i][0];
            }
            tangent.set_right_hand_side(
                pairs.m_u.iter().map(|p| p[1]),
                pairs.c_w.iter().map(|p| p[1]),
            );
        }
    }
    // (Slices of length n: the loops below run without bounds checks, vectorised.)
    let (load, inertia, damping) = (&ws.load[..n], &ws.residual[..n], &ws.force[..n]);
    let effective_load = &mut ws.effective_load[..n];
    for i in 0..n {
        effective_load[i] = load[i] + inertia[i] + damping[i];
    }
    // The floor of the residual test: ‖Q‖, ‖a0 M q‖ (taken as the inertia part of
    // Q*, M(a0 q + a2 q̇ + a3 q̈), which is a0 M q to O(dt)) and 1 N.
    let floor = norm(load).max(norm(inertia)).max(1.0);
    let (q, v, acc, predictor) = (&q[..n], &v[..n], &acc[..n], &mut ws.next.q[..n]);
    for i in 0..n {
        predictor[i] = q[i] + h * v[i] + 0.5 * h * h * acc[i];
    }
    newton(system, ws, floor, stats, t, pending)
}

/// Steps 5–6 of a linear step, K* q' = Q*, with one product instead of Q*'s two: with
/// C = a_M M + a_K K_L and K* = d_m M + (1 + d_k) K_L (K_T = K_L),
/// Q* = Q + M u + C w = Q + M (u + (a_M − s d_m) w) + s K* w for s = a_K / (1 + d_k), so
/// q' = K*⁻¹ (Q + M u') + s w — the same equation, the K* w term solved exactly.
/// (u = a0 q + a2 q̇ + a3 q̈, w = a1 q + a4 q̇ + a5 q̈.)
fn linear_step(ws: &mut Workspace, k: &NewmarkConstants, pending: Option<&mut Pending>) {
    let (a_m, a_k) = ws.rayleigh;
    let d = ws.coefficients;
    let s = a_k / (1.0 + d.d_k);
    let c = a_m - s * d.d_m;
    let (q, v, acc) = (&ws.state.q, &ws.state.v, &ws.state.a);
    k.step5(q, v, acc, &mut ws.work, &mut ws.work2);
    for (u, w) in ws.work.iter_mut().zip(&ws.work2) {
        *u += c * w;
    }
    ws.mass.mul(&ws.work, &mut ws.residual);
    for ((x, l), m) in ws.next.q.iter_mut().zip(&ws.load).zip(&ws.residual) {
        *x = l + m;
    }
    match pending {
        Some(tangent) => {
            // The tangent's right-hand side by its own product (this step has only M·).
            ws.mass.mul_two(
                tangent.u,
                &ws.damping,
                tangent.w,
                &mut ws.work,
                &mut ws.force,
            );
            tangent.set_right_hand_side(ws.work.iter().copied(), ws.force.iter().copied());
            ws.factor.solve_two(&mut ws.next.q, tangent.x);
            tangent.solved();
        }
        None => ws.factor.solve(&mut ws.next.q),
    }
    for (x, w) in ws.next.q.iter_mut().zip(&ws.work2) {
        *x += s * w;
    }
}

/// Step 7 on the converged step: q̇', q̈' of `ws.next` from `ws.state` and q'.
fn update_kinematics(ws: &mut Workspace, k: &NewmarkConstants) {
    let n = ws.state.q.len();
    let (q, v, a) = (&ws.state.q[..n], &ws.state.v[..n], &ws.state.a[..n]);
    let (q1, v1, a1) = (&ws.next.q[..n], &mut ws.next.v[..n], &mut ws.next.a[..n]);
    for i in 0..n {
        (v1[i], a1[i]) = k.step7(q[i], v[i], a[i], q1[i]);
    }
}

/// Modified Newton from the predictor in `ws.next.q` on the residual
/// r(q') = Q − M q̈' − C q̇' − f_int(q'), evaluated in the equal Step-5/6 form
/// r = Q* − D q' − f_int(q') (one product per iteration). The floor of the residual test
/// is `floor` = max(‖Q‖, ‖a0 M q‖, 1 N), computed once per step. The tangent's `pending`
/// right-hand side, if any, is solved together with the first Newton solve.
fn newton<S: System>(
    system: &S,
    ws: &mut Workspace,
    floor: f64,
    stats: &mut IntegrationStats,
    t: f64,
    mut pending: Option<&mut Pending>,
) -> Result<u32, Outcome> {
    let mut solves = 0u32;
    loop {
        let d = ws.coefficients;
        system.restoring_force(&ws.next.q, &ws.dynamic, d, &mut ws.force, &mut ws.work);
        for ((r, e), f) in ws
            .residual
            .iter_mut()
            .zip(&ws.effective_load)
            .zip(&ws.force)
        {
            *r = e - f;
        }
        let r = norm(&ws.residual);
        if !r.is_finite() {
            return Err(Outcome::Diverged {
                time: t,
                residual: r,
                reason: "non-finite residual".into(),
            });
        }
        if r <= RESIDUAL_TOLERANCE * floor {
            return Ok(solves);
        }
        if solves >= MAX_SOLVES {
            return Err(Outcome::Diverged {
                time: t,
                residual: r,
                reason: format!("Newton did not converge in {MAX_SOLVES} solves"),
            });
        }
        if let Some(reason) = refactorisation(Moment::Solve { solves }) {
            if solves == MODIFIED_SOLVES {
                stats.full_newton_steps += 1;
            }
            refresh_effective(system, ws);
            match ws.factor.factorise(&ws.effective) {
                Ok(kind) => count(stats, kind),
                Err(e) => {
                    return Err(Outcome::Failed {
                        message: format!("full Newton at t = {t} s: {e}"),
                    });
                }
            }
            count_refactorisation(stats, reason);
        }
        match pending.take() {
            Some(tangent) => {
                ws.factor.solve_two(&mut ws.residual, tangent.x);
                tangent.solved();
            }
            None => ws.factor.solve(&mut ws.residual),
        }
        solves += 1;
        for (x, d) in ws.next.q.iter_mut().zip(&ws.residual) {
            *x += d;
        }
        if norm(&ws.residual) <= UPDATE_TOLERANCE * norm(&ws.next.q).max(1e-9) {
            return Ok(solves);
        }
    }
}

/// The lowest eigenpair of an indefinite tangent stiffness (dense: once per case).
fn buckled(tangent: &SymMatrix) -> Outcome {
    match tangent.to_dense().self_adjoint_eigen(faer::Side::Lower) {
        Ok(eigen) => Outcome::Buckled {
            lowest_eigenvalue: eigen.S().column_vector()[0],
            mode: eigen.U().col(0).iter().copied().collect(),
        },
        Err(e) => Outcome::Failed {
            message: format!(
                "static start: the tangent stiffness is not positive definite and its eigenvalues could not be computed: {e:?}"
            ),
        },
    }
}

/// q solving f_int(q) = Q(0) by the static Newton on K_T from q = 0 (into `ws.state.q`).
fn static_start<S: System>(
    system: &S,
    ws: &mut Workspace,
    stats: &mut IntegrationStats,
) -> Result<(), Outcome> {
    let scratch = StaticScratch {
        force: &mut ws.force,
        residual: &mut ws.residual,
        tangent: &mut ws.tangent,
        factor: &mut ws.factor,
    };
    let problem = OfSystem(system);
    let found = static_newton(
        &problem,
        &ws.load,
        &mut ws.state.q,
        scratch,
        &mut stats.factorisations_initial,
    );
    match found {
        Ok(()) => Ok(()),
        Err(StaticFailure::Indefinite) => Err(buckled(&ws.tangent)),
        Err(e) => Err(Outcome::Failed {
            message: format!("static start: {e}"),
        }),
    }
}

/// A system as a static problem.
struct OfSystem<'a, S>(&'a S);

impl<S: System> StaticProblem for OfSystem<'_, S> {
    fn internal_force(&self, q: &[f64], out: &mut [f64]) {
        self.0.internal_force(q, out);
    }

    fn tangent(&self, q: &[f64], sink: &mut SymMatrix) {
        self.0.tangent(q, sink);
    }
}
