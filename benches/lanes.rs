//! Issue 18's go/no-go for several cases per core in lockstep (docs/PERFORMANCE.md): the
//! batched kernels alone — factorise K*, two solves and one internal-force element pass —
//! for W = 4 cases of one mesh (diameters 12, 20, 31 (aluminium), 40 mm; K* at t = 0.5 s)
//! as one lane pass (`RowLltLanes`, `LimbLanes`) against 4 sequential scalar calls of the
//! same kernels (`RowLlt`, `FrozenLimb::element_pass`), and against one case's scalar
//! kernels with its data warm (×4: the conservative comparison). Both give the same bits (tests/
//! lanes.rs). Also the tangent refinement's ΔK product, lanes against the cases in turn
//! (`tangent_change_four_cases`). One core. `cargo bench --bench lanes`.

use std::path::Path;
use std::sync::Arc;

use divan::Bencher;
use kedsweep::fem::model::{Frozen, MechanismModel};
use kedsweep::fem::pass_lanes::LimbLanes;
use kedsweep::fem::system::MechanismSystem;
use kedsweep::solve::matrix::{Pattern, SymMatrix};
use kedsweep::solve::row_llt::lanes::RowLltLanes;
use kedsweep::solve::row_llt::{RowLlt, RowLltStructure};
use kedsweep::solve::system::System;
use kedsweep::study::{LoadOptions, Study};

const W: usize = 4;
/// The widest batch measured (`lanes_width`).
const MAX_W: usize = 8;

fn main() {
    divan::main();
}

/// The eight cases' (the first four: the go/no-go's) frozen models at t = 0.5 s, K* values, a state and a right-hand side.
struct Fixture {
    frozen: Vec<Frozen>,
    structure: RowLltStructure,
    values: Vec<Vec<f64>>,
    q: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
}

fn fixture() -> Fixture {
    let study = Study::from_text(
        Path::new("lanes.toml"),
        "name = \"lanes\"\n[[case]]\ndiameter = 0.012\n[[case]]\ndiameter = 0.02\n[[case]]\ndiameter = 0.031\nmaterial = \"aluminium\"\n[[case]]\ndiameter = 0.04\n[[case]]\ndiameter = 0.015\n[[case]]\ndiameter = 0.025\nmaterial = \"aluminium\"\n[[case]]\ndiameter = 0.035\n[[case]]\ndiameter = 0.018\n".into(),
        &LoadOptions::default(),
    )
    .expect("a valid study");
    let models: Vec<MechanismModel> = (0..MAX_W)
        .map(|w| MechanismModel::new(&study.cases[w].mechanism().expect("a mechanism")))
        .collect();
    let mut values = Vec::new();
    let mut pattern = None;
    for model in &models {
        let mut system = MechanismSystem::with_rayleigh(model.clone(), (0.0, 0.0));
        system.begin_unit(0.5);
        let p: &Arc<Pattern> = pattern.get_or_insert_with(|| {
            Arc::new(Pattern::from_entries(system.n_dof(), system.structure()))
        });
        let (mut m, mut k) = (
            SymMatrix::zeros_like_pattern(p, false),
            SymMatrix::zeros_like_pattern(p, false),
        );
        system.mass(&mut m);
        system.tangent(&vec![1e-5; system.n_dof()], &mut k);
        let mut e = k.clone();
        e.assign_sum(1.0, &k, 4e8, &m);
        let SymMatrix::Sparse(s) = e else {
            unreachable!("a sparse K*")
        };
        values.push(s.values);
    }
    let pattern = pattern.expect("the cases");
    let n = pattern.n;
    let wave = |w: usize, scale: f64| -> Vec<f64> {
        (0..n)
            .map(|i| scale * ((i * (w + 1)) as f64 * 0.37).sin())
            .collect()
    };
    Fixture {
        frozen: models.iter().map(|m| m.freeze(&m.pose(0.5))).collect(),
        structure: RowLltStructure::new(&pattern, &[]),
        values,
        q: (0..MAX_W).map(|w| wave(w, 1e-4)).collect(),
        b: (0..MAX_W).map(|w| wave(w, 1.0)).collect(),
    }
}

fn interleave<const W: usize>(columns: &[Vec<f64>]) -> Vec<[f64; W]> {
    (0..columns[0].len())
        .map(|i| std::array::from_fn(|w| columns[w][i]))
        .collect()
}

/// What is timed: "factorise", "solve" (one), "internal force" (one pass over the five
/// limbs), or "all" (factorise + two solves + one pass: the go/no-go set).
const KERNELS: [&str; 4] = ["all", "factorise", "solve", "internal force"];

/// One case's kernels alone, scalar, its data warm in cache (the scalar integrator stays
/// on one case for its whole run): ×4 for four cases.
#[divan::bench(args = KERNELS, sample_count = 1000, sample_size = 10)]
fn scalar_one_case(bencher: Bencher, kernel: &str) {
    let f = fixture();
    let s = &f.structure;
    let w = 1; // d = 20 mm, the baseline
    let mut factor = RowLlt::new(s);
    factor.factorise(s, &f.values[w]).expect("SPD");
    let (mut x, mut out) = (f.b[w].clone(), vec![0.0; s.n()]);
    bencher.bench_local(|| {
        if matches!(kernel, "all" | "factorise") {
            factor.factorise(s, &f.values[w]).expect("SPD");
        }
        if matches!(kernel, "all" | "solve") {
            x.copy_from_slice(&f.b[w]);
            factor.solve(s, &mut x);
        }
        if kernel == "all" {
            factor.solve(s, &mut x);
        }
        if matches!(kernel, "all" | "internal force") {
            out.fill(0.0);
            for limb in &f.frozen[w].limbs {
                limb.element_pass([&f.q[w]], &mut out, |e, [d]| {
                    e.matrices.internal_force(d, true).0
                });
            }
        }
    });
}

/// Four cases one after the other, scalar (each call finds the previous case's data in
/// cache, not its own).
#[divan::bench(args = KERNELS, sample_count = 1000, sample_size = 10)]
fn scalar_four_cases(bencher: Bencher, kernel: &str) {
    let f = fixture();
    let s = &f.structure;
    let mut factors: Vec<RowLlt> = (0..W).map(|_| RowLlt::new(s)).collect();
    for (factor, v) in factors.iter_mut().zip(&f.values) {
        factor.factorise(s, v).expect("SPD");
    }
    let (mut x, mut out) = (f.b.clone(), vec![vec![0.0; s.n()]; W]);
    bencher.bench_local(|| {
        for w in 0..W {
            if matches!(kernel, "all" | "factorise") {
                factors[w].factorise(s, &f.values[w]).expect("SPD");
            }
            if matches!(kernel, "all" | "solve") {
                x[w].copy_from_slice(&f.b[w]);
                factors[w].solve(s, &mut x[w]);
            }
            if kernel == "all" {
                factors[w].solve(s, &mut x[w]);
            }
            if matches!(kernel, "all" | "internal force") {
                out[w].fill(0.0);
                for limb in &f.frozen[w].limbs {
                    limb.element_pass([&f.q[w]], &mut out[w], |e, [d]| {
                        e.matrices.internal_force(d, true).0
                    });
                }
            }
        }
    });
}

/// The same four cases as the lanes of one pass.
#[divan::bench(args = KERNELS, sample_count = 1000, sample_size = 10)]
fn lanes_four_cases(bencher: Bencher, kernel: &str) {
    let f = fixture();
    let s = &f.structure;
    let values = interleave(&f.values);
    let (q, b) = (interleave(&f.q), interleave(&f.b));
    let limbs: Vec<LimbLanes<W>> = (0..5)
        .map(|l| LimbLanes::of(std::array::from_fn(|w| &f.frozen[w].limbs[l])).expect("one shape"))
        .collect();
    let mut factor = RowLltLanes::<W>::new(s);
    factor.factorise(s, &values).expect("SPD");
    let (mut x, mut out) = (b.clone(), vec![[0.0; W]; s.n()]);
    bencher.bench_local(|| {
        if matches!(kernel, "all" | "factorise") {
            factor.factorise(s, &values).expect("SPD");
        }
        if matches!(kernel, "all" | "solve") {
            x.copy_from_slice(&b);
            factor.solve(s, &mut x);
        }
        if kernel == "all" {
            factor.solve(s, &mut x);
        }
        if matches!(kernel, "all" | "internal force") {
            out.fill([0.0; W]);
            for limb in &limbs {
                limb.add_internal_force(&q, &mut out);
            }
        }
    });
}

/// The go/no-go set (factorise + two solves + one pass) for W = 2, 4, 8 cases as lanes:
/// against W × `scalar_one_case` "all", which batch width pays.
#[divan::bench(consts = [2, 4, 8], sample_count = 1000, sample_size = 10)]
fn lanes_width<const WIDTH: usize>(bencher: Bencher) {
    let f = fixture();
    let s = &f.structure;
    let values = interleave::<WIDTH>(&f.values);
    let (q, b) = (interleave::<WIDTH>(&f.q), interleave::<WIDTH>(&f.b));
    let limbs: Vec<LimbLanes<WIDTH>> = (0..5)
        .map(|l| LimbLanes::of(std::array::from_fn(|w| &f.frozen[w].limbs[l])).expect("one shape"))
        .collect();
    let mut factor = RowLltLanes::<WIDTH>::new(s);
    let (mut x, mut out) = (b.clone(), vec![[0.0; WIDTH]; s.n()]);
    bencher.bench_local(|| {
        factor.factorise(s, &values).expect("SPD");
        x.copy_from_slice(&b);
        factor.solve(s, &mut x);
        factor.solve(s, &mut x);
        out.fill([0.0; WIDTH]);
        for limb in &limbs {
            limb.add_internal_force(&q, &mut out);
        }
    });
}

/// The tangent refinement's ΔK x = (K_T(q) − K_T(q_ref)) x (second-order joint map) for
/// the four go/no-go cases at one state, cached as on a converged step (N, b and the ends
/// at both states known; only the products are timed): each case's
/// `tangent_change_mul` in turn against one lane product (`ChangeLanes::mul`). The two
/// give the same bits (tests/lanes.rs).
#[divan::bench(args = ["scalar, in turn", "lanes"], sample_count = 1000, sample_size = 10)]
fn tangent_change_four_cases(bencher: Bencher, variant: &str) {
    use kedsweep::fem::force_lanes::MechanismLanes;
    use kedsweep::solve::lockstep::LaneSystem;
    let f = fixture();
    let n = f.q[0].len();
    let mut systems: Vec<MechanismSystem> = fixture_models()
        .iter()
        .map(|model| MechanismSystem::with_rayleigh(model.clone(), (0.0, 0.0)))
        .collect();
    let mut load = vec![0.0; n];
    let q_ref: Vec<Vec<f64>> = f.q[..W]
        .iter()
        .map(|q| q.iter().map(|v| 0.5 * v).collect())
        .collect();
    for (w, s) in systems.iter_mut().enumerate() {
        s.begin_unit(0.5);
        s.load(0.5, &mut load);
        let pattern = Arc::new(Pattern::from_entries(n, s.structure()));
        let mut sink = SymMatrix::zeros_like_pattern(&pattern, false);
        s.tangent(&q_ref[w], &mut sink); // the reference's loads
        s.load(0.5001, &mut load);
    }
    let by_lane: [&MechanismSystem; W] = std::array::from_fn(|w| &systems[w]);
    let mut lanes = MechanismLanes::<W>::of(by_lane).expect("one mesh");
    let x = &f.b[..W];
    let (mut out, mut work) = (vec![vec![0.0; n]; W], vec![0.0; n]);
    let mut product = |out: &mut [Vec<f64>]| match variant {
        "lanes" => {
            let states = (
                std::array::from_fn(|w| &f.q[w][..]),
                std::array::from_fn(|w| &q_ref[w][..]),
            );
            let xs = std::array::from_fn(|w| Some(&x[w][..]));
            let mut outs = out.iter_mut();
            let outs = std::array::from_fn(|_| Some(&mut outs.next().expect("W outputs")[..]));
            <MechanismSystem as LaneSystem<W>>::tangent_change_lanes(
                &mut lanes, by_lane, states, xs, outs,
            );
        }
        _ => {
            for w in 0..W {
                by_lane[w].tangent_change_mul(&f.q[w], &q_ref[w], &x[w], &mut out[w], &mut work);
            }
        }
    };
    product(&mut out); // the states computed once: what follows is cached
    bencher.bench_local(|| product(&mut out));
}

/// The go/no-go cases' models (as `fixture`'s systems are built from).
fn fixture_models() -> &'static [MechanismModel] {
    static MODELS: std::sync::OnceLock<Vec<MechanismModel>> = std::sync::OnceLock::new();
    MODELS.get_or_init(|| {
        let study = Study::from_text(
            Path::new("lanes.toml"),
            "name = \"lanes\"\n[[case]]\ndiameter = 0.012\n[[case]]\ndiameter = 0.02\n[[case]]\ndiameter = 0.031\nmaterial = \"aluminium\"\n[[case]]\ndiameter = 0.04\n".into(),
            &LoadOptions::default(),
        )
        .expect("a valid study");
        (0..W)
            .map(|w| MechanismModel::new(&study.cases[w].mechanism().expect("a mechanism")))
            .collect()
    })
}

/// The lockstep Newton's first solve and the tangent's first solve of four cases: two lane
/// solves, or one paired lane solve (`RowLltLanes::solve_two`, what the batch does).
#[divan::bench(args = ["two solves", "one paired solve"], sample_count = 1000, sample_size = 10)]
fn lanes_first_solves(bencher: Bencher, variant: &str) {
    let f = fixture();
    let s = &f.structure;
    let values = interleave(&f.values);
    let b = interleave::<W>(&f.b);
    let mut factor = RowLltLanes::<W>::new(s);
    factor.factorise(s, &values).expect("SPD");
    let (mut x, mut y) = (b.clone(), b.clone());
    bencher.bench_local(|| {
        x.copy_from_slice(&b);
        y.copy_from_slice(&b);
        if variant == "two solves" {
            factor.solve(s, &mut x);
            factor.solve(s, &mut y);
        } else {
            factor.solve_two(s, &mut x, &mut y);
        }
    });
}

/// A step's load Q(t) of four cases (the go/no-go's models in the unit from 0.5 s): each
/// system's `load` in turn against one lane load (`LaneSystem::load_lanes`, the same bits:
/// tests/lanes.rs).
#[divan::bench(args = ["scalar, in turn", "lanes"], sample_count = 1000, sample_size = 10)]
fn load_four_cases(bencher: Bencher, variant: &str) {
    use kedsweep::fem::force_lanes::MechanismLanes;
    use kedsweep::solve::lockstep::LaneSystem;
    let mut systems: Vec<MechanismSystem> = fixture_models()
        .iter()
        .map(|model| MechanismSystem::with_rayleigh(model.clone(), (0.0, 0.0)))
        .collect();
    let n = systems[0].n_dof();
    for s in systems.iter_mut() {
        s.begin_unit(0.5);
    }
    let mut lanes = {
        let by_lane: [&MechanismSystem; W] = std::array::from_fn(|w| &systems[w]);
        MechanismLanes::<W>::of(by_lane).expect("one mesh")
    };
    let mut out = vec![vec![0.0; n]; W];
    let mut batch = systems.iter_mut();
    let mut batch: [&mut MechanismSystem; W] =
        std::array::from_fn(|_| batch.next().expect("W systems"));
    bencher.bench_local(|| match variant {
        "lanes" => {
            let mut outs = out.iter_mut();
            let outs = std::array::from_fn(|_| Some(&mut outs.next().expect("W outputs")[..]));
            <MechanismSystem as LaneSystem<W>>::load_lanes(&mut lanes, &mut batch, 0.5003, outs)
        }
        _ => {
            for (s, out) in batch.iter_mut().zip(out.iter_mut()) {
                s.load(0.5003, out);
            }
            true
        }
    });
}
