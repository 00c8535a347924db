//! The global matrix of an interior element (both nodes free) by frame outer products,
//! the per-time-unit assembly's fast path.
//!
//! An interior element's map is `A = Λ` = the limb frame F (rows x, y, z in {A}) on each
//! of its four 3-vectors, so its global matrix is built of the 3×3 blocks `Fᵀ B F`. In
//! the element's own coordinates every 3×3 block B of M_e, K_L, K_b and G (MODEL.md §4)
//! is `diag(α, β, β)` plus a coupling `c` between the two bending planes
//! (`B[1][2] = c`, `B[2][1] = −c`: v–θz and w–θy with opposite signs). For an
//! orthonormal frame that block is `β I + (α − β) x xᵀ + c (y zᵀ − z yᵀ)`: nine entries
//! of three terms each instead of two 3×3 products. The nonlinear tangent adds a
//! rank-one term `(EA/L) b bᵀ`, whose global form is `(Λᵀ b)(Λᵀ b)ᵀ`.

use super::element::{Mat12, Vec12};
use crate::solve::matrix::Accumulate;
use crate::vec3::{M3, V3};

/// The limb frame's products every interior block uses.
#[derive(Debug, Clone)]
pub struct FrameProducts {
    pub(super) frame: [V3; 3],
    /// x xᵀ for the limb axis x.
    pub(super) axial: M3,
    /// y zᵀ − z yᵀ.
    pub(super) coupling: M3,
}

impl FrameProducts {
    pub fn new(frame: &[V3; 3]) -> Self {
        let [x, y, z] = *frame;
        FrameProducts {
            frame: *frame,
            axial: std::array::from_fn(|i| std::array::from_fn(|j| x[i] * x[j])),
            coupling: std::array::from_fn(|i| std::array::from_fn(|j| y[i] * z[j] - z[i] * y[j])),
        }
    }

    /// `Fᵀ B F` for the structured block of `k` at local rows `i0..i0+3`, columns
    /// `j0..j0+3`.
    fn block(&self, k: &Mat12, i0: usize, j0: usize) -> M3 {
        let (alpha, beta, c) = (k[i0][j0], k[i0 + 1][j0 + 1], k[i0 + 1][j0 + 2]);
        debug_assert!(
            k[i0 + 2][j0 + 2] == beta && k[i0 + 2][j0 + 1] == -c,
            "an element block without the bending planes' symmetry"
        );
        let d = alpha - beta;
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let identity = if i == j { beta } else { 0.0 };
                identity + d * self.axial[i][j] + c * self.coupling[i][j]
            })
        })
    }

    /// Λᵀ b: each of b's four 3-vectors back into {A}.
    fn rotate_back(&self, b: &Vec12) -> Vec12 {
        let f = &self.frame;
        std::array::from_fn(|i| {
            let (part, m) = (i / 3, i % 3);
            (0..3).map(|r| f[r][m] * b[3 * part + r]).sum()
        })
    }
}

/// `sink[cols, cols] += Λᵀ (k + scale · b bᵀ) Λ` for an interior element whose twelve
/// system DOFs are `cols` (its two nodes' u and θ in {A}). `k` is group-structured
/// (M_e, K_L, K_b + N G); `rank_one` is (EA/L, b) of the nonlinear tangent, if any.
pub fn scatter<A: Accumulate + ?Sized>(
    products: &FrameProducts,
    k: &Mat12,
    rank_one: Option<(f64, &Vec12)>,
    cols: &[usize],
    sink: &mut A,
) {
    let mut global = [[0.0; 12]; 12];
    for bi in 0..4 {
        for bj in 0..=bi {
            let block = products.block(k, 3 * bi, 3 * bj);
            for i in 0..3 {
                for j in 0..3 {
                    global[3 * bi + i][3 * bj + j] = block[i][j];
                }
            }
        }
    }
    if let Some((scale, b)) = rank_one {
        let g = products.rotate_back(b);
        for i in 0..12 {
            for j in 0..=i {
                global[i][j] += scale * g[i] * g[j];
            }
        }
    }
    for i in 0..12 {
        for j in 0..=i {
            let v = global[i][j];
            if v != 0.0 {
                sink.add_symmetric(cols[i], cols[j], v);
            }
        }
    }
}
