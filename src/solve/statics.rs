//! The one static Newton of the code: q solving f_int(q) = Q by Newton's method on the
//! tangent K_T(q), from the q given (MODEL.md §8 `initial = "static"`, and the preload of
//! `kedsweep modes --preloaded`). A K_T that is not positive definite ends it: the
//! structure buckles under the load.

use super::factor::{Llt, LltError, LltKind};
use super::matrix::SymMatrix;
use super::outcome::Outcome;
use super::stats::IntegrationStats;
use super::system::System;
use super::vector::norm;
use super::workspace::Workspace;

/// Newton stops when ‖Q − f_int(q)‖ ≤ STATIC_TOLERANCE · max(‖Q‖, 1 N).
pub const STATIC_TOLERANCE: f64 = 1e-10;
/// … or fails after this many iterations.
pub const STATIC_ITERATIONS: usize = 50;

/// What a static problem gives Newton: the internal force and its tangent.
pub trait StaticProblem {
    fn internal_force(&self, q: &[f64], out: &mut [f64]);
    /// `sink += K_T(q)` (the sink is cleared first).
    fn tangent(&self, q: &[f64], sink: &mut SymMatrix);
}

/// Why there is no static state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticFailure {
    /// K_T (in `StaticScratch::tangent`) is not positive definite: the structure buckles.
    #[error("the tangent stiffness is not positive definite")]
    Indefinite,
    #[error(transparent)]
    Singular(#[from] LltError),
    #[error(
        "Newton did not converge in {STATIC_ITERATIONS} iterations (residual {residual:.3e} N)"
    )]
    NotConverged { residual: f64 },
}

/// The buffers Newton works in (the integrator's workspace, or a one-off set).
pub struct StaticScratch<'a> {
    pub force: &'a mut [f64],
    pub residual: &'a mut [f64],
    pub tangent: &'a mut SymMatrix,
    pub factor: &'a mut Llt,
}

/// Newton on f_int(q) = `load` from `q`, in place; counts its factorisations.
pub fn static_newton(
    problem: &impl StaticProblem,
    load: &[f64],
    q: &mut [f64],
    scratch: StaticScratch,
    factorisations: &mut u64,
) -> Result<(), StaticFailure> {
    let StaticScratch {
        force,
        residual,
        tangent,
        factor,
    } = scratch;
    let n = q.len();
    let tolerance = STATIC_TOLERANCE * norm(load).max(1.0);
    for _ in 0..STATIC_ITERATIONS {
        problem.internal_force(q, force);
        for i in 0..n {
            residual[i] = load[i] - force[i];
        }
        tangent.clear();
        problem.tangent(q, tangent);
        let kind = factor.factorise(tangent)?;
        *factorisations += 1;
        if kind != LltKind::Llt {
            return Err(StaticFailure::Indefinite);
        }
        if norm(residual) <= tolerance {
            return Ok(());
        }
        factor.solve(residual);
        for i in 0..n {
            q[i] += residual[i];
        }
    }
    problem.internal_force(q, force);
    for i in 0..n {
        residual[i] = load[i] - force[i];
    }
    Err(StaticFailure::NotConverged {
        residual: norm(residual),
    })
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
pub(super) fn static_start<S: System>(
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
