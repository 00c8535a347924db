//! Integration statistics of one case: what the integrator did and why it refactorised.

use super::factor::LltKind;
use super::refactorise::Refactorisation;

/// Counts of one integration (`Default`: all zero).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct IntegrationStats {
    pub steps: u64,
    pub time_units: u64,
    /// Factorisations of K* at time-unit starts.
    pub factorisations_unit: u64,
    /// Refactorisations of the full-Newton fallback.
    pub factorisations_newton: u64,
    /// Factorisations for the initial state (M for q̈(0); K_T for the static start).
    pub factorisations_initial: u64,
    /// Factorisations that needed LDLᵀ (K* not positive definite).
    pub ldlt_fallbacks: u64,
    /// Factorisations that needed dense LU.
    pub lu_fallbacks: u64,
    /// Linear solves of the time steps (Newton iterations; 1 per step when linear).
    pub newton_solves: u64,
    pub max_solves_per_step: u32,
    /// Steps that switched to full Newton after 8 modified-Newton solves.
    pub full_newton_steps: u64,
    pub wall_time_s: f64,
}

impl IntegrationStats {
    pub fn mean_solves_per_step(&self) -> f64 {
        if self.steps == 0 {
            0.0
        } else {
            self.newton_solves as f64 / self.steps as f64
        }
    }

    pub fn factorisations(&self) -> u64 {
        self.factorisations_unit + self.factorisations_newton + self.factorisations_initial
    }

    /// Counts a factorisation that needed a fallback (LDLᵀ or LU).
    pub fn count_fallback(&mut self, kind: LltKind) {
        match kind {
            LltKind::Llt => {}
            LltKind::Ldlt => self.ldlt_fallbacks += 1,
            LltKind::Lu => self.lu_fallbacks += 1,
        }
    }

    /// Counts a refactorisation of K* by its reason.
    pub fn count_refactorisation(&mut self, reason: Refactorisation) {
        match reason {
            Refactorisation::TimeUnit => {
                self.factorisations_unit += 1;
                self.time_units += 1;
            }
            Refactorisation::FullNewton => self.factorisations_newton += 1,
        }
    }
}
