//! The integrator's workspace: the matrices of a time unit, the factorisation slot, the
//! states and every scratch vector a step needs, sized once for one structure and reused
//! for every case of that structure (a step allocates nothing).

use std::sync::Arc;

use super::factor::{Llt, LltSymbolicCache};
use super::matrix::{Pattern, SymMatrix};
use super::settings::Solver;
use super::system::Dynamic;

/// The elastic state (q, q̇, q̈) at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

impl State {
    pub fn zeros(n: usize) -> Self {
        State {
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
        }
    }
}

/// Everything an integration allocates, sized once for one structure and reused.
pub struct Workspace {
    pub pattern: Arc<Pattern>,
    pub(super) mass: SymMatrix,
    pub(super) linear: SymMatrix,
    pub(super) damping: SymMatrix,
    /// D = a0 M + a1 C, so that K* = K_T + D.
    pub(super) dynamic: SymMatrix,
    /// D's coefficients, for systems that apply D element by element.
    pub(super) coefficients: Dynamic,
    /// The Rayleigh coefficients (a_M, a_K) of C, for the linear step.
    pub(super) rayleigh: (f64, f64),
    pub(super) tangent: SymMatrix,
    pub(super) effective: SymMatrix,
    /// The iterate K* = K_T(q) + D was last assembled (and factorised) at.
    pub(super) factored_at: Vec<f64>,
    pub(super) factor: Llt,
    pub(super) state: State,
    pub(super) next: State,
    pub(super) load: Vec<f64>,
    pub(super) force: Vec<f64>,
    pub(super) residual: Vec<f64>,
    /// Q* of the current step (Step 5).
    pub(super) effective_load: Vec<f64>,
    pub(super) work: Vec<f64>,
    pub(super) work2: Vec<f64>,
    /// The step's and the first tangent vector's Step-5 vectors side by side.
    pub(super) pairs: Pairs,
}

/// Two-lane buffers of the paired Q* product ([`SymMatrix::mul_two_paired`]).
pub(super) struct Pairs {
    pub(super) u: Vec<[f64; 2]>,
    pub(super) w: Vec<[f64; 2]>,
    pub(super) m_u: Vec<[f64; 2]>,
    pub(super) c_w: Vec<[f64; 2]>,
}

impl Workspace {
    pub fn new(pattern: Arc<Pattern>, solver: Solver, cache: &LltSymbolicCache) -> Self {
        let n = pattern.n;
        let dense = solver == Solver::Dense;
        let matrix = || SymMatrix::zeros_like_pattern(&pattern, dense);
        let factor = if dense {
            Llt::dense(n)
        } else {
            Llt::sparse(cache.get(&pattern))
        };
        Workspace {
            mass: matrix(),
            linear: matrix(),
            damping: matrix(),
            dynamic: matrix(),
            coefficients: Dynamic::default(),
            rayleigh: (0.0, 0.0),
            tangent: matrix(),
            effective: matrix(),
            factored_at: vec![0.0; n],
            factor,
            state: State::zeros(n),
            next: State::zeros(n),
            load: vec![0.0; n],
            force: vec![0.0; n],
            residual: vec![0.0; n],
            effective_load: vec![0.0; n],
            work: vec![0.0; n],
            work2: vec![0.0; n],
            pairs: Pairs {
                u: vec![[0.0; 2]; n],
                w: vec![[0.0; 2]; n],
                m_u: vec![[0.0; 2]; n],
                c_w: vec![[0.0; 2]; n],
            },
            pattern,
        }
    }

    /// Whether this workspace serves a system with this structure and solver.
    pub fn fits(&self, pattern: &Pattern, solver: Solver) -> bool {
        *self.pattern == *pattern
            && matches!(self.mass, SymMatrix::Dense(_)) == (solver == Solver::Dense)
    }

    /// The final state of the last integration.
    pub fn state(&self) -> &State {
        &self.state
    }

    pub fn factorisation(&mut self) -> &mut Llt {
        &mut self.factor
    }

    pub fn effective_stiffness(&self) -> &SymMatrix {
        &self.effective
    }

    pub fn mass_matrix(&self) -> &SymMatrix {
        &self.mass
    }

    pub fn damping_matrix(&self) -> &SymMatrix {
        &self.damping
    }
}
