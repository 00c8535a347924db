//! The largest Lyapunov exponent by the tangent method (MODEL.md §9): a tangent vector
//! (δq, δv, δa) propagated through the linearisation of each converged Newmark step,
//!
//! ```text
//! K*_exact δq' = M(a0 δq + a2 δv + a3 δa) + C(a1 δq + a4 δv + a5 δa)
//! δa' = a0(δq' − δq) − a2 δv − a3 δa,   δv' = δv + a6 δa + a7 δa'
//! ```
//!
//! with K*_exact = K_T(q_{t+dt}) + a0 M + a1 C solved by iterative refinement on the
//! time unit's cached factorisation to 1e−12 relative (the residuals from the change of
//! K_T since the factorisation, applied matrix-free); renormalised
//! every `renorm_steps` steps in the current unit's energy norm; the logarithms summed only
//! after `transient`.

mod refinement;

use super::constants::NewmarkConstants;
use super::rider::{Pending, Prepared, Rider};
use super::system::System;
use super::workspace::Workspace;
use crate::rng::SplitMix64;

/// Tangent-method settings.
#[derive(Debug, Clone, PartialEq)]
pub struct TangentSettings {
    pub renorm_steps: u64,
    /// Time before the logarithms count, s.
    pub transient: f64,
    pub seed: u64,
}

/// The tangent vectors, their accumulated growth and the running estimate.
#[derive(Debug, Clone)]
pub struct Tangents {
    settings: TangentSettings,
    /// Per vector: δq, δv, δa.
    dq: Vec<Vec<f64>>,
    dv: Vec<Vec<f64>>,
    da: Vec<Vec<f64>>,
    rhs: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
    work: Vec<f64>,
    work2: Vec<f64>,
    counting: bool,
    log_sums: Vec<f64>,
    counted_time: f64,
    /// ln of the first vector's growth over each counted renormalisation interval.
    pub growth_logs: Vec<f64>,
    /// (t, running λ₁) at each counted renormalisation.
    pub running: Vec<(f64, f64)>,
    /// With k > 1 vectors: all k running exponents at the same renormalisations.
    pub running_spectrum: Vec<Vec<f64>>,
    /// The most refinement iterations one solve needed.
    pub max_refinements: u32,
    /// How far the integrator took the first vector's coming step ([`Tangents::prepare`]).
    prepared: Prepared,
}

impl Tangents {
    /// `vectors` seeded random tangent vectors (k = 1: λ₁ only; k > 1: the first k
    /// exponents by QR in the energy norm).
    pub fn new(n: usize, vectors: usize, settings: TangentSettings) -> Self {
        let mut rng = SplitMix64::new(settings.seed);
        let mut random = || {
            (0..n)
                .map(|_| 2.0 * rng.next_f64() - 1.0)
                .collect::<Vec<f64>>()
        };
        let k = vectors.max(1);
        let (mut dq, mut dv) = (Vec::new(), Vec::new());
        for _ in 0..k {
            dq.push(random());
            dv.push(random());
        }
        Tangents {
            settings,
            dq,
            dv,
            da: vec![vec![0.0; n]; k],
            rhs: vec![0.0; n],
            x: vec![0.0; n],
            r: vec![0.0; n],
            work: vec![0.0; n],
            work2: vec![0.0; n],
            counting: false,
            log_sums: vec![0.0; k],
            counted_time: 0.0,
            growth_logs: Vec::new(),
            running: Vec::new(),
            running_spectrum: Vec::new(),
            max_refinements: 0,
            prepared: Prepared::Nothing,
        }
    }

    /// λ₁ in 1/s over the counted window, if any.
    pub fn estimate(&self) -> Option<f64> {
        self.exponents().map(|e| e[0])
    }

    /// The first k exponents in 1/s, descending as QR orders them.
    pub fn exponents(&self) -> Option<Vec<f64>> {
        (self.counted_time > 0.0).then(|| {
            self.log_sums
                .iter()
                .map(|s| s / self.counted_time)
                .collect()
        })
    }

    /// The counted window, s.
    pub fn window(&self) -> f64 {
        self.counted_time
    }

    /// Modified Gram–Schmidt in the energy product; returns ln r_ii per vector.
    fn orthonormalise<S: System>(&mut self, system: &S, ws: &Workspace) -> Vec<f64> {
        let k = self.dq.len();
        let mut logs = Vec::with_capacity(k);
        for i in 0..k {
            for j in 0..i {
                let p = system.lyapunov_inner(
                    (&self.dq[i], &self.dv[i]),
                    (&self.dq[j], &self.dv[j]),
                    &ws.linear,
                    &ws.mass,
                    &mut self.work,
                );
                for m in 0..self.dq[i].len() {
                    self.dq[i][m] -= p * self.dq[j][m];
                    self.dv[i][m] -= p * self.dv[j][m];
                    self.da[i][m] -= p * self.da[j][m];
                }
            }
            let r = system
                .lyapunov_inner(
                    (&self.dq[i], &self.dv[i]),
                    (&self.dq[i], &self.dv[i]),
                    &ws.linear,
                    &ws.mass,
                    &mut self.work,
                )
                .sqrt();
            for v in [&mut self.dq[i], &mut self.dv[i], &mut self.da[i]] {
                for x in v.iter_mut() {
                    *x /= r;
                }
            }
            logs.push(r.ln());
        }
        logs
    }

    /// At t = 0, with the factorisation holding M: vectors with δa consistent,
    /// M δa = −(C δv + K_T δq), orthonormalised.
    fn start_vectors<S: System>(&mut self, system: &S, ws: &mut Workspace) {
        for v in 0..self.dq.len() {
            system.tangent_mul(&ws.state.q, &self.dq[v], &mut self.work);
            ws.damping.mul(&self.dv[v], &mut self.work2);
            for i in 0..self.work.len() {
                self.da[v][i] = -(self.work[i] + self.work2[i]);
            }
            ws.factor.solve(&mut self.da[v]);
        }
        self.orthonormalise(system, ws);
    }

    /// Before a step: the first vector's Step-5 combinations (it needs only the vector
    /// and the unit's M and C), for the integrator to form its right-hand side
    /// rhs = M u + C w with the step's own Q* product and to solve it with the step's
    /// first solve ([`Pending`]). What the integrator leaves undone, `step` does.
    pub(super) fn prepare_first(&mut self, k: &NewmarkConstants) -> Pending<'_> {
        k.step5(
            &self.dq[0],
            &self.dv[0],
            &self.da[0],
            &mut self.work,
            &mut self.work2,
        );
        self.prepared = Prepared::Combinations;
        self.pending()
    }

    /// The first vector's step as [`Self::prepare_first`] left it, for an integrator that
    /// solves it beside its own first solve after forming its right-hand side elsewhere
    /// (the lockstep Newton, `solve::lockstep::newton`).
    pub(super) fn pending(&mut self) -> Pending<'_> {
        Pending {
            u: &self.work,
            w: &self.work2,
            rhs: &mut self.rhs,
            x: &mut self.x,
            state: &mut self.prepared,
        }
    }

    /// rhs = M(a0 δq + a2 δv + a3 δa) + C(a1 δq + a4 δv + a5 δa) for vector v (the
    /// Step-5 combinations already in `work`, `work2` if `combined`).
    fn right_hand_side(&mut self, ws: &Workspace, k: &NewmarkConstants, v: usize, combined: bool) {
        if !combined {
            k.step5(
                &self.dq[v],
                &self.dv[v],
                &self.da[v],
                &mut self.work,
                &mut self.work2,
            );
        }
        ws.mass.mul_two(
            &self.work,
            &ws.damping,
            &self.work2,
            &mut self.rhs,
            &mut self.r,
        );
        for (b, c) in self.rhs.iter_mut().zip(&self.r) {
            *b += c;
        }
    }

    /// After step `step` converged to `ws.next` at time t.
    fn step_vectors<S: System>(
        &mut self,
        system: &S,
        ws: &mut Workspace,
        k: &NewmarkConstants,
        step: u64,
        t: f64,
    ) {
        for v in 0..self.vectors() {
            if self.right_hand_side_of(ws, k, v) {
                ws.factor.solve(&mut self.x);
            }
            self.propagate(system, ws, k, v);
        }
        self.renormalise_when_due(system, ws, step, t);
    }

    /// The number of vectors, k.
    pub(super) fn vectors(&self) -> usize {
        self.dq.len()
    }

    /// Vector v's right-hand side in `rhs` where the integrator did not form it; whether
    /// `x` (then a copy of rhs) is still to be solved in place.
    pub(super) fn right_hand_side_of(
        &mut self,
        ws: &Workspace,
        k: &NewmarkConstants,
        v: usize,
    ) -> bool {
        let prepared = match v {
            0 => std::mem::replace(&mut self.prepared, Prepared::Nothing),
            _ => Prepared::Nothing,
        };
        if matches!(prepared, Prepared::Nothing | Prepared::Combinations) {
            self.right_hand_side(ws, k, v, prepared == Prepared::Combinations);
            self.x.copy_from_slice(&self.rhs);
        }
        prepared != Prepared::Solved
    }

    /// The vector a lane solve takes in place: the first solve's `x`, or a correction's `r`.
    pub(super) fn solve_target(&mut self, first: bool) -> &mut [f64] {
        if first { &mut self.x } else { &mut self.r }
    }

    /// After the vectors' step `step` (at time t): every `renorm_steps` steps the vectors
    /// orthonormalised and, after the transient, their logarithms counted.
    pub(super) fn renormalise_when_due<S: System>(
        &mut self,
        system: &S,
        ws: &Workspace,
        step: u64,
        t: f64,
    ) {
        if step % self.settings.renorm_steps != 0 {
            return;
        }
        let logs = self.orthonormalise(system, ws);
        if t < self.settings.transient {
            return;
        }
        if !self.counting {
            self.counting = true; // the window starts at this renormalisation
            return;
        }
        self.counted_time += self.settings.renorm_steps as f64 * (t / step as f64);
        for (sum, l) in self.log_sums.iter_mut().zip(&logs) {
            *sum += l;
        }
        self.growth_logs.push(logs[0]);
        self.running.push((t, self.log_sums[0] / self.counted_time));
        if self.log_sums.len() > 1 {
            let window = self.counted_time;
            self.running_spectrum
                .push(self.log_sums.iter().map(|s| s / window).collect());
        }
    }

    /// Vector v's Step 7 from its refined δq' in `x`.
    pub(super) fn finish_vector(&mut self, k: &NewmarkConstants, v: usize, refinements: u32) {
        self.max_refinements = self.max_refinements.max(refinements);
        let n = self.rhs.len();
        let (dq, dv, da) = (&mut self.dq[v], &mut self.dv[v], &mut self.da[v]);
        let (dq, dv, da, x) = (&mut dq[..n], &mut dv[..n], &mut da[..n], &self.x[..n]);
        for i in 0..n {
            (dv[i], da[i]) = k.step7(dq[i], dv[i], da[i], x[i]);
            dq[i] = x[i];
        }
    }
}

impl<S: System> Rider<S> for Tangents {
    fn start(&mut self, system: &S, ws: &mut Workspace) {
        self.start_vectors(system, ws);
    }

    fn prepare(&mut self, k: &NewmarkConstants) -> Option<Pending<'_>> {
        Some(self.prepare_first(k))
    }

    fn step(&mut self, system: &S, ws: &mut Workspace, k: &NewmarkConstants, step: u64, t: f64) {
        self.step_vectors(system, ws, k, step, t);
    }
}
