//! The sparse factorisation (our row-run LLᵀ, faer's fallbacks) against the dense faer
//! reference, on random SPD block-arrow and random sparse matrices and on the real effective
//! stiffness: ‖Ax − b‖ ≤ 1e−12 ‖b‖ n, solutions within 1e−12 of the largest component.

use std::path::Path;
use std::sync::Arc;

use kedsweep::fem::system::MechanismSystem;
use kedsweep::rng::SplitMix64;
use kedsweep::solve::factor::{Llt, LltKind, LltSymbolicCache};
use kedsweep::solve::matrix::{Accumulate, Pattern, SymMatrix};
use kedsweep::solve::row_llt::RowLlt;
use kedsweep::solve::system::System;
use kedsweep::study::{LoadOptions, Study};

/// Five banded chains (half-bandwidth 11) coupled through six last DOFs, made SPD by a
/// dominant diagonal.
fn block_arrow(rng: &mut SplitMix64, chain: usize) -> (Arc<Pattern>, Vec<(usize, usize, f64)>) {
    let n = 5 * chain + 6;
    let mut entries = Vec::new();
    for limb in 0..5 {
        let start = limb * chain;
        for i in 0..chain {
            for j in i.saturating_sub(11)..=i {
                let v = if i == j {
                    0.0
                } else {
                    2.0 * rng.next_f64() - 1.0
                };
                entries.push((start + i, start + j, v));
            }
            if i + 6 >= chain {
                for p in 0..6 {
                    entries.push((5 * chain + p, start + i, 2.0 * rng.next_f64() - 1.0));
                }
            }
        }
    }
    for p in 0..6 {
        for q in 0..=p {
            entries.push((
                5 * chain + p,
                5 * chain + q,
                if p == q { 0.0 } else { rng.next_f64() },
            ));
        }
    }
    // Diagonal dominance: each diagonal exceeds its row's absolute sum.
    let mut row_sum = vec![0.0; n];
    for &(i, j, v) in &entries {
        row_sum[i] += f64::abs(v);
        if i != j {
            row_sum[j] += f64::abs(v);
        }
    }
    for (i, s) in row_sum.iter().enumerate() {
        entries.push((i, i, s + 1.0 + rng.next_f64()));
    }
    let pattern = Arc::new(Pattern::from_entries(
        n,
        entries.iter().map(|&(i, j, _)| (i, j)),
    ));
    (pattern, entries)
}

fn fill(pattern: &Arc<Pattern>, entries: &[(usize, usize, f64)], dense: bool) -> SymMatrix {
    let mut m = SymMatrix::zeros_like_pattern(pattern, dense);
    for &(i, j, v) in entries {
        m.add(i, j, v);
        if i != j {
            m.add(j, i, v);
        }
    }
    m
}

fn check_residual(a: &SymMatrix, factor: &mut Llt, rng: &mut SplitMix64) {
    let n = factor.n();
    let b: Vec<f64> = (0..n).map(|_| 2.0 * rng.next_f64() - 1.0).collect();
    let mut x = b.clone();
    factor.solve(&mut x);
    let mut ax = vec![0.0; n];
    a.mul(&x, &mut ax);
    let r: f64 = ax
        .iter()
        .zip(&b)
        .map(|(p, q)| (p - q).powi(2))
        .sum::<f64>()
        .sqrt();
    let nb: f64 = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(
        r <= 1e-12 * nb * n as f64,
        "residual {r:e} for ‖b‖ {nb:e}, n {n}"
    );
}

#[test]
fn sparse_cholesky_solves_random_spd_block_arrow_matrices_like_dense() {
    let mut rng = SplitMix64::new(3);
    let cache = LltSymbolicCache::default();
    for chain in [20, 35, 70] {
        let (pattern, entries) = block_arrow(&mut rng, chain);
        let sparse = fill(&pattern, &entries, false);
        let dense = fill(&pattern, &entries, true);
        let mut fs = Llt::sparse(cache.get(&pattern));
        let mut fd = Llt::dense(pattern.n);
        assert_eq!(fs.factorise(&sparse), Ok(LltKind::Llt));
        assert_eq!(fd.factorise(&dense), Ok(LltKind::Llt));
        check_residual(&sparse, &mut fs, &mut rng);
        check_residual(&dense, &mut fd, &mut rng);
        // Both solve the same system to the same answer.
        let b: Vec<f64> = (0..pattern.n).map(|i| (i as f64).sin()).collect();
        let (mut xs, mut xd) = (b.clone(), b.clone());
        fs.solve(&mut xs);
        fd.solve(&mut xd);
        let diff = xs
            .iter()
            .zip(&xd)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let scale = xd.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(diff <= 1e-12 * scale, "{diff:e}");
    }
    assert_eq!(cache.len(), 3, "one symbolic analysis per structure");
}

/// The baseline mechanism (the default case).
fn baseline() -> MechanismSystem {
    let study = Study::from_text(
        Path::new("t.toml"),
        "name = \"t\"\n".into(),
        &LoadOptions::default(),
    )
    .unwrap();
    MechanismSystem::new(
        &study.cases[0].mechanism().unwrap(),
        &study.cases[0].params.damping,
    )
    .unwrap()
}

#[test]
fn sparse_cholesky_solves_the_real_effective_stiffness() {
    let mut system = baseline();
    let pattern = Arc::new(Pattern::from_entries(system.n_dof(), system.structure()));
    let cache = LltSymbolicCache::default();
    let mut rng = SplitMix64::new(9);
    let a0 = 1.0 / (0.25 * 1e-4 * 1e-4);
    for t in [0.0, 0.5, 1.0] {
        system.begin_unit(t);
        for dense in [false, true] {
            let (mut m, mut k) = (
                SymMatrix::zeros_like_pattern(&pattern, dense),
                SymMatrix::zeros_like_pattern(&pattern, dense),
            );
            system.mass(&mut m);
            system.tangent(&vec![1e-4; system.n_dof()], &mut k);
            let mut effective = k.clone();
            effective.assign_sum(1.0, &k, a0, &m);
            let mut f = if dense {
                Llt::dense(pattern.n)
            } else {
                Llt::sparse(cache.get(&pattern))
            };
            assert_eq!(f.factorise(&effective), Ok(LltKind::Llt));
            check_residual(&effective, &mut f, &mut rng);
        }
    }
}

#[test]
fn an_indefinite_matrix_falls_back_to_ldlt_and_is_counted_as_such() {
    let mut rng = SplitMix64::new(4);
    let (pattern, mut entries) = block_arrow(&mut rng, 20);
    // Flip the sign of one diagonal: still nonsingular, no longer positive definite.
    let last = entries.len() - 1;
    entries[last].2 = -entries[last].2;
    let a = fill(&pattern, &entries, false);
    let mut f = Llt::sparse(LltSymbolicCache::default().get(&pattern));
    let kind = f.factorise(&a).unwrap();
    assert_ne!(kind, LltKind::Llt);
    check_residual(&a, &mut f, &mut rng);
}

/// The pattern and K* = K_T + a0 M of the baseline at t = 0.5 s.
fn real_effective() -> (Arc<Pattern>, SymMatrix) {
    let mut system = baseline();
    system.begin_unit(0.5);
    let pattern = Arc::new(Pattern::from_entries(system.n_dof(), system.structure()));
    let (mut m, mut k) = (
        SymMatrix::zeros_like_pattern(&pattern, false),
        SymMatrix::zeros_like_pattern(&pattern, false),
    );
    system.mass(&mut m);
    system.tangent(&vec![1e-4; system.n_dof()], &mut k);
    let mut effective = k.clone();
    effective.assign_sum(1.0, &k, 4e8, &m);
    (pattern, effective)
}

#[test]
fn the_row_llt_order_adds_no_fill_on_block_arrow_patterns() {
    // The chain order (each chain from its far end, the coupling DOFs last) must keep L's
    // pattern equal to A's lower triangle, no larger than faer's AMD, and each row of L in
    // about one run of consecutive columns (what makes its loops unit-stride).
    let mut rng = SplitMix64::new(5);
    let cache = LltSymbolicCache::default();
    let (arrow, _) = block_arrow(&mut rng, 35);
    let (real, _) = real_effective();
    for pattern in [arrow, real] {
        let symbolic = cache.get(&pattern);
        let rows = &symbolic.rows;
        assert_eq!(rows.nnz(), pattern.nnz(), "no fill (n = {})", pattern.n);
        assert!(rows.nnz() <= symbolic.faer.len_val());
        assert!(
            rows.runs() <= pattern.n * 6 / 5,
            "{} runs for {} rows",
            rows.runs(),
            pattern.n
        );
    }
}

#[test]
fn the_row_llt_solves_random_sparse_spd_matrices_like_dense() {
    // Patterns without chains (random, 8 % dense) go through the same code in the order
    // with the least fill; one- and multi-column solves agree bit for bit.
    let mut rng = SplitMix64::new(11);
    for n in [1, 7, 60] {
        let mut entries = Vec::new();
        for i in 0..n {
            for j in 0..i {
                if rng.next_f64() < 0.08 {
                    entries.push((i, j, 2.0 * rng.next_f64() - 1.0));
                }
            }
        }
        let mut row_sum = vec![0.0; n];
        for &(i, j, v) in &entries {
            row_sum[i] += f64::abs(v);
            row_sum[j] += f64::abs(v);
        }
        for (i, s) in row_sum.iter().enumerate() {
            entries.push((i, i, s + 0.5));
        }
        let pattern = Arc::new(Pattern::from_entries(
            n,
            entries.iter().map(|&(i, j, _)| (i, j)),
        ));
        let sparse = fill(&pattern, &entries, false);
        let dense = fill(&pattern, &entries, true);
        let mut fs = Llt::sparse(LltSymbolicCache::default().get(&pattern));
        let mut fd = Llt::dense(n);
        assert_eq!(fs.factorise(&sparse), Ok(LltKind::Llt));
        assert_eq!(fd.factorise(&dense), Ok(LltKind::Llt));
        check_residual(&sparse, &mut fs, &mut rng);
        // Three columns: a pair solved together and the odd one alone.
        let b: Vec<f64> = (0..3 * n).map(|i| (i as f64).cos()).collect();
        let mut columns = faer::Mat::<f64>::from_fn(n, 3, |i, j| b[j * n + i]);
        fs.solve_mat(columns.as_mut());
        for j in 0..3 {
            let (mut xs, mut xd) = (
                b[j * n..(j + 1) * n].to_vec(),
                b[j * n..(j + 1) * n].to_vec(),
            );
            fs.solve(&mut xs);
            fd.solve(&mut xd);
            let scale = xd.iter().map(|v| v.abs()).fold(0.0, f64::max);
            for i in 0..n {
                assert!(
                    (xs[i] - xd[i]).abs() <= 1e-12 * scale,
                    "n {n}: {} vs {}",
                    xs[i],
                    xd[i]
                );
                assert_eq!(xs[i].to_bits(), columns[(i, j)].to_bits());
            }
        }
    }
}

#[test]
fn the_row_llt_refuses_an_indefinite_matrix_at_its_first_bad_pivot() {
    // Its LLᵀ must not succeed where none exists (the fallback test above relies on it).
    let (pattern, mut a) = real_effective();
    let symbolic = LltSymbolicCache::default().get(&pattern);
    let mut l = RowLlt::new(&symbolic.rows);
    let SymMatrix::Sparse(m) = &mut a else {
        unreachable!()
    };
    assert!(l.factorise(&symbolic.rows, &m.values).is_ok());
    let first_diagonal = pattern.col_ptr[7];
    m.values[first_diagonal] = -m.values[first_diagonal];
    let err = l.factorise(&symbolic.rows, &m.values).unwrap_err();
    assert!(err.pivot <= 0.0, "{err:?}");
}
