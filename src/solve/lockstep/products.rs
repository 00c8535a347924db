//! The unit's M and C of W cases as lanes, and the Step-5 product M u, C w of a batch in
//! one pass over the shared structure: lane l of each result is bit for bit what
//! [`SymMatrix::mul_two`] gives case l (the same loops with every scalar operation on W
//! lanes; docs/LOCKSTEP.md, rule 2).

use crate::solve::lanes::{LaneVec, Lanes};
use crate::solve::matrix::{Pattern, SymMatrix};

/// `out[k][l] = values of matrix l at position k`, the lane layout of W matrices on one
/// pattern (all sparse).
pub fn interleave_values<const W: usize>(matrices: [&SymMatrix; W], out: &mut [Lanes<W>]) {
    for (l, m) in matrices.into_iter().enumerate() {
        let SymMatrix::Sparse(m) = m else {
            unreachable!("a batch holds sparse matrices only");
        };
        for (o, v) in out.iter_mut().zip(&m.values) {
            o[l] = *v;
        }
    }
}

/// The unit's mass and damping matrices of a batch, lane by lane.
#[derive(Debug)]
pub struct UnitMatrices<const W: usize> {
    pub mass: LaneVec<W>,
    pub damping: LaneVec<W>,
}

impl<const W: usize> UnitMatrices<W> {
    pub fn new(nnz: usize) -> Self {
        UnitMatrices {
            mass: LaneVec::zeros(nnz),
            damping: LaneVec::zeros(nnz),
        }
    }

    /// `y1 = M x` and `y2 = C z` per lane, as [`SymMatrix::mul_two`] on the sparse path.
    pub fn mul_two(
        &self,
        p: &Pattern,
        x: &[Lanes<W>],
        z: &[Lanes<W>],
        y1: &mut [Lanes<W>],
        y2: &mut [Lanes<W>],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.mul_two_avx2(p, x, z, y1, y2) };
        }
        self.mul_two_any(p, x, z, y1, y2)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn mul_two_avx2(
        &self,
        p: &Pattern,
        x: &[Lanes<W>],
        z: &[Lanes<W>],
        y1: &mut [Lanes<W>],
        y2: &mut [Lanes<W>],
    ) {
        self.mul_two_any(p, x, z, y1, y2)
    }

    #[inline(always)]
    fn mul_two_any(
        &self,
        p: &Pattern,
        x: &[Lanes<W>],
        z: &[Lanes<W>],
        y1: &mut [Lanes<W>],
        y2: &mut [Lanes<W>],
    ) {
        let (s, o) = (&self.mass[..], &self.damping[..]);
        let n = p.n;
        let (x, z, y1, y2) = (&x[..n], &z[..n], &mut y1[..n], &mut y2[..n]);
        y1.fill([0.0; W]);
        y2.fill([0.0; W]);
        for j in 0..n {
            let (xj, zj, d) = (x[j], z[j], p.col_ptr[j]);
            let (a, b) = (s[d], o[d]);
            let mut acc1: Lanes<W> = std::array::from_fn(|l| a[l] * xj[l]);
            let mut acc2: Lanes<W> = std::array::from_fn(|l| b[l] * zj[l]);
            let (rows, range) = p.below_diagonal(j);
            let values = s[range.clone()].iter().zip(&o[range]);
            for (&i, (a, b)) in rows.iter().zip(values) {
                let i = i as usize;
                for l in 0..W {
                    y1[i][l] += a[l] * xj[l];
                    y2[i][l] += b[l] * zj[l];
                    acc1[l] += a[l] * x[i][l];
                    acc2[l] += b[l] * z[i][l];
                }
            }
            for l in 0..W {
                y1[j][l] += acc1[l];
                y2[j][l] += acc2[l];
            }
        }
    }
}
