//! One Newmark step (MODEL.md §8, paper Steps 5–7) and the matrices of its time unit:
//! the unit's M, K_L, C, D and K*, the right-hand side Q*, modified Newton on the unit's
//! factorisation (full Newton by the refactorise policy), the linear step's single
//! product, and the kinematic update.

use super::constants::NewmarkConstants;
use super::outcome::Outcome;
use super::refactorise::{MODIFIED_SOLVES, Moment, refactorisation};
use super::rider::Pending;
use super::stats::IntegrationStats;
use super::system::System;
use super::vector::norm;
use super::workspace::Workspace;

/// Newton tolerance on the residual: ‖r‖ ≤ 1e−9 max(‖Q‖, ‖a0 M q‖, 1 N).
const RESIDUAL_TOLERANCE: f64 = 1e-9;
/// Newton tolerance on the update: ‖Δq‖ ≤ 1e−12 max(‖q‖, 1e−9 m).
const UPDATE_TOLERANCE: f64 = 1e-12;
/// Solves after which a step has diverged.
const MAX_SOLVES: u32 = 30;

/// Freezes the unit at t and builds M, K_L, C = a_M M + a_K K_L, D = a0 M + a1 C and
/// K* at the current iterate `ws.next.q`.
pub(super) fn assemble_unit<S: System>(
    system: &mut S,
    ws: &mut Workspace,
    t: f64,
    k: &NewmarkConstants,
) {
    system.set_dynamic(k.dynamic(system.rayleigh()));
    system.begin_unit(t);
    assemble_unit_matrices(system, ws, k);
}

/// The matrices of a unit already frozen: M, K_L, C, D and K* at `ws.next.q`.
pub(super) fn assemble_unit_matrices<S: System>(
    system: &S,
    ws: &mut Workspace,
    k: &NewmarkConstants,
) {
    ws.mass.clear();
    system.mass(&mut ws.mass);
    ws.linear.clear();
    system.linear_stiffness(&mut ws.linear);
    let (a_m, a_k) = system.rayleigh();
    ws.damping.assign_sum(a_m, &ws.mass, a_k, &ws.linear);
    ws.dynamic.assign_sum(k.a[0], &ws.mass, k.a[1], &ws.damping);
    ws.coefficients = k.dynamic((a_m, a_k));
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

/// Steps 5–6 of a nonlinear step: Q* = Q + M(a0 q + a2 q̇ + a3 q̈) + C(a1 q + a4 q̇ + a5 q̈),
/// then modified Newton from the predictor q + dt q̇ + ½dt² q̈; returns the solves taken.
pub(super) fn nonlinear_step<S: System>(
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
    let floor = effective_load_and_predictor(ws, h);
    newton(system, ws, floor, stats, t, pending)
}

/// Step 6 after Step 5's products M u, C w (in `ws.residual`, `ws.force`): Q* into
/// `ws.effective_load` and the predictor q + h q̇ + ½h² q̈ into `ws.next.q`; returns the
/// floor of the residual test, max(‖Q‖, ‖a0 M q‖, 1 N).
pub(super) fn effective_load_and_predictor(ws: &mut Workspace, h: f64) -> f64 {
    let n = ws.state.q.len();
    // (Slices of length n: the loops below run without bounds checks, vectorised.)
    let (load, inertia, damping) = (&ws.load[..n], &ws.residual[..n], &ws.force[..n]);
    let effective_load = &mut ws.effective_load[..n];
    for i in 0..n {
        effective_load[i] = load[i] + inertia[i] + damping[i];
    }
    // The floor of the residual test: ‖Q‖, ‖a0 M q‖ (taken as the inertia part of
    // Q*, M(a0 q + a2 q̇ + a3 q̈), which is a0 M q to O(dt)) and 1 N.
    let floor = norm(load).max(norm(inertia)).max(1.0);
    let (q, v, acc) = (&ws.state.q[..n], &ws.state.v[..n], &ws.state.a[..n]);
    let predictor = &mut ws.next.q[..n];
    for i in 0..n {
        predictor[i] = q[i] + h * v[i] + 0.5 * h * h * acc[i];
    }
    floor
}

/// Steps 5–6 of a linear step, K* q' = Q*, with one product instead of Q*'s two: with
/// C = a_M M + a_K K_L and K* = d_m M + (1 + d_k) K_L (K_T = K_L),
/// Q* = Q + M u + C w = Q + M (u + (a_M − s d_m) w) + s K* w for s = a_K / (1 + d_k), so
/// q' = K*⁻¹ (Q + M u') + s w — the same equation, the K* w term solved exactly.
/// (u = a0 q + a2 q̇ + a3 q̈, w = a1 q + a4 q̇ + a5 q̈.)
pub(super) fn linear_step(ws: &mut Workspace, k: &NewmarkConstants, pending: Option<&mut Pending>) {
    let s = linear_right_hand_side(ws, k);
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
    linear_finish(ws, s);
}

/// The linear step's right-hand side Q + M u' into `ws.next.q` (w in `ws.work2`);
/// returns s = a_K / (1 + d_k).
pub(super) fn linear_right_hand_side(ws: &mut Workspace, k: &NewmarkConstants) -> f64 {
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
    s
}

/// After the linear step's solve: q' += s w.
pub(super) fn linear_finish(ws: &mut Workspace, s: f64) {
    for (x, w) in ws.next.q.iter_mut().zip(&ws.work2) {
        *x += s * w;
    }
}

/// Step 7 on the converged step: q̇', q̈' of `ws.next` from `ws.state` and q'.
pub(super) fn update_kinematics(ws: &mut Workspace, k: &NewmarkConstants) {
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
/// right-hand side, if any, is solved together with the first Newton solve (and again
/// after the step, when full Newton refactorised K* since).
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
        if newton_residual(system, ws, floor, solves, t)? {
            return Ok(solves);
        }
        if newton_refactorisation(system, ws, solves, stats, t)? {
            // The tangent's first solve was on the factorisation replaced here.
            if let Some(tangent) = pending.as_deref_mut() {
                tangent.unsolve();
            }
        }
        match pending.as_deref_mut() {
            Some(tangent) if solves == 0 => {
                ws.factor.solve_two(&mut ws.residual, tangent.x);
                tangent.solved();
            }
            _ => ws.factor.solve(&mut ws.residual),
        }
        solves += 1;
        if newton_update(ws) {
            return Ok(solves);
        }
    }
}

/// A Newton iterate's residual test: r = Q* − D q' − f_int(q') at `ws.next.q` into
/// `ws.residual`; `Ok(true)` when ‖r‖ ≤ 1e−9 `floor` (converged), `Ok(false)` when a
/// solve is to be taken, the divergence when r is not finite or `solves` reached the limit.
pub(super) fn newton_residual<S: System>(
    system: &S,
    ws: &mut Workspace,
    floor: f64,
    solves: u32,
    t: f64,
) -> Result<bool, Outcome> {
    let d = ws.coefficients;
    system.restoring_force(&ws.next.q, &ws.dynamic, d, &mut ws.force, &mut ws.work);
    residual_test(ws, floor, solves, t)
}

/// [`newton_residual`] with the restoring force already in `ws.force`.
pub(super) fn residual_test(
    ws: &mut Workspace,
    floor: f64,
    solves: u32,
    t: f64,
) -> Result<bool, Outcome> {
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
        return Ok(true);
    }
    if solves >= MAX_SOLVES {
        return Err(Outcome::Diverged {
            time: t,
            residual: r,
            reason: format!("Newton did not converge in {MAX_SOLVES} solves"),
        });
    }
    Ok(false)
}

/// Before Newton solve `solves` (from 0): K* = K_T(q') + D assembled and factorised anew
/// at the iterate when the refactorise policy asks (full Newton); returns whether it did.
pub(super) fn newton_refactorisation<S: System>(
    system: &S,
    ws: &mut Workspace,
    solves: u32,
    stats: &mut IntegrationStats,
    t: f64,
) -> Result<bool, Outcome> {
    let Some(reason) = refactorisation(Moment::Solve { solves }) else {
        return Ok(false);
    };
    if solves == MODIFIED_SOLVES {
        stats.full_newton_steps += 1;
    }
    refresh_effective(system, ws);
    match ws.factor.factorise(&ws.effective) {
        Ok(kind) => stats.count_fallback(kind),
        Err(e) => {
            return Err(Outcome::Failed {
                message: format!("full Newton at t = {t} s: {e}"),
            });
        }
    }
    stats.count_refactorisation(reason);
    Ok(true)
}

/// After the solve of `ws.residual` (Δq): q' += Δq; whether the update test
/// ‖Δq‖ ≤ 1e−12 max(‖q'‖, 1e−9 m) passed (converged).
pub(super) fn newton_update(ws: &mut Workspace) -> bool {
    for (x, d) in ws.next.q.iter_mut().zip(&ws.residual) {
        *x += d;
    }
    norm(&ws.residual) <= UPDATE_TOLERANCE * norm(&ws.next.q).max(1e-9)
}
