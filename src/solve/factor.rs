//! The factorisation of the effective stiffness K*, cached for a whole time unit: sparse
//! Cholesky on the model's fixed structure (the symbolic analysis shared by every case
//! and thread with the same structure; the numeric factors rebuilt in place, without
//! allocating, in a per-worker buffer) or the dense reference. The sparse LLᵀ is our
//! row-run factorisation ([`super::row_llt`]); if it finds K* not positive
//! definite, faer's sparse LLᵀ and LDLᵀ are tried, and then dense LU, each counted.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LdltRef, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::{ColMut, Conj, Mat, MatMut, Par, Side};

use super::matrix::{Pattern, SymMatrix};
use super::row_llt::{RowLlt, RowLltStructure};

/// The symbolic analyses of one structure: faer's (AMD; its LLᵀ/LDLᵀ are the fallbacks)
/// and the row-run structure of the LLᵀ the sparse path uses.
#[derive(Debug)]
pub struct LltSymbolic {
    pub faer: SymbolicCholesky<usize>,
    pub rows: RowLltStructure,
}

impl LltSymbolic {
    pub fn new(pattern: &Pattern) -> Self {
        let faer = factorize_symbolic_cholesky(
            pattern.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .expect("a symbolic Cholesky of a valid structure");
        // faer's AMD order joins the candidates (`fwd[new] = old`).
        let amd: Vec<Vec<u32>> = faer
            .perm()
            .map(|p| p.arrays().0.iter().map(|&i| i as u32).collect())
            .into_iter()
            .collect();
        let rows = RowLltStructure::new(pattern, &amd);
        LltSymbolic { faer, rows }
    }
}

/// Symbolic factorisations by structure, shared read-only across cases and threads.
#[derive(Debug, Default)]
pub struct LltSymbolicCache {
    entries: Mutex<HashMap<Arc<Pattern>, Arc<LltSymbolic>>>,
}

impl LltSymbolicCache {
    pub fn get(&self, pattern: &Arc<Pattern>) -> Arc<LltSymbolic> {
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        entries
            .entry(pattern.clone())
            .or_insert_with(|| Arc::new(LltSymbolic::new(pattern)))
            .clone()
    }

    /// How many structures were analysed.
    pub fn len(&self) -> usize {
        self.entries.lock().map(|e| e.len()).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Which factorisation holds the current K*.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LltKind {
    Llt,
    Ldlt,
    Lu,
}

/// The factorisation failed in every form.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the effective stiffness is singular (no LLᵀ, LDLᵀ or LU factorisation)")]
pub struct LltError;

enum Numeric {
    Sparse {
        symbolic: Arc<LltSymbolic>,
        /// Our LLᵀ, used while `rows_hold` says it holds the current K*.
        rows: RowLlt,
        rows_hold: bool,
        /// Two right-hand sides of a multi-column solve.
        column: Vec<f64>,
        /// faer's factor values (the fallbacks).
        values: Vec<f64>,
        buffer: MemBuffer,
    },
    Dense {
        factor: Option<DenseFactor>,
    },
}

enum DenseFactor {
    Llt(faer::linalg::solvers::Llt<f64>),
    Ldlt(faer::linalg::solvers::Ldlt<f64>),
    Lu(faer::linalg::solvers::PartialPivLu<f64>),
}

/// A factorisation slot reused for every time unit of a case (and across cases).
pub struct Llt {
    numeric: Numeric,
    kind: LltKind,
    /// A dense LU of the sparse K* when neither sparse factorisation worked.
    sparse_lu: Option<faer::linalg::solvers::PartialPivLu<f64>>,
    n: usize,
}

/// Right-hand sides solved together at most (tangent vectors, twins).
pub const MAX_RHS: usize = 16;

impl Llt {
    pub fn sparse(symbolic: Arc<LltSymbolic>) -> Self {
        let f = &symbolic.faer;
        let n = f.nrows();
        let req = StackReq::any_of(&[
            f.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            f.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default()),
            f.solve_in_place_scratch::<f64>(MAX_RHS, Par::Seq),
        ]);
        let values = vec![0.0; f.len_val()];
        let rows = RowLlt::new(&symbolic.rows);
        Llt {
            numeric: Numeric::Sparse {
                symbolic,
                rows,
                rows_hold: false,
                column: vec![0.0; 2 * n],
                values,
                buffer: MemBuffer::new(req),
            },
            kind: LltKind::Llt,
            sparse_lu: None,
            n,
        }
    }

    pub fn dense(n: usize) -> Self {
        Llt {
            numeric: Numeric::Dense { factor: None },
            kind: LltKind::Llt,
            sparse_lu: None,
            n,
        }
    }

    /// Factorises `a` (the same kind and structure as this slot).
    pub fn factorise(&mut self, a: &SymMatrix) -> Result<LltKind, LltError> {
        self.sparse_lu = None;
        self.kind = match (&mut self.numeric, a) {
            (
                Numeric::Sparse {
                    symbolic,
                    rows,
                    rows_hold,
                    values,
                    buffer,
                    ..
                },
                SymMatrix::Sparse(m),
            ) => {
                *rows_hold = rows.factorise(&symbolic.rows, &m.values).is_ok();
                let symbolic = &symbolic.faer;
                // Ours; if it meets a pivot ≤ 0, faer's LLᵀ, LDLᵀ, then dense LU.
                let llt = *rows_hold
                    || symbolic
                        .factorize_numeric_llt(
                            values,
                            m.as_ref(),
                            Side::Lower,
                            Default::default(),
                            Par::Seq,
                            MemStack::new(buffer),
                            Default::default(),
                        )
                        .is_ok();
                if llt {
                    LltKind::Llt
                } else {
                    let ldlt_ok = symbolic
                        .factorize_numeric_ldlt(
                            values,
                            m.as_ref(),
                            Side::Lower,
                            Default::default(),
                            Par::Seq,
                            MemStack::new(buffer),
                            Default::default(),
                        )
                        .is_ok();
                    if ldlt_ok && values.iter().all(|v| v.is_finite()) {
                        LltKind::Ldlt
                    } else {
                        self.sparse_lu = Some(dense_lu(&a.to_dense())?);
                        LltKind::Lu
                    }
                }
            }
            (Numeric::Dense { factor }, SymMatrix::Dense(m)) => {
                if let Ok(llt) = m.llt(Side::Lower) {
                    *factor = Some(DenseFactor::Llt(llt));
                    LltKind::Llt
                } else if let Ok(ldlt) = m.ldlt(Side::Lower) {
                    *factor = Some(DenseFactor::Ldlt(ldlt));
                    LltKind::Ldlt
                } else {
                    *factor = Some(DenseFactor::Lu(dense_lu(m)?));
                    LltKind::Lu
                }
            }
            _ => panic!("factorisation slot and matrix of different kinds"),
        };
        Ok(self.kind)
    }

    /// The shared symbolic analyses of a sparse slot (`None` when dense).
    pub fn sparse_symbolic(&self) -> Option<&Arc<LltSymbolic>> {
        match &self.numeric {
            Numeric::Sparse { symbolic, .. } => Some(symbolic),
            Numeric::Dense { .. } => None,
        }
    }

    pub fn kind(&self) -> LltKind {
        self.kind
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Solves K* X = B in place for the columns of `rhs` (at most [`MAX_RHS`] at once on
    /// the sparse path).
    pub fn solve_mat(&mut self, rhs: MatMut<'_, f64>) {
        if let Some(lu) = &self.sparse_lu {
            lu.solve_in_place(rhs);
            return;
        }
        match &mut self.numeric {
            Numeric::Sparse {
                symbolic,
                rows,
                rows_hold,
                column,
                values,
                buffer,
            } => {
                if *rows_hold {
                    // Two columns at a time through `column` (faer's columns are strided
                    // views), the odd one alone.
                    let mut rhs = rhs;
                    let (first, second) = column.split_at_mut(self.n);
                    for j in (0..rhs.ncols()).step_by(2) {
                        copy_in(first, rhs.as_mut().col_mut(j));
                        if j + 1 < rhs.ncols() {
                            copy_in(second, rhs.as_mut().col_mut(j + 1));
                            rows.solve_two(&symbolic.rows, first, second);
                            copy_out(second, rhs.as_mut().col_mut(j + 1));
                        } else {
                            rows.solve(&symbolic.rows, first);
                        }
                        copy_out(first, rhs.as_mut().col_mut(j));
                    }
                    return;
                }
                let symbolic = &symbolic.faer;
                let stack = MemStack::new(buffer);
                match self.kind {
                    LltKind::Ldlt => LdltRef::new(symbolic, values).solve_in_place_with_conj(
                        Conj::No,
                        rhs,
                        Par::Seq,
                        stack,
                    ),
                    _ => LltRef::new(symbolic, values).solve_in_place_with_conj(
                        Conj::No,
                        rhs,
                        Par::Seq,
                        stack,
                    ),
                }
            }
            Numeric::Dense { factor } => match factor {
                Some(DenseFactor::Llt(f)) => f.solve_in_place(rhs),
                Some(DenseFactor::Ldlt(f)) => f.solve_in_place(rhs),
                Some(DenseFactor::Lu(f)) => f.solve_in_place(rhs),
                None => panic!("solve before factorise"),
            },
        }
    }

    /// Solves K* x = a and K* y = b in place, together where that is faster (our LLᵀ:
    /// 1.2 times one solve, docs/PERFORMANCE.md); each result equals its own [`Self::solve`] bit for bit.
    pub fn solve_two(&mut self, a: &mut [f64], b: &mut [f64]) {
        if let Numeric::Sparse {
            symbolic,
            rows,
            rows_hold: true,
            ..
        } = &mut self.numeric
        {
            rows.solve_two(&symbolic.rows, a, b);
            return;
        }
        self.solve(a);
        self.solve(b);
    }

    /// Solves K* x = b in place.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        if let Numeric::Sparse {
            symbolic,
            rows,
            rows_hold: true,
            ..
        } = &mut self.numeric
        {
            rows.solve(&symbolic.rows, rhs);
            return;
        }
        let n = rhs.len();
        self.solve_mat(MatMut::from_column_major_slice_mut(rhs, n, 1));
    }
}

/// The last fallback: dense LU with partial pivoting, refused when U has a zero or
/// non-finite pivot.
fn dense_lu(m: &Mat<f64>) -> Result<faer::linalg::solvers::PartialPivLu<f64>, LltError> {
    let lu = m.partial_piv_lu();
    let pivots_ok = lu
        .U()
        .diagonal()
        .column_vector()
        .iter()
        .all(|d| d.is_finite() && *d != 0.0);
    if pivots_ok { Ok(lu) } else { Err(LltError) }
}

/// `buffer = column`.
fn copy_in(buffer: &mut [f64], column: ColMut<'_, f64>) {
    for (b, x) in buffer.iter_mut().zip(column.iter()) {
        *b = *x;
    }
}

/// `column = buffer`.
fn copy_out(buffer: &[f64], column: ColMut<'_, f64>) {
    for (x, b) in column.iter_mut().zip(buffer) {
        *x = *b;
    }
}
