//! Modal analysis at a frozen configuration: the generalised symmetric eigenproblem
//! K φ = ω² M φ (K = K_L, or K_T at the static preload), and each mode's energy split.
//!
//! When K is positive definite the problem is solved as M φ = μ K φ, μ = 1/ω², through
//! the standard problem of L⁻¹ M L⁻ᵀ with K = L Lᵀ: the largest μ — the lowest modes,
//! the ones wanted — then carry a round-off relative to themselves, however stiff or
//! light the rest of the structure (near-massless limbs put ω²_max at 1e20 and wipe out
//! the lowest modes of the M-factored form). Otherwise (a preload past buckling) it falls
//! back to L⁻¹ K L⁻ᵀ with M = L Lᵀ, which gives the negative ω² too. The split: the fractions of its strain
//! energy (in K_L) stored in axial, bending and torsion deformation of the limbs, and the
//! fraction of its kinetic energy carried by the platform.

use faer::linalg::solvers::Llt;
use faer::{Mat, Side};

use super::model::{Frozen, MechanismModel};

/// One natural mode.
#[derive(Debug, Clone)]
pub struct Mode {
    /// f = ω/2π, Hz; negative when ω² < 0 (an unstable direction, e.g. buckling).
    pub frequency_hz: f64,
    /// Mass-normalised shape (φᵀ M φ = 1).
    pub shape: Vec<f64>,
    /// Strain-energy fractions (sum 1).
    pub axial: f64,
    pub bending: f64,
    pub torsion: f64,
    /// Kinetic-energy fraction of the platform's six DOFs.
    pub platform: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    #[error("the mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    #[error("the eigenvalue solver failed: {0}")]
    Eigen(String),
}

/// Dense M and K_L of a frozen configuration.
pub fn dense_mass_stiffness(model: &MechanismModel, frozen: &Frozen) -> (Mat<f64>, Mat<f64>) {
    let n = model.n_dof();
    let mut m = Mat::<f64>::zeros(n, n);
    let mut k = Mat::<f64>::zeros(n, n);
    model.mass(frozen, &mut m);
    model.linear_stiffness(frozen, &mut k);
    (m, k)
}

/// Eigenvalues ascending and the eigenvectors as columns.
type Eigenpairs = (Vec<f64>, Mat<f64>);

/// The standard problem of `a x = λ b x` with `b = L Lᵀ`: L and the symmetric
/// L⁻¹ a L⁻ᵀ (`None` when b is not positive definite).
fn reduced(a: &Mat<f64>, b: &Mat<f64>) -> Option<(Llt<f64>, Mat<f64>)> {
    let n = a.nrows();
    let llt = b.llt(Side::Lower).ok()?;
    let l = llt.L();
    let mut x = a.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut c = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(c.as_mut());
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    Some((llt, c))
}

/// Eigenpairs (λ ascending, columns of shapes) of `a x = λ b x` with `b = L Lᵀ`:
/// λ from L⁻¹ a L⁻ᵀ by the eigenvalues alone ([`generalised_values`]'s, bit for bit),
/// shapes x = L⁻ᵀ y (so xᵀ b x = 1) from the eigenvectors. faer 0.24's eigenvalues with
/// vectors are the less accurate of its two: on the M-factored fallback at 180 DOF they
/// were off by up to 3e−8 relative at near-double pairs (against LAPACK's `dsyevd`: the
/// eigenvalues alone 1e−14), and a case's frequencies must be what `modes` prints.
fn generalised(a: &Mat<f64>, b: &Mat<f64>) -> Option<Result<Eigenpairs, ModalError>> {
    let (llt, c) = reduced(a, b)?;
    let eigen = |c: &Mat<f64>| {
        let values = c.self_adjoint_eigenvalues(Side::Lower)?;
        let eigen = c.self_adjoint_eigen(Side::Lower)?;
        Ok((values, eigen.U().to_owned()))
    };
    Some(
        eigen(&c)
            .map_err(|e: faer::linalg::evd::EvdError| ModalError::Eigen(format!("{e:?}")))
            .map(|(values, mut shapes)| {
                llt.L()
                    .transpose()
                    .solve_upper_triangular_in_place(shapes.as_mut());
                (values, shapes)
            }),
    )
}

/// The eigenvalues alone (ascending) of `a x = λ b x`, as [`generalised`] reduces it:
/// no eigenvectors accumulated and none transformed back (half the cost at 180 DOF).
fn generalised_values(a: &Mat<f64>, b: &Mat<f64>) -> Option<Result<Vec<f64>, ModalError>> {
    let (_, c) = reduced(a, b)?;
    Some(
        c.self_adjoint_eigenvalues(Side::Lower)
            .map_err(|e| ModalError::Eigen(format!("{e:?}"))),
    )
}

/// f = ω/2π, Hz, of ω² = λ; negative when λ < 0.
fn frequency_hz(lambda: f64) -> f64 {
    lambda.signum() * lambda.abs().sqrt() / (2.0 * std::f64::consts::PI)
}

/// Every natural frequency of (K, M), Hz, ascending, with K = K_L or the given stiffness,
/// from the eigenvalues alone: what a case needs (its modal damping, its λ₁ transient
/// and the frequencies it reports), at half the cost of [`modes`]' eigenvectors: the
/// same reduction and eigenvalues as [`modes`], so the same frequencies, bit for bit.
pub fn frequencies(
    model: &MechanismModel,
    frozen: &Frozen,
    stiffness: Option<&Mat<f64>>,
) -> Result<Vec<f64>, ModalError> {
    let (m, k_linear) = dense_mass_stiffness(model, frozen);
    let k = stiffness.unwrap_or(&k_linear);
    let omega2: Vec<f64> = match generalised_values(&m, k) {
        // M x = μ K x: ω² = 1/μ, the largest μ first.
        Some(mu) => mu?.iter().rev().map(|mu| 1.0 / mu).collect(),
        None => generalised_values(k, &m).ok_or(ModalError::MassNotPositiveDefinite)??,
    };
    Ok(omega2.into_iter().map(frequency_hz).collect())
}

/// The lowest `count` modes of (K, M) with their shapes and energy splits, with K = K_L
/// or the given stiffness (the `modes` command; a case needs only [`frequencies`]).
pub fn modes(
    model: &MechanismModel,
    frozen: &Frozen,
    stiffness: Option<&Mat<f64>>,
    count: usize,
) -> Result<Vec<Mode>, ModalError> {
    let (m, k_linear) = dense_mass_stiffness(model, frozen);
    let k = stiffness.unwrap_or(&k_linear);
    let n = model.n_dof();
    // ω² ascending, each with its shape's column in `x` and the divisor that
    // mass-normalises it (the shapes are built only for the `count` modes asked).
    let (omega2, x, columns): (Vec<f64>, Mat<f64>, Vec<(usize, f64)>) = match generalised(&m, k) {
        Some(result) => {
            // M x = μ K x, xᵀ K x = 1: ω² = 1/μ, and x/√μ is mass-normalised.
            let (mu, x) = result?;
            let omega2 = (0..n).rev().map(|i| 1.0 / mu[i]).collect();
            (omega2, x, (0..n).rev().map(|i| (i, mu[i].sqrt())).collect())
        }
        None => {
            let (lambda, x) = generalised(k, &m).ok_or(ModalError::MassNotPositiveDefinite)??;
            (lambda, x, (0..n).map(|i| (i, 1.0)).collect())
        }
    };
    let platform = model.layout.platform();
    let modes = (0..count.min(n))
        .map(|k| {
            let (i, divisor) = columns[k];
            let shape: Vec<f64> = (0..n).map(|r| x[(r, i)] / divisor).collect();
            let lambda = omega2[k];
            let [axial, bending, torsion] = strain_energy_split(frozen, &shape);
            let p = &shape[platform.clone()];
            let platform_kinetic: f64 = (0..6)
                .map(|a| {
                    (0..6)
                        .map(|b| p[a] * m[(platform.start + a, platform.start + b)] * p[b])
                        .sum::<f64>()
                })
                .sum();
            Mode {
                frequency_hz: frequency_hz(lambda),
                shape,
                axial,
                bending,
                torsion,
                platform: platform_kinetic,
            }
        })
        .collect();
    Ok(modes)
}

/// Fractions of ½φᵀK_Lφ in the elements' axial, bending and torsion parts.
pub fn strain_energy_split(frozen: &Frozen, shape: &[f64]) -> [f64; 3] {
    let mut parts = [0.0; 3];
    // δ_e = A_e φ, linear (a mode is a small motion: no second-order offsets).
    for limb in &frozen.limbs {
        super::pass::visit_locals(
            &limb.frame,
            &limb.nodes,
            &limb.elements,
            shape,
            |e, delta| {
                for (part, k) in parts.iter_mut().zip(e.matrices.element.stiffness_parts()) {
                    *part += 0.5 * super::element::dot(delta, &super::element::mat_vec(&k, delta));
                }
            },
        );
    }
    let total: f64 = parts.iter().sum();
    if total > 0.0 {
        parts.map(|p| p / total)
    } else {
        [0.0; 3]
    }
}
