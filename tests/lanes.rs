//! The lane kernels of issue 18's go/no-go (several cases per core in lockstep): W = 4
//! cases of one structure in one pass must give each case's numbers bit for bit as its
//! own scalar pass does (the bit-identity rule: lanes never mix, no operation is
//! reordered). Compared with `to_bits`, so the tolerance is zero.

use kedsweep::fem::model::MechanismModel;
use kedsweep::fem::pass_lanes::LimbLanes;
use kedsweep::fem::system::MechanismSystem;
use kedsweep::rng::SplitMix64;
use kedsweep::solve::matrix::{Pattern, SymMatrix};
use kedsweep::solve::row_llt::lanes::RowLltLanes;
use kedsweep::solve::row_llt::{RowLlt, RowLltStructure};
use kedsweep::solve::system::System;
use kedsweep::study::{LoadOptions, Study};
use std::path::Path;
use std::sync::Arc;

const W: usize = 4;

/// Four cases of one mesh that differ in every element value (diameter and material) and
/// in their poses (trajectory: a map's exact zeros differ between lanes).
fn models() -> [MechanismModel; W] {
    let study = Study::from_text(
        Path::new("lanes.toml"),
        "name = \"lanes\"\n[[case]]\ndiameter = 0.012\n[[case]]\ndiameter = 0.02\ntrajectory = \"eq22\"\n[[case]]\ndiameter = 0.031\nmaterial = \"aluminium\"\ntrajectory = \"eq23\"\n[[case]]\ndiameter = 0.04\n".into(),
        &LoadOptions::default(),
    )
    .expect("a valid study");
    std::array::from_fn(|w| MechanismModel::new(&study.cases[w].mechanism().expect("a mechanism")))
}

/// W displacement vectors of n DOFs, uniform in ±`scale` (each case its own), and the
/// same as lanes.
fn displacements(n: usize, seed: u64, scale: f64) -> (Vec<Vec<f64>>, Vec<[f64; W]>) {
    let mut rng = SplitMix64::new(seed);
    let q: Vec<Vec<f64>> = (0..W)
        .map(|_| {
            (0..n)
                .map(|_| scale * (2.0 * rng.next_f64() - 1.0))
                .collect()
        })
        .collect();
    let lanes = (0..n).map(|i| std::array::from_fn(|w| q[w][i])).collect();
    (q, lanes)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn the_lane_pass_gives_each_case_its_own_internal_force_bit_for_bit() {
    let models = models();
    let frozen: Vec<_> = models.iter().map(|m| m.freeze(&m.pose(0.37))).collect();
    let n = models[0].n_dof();
    // Displacements of the size the limbs see (1e−4 m), different per case.
    let (q, q_lanes) = displacements(n, 7, 1e-4);
    let mut out_lanes = vec![[0.0; W]; n];
    let mut checked = 0;
    for limb in 0..5 {
        let lanes = LimbLanes::<W>::of(std::array::from_fn(|w| &frozen[w].limbs[limb]))
            .expect("one mesh: one shape");
        lanes.add_internal_force(&q_lanes, &mut out_lanes);
    }
    for w in 0..W {
        let mut out = vec![0.0; n];
        for limb in &frozen[w].limbs {
            limb.element_pass([&q[w]], &mut out, |e, [d]| {
                e.matrices.internal_force(d, true).0
            });
        }
        let lane: Vec<f64> = out_lanes.iter().map(|v| v[w]).collect();
        assert_eq!(bits(&lane), bits(&out), "lane {w}");
        assert!(out.iter().filter(|v| **v != 0.0).count() > n / 2);
        checked += 1;
    }
    assert_eq!(checked, W);
    // The lanes differ (the cases do): the comparison is not one case four times.
    assert_ne!(
        bits(&out_lanes.iter().map(|v| v[0]).collect::<Vec<_>>()),
        bits(&out_lanes.iter().map(|v| v[3]).collect::<Vec<_>>())
    );
}

#[test]
fn the_lane_factorisation_and_solve_give_each_matrix_its_own_bits() {
    // The real K* pattern (the baseline at t = 0.5 s) with four SPD value sets: K_T + c M
    // of four cases, c differing too.
    let models = models();
    let mut values: Vec<Vec<f64>> = Vec::new();
    let mut pattern: Option<Arc<Pattern>> = None;
    for (w, model) in models.iter().enumerate() {
        let mut system = MechanismSystem::with_rayleigh(model.clone(), (0.0, 0.0));
        system.begin_unit(0.5);
        let p = pattern
            .get_or_insert_with(|| {
                Arc::new(Pattern::from_entries(system.n_dof(), system.structure()))
            })
            .clone();
        let (mut m, mut k) = (
            SymMatrix::zeros_like_pattern(&p, false),
            SymMatrix::zeros_like_pattern(&p, false),
        );
        system.mass(&mut m);
        system.tangent(&vec![1e-5; system.n_dof()], &mut k);
        let mut e = k.clone();
        e.assign_sum(1.0, &k, 4e8 * (1.0 + w as f64), &m);
        let SymMatrix::Sparse(s) = e else {
            panic!("sparse")
        };
        values.push(s.values);
    }
    let pattern = pattern.unwrap();
    let s = RowLltStructure::new(&pattern, &[]);
    let lane_values: Vec<[f64; W]> = (0..values[0].len())
        .map(|i| std::array::from_fn(|w| values[w][i]))
        .collect();
    let mut lanes = RowLltLanes::<W>::new(&s);
    lanes.factorise(&s, &lane_values).expect("SPD");
    let n = pattern.n;
    let mut rng = SplitMix64::new(11);
    let b: Vec<Vec<f64>> = (0..W)
        .map(|_| (0..n).map(|_| rng.next_f64() - 0.5).collect())
        .collect();
    let mut b_lanes: Vec<[f64; W]> = (0..n).map(|i| std::array::from_fn(|w| b[w][i])).collect();
    let original = b_lanes.clone();
    lanes.solve(&s, &mut b_lanes);
    // The paired solve (Newton's and the tangent's first): each of its two right-hand
    // sides bit for bit its own solve, here the same b beside b reversed in order.
    let (mut first, mut second) = (
        original.clone(),
        original.iter().rev().copied().collect::<Vec<_>>(),
    );
    lanes.solve_two(&s, &mut first, &mut second);
    for w in 0..W {
        let mut scalar = RowLlt::new(&s);
        scalar.factorise(&s, &values[w]).expect("SPD");
        let mut x = b[w].clone();
        scalar.solve(&s, &mut x);
        let lane: Vec<f64> = b_lanes.iter().map(|v| v[w]).collect();
        assert_eq!(bits(&lane), bits(&x), "lane {w}");
        let paired: Vec<f64> = first.iter().map(|v| v[w]).collect();
        assert_eq!(bits(&paired), bits(&x), "lane {w}, first of a pair");
        let mut y: Vec<f64> = b[w].iter().rev().copied().collect();
        scalar.solve(&s, &mut y);
        let paired: Vec<f64> = second.iter().map(|v| v[w]).collect();
        assert_eq!(bits(&paired), bits(&y), "lane {w}, second of a pair");
    }
    // A lane that is not positive definite is named.
    let mut bad = lane_values.clone();
    for v in bad.iter_mut() {
        v[2] = -v[2];
    }
    assert_eq!(lanes.factorise(&s, &bad).map_err(|(w, _)| w), Err(2));
}

/// The four models' systems with joint map `map` (Rayleigh 0.5 1/s, 1e−5 s).
fn systems_with(map: kedsweep::fem::model::JointMap) -> Vec<MechanismSystem> {
    models()
        .into_iter()
        .map(|mut m| {
            m.joint_map = map;
            MechanismSystem::with_rayleigh(m, (0.5, 1e-5))
        })
        .collect()
}

/// [`systems_with`] in the unit from t = 0.37 s, loaded at 0.3705 s (each its own
/// end-node loads).
fn loaded_systems(map: kedsweep::fem::model::JointMap) -> Vec<MechanismSystem> {
    let mut systems = systems_with(map);
    let mut load = vec![0.0; systems[0].n_dof()];
    for s in systems.iter_mut() {
        s.begin_unit(0.37);
        s.load(0.3705, &mut load);
    }
    systems
}

/// The restoring force f_int(q) − (Q(q) − Q) + D q of the lockstep integrator's Newton,
/// with the second-order joint map (the default) and the first-order one: each lane bit
/// for bit its system's own `restoring_force`, with its own loads and D coefficients.
#[test]
fn the_lane_restoring_force_gives_each_case_its_own_bits_with_either_joint_map() {
    use kedsweep::fem::force_lanes::MechanismLanes;
    use kedsweep::fem::model::JointMap;
    use kedsweep::solve::system::Dynamic;
    for map in [JointMap::SecondOrder, JointMap::FirstOrder] {
        let mut systems = loaded_systems(map);
        let n = systems[0].n_dof();
        let (q, q_lanes) = displacements(n, 11, 1e-3);
        let d: [Dynamic; W] =
            std::array::from_fn(|w| Dynamic::new(4e8, 2e4 + w as f64, (0.5, 1e-5)));
        // Each system's elements pre-sum its own D, as the integrators say it.
        for (s, d) in systems.iter_mut().zip(d) {
            s.set_dynamic(d);
        }
        let by_lane: [&MechanismSystem; W] = std::array::from_fn(|w| &systems[w]);
        let mut lanes = MechanismLanes::<W>::of(by_lane).expect("one mesh");
        let mut out_lanes = vec![[0.0; W]; n];
        lanes.restoring_force(by_lane, &q_lanes, d, &mut out_lanes);
        let dummy =
            SymMatrix::zeros_like_pattern(&Arc::new(Pattern::from_entries(1, [(0, 0)])), true);
        for w in 0..W {
            let mut out = vec![0.0; n];
            systems[w].restoring_force(&q[w], &dummy, d[w], &mut out, &mut vec![0.0; n]);
            let lane: Vec<f64> = out_lanes.iter().map(|v| v[w]).collect();
            assert_eq!(bits(&lane), bits(&out), "{map:?}: lane {w}");
        }
        assert_ne!(out_lanes[n - 1][0].to_bits(), out_lanes[n - 1][3].to_bits());
    }
}

/// The tangent refinement's ΔK x = (K_T(q) − K_T(q_ref)) x in lanes, with either joint
/// map: each lane bit for bit its system's own `tangent_change_mul`, at a fresh state,
/// again at the same state with another x and a masked lane, at a new state, and after
/// one lane's reference moved (as full Newton moves it). Each lane has its own loads now
/// and at its reference.
#[test]
fn the_lane_tangent_change_gives_each_case_its_own_bits_with_either_joint_map() {
    use kedsweep::fem::force_lanes::MechanismLanes;
    use kedsweep::fem::model::JointMap;
    use kedsweep::solve::lockstep::LaneSystem;
    for map in [JointMap::SecondOrder, JointMap::FirstOrder] {
        let mut systems = systems_with(map);
        let n = systems[0].n_dof();
        let (mut q_ref, _) = displacements(n, 5, 1e-3);
        let (mut q, _) = displacements(n, 6, 1e-3);
        let pattern = Arc::new(Pattern::from_entries(n, systems[0].structure()));
        let mut load = vec![0.0; n];
        for (w, s) in systems.iter_mut().enumerate() {
            s.begin_unit(0.37);
            s.load(0.37, &mut load);
            let mut sink = SymMatrix::zeros_like_pattern(&pattern, false);
            s.tangent(&q_ref[w], &mut sink); // the reference's loads
            s.load(0.3705, &mut load);
        }
        let by_lane: [&MechanismSystem; W] = std::array::from_fn(|w| &systems[w]);
        let mut lanes = MechanismLanes::<W>::of(by_lane).expect("one mesh");
        let mut calls = 0;
        let mut check = |lanes: &mut MechanismLanes<W>,
                         q: &[Vec<f64>],
                         q_ref: &[Vec<f64>],
                         seed: u64,
                         which: [bool; W]| {
            let (x, _) = displacements(n, seed, 1.0);
            let mut out = vec![vec![f64::NAN; n]; W];
            let states = (
                std::array::from_fn(|w| &q[w][..]),
                std::array::from_fn(|w| &q_ref[w][..]),
            );
            let xs = std::array::from_fn(|w| which[w].then_some(&x[w][..]));
            let mut outs = out.iter_mut();
            let outs = std::array::from_fn(|w| {
                let o = outs.next().unwrap();
                which[w].then_some(&mut o[..])
            });
            let done = <MechanismSystem as LaneSystem<W>>::tangent_change_lanes(
                lanes, by_lane, states, xs, outs,
            );
            assert!(done, "a nonlinear mesh has the lane kernel");
            calls += 1;
            for w in (0..W).filter(|&w| which[w]) {
                let mut expected = vec![0.0; n];
                by_lane[w].tangent_change_mul(
                    &q[w],
                    &q_ref[w],
                    &x[w],
                    &mut expected,
                    &mut vec![0.0; n],
                );
                assert!(
                    expected.iter().any(|v| *v != 0.0),
                    "{map:?}: ΔK x is not zero"
                );
                assert_eq!(
                    bits(&out[w]),
                    bits(&expected),
                    "{map:?}: call {calls}, lane {w}"
                );
            }
        };
        check(&mut lanes, &q, &q_ref, 21, [true; W]);
        check(&mut lanes, &q, &q_ref, 22, [true, false, true, true]);
        q[2][7] += 1e-4;
        q[0][3] -= 2e-4;
        check(&mut lanes, &q, &q_ref, 23, [true, true, true, false]);
        q_ref[1][5] += 3e-4;
        check(&mut lanes, &q, &q_ref, 24, [true; W]);
    }
}

/// Each lane's ΔK x = (K_T(q) − K_T(q_ref)) x by the lane kernel, every lane given.
fn lane_change(
    lanes: &mut kedsweep::fem::force_lanes::MechanismLanes<W>,
    by_lane: [&MechanismSystem; W],
    (q, q_ref): (&[Vec<f64>], &[Vec<f64>]),
    x: &[Vec<f64>],
) -> Vec<Vec<f64>> {
    use kedsweep::solve::lockstep::LaneSystem;
    let n = q[0].len();
    let mut out = vec![vec![f64::NAN; n]; W];
    let states = (
        std::array::from_fn(|w| &q[w][..]),
        std::array::from_fn(|w| &q_ref[w][..]),
    );
    let mut outs = out.iter_mut();
    let outs = std::array::from_fn(|_| Some(&mut outs.next().unwrap()[..]));
    let xs = std::array::from_fn(|w| Some(&x[w][..]));
    let done =
        <MechanismSystem as LaneSystem<W>>::tangent_change_lanes(lanes, by_lane, states, xs, outs);
    assert!(done, "a nonlinear mesh has the lane kernel");
    out
}

/// Once the lane products have asked, the lane restoring force records every lane's
/// element states and ends at its state (`fem::states`): the next lane product at those
/// states reads them, with no fresh pass, and each lane is bit for bit the product its
/// own system computes afresh — at two successive states (the joint stiffness due anew
/// from the recorded end forces), with either joint map. The recorded force is each
/// lane's own force.
#[test]
fn lane_products_on_recorded_states_are_each_cases_fresh_product() {
    use kedsweep::fem::force_lanes::MechanismLanes;
    use kedsweep::fem::model::JointMap;
    use kedsweep::solve::system::Dynamic;
    for map in [JointMap::SecondOrder, JointMap::FirstOrder] {
        let (mut systems, mut fresh) = (systems_with(map), systems_with(map));
        let n = systems[0].n_dof();
        let (q_ref, _) = displacements(n, 5, 1e-3);
        let pattern = Arc::new(Pattern::from_entries(n, systems[0].structure()));
        let mut load = vec![0.0; n];
        let d: [Dynamic; W] =
            std::array::from_fn(|w| Dynamic::new(4e8, 2e4 + w as f64, (0.5, 1e-5)));
        for (w, s) in systems.iter_mut().chain(fresh.iter_mut()).enumerate() {
            s.set_dynamic(d[w % W]);
            s.begin_unit(0.37);
            s.load(0.37, &mut load);
            let mut sink = SymMatrix::zeros_like_pattern(&pattern, false);
            s.tangent(&q_ref[w % W], &mut sink);
            s.load(0.3705, &mut load);
        }
        let by_lane: [&MechanismSystem; W] = std::array::from_fn(|w| &systems[w]);
        let mut lanes = MechanismLanes::<W>::of(by_lane).expect("one mesh");
        let (x, _) = displacements(n, 40, 1.0);
        lane_change(&mut lanes, by_lane, (&q_ref, &q_ref), &x); // turns the recording on
        let dummy = SymMatrix::zeros_like_pattern(&pattern, false);
        for seed in [41, 42] {
            let (q, q_lanes) = displacements(n, seed, 1e-3);
            let mut force = vec![[0.0; W]; n];
            lanes.restoring_force(by_lane, &q_lanes, d, &mut force);
            let before = lanes.tangent_change_fresh_passes();
            let (x, _) = displacements(n, seed + 10, 1.0);
            let out = lane_change(&mut lanes, by_lane, (&q, &q_ref), &x);
            assert_eq!(
                lanes.tangent_change_fresh_passes(),
                before,
                "{map:?}: the product read the recorded states"
            );
            for w in 0..W {
                let mut expected = vec![0.0; n];
                let s = &fresh[w];
                s.tangent_change_mul(&q[w], &q_ref[w], &x[w], &mut expected, &mut vec![0.0; n]);
                assert!(expected.iter().any(|v| *v != 0.0), "ΔK x is not zero");
                assert_eq!(
                    bits(&out[w]),
                    bits(&expected),
                    "{map:?}: state {seed}, lane {w}"
                );
                let mut own = vec![0.0; n];
                s.restoring_force(&q[w], &dummy, d[w], &mut own, &mut vec![0.0; n]);
                let lane: Vec<f64> = force.iter().map(|v| v[w]).collect();
                assert_eq!(bits(&lane), bits(&own), "{map:?}: the force, lane {w}");
            }
        }
    }
}

/// The unit's M, K_L and K_T(q) assembled in lanes (`LaneSystem::assemble_unit_lanes`),
/// with either joint map, at two units (the interior positions are made at the first and
/// reused): each lane bit for bit its system's own sparse `mass`, `linear_stiffness` and
/// `tangent`, which the scalar integrator factorises.
#[test]
fn the_lane_unit_assembly_gives_each_case_its_own_matrices_with_either_joint_map() {
    use kedsweep::fem::model::JointMap;
    use kedsweep::solve::lockstep::LaneSystem;
    use kedsweep::solve::lockstep::unit::LaneMatrix;
    for map in [JointMap::SecondOrder, JointMap::FirstOrder] {
        let mut systems = systems_with(map);
        let n = systems[0].n_dof();
        let pattern = Arc::new(Pattern::from_entries(n, systems[0].structure()));
        let mut slot = None;
        let mut load = vec![0.0; n];
        for (unit, t) in [0.37, 0.81].into_iter().enumerate() {
            for s in systems.iter_mut() {
                s.begin_unit(t);
                s.load(t, &mut load);
            }
            let (q, _) = displacements(n, 30 + unit as u64, 1e-3);
            let by_lane: [&MechanismSystem; W] = std::array::from_fn(|w| &systems[w]);
            <MechanismSystem as LaneSystem<W>>::unit_lanes(&mut slot, by_lane);
            let nnz = pattern.nnz();
            let mut lanes = vec![vec![[0.0; W]; nnz]; 3];
            let [m, kl, kt] = &mut lanes[..] else {
                unreachable!()
            };
            let matrices = (
                LaneMatrix::new(&pattern, m),
                LaneMatrix::new(&pattern, kl),
                LaneMatrix::new(&pattern, kt),
            );
            let q_by_lane = std::array::from_fn(|w| &q[w][..]);
            let unit_lanes = slot.as_mut().expect("a nonlinear mesh has lane data");
            let done = <MechanismSystem as LaneSystem<W>>::assemble_unit_lanes(
                unit_lanes, by_lane, q_by_lane, matrices,
            );
            assert!(done, "{map:?}: a nonlinear mesh has the lane assembly");
            for w in 0..W {
                let mut expected: Vec<SymMatrix> = (0..3)
                    .map(|_| SymMatrix::zeros_like_pattern(&pattern, false))
                    .collect();
                systems[w].mass(&mut expected[0]);
                systems[w].linear_stiffness(&mut expected[1]);
                systems[w].tangent(&q[w], &mut expected[2]);
                for (name, (lane, expected)) in
                    ["M", "K_L", "K_T"].iter().zip(lanes.iter().zip(&expected))
                {
                    let SymMatrix::Sparse(expected) = expected else {
                        unreachable!()
                    };
                    let lane: Vec<f64> = lane.iter().map(|v| v[w]).collect();
                    assert_eq!(
                        bits(&lane),
                        bits(&expected.values),
                        "{map:?}, unit {unit}: {name} of lane {w}"
                    );
                }
            }
            let kt = &lanes[2];
            assert!(
                kt.iter().any(|v| v[0].to_bits() != v[3].to_bits()),
                "the lanes' K_T differ"
            );
        }
    }
}

/// The elements' N and stresses the recorder reads, prepared in lanes
/// (`fem::stress_lanes`), with either joint map: each live lane's values are bit for bit
/// the scalar evaluation at its state, tagged by that state only; a masked lane gets none,
/// and a new time unit forgets them. The displacements are large enough (1e−2) that N's
/// nonlinear strain and the stresses are far from zero.
#[test]
fn the_lane_element_stresses_give_each_case_its_own_bits_with_either_joint_map() {
    use kedsweep::fem::force_lanes::MechanismLanes;
    use kedsweep::fem::model::JointMap;
    use kedsweep::fem::observed::{ObservedStresses, visit_element_stresses};
    for map in [JointMap::SecondOrder, JointMap::FirstOrder] {
        let mut systems = loaded_systems(map);
        let n = systems[0].n_dof();
        let (q, q_lanes) = displacements(n, 17, 1e-2);
        let by_lane: [&MechanismSystem; W] = std::array::from_fn(|w| &systems[w]);
        let mut lanes = MechanismLanes::<W>::of(by_lane).expect("one mesh");
        let live = [true, true, false, true];
        lanes.prepare_observation(by_lane, &q_lanes, live);
        for w in 0..W {
            let mut scalar = Vec::new();
            let (frozen, nonlinear) = (&systems[w].frozen, systems[w].model.nonlinear);
            let none = ObservedStresses::default();
            visit_element_stresses(frozen, nonlinear, &none, &q[w], |i, n, s| {
                scalar.push((i, n, s))
            });
            assert!(
                scalar
                    .iter()
                    .any(|(_, n, s)| n.abs() > 1.0 && s.normal > 1e6)
            );
            let cache = systems[w].observed().borrow();
            let Some(prepared) = cache.at(&q[w]) else {
                assert!(!live[w], "{map:?}: lane {w} was prepared");
                continue;
            };
            assert!(live[w], "{map:?}: masked lane {w} got values");
            assert_eq!(prepared.len(), scalar.len());
            for ((n, s), (_, n_ref, s_ref)) in prepared.iter().zip(&scalar) {
                let b = |s: &kedsweep::fem::stress::ElementStress| {
                    [s.normal, s.shear, s.equivalent].map(f64::to_bits)
                };
                assert_eq!(n.to_bits(), n_ref.to_bits(), "{map:?}: lane {w} N");
                assert_eq!(b(s), b(s_ref), "{map:?}: lane {w} stresses");
            }
            // Tagged by the state: another state is not theirs.
            assert!(cache.at(&q[(w + 1) % W]).is_none());
        }
        // The recorder's view reads the prepared values in limb order.
        let mut seen = Vec::new();
        systems[0].visit_element_stresses(&q[0], |i, n, _| seen.push((i, n.to_bits())));
        let limbs = &systems[0].frozen.limbs;
        assert_eq!(
            seen.len(),
            limbs.iter().map(|l| l.elements.len()).sum::<usize>()
        );
        assert!(seen.windows(2).all(|p| p[0].0 <= p[1].0) && seen.last().unwrap().0 == 4);
        systems[0].begin_unit(0.371);
        assert!(systems[0].observed().borrow().at(&q[0]).is_none());
    }
}

/// The load Q(t) of the lockstep integrator's steps, with either joint map: each lane bit
/// for bit its system's own `load` at that time, Q and the end-node loads the system keeps
/// (four models of different diameters and platform masses, a time within the unit).
#[test]
fn the_lane_load_gives_each_case_its_own_bits_with_either_joint_map() {
    use kedsweep::fem::force_lanes::MechanismLanes;
    use kedsweep::fem::model::JointMap;
    use kedsweep::solve::lockstep::LaneSystem;
    for map in [JointMap::SecondOrder, JointMap::FirstOrder] {
        let mut systems = loaded_systems(map);
        let n = systems[0].n_dof();
        let t = 0.3707;
        let mut alone = loaded_systems(map);
        let expected: Vec<(Vec<f64>, _)> = alone
            .iter_mut()
            .map(|s| {
                let mut q = vec![0.0; n];
                s.load(t, &mut q);
                (q, *s.joint_loads())
            })
            .collect();
        let by_lane: [&MechanismSystem; W] = std::array::from_fn(|w| &systems[w]);
        let mut unit = MechanismLanes::<W>::of(by_lane).expect("one mesh");
        let mut outs = vec![vec![f64::NAN; n]; W];
        let mut batch: Vec<&mut MechanismSystem> = systems.iter_mut().collect();
        let mut batch: [&mut MechanismSystem; W] = std::array::from_fn(|_| batch.remove(0));
        let mut slices = outs.iter_mut();
        let given: [Option<&mut [f64]>; W] =
            std::array::from_fn(|_| Some(&mut slices.next().unwrap()[..]));
        assert!(<MechanismSystem as LaneSystem<W>>::load_lanes(
            &mut unit, &mut batch, t, given
        ));
        for w in 0..W {
            assert_eq!(
                bits(&outs[w]),
                bits(&expected[w].0),
                "{map:?}: Q of lane {w}"
            );
            let kept = batch[w].joint_loads();
            assert!(
                kept == &expected[w].1,
                "{map:?}: end-node loads of lane {w}"
            );
        }
        assert_ne!(outs[0][n - 1].to_bits(), outs[3][n - 1].to_bits());
        if map == JointMap::SecondOrder {
            assert!(expected[1].1.iter().flatten().flatten().any(|&v| v != 0.0));
        }
    }
}
