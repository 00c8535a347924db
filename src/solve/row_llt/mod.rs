//! The sparse path's LLᵀ of K*, compiled once per structure: an elimination order that
//! runs every chain (a limb) towards the densely coupled DOFs (the platform) and leaves
//! those last — no fill on a block-arrow pattern — then L stored by rows, each row's
//! off-diagonal entries in contiguous runs of columns, and a plan of the factorisation's
//! dot products as contiguous segments. The numeric factorisation and the two triangular
//! sweeps are then unit-stride loops without index searches (faer's general simplicial
//! code gathers through an index per entry). faer keeps the fallbacks (LDLᵀ, LU).

pub mod lanes;
mod structure;

pub use structure::RowLltStructure;

/// Σ a_k b_k in four partial sums (unit stride; the compiler vectorises it).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let split = a.len() / 4 * 4;
    let mut acc = [0.0f64; 4];
    for (x, y) in a[..split].chunks_exact(4).zip(b[..split].chunks_exact(4)) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in a[split..].iter().zip(&b[split..]) {
        sum += x * y;
    }
    sum
}

/// K* is not positive definite: the pivot of row `row` (elimination order) was `pivot`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotPositiveDefinite {
    pub row: usize,
    pub pivot: f64,
}

/// The numeric factor L on a shared [`RowLltStructure`], rebuilt in place.
#[derive(Debug)]
pub struct RowLlt {
    l: Vec<f64>,
    inverse_diagonal: Vec<f64>,
    work: Vec<f64>,
    /// Two right-hand sides interleaved, for [`RowLlt::solve_two`].
    pairs: Vec<[f64; 2]>,
}

impl RowLlt {
    pub fn new(s: &RowLltStructure) -> Self {
        RowLlt {
            l: vec![0.0; s.nnz()],
            inverse_diagonal: vec![0.0; s.n],
            work: vec![0.0; s.n],
            pairs: vec![[0.0; 2]; s.n],
        }
    }

    /// L Lᵀ = P A Pᵀ for `values` on the pattern `s` was built from (row by row:
    /// L_ij = (A_ij − Σ_k L_ik L_jk) / L_jj, L_ii = √(A_ii − Σ_k L_ik²)).
    pub fn factorise(
        &mut self,
        s: &RowLltStructure,
        values: &[f64],
    ) -> Result<(), NotPositiveDefinite> {
        let l = &mut self.l;
        l.fill(0.0);
        for (&p, &v) in s.a_to_l.iter().zip(values) {
            l[p as usize] = v;
        }
        for i in 0..s.n {
            let (lo, diag) = (s.row_ptr[i] as usize, s.row_ptr[i + 1] as usize - 1);
            for p in lo..diag {
                let mut sum = l[p];
                for g in &s.segments[s.seg_ptr[p] as usize..s.seg_ptr[p + 1] as usize] {
                    let (a, b, len) = (g.a as usize, g.b as usize, g.len as usize);
                    sum -= dot(&l[a..a + len], &l[b..b + len]);
                }
                l[p] = sum * self.inverse_diagonal[s.cols[p] as usize];
            }
            let pivot = l[diag] - dot(&l[lo..diag], &l[lo..diag]);
            if !(pivot > 0.0 && pivot.is_finite()) {
                return Err(NotPositiveDefinite { row: i, pivot });
            }
            l[diag] = pivot.sqrt();
            self.inverse_diagonal[i] = 1.0 / l[diag];
        }
        Ok(())
    }

    /// Solves A x = b in place (b in the pattern's order).
    pub fn solve(&mut self, s: &RowLltStructure, b: &mut [f64]) {
        let (l, w, inv) = (&self.l, &mut self.work, &self.inverse_diagonal);
        for (wi, &old) in w.iter_mut().zip(&s.order) {
            *wi = b[old as usize];
        }
        // L z = P b, row by row.
        for i in 0..s.n {
            let mut sum = w[i];
            for r in &s.runs[s.run_ptr[i] as usize..s.run_ptr[i + 1] as usize] {
                let (c, p, len) = (r.col as usize, r.pos as usize, r.len as usize);
                sum -= dot(&l[p..p + len], &w[c..c + len]);
            }
            w[i] = sum * inv[i];
        }
        // Lᵀ y = z, subtracting each solved row from the rows it reads.
        for i in (0..s.n).rev() {
            let x = w[i] * inv[i];
            w[i] = x;
            for r in &s.runs[s.run_ptr[i] as usize..s.run_ptr[i + 1] as usize] {
                let (c, p, len) = (r.col as usize, r.pos as usize, r.len as usize);
                for (wk, lk) in w[c..c + len].iter_mut().zip(&l[p..p + len]) {
                    *wk -= lk * x;
                }
            }
        }
        for (wi, &old) in w.iter().zip(&s.order) {
            b[old as usize] = *wi;
        }
    }

    /// Solves A x = b for two right-hand sides at once, in place: the same sweeps with
    /// both columns side by side, so each entry of L and each run is loaded once and the
    /// two columns' arithmetic fills both lanes of a vector (1.2 times one solve at 180
    /// DOF). Each column's result is the same, bit for bit, as from
    /// [`RowLlt::solve`].
    pub fn solve_two(&mut self, s: &RowLltStructure, b1: &mut [f64], b2: &mut [f64]) {
        let (l, w, inv) = (&self.l, &mut self.pairs, &self.inverse_diagonal);
        for (wi, &old) in w.iter_mut().zip(&s.order) {
            *wi = [b1[old as usize], b2[old as usize]];
        }
        for i in 0..s.n {
            let mut sum = w[i];
            for r in &s.runs[s.run_ptr[i] as usize..s.run_ptr[i + 1] as usize] {
                let (c, p, len) = (r.col as usize, r.pos as usize, r.len as usize);
                let d = dot_two(&l[p..p + len], &w[c..c + len]);
                sum = [sum[0] - d[0], sum[1] - d[1]];
            }
            w[i] = [sum[0] * inv[i], sum[1] * inv[i]];
        }
        for i in (0..s.n).rev() {
            let x = [w[i][0] * inv[i], w[i][1] * inv[i]];
            w[i] = x;
            for r in &s.runs[s.run_ptr[i] as usize..s.run_ptr[i + 1] as usize] {
                let (c, p, len) = (r.col as usize, r.pos as usize, r.len as usize);
                for (wk, lk) in w[c..c + len].iter_mut().zip(&l[p..p + len]) {
                    *wk = [wk[0] - lk * x[0], wk[1] - lk * x[1]];
                }
            }
        }
        for (wi, &old) in w.iter().zip(&s.order) {
            b1[old as usize] = wi[0];
            b2[old as usize] = wi[1];
        }
    }
}

/// [`dot`] of `a` with each column of the pairs `b`, in the same order of operations.
#[inline]
fn dot_two(a: &[f64], b: &[[f64; 2]]) -> [f64; 2] {
    let split = a.len() / 4 * 4;
    let mut acc = [[0.0f64; 2]; 4];
    for (x, y) in a[..split].chunks_exact(4).zip(b[..split].chunks_exact(4)) {
        for k in 0..4 {
            acc[k][0] += x[k] * y[k][0];
            acc[k][1] += x[k] * y[k][1];
        }
    }
    let mut sum = [0.0; 2];
    for c in 0..2 {
        sum[c] = (acc[0][c] + acc[1][c]) + (acc[2][c] + acc[3][c]);
    }
    for (x, y) in a[split..].iter().zip(&b[split..]) {
        sum[0] += x * y[0];
        sum[1] += x * y[1];
    }
    sum
}
