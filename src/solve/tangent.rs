//! The largest Lyapunov exponent by the tangent method (MODEL.md §9): a tangent vector
//! (δq, δv, δa) propagated through the linearisation of each converged Newmark step,
//!
//! ```text
//! K*_exact δq' = M(a0 δq + a2 δv + a3 δa) + C(a1 δq + a4 δv + a5 δa)
//! δa' = a0(δq' − δq) − a2 δv − a3 δa,   δv' = δv + a6 δa + a7 δa'
//! ```
//!
//! with K*_exact = K_T(q_{t+dt}) + a0 M + a1 C solved by iterative refinement on the
//! time unit's cached factorisation (K_T applied matrix-free) to 1e−12 relative; renormalised
//! every `renorm_steps` steps in the current unit's energy norm; the logarithms summed only
//! after `transient`.

use super::newmark::{NewmarkConstants, Workspace};
use super::system::System;
use super::vector::norm;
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
    /// The most refinement iterations one solve needed.
    pub max_refinements: u32,
    /// Whether the first vector's right-hand side of the coming step is in `rhs`
    /// ([`Tangents::prepare`]), and whether `x` already holds its first solve.
    prepared: bool,
}

const REFINEMENT_TOLERANCE: f64 = 1e-12;
const MAX_REFINEMENTS: u32 = 50;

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
            max_refinements: 0,
            prepared: false,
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
    pub(super) fn start<S: System>(&mut self, system: &S, ws: &mut Workspace) {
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

    /// Before a step: the first vector's right-hand side (it needs only the vector and the
    /// unit's M and C), copied into the returned buffer for the integrator to solve with
    /// its own first solve. If the integrator does not, `step` solves it.
    pub(super) fn prepare(&mut self, ws: &Workspace, k: &NewmarkConstants) -> &mut [f64] {
        self.right_hand_side(ws, k, 0);
        self.x.copy_from_slice(&self.rhs);
        self.prepared = true;
        &mut self.x
    }

    /// rhs = M(a0 δq + a2 δv + a3 δa) + C(a1 δq + a4 δv + a5 δa) for vector v.
    fn right_hand_side(&mut self, ws: &Workspace, k: &NewmarkConstants, v: usize) {
        k.step5(
            &self.dq[v],
            &self.dv[v],
            &self.da[v],
            &mut self.work,
            &mut self.work2,
        );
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

    /// After step `step` converged to `ws.next` at time t; `solved`: whether the
    /// integrator solved the prepared right-hand side.
    pub(super) fn step<S: System>(
        &mut self,
        system: &S,
        ws: &mut Workspace,
        k: &NewmarkConstants,
        step: u64,
        t: f64,
        solved: bool,
    ) {
        for v in 0..self.dq.len() {
            let prepared = v == 0 && std::mem::take(&mut self.prepared);
            if !prepared {
                self.right_hand_side(ws, k, v);
                self.x.copy_from_slice(&self.rhs);
            }
            if !(prepared && solved) {
                ws.factor.solve(&mut self.x);
            }
            self.propagate(system, ws, k, v);
        }
        if step % self.settings.renorm_steps == 0 {
            let logs = self.orthonormalise(system, ws);
            if t >= self.settings.transient {
                if self.counting {
                    self.counted_time += self.settings.renorm_steps as f64 * (t / step as f64);
                    for (sum, l) in self.log_sums.iter_mut().zip(&logs) {
                        *sum += l;
                    }
                    self.growth_logs.push(logs[0]);
                    self.running.push((t, self.log_sums[0] / self.counted_time));
                } else {
                    self.counting = true; // the window starts at this renormalisation
                }
            }
        }
    }

    /// One vector through the linearised step, from its right-hand side in `rhs` and the
    /// first solve in `x`.
    fn propagate<S: System>(
        &mut self,
        system: &S,
        ws: &mut Workspace,
        k: &NewmarkConstants,
        v: usize,
    ) {
        let n = self.rhs.len();
        let (dq, dv, da) = (&mut self.dq[v], &mut self.dv[v], &mut self.da[v]);
        // Iterative refinement of (K_T(q') + D) x = rhs on the unit's factorisation.
        let target = REFINEMENT_TOLERANCE * norm(&self.rhs);
        let mut refinements = 0;
        while refinements < MAX_REFINEMENTS {
            let (q, d) = (&ws.next.q, ws.coefficients);
            system.effective_mul(q, &self.x, &ws.dynamic, d, &mut self.work, &mut self.work2);
            for ((r, b), w) in self.r.iter_mut().zip(&self.rhs).zip(&self.work) {
                *r = b - w;
            }
            if norm(&self.r) <= target {
                break;
            }
            ws.factor.solve(&mut self.r);
            for (x, r) in self.x.iter_mut().zip(&self.r) {
                *x += r;
            }
            refinements += 1;
        }
        self.max_refinements = self.max_refinements.max(refinements);
        let (dq, dv, da, x) = (&mut dq[..n], &mut dv[..n], &mut da[..n], &self.x[..n]);
        for i in 0..n {
            (dv[i], da[i]) = k.step7(dq[i], dv[i], da[i], x[i]);
            dq[i] = x[i];
        }
    }
}
