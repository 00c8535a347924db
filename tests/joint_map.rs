//! The second-order joint map (MODEL.md §5, revised 2026-12-17): the consistent K_T
//! against finite differences at every kind of joint, the products and the tangent
//! refinement's ΔK against the assembled K_T, the first-order switch, and the preloaded
//! frequencies and static rotation that an independent implementation of the same
//! formulas gives (issue 21).

use faer::Mat;
use kedsweep::fem::ends::JointLoads;
use kedsweep::fem::model::{JointMap, MechanismModel};
use kedsweep::fem::system::MechanismSystem;
use kedsweep::fem::{modal, statics};
use kedsweep::rng::SplitMix64;
use kedsweep::solve::matrix::{Pattern, SymMatrix};
use kedsweep::solve::system::{Dynamic, System};
use kedsweep::study::{ResolvedCase, Study};
use kedsweep::vec3;

fn case(extra: &str) -> ResolvedCase {
    Study::first_case(extra).expect("a valid test study")
}

/// Steel, 36.64 kg, paper inertia, full gravity, d = 10 mm, on a paper trajectory.
fn slender(trajectory: &str) -> ResolvedCase {
    case(&format!(
        "[mechanism]\ntrajectory = \"{trajectory}\"\ndiameter = 0.010\n"
    ))
}

/// The same mechanism frozen at a paper trajectory's t = 0 pose: a constant trajectory
/// (no rigid motion, so the load is gravity alone). Issue 21's values are for these
/// frozen poses; on the moving trajectory the t = 0 rigid inertia adds to the load.
fn frozen_at_start(trajectory: &str) -> ResolvedCase {
    let (x, y, z, angle) = match trajectory {
        "eq21" => ("1.2", "-0.15", "0", "-pi/36"),
        "eq23" => ("1.25", "0", "0", "0"),
        _ => unreachable!("eq21 or eq23"),
    };
    case(&format!(
        "[trajectories.frozen]\nx = \"{x}\"\ny = \"{y}\"\nz = \"{z}\"\nalpha = \"{angle}\"\nbeta = \"{angle}\"\n\
         [mechanism]\ntrajectory = \"frozen\"\ndiameter = 0.010\n"
    ))
}

fn uniform(rng: &mut SplitMix64, n: usize, scale: f64) -> Vec<f64> {
    (0..n)
        .map(|_| scale * (2.0 * rng.next_f64() - 1.0))
        .collect()
}

/// The preloaded lowest frequency at `t` and the static platform rotation |θ_0|.
fn preloaded(model: &MechanismModel, t: f64) -> (f64, f64) {
    let pose = model.pose(t);
    let frozen = model.freeze(&pose);
    let q = statics::static_deflection(model, &frozen, &pose).unwrap();
    let loads = model.joint_loads(&frozen, &pose);
    let k = statics::dense_tangent(model, &frozen, &q, &loads);
    let f1 = modal::modes(model, &frozen, Some(&k), 1).unwrap()[0].frequency_hz;
    let p = model.layout.platform().start;
    (f1, vec3::norm([q[p + 3], q[p + 4], q[p + 5]]))
}

/// Independent values for the same formulas (issue 21): f₁ at eq23 (t = 0) 0.606 Hz and at
/// eq21 (t = 0) 0.563 Hz, each within 0.5 %; the static platform rotation at eq21 (t = 0)
/// 0.0318 rad within 1 % (a geometrically exact model: 0.607 Hz, 0.567 Hz, 0.0315 rad).
#[test]
fn slender_limbs_soften_the_preloaded_twist_as_the_independent_model_says() {
    let (f23, _) = preloaded(
        &MechanismModel::new(&frozen_at_start("eq23").mechanism().unwrap()),
        0.0,
    );
    let (f21, rot21) = preloaded(
        &MechanismModel::new(&frozen_at_start("eq21").mechanism().unwrap()),
        0.0,
    );
    println!("eq23 f1 {f23:.5} Hz; eq21 f1 {f21:.5} Hz, |θ_0| {rot21:.5} rad");
    assert!((f23 / 0.606 - 1.0).abs() <= 0.005, "eq23 f1 {f23} Hz");
    assert!((f21 / 0.563 - 1.0).abs() <= 0.005, "eq21 f1 {f21} Hz");
    assert!(
        (rot21 / 0.0318 - 1.0).abs() <= 0.01,
        "eq21 |θ_0| {rot21} rad"
    );
}

/// The test switch gives the model before the revision: 1.0204 Hz for eq23 (t = 0,
/// d = 10 mm; `modes --preloaded` printed it) and a static rotation of 0.0092 rad at eq21
/// (issue 21), to the digits quoted (half a unit of the last).
#[test]
fn the_first_order_switch_is_the_model_before_the_revision() {
    let first_order = |trajectory: &str| {
        let mut model = MechanismModel::new(&frozen_at_start(trajectory).mechanism().unwrap());
        model.joint_map = JointMap::FirstOrder;
        model
    };
    let model = first_order("eq23");
    let frozen = model.freeze(&model.pose(0.0));
    assert!(frozen.limbs.iter().all(|l| l.joints.is_none()));
    let (f23, _) = preloaded(&model, 0.0);
    let (_, rot21) = preloaded(&first_order("eq21"), 0.0);
    assert!((f23 - 1.0204).abs() <= 5e-5, "first-order eq23 f1 {f23} Hz");
    assert!(
        (rot21 - 0.0092).abs() < 5e-5,
        "first-order eq21 |θ_0| {rot21} rad"
    );
    // A linear case never carries the quadratic map.
    let linear = MechanismModel::new(
        &case("[simulation]\nnonlinear = false\n")
            .mechanism()
            .unwrap(),
    );
    assert!(!linear.second_order());
}

/// A deflected state with large platform rotations (the joint map's quadratic part is
/// then well above round-off) at a pose with gravity and rigid inertia.
fn state(model: &MechanismModel, seed: u64) -> Vec<f64> {
    let n = model.n_dof();
    let mut rng = SplitMix64::new(seed);
    let mut q = uniform(&mut rng, n, 1e-3);
    let p = model.layout.platform().start;
    for k in 0..3 {
        q[p + 3 + k] = 0.02 * (2.0 * rng.next_f64() - 1.0);
    }
    // Node rotations of the order of the platform's, so that a, b are too.
    for limb in &model.layout.limbs {
        for d in limb.range.clone() {
            q[d] *= 10.0;
        }
    }
    q
}

/// Columns of every joint kind: each limb's node 0 pair (a, b), the UPU tip's pair, a UPS
/// tip's three rotations, an interior node, and the six platform DOFs.
fn joint_columns(model: &MechanismModel) -> Vec<usize> {
    let layout = &model.layout;
    let mut cols = Vec::new();
    for limb in &layout.limbs {
        let n = limb.nodes.len() - 1;
        cols.extend([limb.node_start[0], limb.node_start[0] + 1]);
        let tip = limb.node_start[n];
        cols.extend(tip..tip + limb.nodes[n].count());
    }
    cols.push(layout.limbs[2].node_start[2] + 4);
    cols.extend(layout.platform());
    cols
}

/// K_T (assembled) against central differences of the net force f_int − (Q(q) − Q) at a
/// random deflected state, column by column, within 1e−7 of the column's largest entry
/// (h = 1e−7 against states of 1e−2: truncation ≈ (h/q)² ≈ 1e−10, round-off
/// ≈ 1e−16 |f| / h ≈ 1e−9 of the column). In every node-0 and platform-rotation column the
/// second-order share (K_T less the first-order map's K_T at the same state) is checked to
/// be at least ten times that tolerance, so the test would see the joint stiffness missing.
#[test]
fn tangent_is_the_jacobian_of_the_net_force_at_every_joint_kind() {
    for trajectory in ["eq21", "eq23"] {
        let model = MechanismModel::new(&slender(trajectory).mechanism().unwrap());
        let pose = model.pose(0.3);
        let frozen = model.freeze(&pose);
        let loads = model.joint_loads(&frozen, &pose);
        let q = state(&model, 11);
        let n = model.n_dof();
        let kt = statics::dense_tangent(&model, &frozen, &q, &loads);
        let mut first = model.clone();
        first.joint_map = JointMap::FirstOrder;
        let frozen_first = first.freeze(&pose);
        let kt_first = statics::dense_tangent(&first, &frozen_first, &q, &loads);
        for i in 0..n {
            for j in 0..i {
                assert_eq!(kt[(i, j)], kt[(j, i)], "K_T symmetric at ({i}, {j})");
            }
        }
        let h = 1e-7;
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        let platform = model.layout.platform().start;
        for c in joint_columns(&model) {
            let (mut plus, mut minus) = (q.clone(), q.clone());
            plus[c] += h;
            minus[c] -= h;
            model.internal_force(&frozen, &plus, &loads, &mut fp);
            model.internal_force(&frozen, &minus, &loads, &mut fm);
            let scale = (0..n).map(|r| kt[(r, c)].abs()).fold(0.0, f64::max);
            let (mut worst, mut second) = (0.0f64, 0.0f64);
            for r in 0..n {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                worst = worst.max((kt[(r, c)] - fd).abs());
                second = second.max((kt[(r, c)] - kt_first[(r, c)]).abs());
            }
            println!(
                "{trajectory} column {c}: |K_T − FD| {:.1e}, second-order share {:.1e} of the column",
                worst / scale,
                second / scale
            );
            assert!(
                worst <= 1e-7 * scale,
                "{trajectory}: column {c}: |K_T − FD| {worst:e} of {scale:e}"
            );
            if c >= platform + 3 || model.layout.limbs.iter().any(|l| l.node_start[0] == c) {
                assert!(
                    second >= 10.0 * 1e-7 * scale,
                    "{trajectory}: column {c}: the second-order share {second:e} is not above the tolerance"
                );
            }
        }
    }
}

/// Largest |a − b| over the largest |b|.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

fn dense_mul(k: &Mat<f64>, x: &[f64]) -> Vec<f64> {
    (0..x.len())
        .map(|i| (0..x.len()).map(|j| k[(i, j)] * x[j]).sum())
        .collect()
}

/// The matrix-free K_T x, the Newton residual's f + D q, and the tangent refinement's
/// cached ΔK x (each state with its own end-node loads, the reference's from the unit
/// start, the current's from a later step time) against the assembled K_T and the
/// assembled M, K_L: the same terms summed in another order, 1e−12 of the largest entry.
#[test]
fn products_residual_and_tangent_change_agree_with_the_assembled_tangent() {
    let c = slender("eq21");
    let mut system = MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).unwrap();
    let n = system.n_dof();
    system.begin_unit(0.2);
    let q_ref = state(&system.model, 3);
    let q = state(&system.model, 4);
    let mut rng = SplitMix64::new(5);
    let x = uniform(&mut rng, n, 1.0);
    // The unit's K_T at q_ref with the unit start's loads, then a step time's load.
    let pattern = Pattern::from_entries(n, system.structure());
    let mut sink = SymMatrix::zeros_like_pattern(&std::sync::Arc::new(pattern), false);
    system.tangent(&q_ref, &mut sink);
    let model = &system.model;
    let loads_ref: JointLoads = model.joint_loads(&system.frozen, &model.pose(0.2));
    let mut load = vec![0.0; n];
    system.load(0.2007, &mut load);
    let model = &system.model;
    let loads: JointLoads = model.joint_loads(&system.frozen, &model.pose(0.2007));
    assert_ne!(loads, loads_ref, "the end-node loads move within the unit");
    let k_ref = statics::dense_tangent(model, &system.frozen, &q_ref, &loads_ref);
    let k = statics::dense_tangent(model, &system.frozen, &q, &loads);
    let assembled = dense_values(&sink.to_dense());
    assert!(
        relative(&assembled, &dense_values(&k_ref)) <= 1e-12,
        "sparse K_T"
    );

    let mut kx = vec![0.0; n];
    system.tangent_mul(&q, &x, &mut kx);
    assert!(relative(&kx, &dense_mul(&k, &x)) <= 1e-12, "K_T x");

    let (mut change, mut work) = (vec![0.0; n], vec![0.0; n]);
    // Twice at q (computed, then from the cache), then at a new current state.
    let q_next = state(&system.model, 6);
    let k_next = statics::dense_tangent(&system.model, &system.frozen, &q_next, &loads);
    for (state, k_now) in [(&q, &k), (&q, &k), (&q_next, &k_next)] {
        let expected: Vec<f64> = dense_mul(k_now, &x)
            .iter()
            .zip(dense_mul(&k_ref, &x))
            .map(|(a, b)| a - b)
            .collect();
        let scale = dense_mul(k_now, &x)
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        system.tangent_change_mul(state, &q_ref, &x, &mut change, &mut work);
        let worst = change
            .iter()
            .zip(&expected)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst <= 1e-12 * scale, "ΔK x off by {worst:e} of {scale:e}");
    }

    let (mass, linear) = modal::dense_mass_stiffness(&system.model, &system.frozen);
    let d = Dynamic::new(4e8, 2e4, (0.8, 2e-5));
    let mut f = vec![0.0; n];
    system.internal_force(&q, &mut f);
    let dq: Vec<f64> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| (d.d_m * mass[(i, j)] + d.d_k * linear[(i, j)]) * q[j])
                .sum::<f64>()
        })
        .collect();
    let expected: Vec<f64> = f.iter().zip(&dq).map(|(a, b)| a + b).collect();
    let mut r = vec![0.0; n];
    let model = &system.model;
    model.restoring_force(&system.frozen, &q, &loads, d, &mut r, None);
    assert!(relative(&r, &expected) <= 1e-12, "f + D q");
}

/// Once the tangent refinement has asked, the restoring force records every element's N
/// and b and the ends at its state (`fem::states`), and the refinement's next product at
/// that state reads them instead of computing them: bit for bit the product a system that
/// never records computes afresh, at a new state (the joint stiffness due again from the
/// recorded end forces), after a load time moved the end-node loads (part of the record's
/// key), and at a state other than the one recorded (then computed afresh). The recorded
/// force is the force computed without recording, bit for bit.
#[test]
fn a_state_the_restoring_force_recorded_gives_the_fresh_product_bit_for_bit() {
    let c = slender("eq21");
    let new_system = || {
        let mut s = MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).unwrap();
        s.begin_unit(0.2);
        s
    };
    let (mut recording, mut fresh) = (new_system(), new_system());
    let n = recording.n_dof();
    let q_ref = state(&recording.model, 3);
    let pattern = std::sync::Arc::new(Pattern::from_entries(n, recording.structure()));
    let mut load = vec![0.0; n];
    for s in [&mut recording, &mut fresh] {
        let mut sink = SymMatrix::zeros_like_pattern(&pattern, false);
        s.tangent(&q_ref, &mut sink); // the reference's loads: the unit start's
    }
    let d = Dynamic::new(4e8, 2e4, (0.8, 2e-5));
    let mut rng = SplitMix64::new(9);
    let (mut a, mut b, mut work) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // The first product (at the reference) turns the recording on.
    let x = uniform(&mut rng, n, 1.0);
    recording.tangent_change_mul(&q_ref, &q_ref, &x, &mut a, &mut work);
    // (load time, the state the force is evaluated at, the state of the product)
    let steps = [
        (0.2007, 4, 4),
        (0.2007, 6, 6),
        (0.2011, 6, 6),
        (0.2011, 7, 8),
    ];
    let mut last_time = None;
    for (t, forced, product) in steps {
        if last_time != Some(t) {
            recording.load(t, &mut load);
            fresh.load(t, &mut load);
            last_time = Some(t);
        }
        let (q_force, q) = (
            state(&recording.model, forced),
            state(&recording.model, product),
        );
        let mut force = vec![0.0; n];
        recording.restoring_force(
            &q_force,
            &pattern_matrix(&pattern),
            d,
            &mut force,
            &mut work,
        );
        let model = &fresh.model;
        let loads = model.joint_loads(&fresh.frozen, &model.pose(t));
        let mut unrecorded = vec![0.0; n];
        model.restoring_force(&fresh.frozen, &q_force, &loads, d, &mut unrecorded, None);
        assert_eq!(bits(&force), bits(&unrecorded), "t = {t}: the force");

        let x = uniform(&mut rng, n, 1.0);
        let before = (
            recording.tangent_change_fresh_passes(),
            fresh.tangent_change_fresh_passes(),
        );
        recording.tangent_change_mul(&q, &q_ref, &x, &mut a, &mut work);
        fresh.tangent_change_mul(&q, &q_ref, &x, &mut b, &mut work);
        assert!(a.iter().any(|v| *v != 0.0), "ΔK x is not zero");
        assert_eq!(bits(&a), bits(&b), "t = {t}, state {product}");
        let recorded = u64::from(forced != product);
        assert_eq!(
            recording.tangent_change_fresh_passes() - before.0,
            recorded,
            "t = {t}, state {product}: read from the record unless another state"
        );
        assert_eq!(fresh.tangent_change_fresh_passes() - before.1, 1);
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A matrix of the pattern, for the `System` calls that take one and do not read it.
fn pattern_matrix(pattern: &std::sync::Arc<Pattern>) -> SymMatrix {
    SymMatrix::zeros_like_pattern(pattern, false)
}

fn dense_values(k: &Mat<f64>) -> Vec<f64> {
    let n = k.nrows();
    (0..n)
        .flat_map(|j| (0..n).map(move |i| k[(i, j)]))
        .collect()
}

/// λ₁ of the tangent method and of the twin over the same window, both started along the
/// same seeded direction (the twin's seed is the tangent's xor "tWIN").
fn tangent_and_twin<S: System>(
    system: &mut S,
    c: &ResolvedCase,
    seed: u64,
    transient: f64,
) -> (f64, f64) {
    use kedsweep::solve::factor::LltSymbolicCache;
    use kedsweep::solve::newmark::{self, Outcome, Workspace};
    use kedsweep::solve::settings::NewmarkSettings;
    use kedsweep::solve::tangent::{TangentSettings, Tangents};
    use kedsweep::solve::twin::{Twin, TwinSettings};
    let settings = NewmarkSettings::from_simulation(&c.params.simulation);
    let pattern = std::sync::Arc::new(newmark::pattern_of(system));
    let mut ws = Workspace::new(pattern, settings.solver, &LltSymbolicCache::default());
    let n = system.n_dof();
    let renorm_steps = 10;
    let mut tangents = Tangents::new(
        n,
        1,
        TangentSettings {
            renorm_steps,
            transient,
            seed,
        },
    );
    let mut twin = Twin::new(
        n,
        TwinSettings {
            renorm_steps,
            transient,
            d0: TWIN_D0,
            seed: seed ^ 0x7457_494e,
        },
    );
    let (outcome, _) = newmark::integrate_with_riders(
        system,
        &settings,
        &mut ws,
        &mut newmark::NoObserver,
        None,
        &mut [&mut tangents, &mut twin],
    );
    assert_eq!(outcome, Outcome::Completed);
    assert_eq!(twin.failed, None);
    assert_eq!(twin.window(), tangents.window(), "the same window");
    (tangents.estimate().unwrap(), twin.estimate().unwrap())
}

/// The twin's separation here, relative to the state's norm: 4e−8, not MODEL.md's default
/// 1e−8. On this slender case a 1e−8 twin is at its round-off limit: its estimate over
/// [2, 3] s moved from −1.182 to −1.279 1/s between d0 = 1e−8 and 1.01e−8 (0.98 % and
/// 9.2 % from the tangent's −1.171), and by 8 % when the element's D was pre-summed (a
/// round-off-level change of the restoring force: 5e−18 of its norm). At 4e−8 the seeds
/// 11, 23 and 37 stay within 3.3 % of the tangent with either sum (measured 2026-12-24).
const TWIN_D0: f64 = 4e-8;

/// End to end through the integrator: the tangent method (K_T, the ΔK refinement with
/// each state's end-node loads) against the twin trajectory (a [`TWIN_D0`] copy stepped by
/// the nonlinear residual alone) on the slender mechanism (eq21, d = 10 mm, static
/// start), over [2, 3] s. The twin starts ten steps after the tangent vector, so the two
/// sample the finite-time exponent of slightly different directions: over this window
/// the tangent's estimate moves by 40 % from seed to seed (−0.81 … −1.17 1/s for seeds
/// 11, 23, 37) while tangent and twin differ by 0.6–3.3 %; 5 % is asserted. This is a coarse check; the sharp ones are the finite-difference and
/// assembled-matrix tests above. (A tangent from the first-order map on the second-order
/// residual cannot even serve Newton here: the static start and, from rest, the run at
/// 0.69 s fail.)
#[test]
fn the_tangent_follows_the_twin_on_the_slender_mechanism() {
    let c = case(
        "[mechanism]\ntrajectory = \"eq21\"\ndiameter = 0.010\n[simulation]\nduration = 3.0\n",
    );
    let mut system = MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).unwrap();
    assert!(system.model.second_order());
    let (tangent, twin) = tangent_and_twin(&mut system, &c, 11, 2.0);
    println!("tangent {tangent:.5}, twin {twin:.5} 1/s");
    assert!(
        (twin / tangent - 1.0).abs() < 0.05,
        "twin {twin} vs tangent {tangent}"
    );
}
