//! The static deflection under a time's load: q solving f_int(q) = Q(q) by Newton's
//! method on the tangent K_T (MODEL.md §8 `initial = "static"`, and the preload of modes;
//! Q depends on q through the second-order joint map, §5).

use faer::{Mat, Side};

use super::ends::JointLoads;
use super::model::{Frozen, MechanismModel};
use crate::mechanism::kinematics::Pose;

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

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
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

/// Solves f_int(q) = Q(pose) with the configuration `frozen`, from q = 0: Newton until
/// ‖Q − f_int(q)‖ ≤ 1e−10·max(‖Q‖, 1 N), at most 50 iterations.
pub fn static_deflection(
    model: &MechanismModel,
    frozen: &Frozen,
    pose: &Pose,
) -> Result<Vec<f64>, StaticError> {
    let n = model.n_dof();
    let mut load = vec![0.0; n];
    model.load(frozen, pose, &mut load);
    let loads = model.joint_loads(frozen, pose);
    let tolerance = 1e-10 * norm(&load).max(1.0);
    let mut q = vec![0.0; n];
    let mut f = vec![0.0; n];
    const MAX_ITERATIONS: usize = 50;
    for _ in 0..MAX_ITERATIONS {
        model.internal_force(frozen, &q, &loads, &mut f);
        let r: Vec<f64> = load.iter().zip(&f).map(|(a, b)| a - b).collect();
        let k = dense_tangent(model, frozen, &q, &loads);
        if norm(&r) <= tolerance {
            return match k.llt(Side::Lower) {
                Ok(_) => Ok(q),
                Err(_) => Err(StaticError::NotPositiveDefinite {
                    lowest_eigenvalue: lowest_eigenvalue(&k),
                }),
            };
        }
        let Ok(llt) = k.llt(Side::Lower) else {
            return Err(StaticError::NotPositiveDefinite {
                lowest_eigenvalue: lowest_eigenvalue(&k),
            });
        };
        let mut dq = Mat::from_fn(n, 1, |i, _| r[i]);
        faer::linalg::solvers::Solve::solve_in_place(&llt, dq.as_mut());
        for i in 0..n {
            q[i] += dq[(i, 0)];
        }
    }
    model.internal_force(frozen, &q, &loads, &mut f);
    let residual = norm(&load.iter().zip(&f).map(|(a, b)| a - b).collect::<Vec<_>>());
    Err(StaticError::NotConverged {
        iterations: MAX_ITERATIONS,
        residual,
    })
}
