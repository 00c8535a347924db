//! The twin-trajectory estimate of λ₁ (MODEL.md §9, the cross-check of the tangent
//! method): two copies of the full nonlinear case stepped in lockstep with the nominal
//! integration on its time unit's factorisation — a reference copy and one perturbed by
//! `d0` times the state's energy norm — whose separation is measured every `renorm_steps`
//! steps in the unit's energy norm, scaled back to d0 and re-based on the nominal state (so
//! the twin measures growth along the same trajectory as the tangent vectors). Like the
//! tangent vectors it starts at the first renormalisation (once the state is not at rest),
//! aligns during the transient, and counts from the end of the transient, where d0 is
//! re-taken relative to the state's norm. Both copies solve their Newton iterations far
//! below d0 (the nominal run's own tolerance, 1e−9 of the load, would be noise at
//! d0 = 1e−8), so the separation is that of two exact trajectories of the same Newmark map.

use super::constants::NewmarkConstants;
use super::rider::Rider;
use super::system::System;
use super::vector::norm;
use super::workspace::{State, Workspace};
use crate::rng::SplitMix64;

/// Twin settings.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinSettings {
    pub renorm_steps: u64,
    /// Time before the twin starts, s.
    pub transient: f64,
    /// The separation relative to the state's energy norm at the start.
    pub d0: f64,
    pub seed: u64,
}

/// Updates smaller than this fraction of d0 (relative to ‖q‖) end a copy's Newton
/// iterations: 1e−14 relative at d0 = 1e−8, a few ulps.
const NEWTON_FRACTION_OF_D0: f64 = 1e-6;
const MAX_SOLVES: u32 = 30;

/// The two copies, their separation's accumulated growth and the running estimate.
#[derive(Debug, Clone)]
pub struct Twin {
    settings: TwinSettings,
    started: bool,
    /// Past the transient: the logarithms count (the window starts at the first
    /// renormalisation after it, as the tangent vectors' does).
    counting: bool,
    /// Why the twin stopped (a copy's Newton iterations did not converge).
    pub failed: Option<String>,
    reference: State,
    perturbed: State,
    /// The separation every renormalisation restores, in the energy norm.
    d0_abs: f64,
    effective_load: Vec<f64>,
    next: Vec<f64>,
    residual: Vec<f64>,
    work: Vec<f64>,
    work2: Vec<f64>,
    inertia: Vec<f64>,
    damping: Vec<f64>,
    log_sum: f64,
    counted_time: f64,
    /// (t, running λ₁) at each counted renormalisation.
    pub running: Vec<(f64, f64)>,
    /// The most Newton solves one copy's step needed.
    pub max_solves: u32,
}

/// Why a copy's step failed (the twin then reports no estimate, with this reason).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
enum CopyFailure {
    #[error("non-finite update")]
    NonFinite,
    #[error("Newton update {update:e} after {MAX_SOLVES} solves")]
    NotConverged { update: f64 },
}

impl Twin {
    pub fn new(n: usize, settings: TwinSettings) -> Self {
        let zeros = vec![0.0; n];
        Twin {
            settings,
            started: false,
            counting: false,
            failed: None,
            reference: State::zeros(n),
            perturbed: State::zeros(n),
            d0_abs: 0.0,
            effective_load: zeros.clone(),
            next: zeros.clone(),
            residual: zeros.clone(),
            work: zeros.clone(),
            work2: zeros.clone(),
            inertia: zeros.clone(),
            damping: zeros,
            log_sum: 0.0,
            counted_time: 0.0,
            running: Vec::new(),
            max_solves: 0,
        }
    }

    /// λ₁ in 1/s over the counted window, if any (none if the twin failed).
    pub fn estimate(&self) -> Option<f64> {
        (self.failed.is_none() && self.counted_time > 0.0).then(|| self.log_sum / self.counted_time)
    }

    pub fn window(&self) -> f64 {
        self.counted_time
    }

    /// The energy norm of `a − b` (its q and q̇ parts) in the current unit.
    fn separation<S: System>(&mut self, system: &S, ws: &Workspace) -> f64 {
        let n = self.work.len();
        for i in 0..n {
            self.inertia[i] = self.perturbed.q[i] - self.reference.q[i];
            self.damping[i] = self.perturbed.v[i] - self.reference.v[i];
        }
        let (dq, dv) = (&self.inertia, &self.damping);
        system
            .lyapunov_inner((dq, dv), (dq, dv), &ws.linear, &ws.mass, &mut self.work)
            .sqrt()
    }

    /// Starts both copies at the nominal state in `ws.next`; the perturbed one displaced
    /// along a seeded random direction (q and q̇) by d0 times the state's energy norm.
    fn start<S: System>(&mut self, system: &S, ws: &Workspace) -> bool {
        let n = self.work.len();
        self.reference.q.copy_from_slice(&ws.next.q);
        self.reference.v.copy_from_slice(&ws.next.v);
        self.reference.a.copy_from_slice(&ws.next.a);
        let state_norm = self.state_norm(system, ws);
        if state_norm.is_nan() || state_norm <= 0.0 {
            return false; // still at rest: nothing to be relative to
        }
        let mut rng = SplitMix64::new(self.settings.seed ^ 0x7457_494e); // "tWIN"
        let dq: Vec<f64> = (0..n).map(|_| 2.0 * rng.next_f64() - 1.0).collect();
        let dv: Vec<f64> = (0..n).map(|_| 2.0 * rng.next_f64() - 1.0).collect();
        let size = system
            .lyapunov_inner((&dq, &dv), (&dq, &dv), &ws.linear, &ws.mass, &mut self.work)
            .sqrt();
        self.d0_abs = self.settings.d0 * state_norm;
        let scale = self.d0_abs / size;
        self.perturbed = self.reference.clone();
        for i in 0..n {
            self.perturbed.q[i] += scale * dq[i];
            self.perturbed.v[i] += scale * dv[i];
        }
        self.started = true;
        true
    }

    /// The energy norm of the nominal state in `ws.next`.
    fn state_norm<S: System>(&mut self, system: &S, ws: &Workspace) -> f64 {
        let s = &ws.next;
        system
            .lyapunov_inner(
                (&s.q, &s.v),
                (&s.q, &s.v),
                &ws.linear,
                &ws.mass,
                &mut self.work,
            )
            .sqrt()
    }

    /// After the nominal step `step` converged to `ws.next` at time t (load Q(t) in
    /// `ws.load`, the unit's factorisation in `ws.factor`).
    fn step_copy<S: System>(
        &mut self,
        system: &S,
        ws: &mut Workspace,
        k: &NewmarkConstants,
        step: u64,
        t: f64,
    ) {
        if self.failed.is_some() {
            return;
        }
        let renormalise = step % self.settings.renorm_steps == 0;
        if !self.started {
            if renormalise {
                self.start(system, ws);
            }
            return;
        }
        for which in [false, true] {
            if let Err(why) = self.advance(system, ws, k, which) {
                self.failed = Some(format!("twin at t = {t} s: {why}"));
                return;
            }
        }
        if renormalise {
            let d = self.separation(system, ws);
            if !(d.is_finite() && d > 0.0) {
                self.failed = Some(format!("twin at t = {t} s: separation {d}"));
                return;
            }
            if self.counting {
                self.log_sum += (d / self.d0_abs).ln();
                self.counted_time += self.settings.renorm_steps as f64 * (t / step as f64);
                self.running.push((t, self.log_sum / self.counted_time));
            } else if t >= self.settings.transient {
                // The window starts here, with d0 relative to the state's norm now
                // (MODEL.md §9); the transient aligned the separation.
                self.counting = true;
                let norm = self.state_norm(system, ws);
                if norm > 0.0 {
                    self.d0_abs = self.settings.d0 * norm;
                }
            }
            // Re-base both copies on the nominal state: the reference copy would otherwise
            // drift away from the nominal trajectory (its Newton errors differ; in a chaotic
            // case round-off grows), and the twin would sample another finite-time exponent
            // than the tangent vectors riding the nominal run.
            let scale = self.d0_abs / d;
            let (p, r, nominal) = (&mut self.perturbed, &mut self.reference, &ws.next);
            for i in 0..p.q.len() {
                p.q[i] = nominal.q[i] + scale * (p.q[i] - r.q[i]);
                p.v[i] = nominal.v[i] + scale * (p.v[i] - r.v[i]);
                p.a[i] = nominal.a[i] + scale * (p.a[i] - r.a[i]);
            }
            r.q.copy_from_slice(&nominal.q);
            r.v.copy_from_slice(&nominal.v);
            r.a.copy_from_slice(&nominal.a);
        }
    }

    /// One Newmark step of one copy (the perturbed one if `perturbed`), modified Newton on
    /// the unit's factorisation from the nominal step's increment as predictor.
    fn advance<S: System>(
        &mut self,
        system: &S,
        ws: &mut Workspace,
        k: &NewmarkConstants,
        perturbed: bool,
    ) -> Result<(), CopyFailure> {
        let n = self.work.len();
        let copy = if perturbed {
            &mut self.perturbed
        } else {
            &mut self.reference
        };
        k.step5(&copy.q, &copy.v, &copy.a, &mut self.work, &mut self.work2);
        ws.mass.mul_two(
            &self.work,
            &ws.damping,
            &self.work2,
            &mut self.inertia,
            &mut self.damping,
        );
        for i in 0..n {
            self.effective_load[i] = ws.load[i] + self.inertia[i] + self.damping[i];
        }
        // q' = q + (the nominal step's increment).
        let next = &mut self.next;
        for (i, x) in next.iter_mut().enumerate() {
            *x = copy.q[i] + ws.next.q[i] - ws.state.q[i];
        }
        let mut solves = 0;
        let mut previous = f64::INFINITY;
        loop {
            system.restoring_force(
                next,
                &ws.dynamic,
                ws.coefficients,
                &mut self.work,
                &mut self.work2,
            );
            for i in 0..n {
                self.residual[i] = self.effective_load[i] - self.work[i];
            }
            ws.factor.solve(&mut self.residual);
            solves += 1;
            for (x, dx) in next.iter_mut().zip(&self.residual) {
                *x += dx;
            }
            let update = norm(&self.residual);
            if !update.is_finite() {
                return Err(CopyFailure::NonFinite);
            }
            let size = norm(next);
            // Converged far below d0, or stalled at round-off (no longer decreasing).
            if update <= NEWTON_FRACTION_OF_D0 * self.settings.d0 * size
                || update == 0.0
                || (update >= previous && update <= 1e-12 * size)
            {
                break;
            }
            previous = update;
            if solves >= MAX_SOLVES {
                return Err(CopyFailure::NotConverged { update });
            }
        }
        self.max_solves = self.max_solves.max(solves);
        for (i, &q_new) in next.iter().enumerate() {
            (copy.v[i], copy.a[i]) = k.step7(copy.q[i], copy.v[i], copy.a[i], q_new);
        }
        std::mem::swap(&mut copy.q, next);
        Ok(())
    }
}

impl<S: System> Rider<S> for Twin {
    fn step(&mut self, system: &S, ws: &mut Workspace, k: &NewmarkConstants, step: u64, t: f64) {
        self.step_copy(system, ws, k, step, t);
    }
}
