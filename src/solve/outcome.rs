//! What an integration tells the outside: its observer, which sees every converged state,
//! and how it ended ([`Outcome`]).

use super::workspace::State;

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
    /// Whether `step` reads what a lockstep batch prepares of each converged state in
    /// lanes ([`crate::solve::lockstep::LaneSystem::prepare_observation_lanes`]; the
    /// mechanism's element stresses). Only then does the batch prepare it.
    fn reads_prepared(&self) -> bool {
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
