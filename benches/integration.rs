//! Integration cost (docs/PERFORMANCE.md): µs per Newmark step of the baseline case
//! (eq21, steel, d = 20 mm, 36.64 kg, dt = 1e−4 s, 1 s simulated), linear and nonlinear,
//! sparse and dense; the tangent λ₁'s cost against the plain run; the factorisation and
//! solve of K* at 180 DOF and the per-step kernels; and the cost per step as the mesh
//! grows (3+3, 6+6, 12+12 elements per limb). One core (`--threads` does not apply: a
//! case runs on one thread). Quick smoke run: `cargo bench --bench integration -- factor`.

use std::sync::Arc;

use divan::Bencher;
use kedsweep::case::integrate;
use kedsweep::fem::system::MechanismSystem;
use kedsweep::solve::factor::{Llt, LltSymbolicCache, MAX_RHS};
use kedsweep::solve::matrix::{Pattern, SymMatrix};
use kedsweep::solve::newmark::NoObserver;
use kedsweep::solve::system::System;
use kedsweep::solve::tangent::{TangentSettings, Tangents};
use kedsweep::study::{ResolvedCase, Study};

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    divan::main();
}

fn case(extra: &str) -> ResolvedCase {
    Study::first_case(extra).expect("a valid test study")
}

/// One whole case of 1 s (10,000 steps): divide the time by 10,000 for µs per step.
#[divan::bench(args = ["nonlinear sparse", "linear sparse", "nonlinear dense", "linear dense"], sample_count = 3, sample_size = 1)]
fn baseline_one_second(bencher: Bencher, variant: &str) {
    let nonlinear = variant.starts_with("nonlinear");
    let solver = if variant.ends_with("dense") {
        "dense"
    } else {
        "sparse"
    };
    let c = case(&format!(
        "[simulation]\nnonlinear = {nonlinear}\nsolver = \"{solver}\"\n"
    ));
    let shared = integrate::Shared::default();
    let mut ws = None;
    bencher.bench_local(|| integrate::integrate(&c, &mut ws, &shared, &mut NoObserver));
}

/// The tangent λ₁ (MODEL.md §9, one vector, the default) against the plain nonlinear
/// run of the same 1 s baseline: issue 6's target is "with" ≤ 1.5 × "without".
#[divan::bench(args = ["without", "with"], sample_count = 3, sample_size = 1)]
fn lyapunov_one_second(bencher: Bencher, variant: &str) {
    let c = case("");
    let shared = integrate::Shared::default();
    let mut ws = None;
    bencher.bench_local(|| {
        let mut tangents = (variant == "with").then(|| {
            let settings = TangentSettings {
                renorm_steps: 10,
                transient: 0.1,
                seed: 1,
            };
            Tangents::new(180, 1, settings)
        });
        let riders = integrate::Riders {
            tangents: tangents.as_mut(),
            twin: None,
        };
        integrate::integrate_with(&c, None, &mut ws, &shared, &mut NoObserver, riders)
    });
}

/// 0.02 s (200 steps) at a growing mesh: divide by 200 for µs per step.
#[divan::bench(args = [3, 6, 12], consts = [false, true], sample_count = 5, sample_size = 1)]
fn mesh_per_200_steps<const DENSE: bool>(bencher: Bencher, elements: usize) {
    let solver = if DENSE { "dense" } else { "sparse" };
    let c = case(&format!(
        "[simulation]\nduration = 0.02\nsolver = \"{solver}\"\n[mechanism]\ncylinder_elements = {elements}\npiston_elements = {elements}\n"
    ));
    let shared = integrate::Shared::default();
    let mut ws = None;
    bencher.bench_local(|| integrate::integrate(&c, &mut ws, &shared, &mut NoObserver));
}

/// K* of the baseline at t = 0.5 s.
fn effective(dense: bool) -> (Arc<Pattern>, SymMatrix) {
    let c = case("");
    let mut system =
        MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).expect("baseline");
    system.begin_unit(0.5);
    let pattern = Arc::new(Pattern::from_entries(system.n_dof(), system.structure()));
    let (mut m, mut k) = (
        SymMatrix::zeros_like_pattern(&pattern, dense),
        SymMatrix::zeros_like_pattern(&pattern, dense),
    );
    system.mass(&mut m);
    system.tangent(&vec![1e-5; system.n_dof()], &mut k);
    let mut e = k.clone();
    e.assign_sum(1.0, &k, 4e8, &m);
    (pattern, e)
}

fn slot(pattern: &Arc<Pattern>, dense: bool) -> Llt {
    if dense {
        Llt::dense(pattern.n)
    } else {
        Llt::sparse(LltSymbolicCache::default().get(pattern))
    }
}

#[divan::bench(consts = [false, true])]
fn factor<const DENSE: bool>(bencher: Bencher) {
    let (pattern, e) = effective(DENSE);
    let mut f = slot(&pattern, DENSE);
    bencher.bench_local(|| f.factorise(&e).expect("SPD"));
}

#[divan::bench(args = [1, 2, MAX_RHS], consts = [false, true])]
fn solve<const DENSE: bool>(bencher: Bencher, rhs: usize) {
    let (pattern, e) = effective(DENSE);
    let mut f = slot(&pattern, DENSE);
    f.factorise(&e).expect("SPD");
    let mut b = faer::Mat::<f64>::from_fn(pattern.n, rhs, |i, j| ((i + j) as f64).sin());
    let mut columns: Vec<Vec<f64>> = (0..2)
        .map(|j| b.col(j.min(rhs - 1)).iter().copied().collect())
        .collect();
    match rhs {
        // The integrator's one- and two-column calls.
        1 => bencher.bench_local(|| f.solve(&mut columns[0])),
        2 => bencher.bench_local(|| {
            let (first, second) = columns.split_at_mut(1);
            f.solve_two(&mut first[0], &mut second[0])
        }),
        _ => bencher.bench_local(|| f.solve_mat(b.as_mut())),
    }
}

/// The per-step kernels of the baseline at t = 0.5 s: a sparse symmetric product
/// (K*, lower-triangle storage; two matrices; two matrices on two lanes, the step's and the
/// tangent vector's), the internal force, the matrix-free tangent product, the tangent
/// λ₁'s ΔK products and the load of one step.
#[divan::bench(args = ["mul", "mul_two", "mul_two_paired", "internal_force", "tangent_mul", "tangent_change_fresh", "tangent_change_cached", "load", "unit", "unit_refreeze"])]
fn kernel(bencher: Bencher, what: &str) {
    let c = case("");
    let mut system =
        MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).expect("baseline");
    system.begin_unit(0.5);
    let n = system.n_dof();
    let (_, e) = effective(false);
    let x: Vec<f64> = (0..n).map(|i| 1e-5 * (i as f64).sin()).collect();
    let (mut y, mut z) = (vec![0.0; n], vec![0.0; n]);
    match what {
        "mul" => bencher.bench_local(|| e.mul(&x, &mut y)),
        "mul_two" => bencher.bench_local(|| e.mul_two(&x, &e, &x, &mut y, &mut z)),
        "mul_two_paired" => {
            let pairs: Vec<[f64; 2]> = x.iter().map(|&v| [v, -v]).collect();
            let (mut y2, mut z2) = (vec![[0.0; 2]; n], vec![[0.0; 2]; n]);
            bencher.bench_local(|| e.mul_two_paired(&pairs, &e, &pairs, &mut y2, &mut z2))
        }
        "internal_force" => bencher.bench_local(|| system.internal_force(&x, &mut y)),
        "tangent_mul" => bencher.bench_local(|| system.tangent_mul(&x, &x, &mut y)),
        // The tangent λ₁'s refinement products ΔK y = (K_T(q) − K_T(q_F)) y: at a new q
        // (the first of a step: N, b and the ends at q in the same pass; two states
        // alternate so that every call is fresh) and at a cached one (the check).
        "tangent_change_fresh" | "tangent_change_cached" => {
            let q_f: Vec<f64> = x.iter().map(|v| 0.5 * v).collect();
            let q2: Vec<f64> = x.iter().map(|v| 1.01 * v).collect();
            let fresh = what == "tangent_change_fresh";
            let mut flip = false;
            let mut work = vec![0.0; n];
            bencher.bench_local(|| {
                flip = fresh && !flip;
                let q = if flip { &q2 } else { &x };
                system.tangent_change_mul(q, &q_f, &x, &mut y, &mut work)
            })
        }
        // A time unit's matrices: refreeze at t, then M, K_L and K_T assembled into the
        // sparse pattern ("unit"), or the refreeze alone.
        "unit" | "unit_refreeze" => {
            let pattern = Arc::new(Pattern::from_entries(n, system.structure()));
            let mut matrices: Vec<SymMatrix> = (0..3)
                .map(|_| SymMatrix::zeros_like_pattern(&pattern, false))
                .collect();
            let assemble = what == "unit";
            bencher.bench_local(|| {
                system.begin_unit(0.5);
                if assemble {
                    for m in matrices.iter_mut() {
                        m.clear();
                    }
                    system.mass(&mut matrices[0]);
                    system.linear_stiffness(&mut matrices[1]);
                    system.tangent(&x, &mut matrices[2]);
                }
            })
        }
        _ => bencher.bench_local(|| system.load(0.5005, &mut y)),
    }
}
