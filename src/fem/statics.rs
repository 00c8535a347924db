//! The static deflection of the mechanism under one time's load (the preload of
//! `kedsweep modes --preloaded`): q solving f_int(q) = Q(q) by the static Newton of
//! `solve::statics` (Q depends on q through the second-order joint map, §5: that part
//! rides in f_int with the end-node loads), and the dense K_T there.

use faer::{Mat, Side};

use super::ends::JointLoads;
use super::model::{Frozen, MechanismModel};
use crate::mechanism::kinematics::Pose;
use crate::solve::factor::Llt;
use crate::solve::matrix::SymMatrix;
use crate::solve::statics::{
    STATIC_ITERATIONS, StaticFailure, StaticProblem, StaticScratch, static_newton,
};

/// Why no static state was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticError {
    #[error(
        "the tangent stiffness is not positive definite at the static state (lowest eigenvalue {lowest_eigenvalue:.6e})"
    )]
    NotPositiveDefinite { lowest_eigenvalue: f64 },
    #[error(
        "the static solve did not converge in {iterations} Newton iterations (residual {residual:.3e} N)"
    )]
    NotConverged { iterations: usize, residual: f64 },
}

/// Dense K_T(q) with the end-node loads `loads` ([`MechanismModel::joint_loads`]).
pub fn dense_tangent(
    model: &MechanismModel,
    frozen: &Frozen,
    q: &[f64],
    loads: &JointLoads,
) -> Mat<f64> {
    let n = model.n_dof();
    let mut k = Mat::<f64>::zeros(n, n);
    model.tangent(frozen, q, loads, &mut k);
    k
}

/// The lowest eigenvalue of a symmetric matrix.
pub fn lowest_eigenvalue(k: &Mat<f64>) -> f64 {
    k.self_adjoint_eigenvalues(Side::Lower)
        .ok()
        .and_then(|v| v.first().copied())
        .unwrap_or(f64::NAN)
}

/// The mechanism at a frozen configuration and load, as a static problem.
struct Preloaded<'a> {
    model: &'a MechanismModel,
    frozen: &'a Frozen,
    loads: &'a JointLoads,
}

impl StaticProblem for Preloaded<'_> {
    fn internal_force(&self, q: &[f64], out: &mut [f64]) {
        self.model.internal_force(self.frozen, q, self.loads, out);
    }

    fn tangent(&self, q: &[f64], sink: &mut SymMatrix) {
        self.model.tangent(self.frozen, q, self.loads, sink);
    }
}

/// Solves f_int(q) = Q(pose) with the configuration `frozen`, from q = 0, by the static
/// Newton of `solve::statics` on a dense K_T.
pub fn static_deflection(
    model: &MechanismModel,
    frozen: &Frozen,
    pose: &Pose,
) -> Result<Vec<f64>, StaticError> {
    let n = model.n_dof();
    let mut load = vec![0.0; n];
    let loads = model.load(frozen, pose, &mut load);
    let mut q = vec![0.0; n];
    let (mut force, mut residual) = (vec![0.0; n], vec![0.0; n]);
    let mut tangent = SymMatrix::Dense(Mat::zeros(n, n));
    let mut factor = Llt::dense(n);
    let scratch = StaticScratch {
        force: &mut force,
        residual: &mut residual,
        tangent: &mut tangent,
        factor: &mut factor,
    };
    let problem = Preloaded {
        model,
        frozen,
        loads: &loads,
    };
    match static_newton(&problem, &load, &mut q, scratch, &mut 0) {
        Ok(()) => Ok(q),
        Err(StaticFailure::NotConverged { residual }) => Err(StaticError::NotConverged {
            iterations: STATIC_ITERATIONS,
            residual,
        }),
        Err(_) => Err(StaticError::NotPositiveDefinite {
            lowest_eigenvalue: lowest_eigenvalue(&tangent.to_dense()),
        }),
    }
}
