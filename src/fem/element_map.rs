//! The map from the system DOFs an element touches to its 12 local DOFs,
//! `δ_local = A q[cols]` with `A = Λ R_i` (MODEL.md §5), kept dense and by columns; the
//! element's force and matrices go back through Aᵀ.

use super::element::{Coupling, Mat12};
use crate::solve::matrix::Accumulate;

/// Most system DOFs one element depends on: 6 + 6 at two interior nodes, or 6 own + 3
/// rotations + 6 platform at the platform end.
pub const MAX_ELEMENT_COLS: usize = 18;

/// Most non-zeros in one column of A: a platform rotation moves the three translations
/// of the joint node and, at the UPU joint, its three rotations.
pub const MAX_COLUMN_ENTRIES: usize = 6;

/// `δ_local = A q[cols]` for one element. A is kept dense (`a`) and by columns, non-zeros
/// only (`entries`), which the kernels use: each column has at most six.
#[derive(Debug, Clone)]
pub struct ElementMap {
    pub cols: [usize; MAX_ELEMENT_COLS],
    pub n: usize,
    pub a: [[f64; MAX_ELEMENT_COLS]; 12],
    /// (local row, value) of the non-zeros of each column; `counts[c]` of them.
    pub entries: [[(usize, f64); MAX_COLUMN_ENTRIES]; MAX_ELEMENT_COLS],
    pub counts: [usize; MAX_ELEMENT_COLS],
    /// Whether `a`, `entries` and `counts` hold A. An interior element's map keeps only
    /// its columns (`cols`, `n`): its element passes and assembly go through its nodes'
    /// frames, so a unit does not rebuild a map no one reads.
    pub indexed: bool,
}

impl ElementMap {
    fn column(&self, c: usize) -> &[(usize, f64)] {
        &self.entries[c][..self.counts[c]]
    }

    fn check_indexed(&self) {
        assert!(
            self.indexed,
            "an interior element's map holds only its columns (its values go through the nodes' frames)"
        );
    }

    /// Fills `entries` from `a`.
    pub(super) fn index_columns(&mut self) {
        self.indexed = true;
        for c in 0..self.n {
            self.counts[c] = 0;
            for r in 0..12 {
                if self.a[r][c] != 0.0 {
                    assert!(
                        self.counts[c] < MAX_COLUMN_ENTRIES,
                        "a column of A with more than six non-zeros"
                    );
                    self.entries[c][self.counts[c]] = (r, self.a[r][c]);
                    self.counts[c] += 1;
                }
            }
        }
    }

    /// The element's local displacement from the system vector.
    pub fn local(&self, q: &[f64]) -> [f64; 12] {
        self.check_indexed();
        let mut delta = [0.0; 12];
        for c in 0..self.n {
            let x = q[self.cols[c]];
            for &(r, v) in self.column(c) {
                delta[r] += v * x;
            }
        }
        delta
    }

    /// `out[cols] += Aᵀ f`.
    pub fn scatter_force(&self, f: &[f64; 12], out: &mut [f64]) {
        self.check_indexed();
        for c in 0..self.n {
            out[self.cols[c]] += self.column(c).iter().map(|&(r, v)| v * f[r]).sum::<f64>();
        }
    }

    /// `sink[cols, cols] += Aᵀ K A` for a symmetric K: each pair (a, b) is computed once
    /// and written to both triangles, so the result is exactly symmetric.
    pub fn scatter_matrix<A: Accumulate + ?Sized>(
        &self,
        k: &Mat12,
        coupling: Coupling,
        sink: &mut A,
    ) {
        self.check_indexed();
        let n = self.n;
        // KA by the columns of A, then Aᵀ(KA) by the columns of A again.
        let mut ka = [[0.0; 12]; MAX_ELEMENT_COLS];
        for (c, column) in ka.iter_mut().enumerate().take(n) {
            for &(r, v) in self.column(c) {
                for &i in coupling.rows(r) {
                    column[i] += k[i][r] * v;
                }
            }
        }
        for a in 0..n {
            for b in a..n {
                let v: f64 = self.column(a).iter().map(|&(r, w)| w * ka[b][r]).sum();
                if v != 0.0 {
                    sink.add_symmetric(self.cols[a], self.cols[b], v);
                }
            }
        }
    }
}

impl ElementMap {
    pub(super) fn empty() -> Self {
        ElementMap {
            cols: [0; MAX_ELEMENT_COLS],
            n: 0,
            a: [[0.0; MAX_ELEMENT_COLS]; 12],
            entries: [[(0, 0.0); MAX_COLUMN_ENTRIES]; MAX_ELEMENT_COLS],
            counts: [0; MAX_ELEMENT_COLS],
            indexed: false,
        }
    }
}
