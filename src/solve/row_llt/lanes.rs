//! The row-run LLᵀ of W matrices of one structure at once, each value a lane
//! (`[f64; W]`): the same loops as [`super::RowLlt`] with every scalar operation done on W
//! lanes, which the compiler turns into vector instructions. Each lane follows the scalar
//! code's order of operations exactly (the four partial sums of `dot`, their pairing,
//! the tail), so lane k's factor and solutions are bit for bit those of the scalar
//! factorisation of matrix k. This is issue 18's go/no-go kernel for running several
//! cases per core in lockstep (`benches/lanes.rs`, docs/PERFORMANCE.md).

use super::{NotPositiveDefinite, RowLltStructure};
use crate::solve::lanes::{LaneVec, Lanes, array_of};

/// Σ a_k b_k per lane, in the scalar [`super::dot`]'s order.
#[inline(always)]
fn dot<const W: usize>(a: &[Lanes<W>], b: &[Lanes<W>]) -> Lanes<W> {
    let split = a.len() / 4 * 4;
    let mut acc = [[0.0f64; W]; 4];
    for (x, y) in a[..split].chunks_exact(4).zip(b[..split].chunks_exact(4)) {
        for k in 0..4 {
            for w in 0..W {
                acc[k][w] += x[k][w] * y[k][w];
            }
        }
    }
    let mut sum = [0.0; W];
    for w in 0..W {
        sum[w] = (acc[0][w] + acc[1][w]) + (acc[2][w] + acc[3][w]);
    }
    for (x, y) in a[split..].iter().zip(&b[split..]) {
        for w in 0..W {
            sum[w] += x[w] * y[w];
        }
    }
    sum
}

/// [`dot`] of `a` with `b1` and with `b2` in one sweep over `a`, each in [`dot`]'s order.
#[inline(always)]
fn dot_two<const W: usize>(a: &[Lanes<W>], b1: &[Lanes<W>], b2: &[Lanes<W>]) -> [Lanes<W>; 2] {
    let split = a.len() / 4 * 4;
    let mut acc = [[[0.0f64; W]; 4]; 2];
    let pairs = b1[..split].chunks_exact(4).zip(b2[..split].chunks_exact(4));
    for (x, (y, z)) in a[..split].chunks_exact(4).zip(pairs) {
        for k in 0..4 {
            for w in 0..W {
                acc[0][k][w] += x[k][w] * y[k][w];
                acc[1][k][w] += x[k][w] * z[k][w];
            }
        }
    }
    let mut sum = [[0.0; W]; 2];
    for (s, acc) in sum.iter_mut().zip(&acc) {
        for w in 0..W {
            s[w] = (acc[0][w] + acc[1][w]) + (acc[2][w] + acc[3][w]);
        }
    }
    for ((x, y), z) in a[split..].iter().zip(&b1[split..]).zip(&b2[split..]) {
        for w in 0..W {
            sum[0][w] += x[w] * y[w];
            sum[1][w] += x[w] * z[w];
        }
    }
    sum
}

/// `w − l x` per lane, as one value: the backward solve's update of an entry. Written
/// whole so that the compiler keeps each entry one vector operation and store (a loop over
/// the entries' lanes had its tail entries stored lane by lane, and the next row's vector
/// load of them then waited for those stores to retire instead of forwarding).
#[inline(always)]
fn minus_product<const W: usize>(w: Lanes<W>, l: Lanes<W>, x: Lanes<W>) -> Lanes<W> {
    std::array::from_fn(|k| w[k] - l[k] * x[k])
}

/// The numeric factors of W matrices on one [`RowLltStructure`].
#[derive(Debug)]
pub struct RowLltLanes<const W: usize> {
    l: LaneVec<W>,
    inverse_diagonal: LaneVec<W>,
    work: LaneVec<W>,
    /// The second right-hand side of [`RowLltLanes::solve_two`].
    work2: LaneVec<W>,
}

impl<const W: usize> RowLltLanes<W> {
    pub fn new(s: &RowLltStructure) -> Self {
        RowLltLanes {
            l: LaneVec::zeros(s.nnz()),
            inverse_diagonal: LaneVec::zeros(s.n),
            work: LaneVec::zeros(s.n),
            work2: LaneVec::zeros(s.n),
        }
    }

    /// Factorises the W matrices whose values (the pattern's order) are `values[..][w]`;
    /// the error names the first lane whose matrix is not positive definite. On x86-64
    /// with AVX2 the loops are compiled for it (no FMA: the bits stay the scalar code's).
    pub fn factorise(
        &mut self,
        s: &RowLltStructure,
        values: &[Lanes<W>],
    ) -> Result<(), (usize, NotPositiveDefinite)> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.factorise_avx2(s, values) };
        }
        self.factorise_any(s, values)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn factorise_avx2(
        &mut self,
        s: &RowLltStructure,
        values: &[Lanes<W>],
    ) -> Result<(), (usize, NotPositiveDefinite)> {
        self.factorise_any(s, values)
    }

    #[inline(always)]
    fn factorise_any(
        &mut self,
        s: &RowLltStructure,
        values: &[Lanes<W>],
    ) -> Result<(), (usize, NotPositiveDefinite)> {
        let l = &mut self.l;
        l.fill([0.0; W]);
        for (&p, v) in s.a_to_l.iter().zip(values) {
            l[p as usize] = *v;
        }
        for i in 0..s.n {
            let (lo, diag) = (s.row_ptr[i] as usize, s.row_ptr[i + 1] as usize - 1);
            for p in lo..diag {
                let mut sum = l[p];
                for g in &s.segments[s.seg_ptr[p] as usize..s.seg_ptr[p + 1] as usize] {
                    let (a, b, len) = (g.a as usize, g.b as usize, g.len as usize);
                    let d = dot(&l[a..a + len], &l[b..b + len]);
                    for w in 0..W {
                        sum[w] -= d[w];
                    }
                }
                let inv = self.inverse_diagonal[s.cols[p] as usize];
                l[p] = std::array::from_fn(|w| sum[w] * inv[w]);
            }
            let d = dot(&l[lo..diag], &l[lo..diag]);
            let pivot: Lanes<W> = std::array::from_fn(|w| l[diag][w] - d[w]);
            if let Some(w) = (0..W).find(|&w| !(pivot[w] > 0.0 && pivot[w].is_finite())) {
                return Err((
                    w,
                    NotPositiveDefinite {
                        row: i,
                        pivot: pivot[w],
                    },
                ));
            }
            l[diag] = pivot.map(f64::sqrt);
            self.inverse_diagonal[i] = l[diag].map(|v| 1.0 / v);
        }
        Ok(())
    }

    /// Solves A_w x_w = b_w for every lane, in place (b in the pattern's order).
    pub fn solve(&mut self, s: &RowLltStructure, b: &mut [Lanes<W>]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.solve_avx2(s, b) };
        }
        self.solve_any(s, b)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn solve_avx2(&mut self, s: &RowLltStructure, b: &mut [Lanes<W>]) {
        self.solve_any(s, b)
    }

    #[inline(always)]
    fn solve_any(&mut self, s: &RowLltStructure, b: &mut [Lanes<W>]) {
        let (l, w, inv) = (&self.l, &mut self.work, &self.inverse_diagonal);
        for (wi, &old) in w.iter_mut().zip(&s.order) {
            *wi = b[old as usize];
        }
        for i in 0..s.n {
            let mut sum = w[i];
            for r in &s.runs[s.run_ptr[i] as usize..s.run_ptr[i + 1] as usize] {
                let (c, p, len) = (r.col as usize, r.pos as usize, r.len as usize);
                let d = dot(&l[p..p + len], &w[c..c + len]);
                for k in 0..W {
                    sum[k] -= d[k];
                }
            }
            w[i] = std::array::from_fn(|k| sum[k] * inv[i][k]);
        }
        for i in (0..s.n).rev() {
            let x: Lanes<W> = std::array::from_fn(|k| w[i][k] * inv[i][k]);
            w[i] = x;
            for r in &s.runs[s.run_ptr[i] as usize..s.run_ptr[i + 1] as usize] {
                let (c, p, len) = (r.col as usize, r.pos as usize, r.len as usize);
                for (wk, lk) in w[c..c + len].iter_mut().zip(&l[p..p + len]) {
                    *wk = minus_product(*wk, *lk, x);
                }
            }
        }
        for (wi, &old) in w.iter().zip(&s.order) {
            b[old as usize] = *wi;
        }
    }

    /// Solves A_w x_w = b1_w and A_w y_w = b2_w for every lane, in place: the same sweeps
    /// with both right-hand sides side by side, so each entry of L is loaded once (the
    /// scalar [`super::RowLlt::solve_two`] on lanes). Each result is bit for bit
    /// [`Self::solve`]'s.
    pub fn solve_two(&mut self, s: &RowLltStructure, b1: &mut [Lanes<W>], b2: &mut [Lanes<W>]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.solve_two_avx2(s, b1, b2) };
        }
        self.solve_two_any(s, b1, b2)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn solve_two_avx2(&mut self, s: &RowLltStructure, b1: &mut [Lanes<W>], b2: &mut [Lanes<W>]) {
        self.solve_two_any(s, b1, b2)
    }

    #[inline(always)]
    fn solve_two_any(&mut self, s: &RowLltStructure, b1: &mut [Lanes<W>], b2: &mut [Lanes<W>]) {
        let (l, inv) = (&self.l, &self.inverse_diagonal);
        let (w1, w2) = (&mut self.work, &mut self.work2);
        for (i, &old) in s.order.iter().enumerate() {
            w1[i] = b1[old as usize];
            w2[i] = b2[old as usize];
        }
        for i in 0..s.n {
            let (mut sum1, mut sum2) = (w1[i], w2[i]);
            for r in &s.runs[s.run_ptr[i] as usize..s.run_ptr[i + 1] as usize] {
                let (c, p, len) = (r.col as usize, r.pos as usize, r.len as usize);
                let d = dot_two(&l[p..p + len], &w1[c..c + len], &w2[c..c + len]);
                for k in 0..W {
                    sum1[k] -= d[0][k];
                    sum2[k] -= d[1][k];
                }
            }
            w1[i] = array_of(|k| sum1[k] * inv[i][k]);
            w2[i] = array_of(|k| sum2[k] * inv[i][k]);
        }
        for i in (0..s.n).rev() {
            let x1: Lanes<W> = array_of(|k| w1[i][k] * inv[i][k]);
            let x2: Lanes<W> = array_of(|k| w2[i][k] * inv[i][k]);
            (w1[i], w2[i]) = (x1, x2);
            for r in &s.runs[s.run_ptr[i] as usize..s.run_ptr[i + 1] as usize] {
                let (c, p, len) = (r.col as usize, r.pos as usize, r.len as usize);
                let pairs = w1[c..c + len].iter_mut().zip(&mut w2[c..c + len]);
                for ((a, b), lk) in pairs.zip(&l[p..p + len]) {
                    *a = minus_product(*a, *lk, x1);
                    *b = minus_product(*b, *lk, x2);
                }
            }
        }
        for (i, &old) in s.order.iter().enumerate() {
            b1[old as usize] = w1[i];
            b2[old as usize] = w2[i];
        }
    }
}
