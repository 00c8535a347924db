//! The mechanism through the integrator (MODEL.md §8, §11): free vibration at a frozen
//! pose decays exactly as the discrete Newmark recursion of each mode; the baseline runs
//! linear and nonlinear; results converge as the time unit shrinks to dt; the sparse and
//! dense paths agree; repeated runs are bit-identical.

use std::sync::Arc;

use kedsweep::case::integrate;
use kedsweep::fem::modal;
use kedsweep::fem::system::MechanismSystem;
use kedsweep::solve::factor::LltSymbolicCache;
use kedsweep::solve::newmark::{self, NewmarkConstants, Observer, Outcome, State, Workspace};
use kedsweep::solve::settings::NewmarkSettings;
use kedsweep::study::{ResolvedCase, Study};

fn case(extra: &str) -> ResolvedCase {
    Study::first_case(extra).expect("a valid test study")
}

/// The platform's elastic displacement u_0 at every step, and the full final state.
#[derive(Default)]
struct Platform {
    u: Vec<[f64; 3]>,
    last: Option<State>,
}

impl<S: ?Sized> Observer<S> for Platform {
    fn step(&mut self, _: u64, _: f64, s: &State, _: &S) {
        let n = s.q.len();
        self.u.push([s.q[n - 6], s.q[n - 5], s.q[n - 4]]);
        self.last = Some(s.clone());
    }
}

fn run(c: &ResolvedCase) -> (integrate::CaseRun, Platform) {
    let mut obs = Platform::default();
    let run = integrate::integrate(c, &mut None, &integrate::Shared::default(), &mut obs);
    (run, obs)
}

#[test]
fn free_vibration_at_a_frozen_pose_follows_the_discrete_newmark_recursion_of_each_mode() {
    // A still platform, no gravity: Q = 0; the matrices of every unit are the same.
    let c = case(
        "[trajectories.still]\nx = 1.2\ny = 0\nz = 0\n[mechanism]\ntrajectory = \"still\"\n\
         [simulation]\nnonlinear = false\ngravity = [0, 0, 0]\ninitial = \"rest\"\nduration = 0.2\n",
    );
    let mut system = MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).unwrap();
    let frozen = system.model.freeze(&system.model.pose(0.0));
    let modes = modal::modes(&system.model, &frozen, None, 2).unwrap();
    let (m, _) = modal::dense_mass_stiffness(&system.model, &frozen);
    let settings = NewmarkSettings::from_simulation(&c.params.simulation);
    let consts = NewmarkConstants::new(settings.dt, settings.gamma, settings.beta).a;
    for mode in &modes {
        let x0 = 1e-4;
        let q0: Vec<f64> = mode.shape.iter().map(|p| x0 * p).collect();
        let mut obs = Platform::default();
        let mut states = Vec::new();
        struct All<'a>(&'a mut Vec<State>);
        impl<S: ?Sized> Observer<S> for All<'_> {
            fn step(&mut self, _: u64, _: f64, s: &State, _: &S) {
                self.0.push(s.clone());
            }
        }
        let mut ws = Workspace::new(
            Arc::new(newmark::pattern_of(&system)),
            settings.solver,
            &LltSymbolicCache::default(),
        );
        let (outcome, _) = newmark::integrate_from(
            &mut system,
            &settings,
            &mut ws,
            &mut All(&mut states),
            &q0,
            &vec![0.0; q0.len()],
        );
        assert_eq!(outcome, Outcome::Completed);
        let _ = &mut obs;
        // The scalar recursion of x'' + c x' + ω² x = 0, c = a_M + a_K ω² (Steps 3–7).
        let w2 = (2.0 * std::f64::consts::PI * mode.frequency_hz).powi(2);
        let cm = system.a_m + system.a_k * w2;
        let (mut x, mut v) = (x0, 0.0);
        let mut a = -w2 * x;
        let k_star = w2 + consts[0] + consts[1] * cm;
        let mut worst: f64 = 0.0;
        for s in &states {
            let q_star = consts[0] * x
                + consts[2] * v
                + consts[3] * a
                + cm * (consts[1] * x + consts[4] * v + consts[5] * a);
            let x1 = q_star / k_star;
            let a1 = consts[0] * (x1 - x) - consts[2] * v - consts[3] * a;
            v += consts[6] * a + consts[7] * a1;
            (x, a) = (x1, a1);
            // Modal coordinate φᵀ M q of the mechanism.
            let n = s.q.len();
            let modal: f64 = (0..n)
                .map(|i| mode.shape[i] * (0..n).map(|j| m[(i, j)] * s.q[j]).sum::<f64>())
                .sum();
            worst = worst.max((modal - x).abs());
        }
        println!(
            "mode {:.4} Hz: final amplitude {x:.3e} of {x0:e}, worst deviation {worst:.2e}",
            mode.frequency_hz
        );
        // Decoupled modes (Rayleigh damping, M-orthonormal shapes): only round-off of the
        // 180-DOF solves separates the two, accumulated over 2000 steps.
        assert!(worst < 1e-9 * x0, "worst deviation {worst:e}");
        assert!(x.abs() < x0, "the mode decays");
    }
}

#[test]
fn baseline_runs_linear_and_nonlinear_with_few_newton_solves() {
    for nonlinear in [false, true] {
        let c = case(&format!(
            "[simulation]\nduration = 0.2\nnonlinear = {nonlinear}\n"
        ));
        let (run, obs) = run(&c);
        assert_eq!(run.outcome, Outcome::Completed);
        let s = &run.stats;
        println!(
            "nonlinear {nonlinear}: {} steps, {} units, {} factorisations ({} unit, {} Newton, {} initial), solves mean {:.3} max {}, full-Newton steps {}, {:.3} s",
            s.steps,
            s.time_units,
            s.factorisations(),
            s.factorisations_unit,
            s.factorisations_newton,
            s.factorisations_initial,
            s.mean_solves_per_step(),
            s.max_solves_per_step,
            s.full_newton_steps,
            s.wall_time_s
        );
        assert_eq!(
            (s.steps, s.time_units, s.factorisations_unit),
            (2000, 200, 200)
        );
        assert_eq!(
            s.full_newton_steps, 0,
            "modified Newton suffices for the baseline"
        );
        assert!(s.max_solves_per_step <= 3 && s.mean_solves_per_step() >= 1.0);
        assert_eq!(obs.u.len(), 2000);
        let peak = obs.u.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(peak > 1e-7 && peak < 1e-3, "platform deflection {peak:e} m");
    }
}

#[test]
fn results_converge_as_the_time_unit_shrinks_to_dt() {
    let series = |unit: f64| {
        let c = case(&format!(
            "[simulation]\nduration = 0.2\ntime_unit = {unit:e}\ninitial = \"rest\"\n"
        ));
        run(&c).1.u
    };
    let reference = series(1e-4);
    let scale = reference
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let mut table = Vec::new();
    for unit in [1e-3, 5e-4, 2e-4] {
        let s = series(unit);
        let diff = s
            .iter()
            .zip(&reference)
            .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
            .fold(0.0, f64::max);
        table.push((unit, diff / scale));
    }
    println!("time unit → max |u0 − u0(time unit = dt)| / max |u0|: {table:?}");
    // Freezing the coefficients over a unit is a first-order error in its length.
    assert!(
        table.windows(2).all(|w| w[1].1 < w[0].1),
        "decreasing: {table:?}"
    );
    assert!(
        table[0].1 < 0.05,
        "1 ms units within 5 % of per-step matrices: {table:?}"
    );
}

#[test]
fn sparse_and_dense_paths_agree_and_repeated_runs_are_bit_identical() {
    let sparse = case("[simulation]\nduration = 0.05\ninitial = \"rest\"\n");
    let dense = case("[simulation]\nduration = 0.05\ninitial = \"rest\"\nsolver = \"dense\"\n");
    let (_, a) = run(&sparse);
    let (_, b) = run(&dense);
    let scale = a.u.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff =
        a.u.iter()
            .zip(&b.u)
            .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
            .fold(0.0, f64::max);
    // Two factorisations of the same matrices: round-off only.
    assert!(
        diff <= 1e-9 * scale,
        "sparse vs dense {diff:e} of {scale:e}"
    );
    // The same case twice, and after another case in a reused workspace: same bits.
    let (_, again) = run(&sparse);
    assert_eq!(a.last, again.last);
    let shared = integrate::Shared::default();
    let mut ws = None;
    let other = case("[simulation]\nduration = 0.05\n[mechanism]\ndiameter = 0.03\n");
    integrate::integrate(&other, &mut ws, &shared, &mut Platform::default());
    let mut reused = Platform::default();
    integrate::integrate(&sparse, &mut ws, &shared, &mut reused);
    assert_eq!(a.last, reused.last);
    assert_eq!(
        shared.symbolic.len(),
        1,
        "one symbolic analysis for one mesh topology"
    );
}

#[test]
fn shared_kinematics_tables_change_no_bit_and_are_shared_by_trajectory() {
    let c = case("[simulation]\nduration = 0.03\n");
    // Without a table: the system evaluates the trajectory's expressions at every step.
    let mut system = MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).unwrap();
    assert!(system.model.jets.is_none());
    let settings = NewmarkSettings::from_simulation(&c.params.simulation);
    let mut direct = Platform::default();
    integrate::integrate_system(
        &mut system,
        &settings,
        &mut None,
        &LltSymbolicCache::default(),
        &mut direct,
    );
    // With one (run_case always shares them).
    let shared = integrate::Shared::default();
    let mut tabled = Platform::default();
    integrate::integrate(&c, &mut None, &shared, &mut tabled);
    assert_eq!(direct.u, tabled.u);
    assert_eq!(direct.last, tabled.last);
    let other = case("[simulation]\nduration = 0.03\n[mechanism]\ndiameter = 0.03\n");
    integrate::integrate(&other, &mut None, &shared, &mut Platform::default());
    assert_eq!(
        shared.kinematics.len(),
        1,
        "the same trajectory and steps: one table"
    );
}
