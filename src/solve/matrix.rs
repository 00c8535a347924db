//! Symmetric system matrices on a fixed structure: dense (the reference) or sparse
//! compressed columns holding the lower triangle. Values are rebuilt every time unit on
//! the same structure, so the sparse symbolic factorisation is computed once.

use std::sync::Arc;

use faer::Mat;
use faer::sparse::SparseColMatRef;

pub use super::pattern::{DIRECT_INDEX_MAX, Pattern};

/// Something a symmetric matrix can be assembled into. Assemblers add both (i, j) and
/// (j, i); lower-triangle storage keeps the one with i ≥ j.
pub trait Accumulate {
    fn add(&mut self, row: usize, col: usize, value: f64);
    /// Adds `value` at (row, col) and, off the diagonal, at (col, row): what a symmetric
    /// assembler adds; lower-triangle storage then looks up one position, not two.
    fn add_symmetric(&mut self, row: usize, col: usize, value: f64) {
        self.add(row, col, value);
        if row != col {
            self.add(col, row, value);
        }
    }
}

impl Accumulate for Mat<f64> {
    fn add(&mut self, row: usize, col: usize, value: f64) {
        self[(row, col)] += value;
    }
}

/// Values on a [`Pattern`].
#[derive(Debug, Clone)]
pub struct SparseSymmetric {
    pub pattern: Arc<Pattern>,
    pub values: Vec<f64>,
}

impl SparseSymmetric {
    pub fn zeros(pattern: Arc<Pattern>) -> Self {
        let values = vec![0.0; pattern.nnz()];
        SparseSymmetric { pattern, values }
    }

    pub fn as_ref(&self) -> SparseColMatRef<'_, usize, f64> {
        SparseColMatRef::new(self.pattern.symbolic(), &self.values)
    }
}

/// Values held as the lower triangle on a [`Pattern`] (a sparse matrix; one lane of
/// lane matrices): an assembler's (i, j) and (j, i) land on one value position.
pub trait LowerTriangle {
    fn pattern(&self) -> &Pattern;
    /// `values[k] += value`.
    fn add_at(&mut self, k: usize, value: f64);
}

impl<T: LowerTriangle> Accumulate for T {
    fn add_symmetric(&mut self, row: usize, col: usize, value: f64) {
        self.add(row.max(col), row.min(col), value);
    }

    fn add(&mut self, row: usize, col: usize, value: f64) {
        if row < col {
            return; // the mirror (col, row) carries it
        }
        let k = self.pattern().assembly_position(row, col);
        self.add_at(k, value);
    }
}

impl LowerTriangle for SparseSymmetric {
    fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    fn add_at(&mut self, k: usize, value: f64) {
        self.values[k] += value;
    }
}

/// A symmetric matrix, dense or sparse.
#[derive(Debug, Clone)]
pub enum SymMatrix {
    Dense(Mat<f64>),
    Sparse(SparseSymmetric),
}

impl SymMatrix {
    pub fn zeros_like_pattern(pattern: &Arc<Pattern>, dense: bool) -> Self {
        if dense {
            SymMatrix::Dense(Mat::zeros(pattern.n, pattern.n))
        } else {
            SymMatrix::Sparse(SparseSymmetric::zeros(pattern.clone()))
        }
    }

    pub fn clear(&mut self) {
        match self {
            SymMatrix::Dense(m) => m.fill(0.0),
            SymMatrix::Sparse(s) => s.values.fill(0.0),
        }
    }

    /// `y = A x`.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        match self {
            SymMatrix::Dense(m) => {
                y.fill(0.0);
                for j in 0..m.ncols() {
                    let xj = x[j];
                    if xj != 0.0 {
                        for (i, yi) in y.iter_mut().enumerate() {
                            *yi += m[(i, j)] * xj;
                        }
                    }
                }
            }
            SymMatrix::Sparse(s) => {
                let p = &s.pattern;
                y.fill(0.0);
                for j in 0..p.n {
                    let xj = x[j];
                    let mut acc = s.values[p.col_ptr[j]] * xj;
                    let (rows, range) = p.below_diagonal(j);
                    for (&i, &v) in rows.iter().zip(&s.values[range]) {
                        let i = i as usize;
                        y[i] += v * xj;
                        acc += v * x[i];
                    }
                    y[j] += acc;
                }
            }
        }
    }

    /// `y1 = self·x` and `y2 = other·z` in one pass over a shared sparse structure.
    pub fn mul_two(&self, x: &[f64], other: &SymMatrix, z: &[f64], y1: &mut [f64], y2: &mut [f64]) {
        let (SymMatrix::Sparse(s), SymMatrix::Sparse(o)) = (self, other) else {
            self.mul(x, y1);
            other.mul(z, y2);
            return;
        };
        let p = &s.pattern;
        y1.fill(0.0);
        y2.fill(0.0);
        for j in 0..p.n {
            let (xj, zj, d) = (x[j], z[j], p.col_ptr[j]);
            let (mut acc1, mut acc2) = (s.values[d] * xj, o.values[d] * zj);
            let (rows, range) = p.below_diagonal(j);
            let values = s.values[range.clone()].iter().zip(&o.values[range]);
            for (&i, (&a, &b)) in rows.iter().zip(values) {
                let i = i as usize;
                y1[i] += a * xj;
                y2[i] += b * zj;
                acc1 += a * x[i];
                acc2 += b * z[i];
            }
            y1[j] += acc1;
            y2[j] += acc2;
        }
    }

    /// [`Self::mul_two`] for two pairs of vectors at once (lane l of `y1` is self·(lane l
    /// of `x`), of `y2` other·(lane l of `z`)): one pass over the structure and the values
    /// for both lanes, each lane bit for bit its own `mul_two`.
    pub fn mul_two_paired(
        &self,
        x: &[[f64; 2]],
        other: &SymMatrix,
        z: &[[f64; 2]],
        y1: &mut [[f64; 2]],
        y2: &mut [[f64; 2]],
    ) {
        let (SymMatrix::Sparse(s), SymMatrix::Sparse(o)) = (self, other) else {
            self.mul_lanes(x, y1);
            other.mul_lanes(z, y2);
            return;
        };
        let p = &s.pattern;
        let n = p.n;
        let (x, z, y1, y2) = (&x[..n], &z[..n], &mut y1[..n], &mut y2[..n]);
        y1.fill([0.0; 2]);
        y2.fill([0.0; 2]);
        for j in 0..n {
            let (xj, zj, d) = (x[j], z[j], p.col_ptr[j]);
            let (a, b) = (s.values[d], o.values[d]);
            let (mut acc1, mut acc2) = ([a * xj[0], a * xj[1]], [b * zj[0], b * zj[1]]);
            let (rows, range) = p.below_diagonal(j);
            let values = s.values[range.clone()].iter().zip(&o.values[range]);
            for (&i, (&a, &b)) in rows.iter().zip(values) {
                let i = i as usize;
                for l in 0..2 {
                    y1[i][l] += a * xj[l];
                    y2[i][l] += b * zj[l];
                    acc1[l] += a * x[i][l];
                    acc2[l] += b * z[i][l];
                }
            }
            for l in 0..2 {
                y1[j][l] += acc1[l];
                y2[j][l] += acc2[l];
            }
        }
    }

    /// `y = A x` lane by lane, as [`Self::mul`] (the dense path of the paired product).
    fn mul_lanes(&self, x: &[[f64; 2]], y: &mut [[f64; 2]]) {
        let SymMatrix::Dense(m) = self else {
            unreachable!("the sparse pair is handled by mul_two_paired");
        };
        y.fill([0.0; 2]);
        for j in 0..m.ncols() {
            for l in 0..2 {
                let xj = x[j][l];
                if xj != 0.0 {
                    for (i, yi) in y.iter_mut().enumerate() {
                        yi[l] += m[(i, j)] * xj;
                    }
                }
            }
        }
    }

    /// `self = a + α b + β c` for matrices of the same kind and structure.
    pub fn combine(&mut self, a: &SymMatrix, alpha: f64, b: &SymMatrix, beta: f64, c: &SymMatrix) {
        match (self, a, b, c) {
            (
                SymMatrix::Dense(out),
                SymMatrix::Dense(a),
                SymMatrix::Dense(b),
                SymMatrix::Dense(c),
            ) => {
                for j in 0..out.ncols() {
                    for i in 0..out.nrows() {
                        out[(i, j)] = a[(i, j)] + alpha * b[(i, j)] + beta * c[(i, j)];
                    }
                }
            }
            (
                SymMatrix::Sparse(out),
                SymMatrix::Sparse(a),
                SymMatrix::Sparse(b),
                SymMatrix::Sparse(c),
            ) => {
                for k in 0..out.values.len() {
                    out.values[k] = a.values[k] + alpha * b.values[k] + beta * c.values[k];
                }
            }
            _ => panic!("combine needs matrices of one kind"),
        }
    }

    /// `self = α a + β b` for matrices of the same kind and structure.
    pub fn assign_sum(&mut self, alpha: f64, a: &SymMatrix, beta: f64, b: &SymMatrix) {
        match (self, a, b) {
            (SymMatrix::Dense(out), SymMatrix::Dense(a), SymMatrix::Dense(b)) => {
                for j in 0..out.ncols() {
                    for i in 0..out.nrows() {
                        out[(i, j)] = alpha * a[(i, j)] + beta * b[(i, j)];
                    }
                }
            }
            (SymMatrix::Sparse(out), SymMatrix::Sparse(a), SymMatrix::Sparse(b)) => {
                for k in 0..out.values.len() {
                    out.values[k] = alpha * a.values[k] + beta * b.values[k];
                }
            }
            _ => panic!("assign_sum needs matrices of one kind"),
        }
    }

    /// As a dense matrix (for the dense fallback factorisations and diagnostics).
    pub fn to_dense(&self) -> Mat<f64> {
        match self {
            SymMatrix::Dense(m) => m.clone(),
            SymMatrix::Sparse(s) => {
                let p = &s.pattern;
                let mut m = Mat::zeros(p.n, p.n);
                for j in 0..p.n {
                    for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                        let i = p.row_idx[k];
                        m[(i, j)] = s.values[k];
                        m[(j, i)] = s.values[k];
                    }
                }
                m
            }
        }
    }
}

impl Accumulate for SymMatrix {
    fn add(&mut self, row: usize, col: usize, value: f64) {
        match self {
            SymMatrix::Dense(m) => m.add(row, col, value),
            SymMatrix::Sparse(s) => s.add(row, col, value),
        }
    }

    fn add_symmetric(&mut self, row: usize, col: usize, value: f64) {
        match self {
            SymMatrix::Dense(m) => m.add_symmetric(row, col, value),
            SymMatrix::Sparse(s) => s.add_symmetric(row, col, value),
        }
    }
}
