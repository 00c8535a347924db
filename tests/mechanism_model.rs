//! The assembled 4-UPS-UPU model (MODEL.md §5, §6, §11): structure, limb masses,
//! system-level internal force and tangent, force balance of the loads, positive
//! definiteness along the paper trajectories, and the rigid-platform limit.

use faer::{Mat, Side};
use kedsweep::fem::element::Coupling;
use kedsweep::fem::ends::JointLoads;
use kedsweep::fem::limb::Part;
use kedsweep::fem::modal;
use kedsweep::fem::model::{Frozen, JointMap, MechanismModel};
use kedsweep::fem::statics;
use kedsweep::fem::system::MechanismSystem;
use kedsweep::rng::SplitMix64;
use kedsweep::solve::system::{Dynamic, System};
use kedsweep::study::{ResolvedCase, Study};
use kedsweep::vec3::{self, V3};

fn case(extra: &str) -> ResolvedCase {
    Study::first_case(extra).expect("a valid test study")
}

fn dense(model: &MechanismModel, frozen: &Frozen) -> (Mat<f64>, Mat<f64>) {
    modal::dense_mass_stiffness(model, frozen)
}

#[test]
fn matrices_are_symmetric_block_arrow_with_banded_limb_blocks() {
    let model = MechanismModel::new(&case("").mechanism().unwrap());
    let frozen = model.freeze(&model.pose(0.3));
    let (m, k) = dense(&model, &frozen);
    let layout = &model.layout;
    let limb_of = |d: usize| (0..5).find(|&i| layout.limb(i).contains(&d));
    for a in [&m, &k] {
        for i in 0..180 {
            for j in 0..180 {
                assert_eq!(a[(i, j)], a[(j, i)], "symmetric at ({i}, {j})");
                if a[(i, j)] == 0.0 {
                    continue;
                }
                // Platform rows and columns may couple to anything.
                if let (Some(li), Some(lj)) = (limb_of(i), limb_of(j)) {
                    assert_eq!(li, lj, "limbs couple only through the platform: ({i}, {j})");
                    assert!(
                        i.abs_diff(j) <= 11,
                        "half-bandwidth ≤ 11 in limb {li}: ({i}, {j})"
                    );
                }
            }
        }
    }
    assert!(m.llt(Side::Lower).is_ok(), "M positive definite");
}

#[test]
fn each_limb_carries_rho_a_times_cylinder_plus_piston_length() {
    for diameters in ["", "[mechanism]\npiston_diameter = 0.015\n"] {
        let c = case(diameters);
        let model = MechanismModel::new(&c.mechanism().unwrap());
        let frozen = model.freeze(&model.pose(0.7));
        let s = &model.sections;
        let rho = s.material.density;
        let expected =
            rho * (s.cylinder.area * s.cylinder_length + s.piston.area * s.piston_length);
        for limb in &frozen.limbs {
            // Mass carried by a unit translation along the limb axis (local u at both nodes).
            let elements: f64 = limb
                .elements
                .iter()
                .map(|e| e.mass[0][0] + 2.0 * e.mass[0][6] + e.mass[6][6])
                .sum();
            let total = elements + limb.hidden_mass;
            assert!(
                (total / expected - 1.0).abs() < 1e-14,
                "{total} vs {expected} kg"
            );
        }
    }
}

/// n values uniform in (−scale, scale).
fn uniform(rng: &mut SplitMix64, n: usize, scale: f64) -> Vec<f64> {
    (0..n)
        .map(|_| scale * (2.0 * rng.next_f64() - 1.0))
        .collect()
}

/// Σ U_e(δ_e(q)) − Σ Q_node · e(q): the potential whose gradient `internal_force` is
/// (MODEL.md §5; the load's part linear in q, Σ R_iᵀ Q_i, is on the other side).
fn total_energy(model: &MechanismModel, frozen: &Frozen, loads: &JointLoads, q: &[f64]) -> f64 {
    let mut energy = 0.0;
    for (limb, ends) in frozen.limbs.iter().zip(loads) {
        limb.visit_locals(q, |e, d| {
            energy += e.matrices.element.strain_energy(d, model.nonlinear)
        });
        for (joint, load) in limb.joints.iter().flatten().zip(ends) {
            let offset = joint.at(q).offset;
            energy -= (0..6).map(|r| load[r] * offset[r]).sum::<f64>();
        }
    }
    energy
}

#[test]
fn system_internal_force_and_tangent_match_finite_differences() {
    for nonlinear in [true, false] {
        let c = case(&format!("[simulation]\nnonlinear = {nonlinear}\n"));
        let model = MechanismModel::new(&c.mechanism().unwrap());
        let pose = model.pose(0.4);
        let frozen = model.freeze(&pose);
        let loads = model.joint_loads(&frozen, &pose);
        let n = model.n_dof();
        let mut rng = SplitMix64::new(5);
        let q = uniform(&mut rng, n, 2e-3);
        let mut f = vec![0.0; n];
        model.internal_force(&frozen, &q, &loads, &mut f);
        let kt = statics::dense_tangent(&model, &frozen, &q, &loads);
        let f_scale = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut k_scale = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                k_scale = k_scale.max(kt[(i, j)].abs());
            }
        }
        // Central differences with h = 1e−9 m: truncation and round-off ≈ 1e−8 relative.
        let h = 1e-9;
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        for i in (0..n).step_by(7).chain([n - 6, n - 4, n - 1]) {
            let (mut plus, mut minus) = (q.clone(), q.clone());
            plus[i] += h;
            minus[i] -= h;
            let energy = |q: &[f64]| total_energy(&model, &frozen, &loads, q);
            let fd = (energy(&plus) - energy(&minus)) / (2.0 * h);
            assert!(
                (f[i] - fd).abs() <= 1e-6 * f_scale,
                "nonlinear {nonlinear}: f[{i}] {} vs {fd}",
                f[i]
            );
            model.internal_force(&frozen, &plus, &loads, &mut fp);
            model.internal_force(&frozen, &minus, &loads, &mut fm);
            for j in 0..n {
                let fd = (fp[j] - fm[j]) / (2.0 * h);
                assert!(
                    (kt[(j, i)] - fd).abs() <= 1e-6 * k_scale,
                    "K_T[{j}][{i}] {} vs {fd}",
                    kt[(j, i)]
                );
            }
        }
    }
}

/// `max |a − b| ≤ tol · max |b|`, reported with the name and the worst index.
fn assert_close(name: &str, a: &[f64], b: &[f64], tol: f64) {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (worst, diff) = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .enumerate()
        .fold((0, 0.0), |w, (i, d)| if d > w.1 { (i, d) } else { w });
    assert!(
        diff <= tol * scale,
        "{name}: |Δ| = {diff:e} at {worst}, scale {scale:e}"
    );
}

/// The model with the first-order joint map `d_i = R_i q`, whose every element map is
/// A_e = Λ R_i (the reference the per-step passes are checked against).
fn first_order(c: &ResolvedCase) -> MechanismModel {
    let mut model = MechanismModel::new(&c.mechanism().unwrap());
    model.joint_map = JointMap::FirstOrder;
    model
}

/// The per-step element passes (each node gathered once in the limb frame; D applied
/// element by element, fused with f_int) against the element maps A_e and the
/// assembled M and K_L, with the first-order map (the second-order ends against the
/// assembled K_T: tests/joint_map.rs). The same terms summed in another order: equal to
/// 1e−12 of the largest component (the sums have ≲ 100 terms of mixed sign, so round-off
/// ≈ 1e−14).
#[test]
fn element_passes_match_the_element_maps_and_the_assembled_matrices() {
    for nonlinear in [true, false] {
        let c = case(&format!("[simulation]\nnonlinear = {nonlinear}\n"));
        let model = first_order(&c);
        let frozen = model.freeze(&model.pose(0.7));
        let loads = model.joint_loads(&frozen, &model.pose(0.7));
        let n = model.n_dof();
        let mut rng = SplitMix64::new(9);
        let mut random = |scale: f64| uniform(&mut rng, n, scale);
        let (q, x) = (random(2e-3), random(1.0));
        // References element by element through A_e.
        let (mut f_ref, mut kx_ref) = (vec![0.0; n], vec![0.0; n]);
        for e in frozen.elements() {
            let (d, y) = (e.map.local(&q), e.map.local(&x));
            e.map
                .scatter_force(&e.matrices.internal_force(&d, nonlinear).0, &mut f_ref);
            e.map
                .scatter_force(&e.matrices.tangent_mul(&d, &y, nonlinear), &mut kx_ref);
        }
        let (mut f, mut kx) = (vec![0.0; n], vec![0.0; n]);
        model.internal_force(&frozen, &q, &loads, &mut f);
        model.tangent_mul(&frozen, &q, &loads, &x, &mut kx);
        assert_close("f_int", &f, &f_ref, 1e-12);
        assert_close("K_T x", &kx, &kx_ref, 1e-12);
        // D = d_m M + d_k K_L from the assembled matrices.
        let (m, k) = dense(&model, &frozen);
        let d = Dynamic::new(4e8, 2e4, (0.8, 2e-5));
        let apply_d = |v: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| (d.d_m * m[(i, j)] + d.d_k * k[(i, j)]) * v[j])
                        .sum()
                })
                .collect()
        };
        let dq = apply_d(&q);
        let restoring_ref: Vec<f64> = (0..n).map(|i| f_ref[i] + dq[i]).collect();
        let mut r = vec![0.0; n];
        model.restoring_force(&frozen, &q, &loads, d, &mut r, None);
        assert_close("f_int + D q", &r, &restoring_ref, 1e-12);
        // The same with every element's D_e and K_b + D_e pre-summed for d, as a run's
        // units have them (`System::set_dynamic`).
        let mut presummed = frozen.clone();
        presummed.presum(d);
        model.restoring_force(&presummed, &q, &loads, d, &mut r, None);
        assert_close("f_int + D q, pre-summed", &r, &restoring_ref, 1e-12);

        // Axial forces from the node gathers against A_e.
        let axial: Vec<f64> = model.axial_forces(&frozen, &q).concat();
        let axial_ref: Vec<f64> = frozen
            .elements()
            .map(|e| e.matrices.axial_force(&e.map.local(&q), nonlinear))
            .collect();
        assert_close("N", &axial, &axial_ref, 1e-12);
    }
}

/// The restoring force f_int(q) − (Q(q) − Q) + D q of the second-order joint map (its
/// end elements apply f_int to δ + Λ e(q) and D to the linear δ) with the elements' D_e
/// and K_b + D_e pre-summed, against the same force summed term by term: the same terms
/// in another order, so equal to round-off (1e−14 of the largest entry asserted; 5e−18
/// of the norm measured), where a term of D_e or K_b missed or counted twice moves it by
/// more than 1e−6. For another D than the pre-summed one the force is the summed one
/// bit for bit.
#[test]
fn the_pre_summed_restoring_force_is_the_summed_one() {
    let c = case("[mechanism]\ndiameter = 0.010\n");
    let model = MechanismModel::new(&c.mechanism().unwrap());
    assert!(model.second_order());
    let pose = model.pose(0.43);
    let frozen = model.freeze(&pose);
    let loads = model.joint_loads(&frozen, &pose);
    let n = model.n_dof();
    let q = uniform(&mut SplitMix64::new(17), n, 2e-3);
    let d = Dynamic::new(4e8, 2e4, (1.2, 3e-5));
    let force = |frozen: &Frozen, d: Dynamic| {
        let mut r = vec![0.0; n];
        model.restoring_force(frozen, &q, &loads, d, &mut r, None);
        r
    };
    let summed = force(&frozen, d);
    let mut presummed = frozen.clone();
    presummed.presum(d);
    assert_close("pre-summed", &force(&presummed, d), &summed, 1e-14);
    assert_ne!(
        force(&presummed, d),
        summed,
        "the pre-summed path ran (its rounding differs somewhere)"
    );
    let other = Dynamic::new(4e8, 2.1e4, (1.2, 3e-5));
    assert_eq!(
        force(&presummed, other),
        force(&frozen, other),
        "another D: summed"
    );
}

/// K_T(q) x element by element through A_e.
fn tangent_reference(model: &MechanismModel, frozen: &Frozen, q: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; model.n_dof()];
    for e in frozen.elements() {
        let y = e
            .matrices
            .tangent_mul(&e.map.local(q), &e.map.local(x), model.nonlinear);
        e.map.scatter_force(&y, &mut out);
    }
    out
}

/// ΔK x = (K_T(q) − K_T(q_ref)) x through the system's cache (N and b per state, K_b
/// cancelled) against the difference of two A_eᵀ K_T,e A_e x, as the cache is reused (same
/// states, other x), refreshed (new q, new q_ref) and invalidated (new time unit): equal to
/// 1e−12 of the largest component of K_T(q) x (the same terms grouped differently; the
/// difference itself is small). Linear: exactly zero. First-order map (the reference is
/// A_e = Λ R_i; the second-order ends: tests/joint_map.rs).
#[test]
fn cached_tangent_change_matches_the_element_maps() {
    for nonlinear in [true, false] {
        let c = case(&format!("[simulation]\nnonlinear = {nonlinear}\n"));
        let mut system = MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).unwrap();
        // The first unit below re-freezes with the first-order map.
        system.model.joint_map = JointMap::FirstOrder;
        let n = system.n_dof();
        let mut rng = SplitMix64::new(21);
        let mut random = |scale: f64| uniform(&mut rng, n, scale);
        let (mut cached, mut work) = (vec![0.0; n], vec![0.0; n]);
        let (q1, q2, q3) = (random(2e-3), random(2e-3), random(2e-3));
        let steps = [
            (0.2, &q1, &q2),
            (0.2, &q1, &q2),
            (0.2, &q3, &q2),
            (0.2, &q3, &q1),
            (0.9, &q3, &q1),
        ];
        for (unit, q, q_ref) in steps {
            if system.frozen.time != unit {
                system.begin_unit(unit);
            }
            let x = random(1.0);
            system.tangent_change_mul(q, q_ref, &x, &mut cached, &mut work);
            // The unit frozen afresh: every element's map filled (a unit re-frozen in
            // place keeps only the interior elements' columns).
            let fresh = system.model.freeze(&system.model.pose(unit));
            let now = tangent_reference(&system.model, &fresh, q, &x);
            let then = tangent_reference(&system.model, &fresh, q_ref, &x);
            if !nonlinear {
                assert!(cached.iter().all(|&v| v == 0.0), "linear: ΔK = 0");
                continue;
            }
            let scale = now.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let worst = (0..n)
                .map(|i| (cached[i] - (now[i] - then[i])).abs())
                .fold(0.0, f64::max);
            assert!(worst <= 1e-12 * scale, "ΔK x off by {worst:e} of {scale:e}");
            let size = (0..n).map(|i| (now[i] - then[i]).abs()).fold(0.0, f64::max);
            assert!(
                size > 1e-9 * scale,
                "the states differ, so must K_T: {size:e}"
            );
        }
    }
}

/// A unit frozen in place over an earlier one (the integrator's path) is the unit frozen
/// afresh: M, K_L and f_int bitwise equal (the same arithmetic; the element matrices kept
/// where the length did not change are the ones a fresh freeze computes), and so are the
/// maps it keeps.
#[test]
fn refreeze_in_place_equals_a_fresh_freeze() {
    let model = MechanismModel::new(&case("").mechanism().unwrap());
    let n = model.n_dof();
    let q: Vec<f64> = (0..n).map(|i| 1e-4 * (i as f64).cos()).collect();
    let fresh = model.freeze(&model.pose(0.85));
    let mut reused = model.freeze(&model.pose(0.1));
    model.refreeze(&mut reused, &model.pose(0.85));
    let zeros = || Mat::<f64>::zeros(n, n);
    for frozen in [&fresh, &reused] {
        assert_eq!(frozen.time, 0.85);
    }
    let (mut a, mut b) = (zeros(), zeros());
    model.mass(&fresh, &mut a);
    model.mass(&reused, &mut b);
    assert!(a == b, "M differs after refreeze");
    let (mut a, mut b) = (zeros(), zeros());
    model.linear_stiffness(&fresh, &mut a);
    model.linear_stiffness(&reused, &mut b);
    assert!(a == b, "K_L differs after refreeze");
    let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
    let loads = model.joint_loads(&fresh, &model.pose(0.85));
    assert_eq!(loads, model.joint_loads(&reused, &model.pose(0.85)));
    model.internal_force(&fresh, &q, &loads, &mut f);
    model.internal_force(&reused, &q, &loads, &mut g);
    assert_eq!(f, g);
    // The maps: every element's columns; the values of the end elements' (read through
    // their maps) but not of the interior ones' (read through their nodes' frames).
    for (a, b) in fresh.elements().zip(reused.elements()) {
        assert_eq!(a.map.cols[..a.map.n], b.map.cols[..b.map.n]);
        assert!(a.map.indexed, "a fresh freeze fills every map");
        assert_eq!(b.map.indexed, !b.interior);
        if !b.interior {
            assert!(a.map.a == b.map.a && a.map.counts == b.map.counts);
        }
    }
}

/// The per-unit assembly (interior elements by frame outer products, the others through
/// A_e) against A_eᵀ K_e A_e for every element: M, K_L and K_T at a deflected state,
/// equal to 1e−12 of the largest entry (the same products in another order). First-order
/// map, whose A_e are the reference.
#[test]
fn assembly_by_frame_products_matches_the_element_maps() {
    let model = first_order(&case(""));
    let frozen = model.freeze(&model.pose(0.55));
    let loads = model.joint_loads(&frozen, &model.pose(0.55));
    let n = model.n_dof();
    let mut rng = SplitMix64::new(3);
    let q = uniform(&mut rng, n, 2e-3);
    let interior = frozen.elements().filter(|e| e.interior).count();
    assert_eq!(
        interior,
        5 * 4,
        "3 + 3 elements: four interior ones per limb"
    );
    let zeros = || Mat::<f64>::zeros(n, n);
    let (mut m, mut k, mut kt) = (zeros(), zeros(), zeros());
    model.mass(&frozen, &mut m);
    model.linear_stiffness(&frozen, &mut k);
    model.tangent(&frozen, &q, &loads, &mut kt);
    let (mut m_ref, mut k_ref, mut kt_ref) = (zeros(), zeros(), zeros());
    for e in frozen.elements() {
        e.map.scatter_matrix(&e.mass, Coupling::Groups, &mut m_ref);
        e.map
            .scatter_matrix(&e.matrices.k_l, Coupling::Groups, &mut k_ref);
        let t = e.matrices.tangent(&e.map.local(&q), true);
        e.map.scatter_matrix(&t, Coupling::Tangent, &mut kt_ref);
    }
    // M outside the elements: the hidden pistons and the platform (MODEL.md §5).
    for limb in &frozen.limbs {
        for &d in &limb.hidden_dofs {
            m_ref[(d, d)] += limb.hidden_mass;
        }
    }
    let p = model.layout.platform().start;
    for i in 0..3 {
        m_ref[(p + i, p + i)] += model.platform_mass;
        for j in 0..3 {
            m_ref[(p + 3 + i, p + 3 + j)] += frozen.platform_inertia[i][j];
        }
    }
    for (name, a, b) in [
        ("M", &m, &m_ref),
        ("K_L", &k, &k_ref),
        ("K_T", &kt, &kt_ref),
    ] {
        let flat = |x: &Mat<f64>| -> Vec<f64> {
            (0..n)
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .map(|(i, j)| x[(i, j)])
                .collect()
        };
        assert_close(name, &flat(a), &flat(b), 1e-12);
        for i in 0..n {
            for j in 0..i {
                assert_eq!(a[(i, j)], a[(j, i)], "{name} symmetric at ({i}, {j})");
            }
        }
    }
}

fn integral_of_linear(a0: V3, a1: V3, length: f64) -> V3 {
    vec3::scale(0.5 * length, vec3::add(a0, a1))
}

#[test]
fn base_reactions_balance_the_total_rigid_inertia_and_gravity_load() {
    for (t, extra) in [
        (0.0, ""),
        (0.5, ""),
        (
            0.35,
            "[mechanism]\ntrajectory = \"eq22\"\npiston_diameter = 0.016\n",
        ),
    ] {
        let c = case(extra);
        let model = MechanismModel::new(&c.mechanism().unwrap());
        let pose = model.pose(t);
        let frozen = model.freeze(&pose);
        let q = statics::static_deflection(&model, &frozen, &pose).unwrap();
        let g = model.gravity;
        let s = &model.sections;
        let rho = s.material.density;
        // Independent d'Alembert resultant: Σ m (g − a), integrated from the kinematics.
        let pm = &pose.platform;
        let mut expected = vec3::scale(model.platform_mass, vec3::sub(g, pm.acceleration));
        let mut reactions = [0.0; 3];
        for (limb, motion) in frozen.limbs.iter().zip(&pose.limbs) {
            let l_c = s.cylinder_length;
            let field = |s_: f64, piston: bool| {
                vec3::sub(
                    g,
                    if piston {
                        motion.piston_acceleration(s_)
                    } else {
                        motion.cylinder_acceleration(s_)
                    },
                )
            };
            let cyl = integral_of_linear(field(0.0, false), field(l_c, false), l_c);
            let exposed = motion.length - l_c;
            let pis = integral_of_linear(field(l_c, true), field(motion.length, true), exposed);
            let hidden_mass = rho * s.piston.area * (s.piston_length - exposed);
            expected = vec3::add(expected, vec3::scale(rho * s.cylinder.area, cyl));
            expected = vec3::add(expected, vec3::scale(rho * s.piston.area, pis));
            expected = vec3::add(expected, vec3::scale(hidden_mass, field(l_c, true)));
            assert_eq!(limb.hidden_mass, hidden_mass);
            // The reaction at the base joint: element 0's internal force there minus its
            // load, at its deformation δ (with the joint map's quadratic part).
            let e = &limb.elements[0];
            assert_eq!(e.part, Part::Cylinder);
            let mut delta = None;
            limb.visit_locals(&q, |_, d| {
                delta.get_or_insert(*d);
            });
            let (f, _) = e.matrices.internal_force(&delta.unwrap(), model.nonlinear);
            let [x, y, z] = limb.frame;
            let local = |v: V3| [vec3::dot(x, v), vec3::dot(y, v), vec3::dot(z, v)];
            let mut w = [0.0; 12];
            for (node, &sn) in e.node_positions.iter().enumerate() {
                w[6 * node..6 * node + 3]
                    .copy_from_slice(&local(vec3::sub(g, motion.cylinder_acceleration(sn))));
                w[6 * node + 3..6 * node + 6]
                    .copy_from_slice(&local(vec3::scale(-1.0, motion.angular_acceleration)));
            }
            let load = kedsweep::fem::element::mat_vec(&e.mass, &w);
            for k in 0..3 {
                let global = |v: &[f64; 12]| x[k] * v[0] + y[k] * v[1] + z[k] * v[2];
                reactions[k] += global(&f) - global(&load);
            }
        }
        let weight = vec3::norm(expected);
        let balance = vec3::norm(vec3::add(reactions, expected));
        // Consistent mass integrates the linear acceleration fields exactly: round-off only.
        assert!(
            balance <= 1e-9 * weight,
            "t = {t}: reactions {reactions:?} vs load {expected:?}"
        );
    }
}

#[test]
fn linear_stiffness_is_positive_definite_along_the_paper_trajectories() {
    // Every step time (dt = 1e−4 s, 1 s) of eq21, eq22, eq23 at d = 20 mm; the lowest
    // frequency every 50 steps. MODEL.md §1: the lowest mode is the platform twist at
    // about 4.1–4.6 Hz along the paper trajectories; §11: f₁ ≥ 1 Hz.
    for trajectory in ["eq21", "eq22", "eq23"] {
        let model = MechanismModel::new(
            &case(&format!("[mechanism]\ntrajectory = \"{trajectory}\"\n"))
                .mechanism()
                .unwrap(),
        );
        let (mut f_min, mut f_max) = (f64::INFINITY, 0.0f64);
        for step in 0..=10_000 {
            let frozen = model.freeze(&model.pose(step as f64 * 1e-4));
            let n = model.n_dof();
            let mut k = Mat::<f64>::zeros(n, n);
            model.linear_stiffness(&frozen, &mut k);
            assert!(
                k.llt(Side::Lower).is_ok(),
                "{trajectory}: K_L not positive definite at step {step}"
            );
            if step % 50 == 0 {
                let f1 = modal::modes(&model, &frozen, None, 1).unwrap()[0].frequency_hz;
                f_min = f_min.min(f1);
                f_max = f_max.max(f1);
            }
        }
        println!("{trajectory}: f1 from {f_min:.3} to {f_max:.3} Hz");
        assert!(
            f_min >= 4.0 && f_max <= 4.7,
            "{trajectory}: f1 {f_min:.3}–{f_max:.3} Hz"
        );
    }
}

#[test]
fn stiff_massless_limbs_leave_a_rigid_platform_on_axial_springs() {
    // Limb inertia → 0 (density 1e−6 of steel): the limbs' own modes go to infinity and
    // the lowest six modes are the platform's rigid-body motion on the five limbs' axial
    // springs plus the UPU limb's torsion (its two Hooke joints pass torsion; pinned–
    // pinned limbs carry no transverse load). E alone scales every frequency alike, so
    // it is the limb-to-platform inertia ratio that isolates this limit.
    let c = case(
        "[materials.light]\nyoungs_modulus = 2.1e11\nshear_modulus = 8.0e10\ndensity = 7.801e-3\nyield_strength = 355e6\n[mechanism]\nmaterial = \"light\"\n",
    );
    let model = MechanismModel::new(&c.mechanism().unwrap());
    let pose = model.pose(0.2);
    let frozen = model.freeze(&pose);
    let full: Vec<f64> = modal::modes(&model, &frozen, None, 6)
        .unwrap()
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    // The small model: K0 = Σ k_i g_i g_iᵀ + k_t h hᵀ on the platform's 6 DOFs, with the
    // line g_i = [e_i; s_i × e_i] and h = [0; e_1].
    let s = &model.sections;
    let (e_mod, g_mod) = (s.material.youngs_modulus, s.material.shear_modulus);
    let mut k0 = Mat::<f64>::zeros(6, 6);
    for (i, limb) in pose.limbs.iter().enumerate() {
        let exposed = limb.length - s.cylinder_length;
        let k_axial = 1.0
            / (s.cylinder_length / (e_mod * s.cylinder.area) + exposed / (e_mod * s.piston.area));
        let m = vec3::cross(limb.joint_offset, limb.axis);
        let line = [limb.axis[0], limb.axis[1], limb.axis[2], m[0], m[1], m[2]];
        for a in 0..6 {
            for b in 0..6 {
                k0[(a, b)] += k_axial * line[a] * line[b];
            }
        }
        if i == 0 {
            let k_t = 1.0
                / (s.cylinder_length / (g_mod * s.cylinder.polar_moment)
                    + exposed / (g_mod * s.piston.polar_moment));
            for a in 0..3 {
                for b in 0..3 {
                    k0[(3 + a, 3 + b)] += k_t * limb.axis[a] * limb.axis[b];
                }
            }
        }
    }
    let mut m0 = Mat::<f64>::zeros(6, 6);
    for a in 0..3 {
        m0[(a, a)] = model.platform_mass;
        for b in 0..3 {
            m0[(3 + a, 3 + b)] = frozen.platform_inertia[a][b];
        }
    }
    let l = m0.llt(Side::Lower).unwrap();
    let l = l.L();
    let mut x = k0.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut cm = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(cm.as_mut());
    let cm = Mat::from_fn(6, 6, |i, j| 0.5 * (cm[(i, j)] + cm[(j, i)]));
    let rigid: Vec<f64> = cm
        .self_adjoint_eigenvalues(Side::Lower)
        .unwrap()
        .iter()
        .map(|l| l.sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    for (a, b) in full.iter().zip(&rigid) {
        // The remaining limb inertia (1e−6 of steel) shifts them by ~1e−6 relative.
        assert!(
            (a / b - 1.0).abs() < 1e-4,
            "full {full:?} vs rigid platform {rigid:?}"
        );
    }
}

#[test]
fn modal_damping_uses_the_two_lowest_frequencies_above_f_min() {
    let c = case("[damping]\nmode = \"modal\"\nratio = 0.03\nf_min_hz = 5.0\n");
    let model = MechanismModel::new(&c.mechanism().unwrap());
    let (a_m, a_k) = kedsweep::fem::damping::coefficients(&c.params.damping, &model).unwrap();
    let modes = modal::modes(&model, &model.freeze(&model.pose(0.0)), None, 3).unwrap();
    // f1 ≈ 4.26 Hz is below f_min = 5 Hz: the pair is modes 2 and 3.
    assert!(modes[0].frequency_hz < 5.0);
    for m in &modes[1..3] {
        let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
        let zeta = a_m / (2.0 * w) + a_k * w / 2.0;
        assert!(
            (zeta - 0.03).abs() < 1e-12,
            "ζ at {} Hz = {zeta}",
            m.frequency_hz
        );
    }
    // A case's setup runs that modal analysis once and keeps its frequencies for the case
    // to report: the same coefficients and frequencies as `modal::frequencies`, bit for bit.
    let setup = kedsweep::case::MechanismSetup::of(&c).unwrap();
    assert_eq!(
        setup
            .rayleigh
            .as_ref()
            .map(|r| [r.0.to_bits(), r.1.to_bits()]),
        Ok([a_m.to_bits(), a_k.to_bits()])
    );
    let kept = setup
        .frequencies_at_t0
        .as_ref()
        .expect("modal damping keeps its frequencies");
    let all = modal::frequencies(&model, &model.freeze(&model.pose(0.0)), None).unwrap();
    assert_eq!(kept.len(), model.n_dof());
    assert!(
        kept.iter()
            .zip(&all)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    let six = setup.lowest_frequencies().unwrap();
    assert_eq!(six.len(), 6);
    assert!(
        six.iter()
            .zip(&all)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    // Fixed coefficients run no modal analysis in the setup.
    assert!(
        kedsweep::case::MechanismSetup::of(&case(""))
            .unwrap()
            .frequencies_at_t0
            .is_none()
    );
    let none = case("[damping]\nmode = \"modal\"\nf_min_hz = 1e6\n");
    let model = MechanismModel::new(&none.mechanism().unwrap());
    let err = kedsweep::fem::damping::coefficients(&none.params.damping, &model).unwrap_err();
    assert!(
        err.to_string()
            .contains("needs two natural frequencies above 1000000 Hz"),
        "{err}"
    );
}

/// `modal::frequencies` (faer's eigenvalues alone, what a case computes) gives `modal::modes`'
/// frequencies bit for bit (the `modes` command prints what a case reports), and they are
/// the eigenvalues of the shapes `modes` finds with them: each shape's Rayleigh quotient
/// φᵀKφ / φᵀMφ (an independent estimate, second order in the shape's error) is its ω² to
/// 1e−10 relative for the lowest 12 modes. Steel and aluminium, thin and thick limbs, a
/// heavy platform, and an indefinite stiffness (K_L − σM with σ between the first two ω²:
/// the M-factored fallback, with one negative ω²; there to 1e−8 of the largest |ω²|).
#[test]
fn frequencies_alone_are_the_modes_frequencies_and_their_shapes_eigenvalues() {
    let w2 = |f: f64| f.signum() * (2.0 * std::f64::consts::PI * f).powi(2);
    for extra in [
        "",
        "[mechanism]\nmaterial = \"aluminium\"\n",
        "[mechanism]\ndiameter = 0.010\n",
        "[mechanism]\ndiameter = 0.040\n",
        "[mechanism]\nplatform_mass = 105.0\n",
    ] {
        let model = MechanismModel::new(&case(extra).mechanism().unwrap());
        let frozen = model.freeze(&model.pose(0.0));
        let n = model.n_dof();
        let (m, k) = modal::dense_mass_stiffness(&model, &frozen);
        let (f1, f2) = {
            let f = modal::frequencies(&model, &frozen, None).unwrap();
            (f[0], f[1])
        };
        let sigma = w2(0.5 * (f1 + f2));
        let shifted = faer::Mat::from_fn(n, n, |i, j| k[(i, j)] - sigma * m[(i, j)]);
        for (stiffness, tolerance) in [(&k, None), (&shifted, Some(1e-8))] {
            let alone = modal::frequencies(&model, &frozen, Some(stiffness)).unwrap();
            let modes = modal::modes(&model, &frozen, Some(stiffness), n).unwrap();
            assert_eq!(alone.len(), n);
            assert!(alone.windows(2).all(|w| w[0] <= w[1]), "ascending");
            assert!(
                alone
                    .iter()
                    .zip(&modes)
                    .all(|(a, m)| a.to_bits() == m.frequency_hz.to_bits()),
                "{extra:?}: the same frequencies"
            );
            let w2_max = alone.iter().map(|&f| w2(f).abs()).fold(0.0, f64::max);
            for (i, mode) in modes.iter().enumerate().take(12) {
                let p = &mode.shape;
                let quadratic = |a: &faer::Mat<f64>| -> f64 {
                    (0..n)
                        .map(|r| p[r] * (0..n).map(|c| a[(r, c)] * p[c]).sum::<f64>())
                        .sum()
                };
                let quotient = quadratic(stiffness) / quadratic(&m);
                let expected = w2(mode.frequency_hz);
                let error = (quotient - expected).abs();
                let scale = tolerance.map_or(1e-10 * expected.abs(), |t| t * w2_max);
                assert!(
                    error < scale,
                    "{extra:?} mode {i}: Rayleigh quotient {quotient} against ω² {expected}"
                );
            }
            if tolerance.is_some() {
                assert!(
                    alone[0] < 0.0 && alone[1] > 0.0,
                    "one negative ω²: {:?}",
                    &alone[..3]
                );
            }
        }
    }
}
