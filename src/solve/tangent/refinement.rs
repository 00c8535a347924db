//! The tangent's solve on the time unit's factorisation (MODEL.md §9): K*_exact x = rhs by
//! iterative refinement to 1e−12 relative, the residuals from ΔK = K_T(q') − K_T(q_F)
//! applied matrix-free. Its parts are what the lockstep integrator runs lane by lane
//! with its solves in lanes (`solve::lockstep::tangents`).

use super::Tangents;
use crate::solve::constants::NewmarkConstants;
use crate::solve::system::System;
use crate::solve::vector::norm;
use crate::solve::workspace::Workspace;

const REFINEMENT_TOLERANCE: f64 = 1e-12;
const MAX_REFINEMENTS: u32 = 50;

impl Tangents {
    /// One vector through the linearised step, from its right-hand side in `rhs` and the
    /// first solve in `x`.
    pub(super) fn propagate<S: System>(
        &mut self,
        system: &S,
        ws: &mut Workspace,
        k: &NewmarkConstants,
        v: usize,
    ) {
        let target = self.first_residual(system, ws);
        let mut refinements = 0;
        while self.needs_correction(target, refinements) {
            ws.factor.solve(&mut self.r);
            self.correct(system, ws, refinements);
            refinements += 1;
        }
        self.finish_vector(k, v, refinements);
    }

    // (K_T(q') + D) x = rhs is (F + ΔK) x = rhs with F = K_T(q_F) + D the unit's
    // factorisation and ΔK = K_T(q') − K_T(q_F). Refinement x ← x + F⁻¹ r: with x
    // = F⁻¹ rhs the residual r = rhs − (F + ΔK) x is −ΔK x, and after a correction
    // c = F⁻¹ r it is −ΔK c (F c = r; D and K_b cancel, so only ΔK is applied).
    // No pass negates: `self.r` holds ΔK x = −r₀ at first, and a triangular solve
    // commutes with negation, so F⁻¹ of it is −c₀ exactly and x − F⁻¹(ΔK x) is x + c₀ bit
    // for bit; the next product ΔK(−c₀) is +r₁, so the next correction adds, and the sign
    // alternates from there (`correct`'s `refinements`).

    /// The refinement's start from the first solve in `x`: ΔK x into `r`; returns the
    /// target 1e−12 ‖rhs‖.
    pub(in crate::solve) fn first_residual<S: System>(
        &mut self,
        system: &S,
        ws: &Workspace,
    ) -> f64 {
        let (q, q_f) = (&ws.next.q, &ws.factored_at);
        system.tangent_change_mul(q, q_f, &self.x, &mut self.r, &mut self.work);
        self.refinement_target()
    }

    /// The refinement's target, 1e−12 ‖rhs‖.
    pub(in crate::solve) fn refinement_target(&self) -> f64 {
        REFINEMENT_TOLERANCE * norm(&self.rhs)
    }

    /// Whether `r` is still above `target` after `refinements` corrections (and the
    /// limit not reached): then `r` is to be solved in place and [`Self::correct`] called.
    pub(in crate::solve) fn needs_correction(&self, target: f64, refinements: u32) -> bool {
        refinements < MAX_REFINEMENTS && norm(&self.r) > target
    }

    /// After `r` (∓ the residual after `refinements` corrections) was solved in place:
    /// the correction ±F⁻¹ r added to x, and ΔK of what was solved into `r` (± the next
    /// residual, the sign turned).
    pub(in crate::solve) fn correct<S: System>(
        &mut self,
        system: &S,
        ws: &Workspace,
        refinements: u32,
    ) {
        self.apply_correction(refinements);
        let (q, q_f) = (&ws.next.q, &ws.factored_at);
        system.tangent_change_mul(q, q_f, &self.work2, &mut self.r, &mut self.work);
    }

    /// [`Self::correct`] without its product: x ∓= r, and what was solved set aside as
    /// the product's input ([`Self::product`]).
    pub(in crate::solve) fn apply_correction(&mut self, refinements: u32) {
        // r held −residual after an even count: x + (−1)·c is x − c bit for bit.
        let sign = if refinements % 2 == 0 { -1.0 } else { 1.0 };
        for (x, c) in self.x.iter_mut().zip(&self.r) {
            *x += sign * c;
        }
        std::mem::swap(&mut self.r, &mut self.work2);
    }

    /// The ΔK product's input, output and scratch: x and r for the first residual, what
    /// the last correction solved and r after [`Self::apply_correction`].
    pub(in crate::solve) fn product(&mut self, first: bool) -> (&[f64], &mut [f64], &mut [f64]) {
        let input = if first { &self.x } else { &self.work2 };
        (input, &mut self.r, &mut self.work)
    }
}
