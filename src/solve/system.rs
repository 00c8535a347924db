//! What the integrator integrates: any second-order system `M q̈ + C q̇ + f_int(q) = Q(t)`
//! whose matrices are frozen per time unit. The 4-UPS-UPU mechanism, the Duffing
//! oscillator and the test systems implement it, and all run through the same Newmark.
//! Damping is Rayleigh, formed by the integrator from M and K_L on the shared structure.

use super::matrix::SymMatrix;

/// The q-independent part of K* = K_T + D: D = a0 M + a1 C = d_m M + d_k K_L for the
/// Rayleigh damping C = a_M M + a_K K_L (Step 3's a0, a1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dynamic {
    pub d_m: f64,
    pub d_k: f64,
}

impl Dynamic {
    pub fn new(a0: f64, a1: f64, (a_m, a_k): (f64, f64)) -> Self {
        Dynamic {
            d_m: a0 + a1 * a_m,
            d_k: a1 * a_k,
        }
    }
}

pub trait System {
    fn n_dof(&self) -> usize;
    /// Every structurally non-zero entry (i, j) of M, C and K_T (either triangle).
    fn structure(&self) -> Vec<(usize, usize)>;
    /// Whether f_int is nonlinear (modified Newton) or K_L q (one solve per step).
    fn nonlinear(&self) -> bool;
    /// Freezes the configuration of the time unit starting at `t`.
    fn begin_unit(&mut self, t: f64);
    /// The D = d_m M + d_k K_L the integrator's Newton residuals will pass
    /// ([`System::restoring_force`]), said before each unit: a system may sum its parts
    /// once per unit. By default nothing.
    fn set_dynamic(&mut self, _d: Dynamic) {}
    /// `sink += M` (frozen).
    fn mass(&self, sink: &mut SymMatrix);
    /// `sink += K_L` (frozen), the linear stiffness that Rayleigh damping uses.
    fn linear_stiffness(&self, sink: &mut SymMatrix);
    /// (a_M, a_K) of the damping `C = a_M M + a_K K_L` (a viscous `c` on a mass `m` is
    /// a_M = c/m).
    fn rayleigh(&self) -> (f64, f64);
    /// `sink += K_T(q)` (frozen configuration; K_L when linear).
    fn tangent(&self, q: &[f64], sink: &mut SymMatrix);
    /// `out = f_int(q)`. A system whose load depends on q as well (the mechanism's
    /// second-order joint map, MODEL.md §5) returns `f_int(q) − (Q(q) − Q)` with Q the
    /// last `load`, so that `Q − internal_force(q)` is always the residual; `tangent` is
    /// its Jacobian.
    fn internal_force(&self, q: &[f64], out: &mut [f64]);
    /// `out = Q(t)` with the frozen matrices and the rigid motion at t; the time of every
    /// force, product and tangent that follows (until the next `load` or `begin_unit`).
    fn load(&mut self, t: f64, out: &mut [f64]);
    /// `out = K_T(q) x` without assembling K_T (tangent vectors, MODEL.md §9).
    fn tangent_mul(&self, q: &[f64], x: &[f64], out: &mut [f64]);
    /// `out = f_int(q) + D q`, the q-dependent part of the Newton residual
    /// r = Q* − D q − f_int(q). By default the assembled D (`dynamic`) times q; a system
    /// may apply D = d_m M + d_k K_L in its own element pass instead (same values, one
    /// pass). `work`: scratch of n.
    fn restoring_force(
        &self,
        q: &[f64],
        dynamic: &SymMatrix,
        _d: Dynamic,
        out: &mut [f64],
        work: &mut [f64],
    ) {
        self.internal_force(q, out);
        dynamic.mul(q, work);
        for (o, w) in out.iter_mut().zip(work.iter()) {
            *o += w;
        }
    }
    /// `out = (K_T(q) − K_T(q_ref)) x`: how the tangent stiffness changed from the state
    /// the unit's K* was factorised at (the tangent refinement, MODEL.md §9). By default
    /// two matrix-free products; a system may cache what a state determines. `work`:
    /// scratch of n.
    fn tangent_change_mul(
        &self,
        q: &[f64],
        q_ref: &[f64],
        x: &[f64],
        out: &mut [f64],
        work: &mut [f64],
    ) {
        self.tangent_mul(q, x, out);
        self.tangent_mul(q_ref, x, work);
        for (o, w) in out.iter_mut().zip(work.iter()) {
            *o -= w;
        }
    }
    /// The inner product of two tangent vectors (uq, uv), (wq, wv) for the Lyapunov
    /// renormalisation: by default the energy product uqᵀ K_L wq + uvᵀ M wv with the
    /// unit's matrices.
    fn lyapunov_inner(
        &self,
        u: (&[f64], &[f64]),
        w: (&[f64], &[f64]),
        linear: &SymMatrix,
        mass: &SymMatrix,
        work: &mut [f64],
    ) -> f64 {
        linear.mul(w.0, work);
        let k: f64 = u.0.iter().zip(work.iter()).map(|(a, b)| a * b).sum();
        mass.mul(w.1, work);
        let m: f64 = u.1.iter().zip(work.iter()).map(|(a, b)| a * b).sum();
        k + m
    }
}
