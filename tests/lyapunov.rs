//! The tangent-method λ₁ through the real Newmark integrator (MODEL.md §9, §11).
#![allow(clippy::needless_range_loop)] // index loops over 2×2 matrices read as the formulas

use std::sync::Arc;

use kedsweep::chaos::convergence::{LleStatus, batch_means, status};
use kedsweep::duffing::DuffingParams;
use kedsweep::duffing::DuffingSystem;
use kedsweep::rng::SplitMix64;
use kedsweep::solve::constants::NewmarkConstants;
use kedsweep::solve::factor::LltSymbolicCache;
use kedsweep::solve::newmark::{self, NoObserver, Observer, Outcome, State, Workspace};
use kedsweep::solve::settings::NewmarkSettings;
use kedsweep::solve::settings::{Initial, Solver};
use kedsweep::solve::system::System;
use kedsweep::solve::tangent::{TangentSettings, Tangents};

/// Newmark settings with the trapezoidal rule, one step per time unit, from `Initial::Rest`
/// (the tests pass their own initial state), and a sparse workspace for `system`.
fn one_step_units(system: &impl System, h: f64, steps: u64) -> (NewmarkSettings, Workspace) {
    let settings = NewmarkSettings {
        dt: h,
        steps,
        steps_per_unit: 1,
        gamma: 0.5,
        beta: 0.25,
        initial: Initial::Rest,
        solver: Solver::Sparse,
    };
    let ws = Workspace::new(
        Arc::new(newmark::pattern_of(system)),
        Solver::Sparse,
        &LltSymbolicCache::default(),
    );
    (settings, ws)
}

#[test]
fn chaotic_duffing_gives_the_published_exponent_within_two_percent() {
    // x'' + 0.2x' − x + x³ = 0.3 cos t, h = 2π/200 (MODEL.md §10: 0.1578–0.1581 for the
    // Newmark map at this h; 0.158 ± 2 % asked).
    let h = 2.0 * std::f64::consts::PI / 200.0;
    let periods = 15_000u64;
    let mut system = DuffingSystem {
        params: DuffingParams::default(),
        nonlinear: true,
    };
    let (settings, mut ws) = one_step_units(&system, h, 200 * periods);
    let transient = 100.0 * 2.0 * std::f64::consts::PI;
    let mut tangents = Tangents::new(
        1,
        1,
        TangentSettings {
            renorm_steps: 10,
            transient,
            seed: 7,
        },
    );
    let (outcome, _) = newmark::integrate_with_tangents(
        &mut system,
        &settings,
        &mut ws,
        &mut NoObserver,
        Some((&[1.0], &[0.0])),
        &mut tangents,
    );
    assert_eq!(outcome, Outcome::Completed);
    let lambda = tangents.estimate().unwrap();
    let se = batch_means(&tangents.growth_logs, 10.0 * h).unwrap();
    let error = se.standard_error;
    println!(
        "λ1 = {lambda:.5} 1/s over {:.0} s; ± {error:.5} (standard error, {} batches); refinements ≤ {}",
        tangents.window(),
        se.batches,
        tangents.max_refinements
    );
    assert!(
        error < 0.01 * lambda,
        "standard error {error} not under 1 % of {lambda}"
    );
    assert!((lambda / 0.158 - 1.0).abs() < 0.02, "λ1 = {lambda}");
}

#[test]
fn linear_frozen_mechanism_decays_at_the_discrete_newmark_rate_of_its_slowest_mode() {
    use kedsweep::fem::modal;
    use kedsweep::fem::system::MechanismSystem;
    use kedsweep::solve::system::System;
    use kedsweep::study::{LoadOptions, Study};
    // The baseline pose (eq21 at t = 0) held still, gravity off, linear, dt = 1e−3.
    let text = "name = \"frozen\"\n[trajectories.still]\nx = 1.2\ny = -0.15\nz = 0\nalpha = \"-pi/36\"\nbeta = \"-pi/36\"\n\
                [mechanism]\ntrajectory = \"still\"\n[simulation]\nnonlinear = false\ngravity = [0, 0, 0]\n\
                initial = \"rest\"\ndt = 1e-3\ntime_unit = 1e-3\nduration = 1.0\n";
    let study = Study::from_text(
        std::path::Path::new("frozen.toml"),
        text.into(),
        &LoadOptions::default(),
    )
    .unwrap();
    let case = &study.cases[0];
    let mut system =
        MechanismSystem::new(&case.mechanism().unwrap(), &case.params.damping).unwrap();
    let h = 1e-3;
    // Each mode's rate (1/2h) ln|ρ|², ρ the eigenvalues of its Newmark amplification.
    let frozen = system.model.freeze(&system.model.pose(0.0));
    let modes = modal::modes(&system.model, &frozen, None, 12).unwrap();
    let mut rates: Vec<f64> = modes
        .iter()
        .map(|m| {
            let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
            let c = system.a_m + system.a_k * w * w;
            let (num, den) = (
                1.0 - c * h / 2.0 + w * w * h * h / 4.0,
                1.0 + c * h / 2.0 + w * w * h * h / 4.0,
            );
            (num / den).ln() / (2.0 * h)
        })
        .collect();
    rates.sort_by(|a, b| b.total_cmp(a));
    let (expected, gap) = (rates[0], rates[0] - rates[1]);
    println!(
        "expected λ1 {expected:.4} 1/s (twist at {:.3} Hz), gap {gap:.4} 1/s",
        modes[0].frequency_hz
    );
    assert!(
        (expected + 0.624).abs() < 0.005,
        "MODEL.md §11 gives −0.624: {expected}"
    );
    let transient = 10.0 / gap;
    let window = 20.0 / gap;
    let mut sim = case.params.simulation.clone();
    sim.duration = transient + window;
    let settings = NewmarkSettings::from_simulation(&sim);
    let mut ws = Workspace::new(
        Arc::new(newmark::pattern_of(&system)),
        Solver::Sparse,
        &LltSymbolicCache::default(),
    );
    let mut tangents = Tangents::new(
        system.n_dof(),
        1,
        TangentSettings {
            renorm_steps: 10,
            transient,
            seed: 3,
        },
    );
    let (outcome, _) = newmark::integrate_with_tangents(
        &mut system,
        &settings,
        &mut ws,
        &mut NoObserver,
        None,
        &mut tangents,
    );
    assert_eq!(outcome, Outcome::Completed);
    let lambda = tangents.estimate().unwrap();
    println!("tangent λ1 {lambda:.4} 1/s over {:.0} s", tangents.window());
    assert!(
        (lambda / expected - 1.0).abs() < 0.01,
        "λ1 {lambda} vs {expected}"
    );
}

/// Two masses on two springs (ground–m1–m2), Rayleigh damped, no load.
struct TwoMasses {
    m: [f64; 2],
    k: [f64; 2],
    rayleigh: (f64, f64),
}

impl TwoMasses {
    fn stiffness(&self) -> [[f64; 2]; 2] {
        [[self.k[0] + self.k[1], -self.k[1]], [-self.k[1], self.k[1]]]
    }
}

impl kedsweep::solve::system::System for TwoMasses {
    fn n_dof(&self) -> usize {
        2
    }
    fn structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 0), (1, 1)]
    }
    fn nonlinear(&self) -> bool {
        false
    }
    fn begin_unit(&mut self, _: f64) {}
    fn mass(&self, sink: &mut kedsweep::solve::matrix::SymMatrix) {
        use kedsweep::solve::matrix::Accumulate;
        sink.add(0, 0, self.m[0]);
        sink.add(1, 1, self.m[1]);
    }
    fn linear_stiffness(&self, sink: &mut kedsweep::solve::matrix::SymMatrix) {
        use kedsweep::solve::matrix::Accumulate;
        let k = self.stiffness();
        for i in 0..2 {
            for j in 0..2 {
                sink.add(i, j, k[i][j]);
            }
        }
    }
    fn rayleigh(&self) -> (f64, f64) {
        self.rayleigh
    }
    fn tangent(&self, _: &[f64], sink: &mut kedsweep::solve::matrix::SymMatrix) {
        self.linear_stiffness(sink);
    }
    fn internal_force(&self, q: &[f64], out: &mut [f64]) {
        self.tangent_mul(q, q, out);
    }
    fn load(&mut self, _: f64, out: &mut [f64]) {
        out.fill(0.0);
    }
    fn tangent_mul(&self, _: &[f64], x: &[f64], out: &mut [f64]) {
        let k = self.stiffness();
        for i in 0..2 {
            out[i] = k[i][0] * x[0] + k[i][1] * x[1];
        }
    }
}

#[test]
fn all_exponents_of_a_small_system_sum_to_the_log_determinant_of_the_step_map() {
    let mut system = TwoMasses {
        m: [1.0, 0.5],
        k: [40.0, 25.0],
        rayleigh: (0.3, 0.004),
    };
    let h = 0.01;
    // The vectors settle into the modes' planes at the gap between the pairs (≈ 0.14
    // 1/s per exponent here): a transient of 150 s leaves e^−21 of the other plane.
    let (settings, mut ws) = one_step_units(&system, h, 20_000);
    let mut tangents = Tangents::new(
        2,
        4,
        TangentSettings {
            renorm_steps: 10,
            transient: 150.0,
            seed: 5,
        },
    );
    let (outcome, _) = newmark::integrate_with_tangents(
        &mut system,
        &settings,
        &mut ws,
        &mut NoObserver,
        None,
        &mut tangents,
    );
    assert_eq!(outcome, Outcome::Completed);
    let exponents = tangents.exponents().unwrap();
    // The modes: ω² from det(K − ω² M) = 0; each contributes (1/h) ln|ρ|² with
    // |ρ|² = (1 − ch/2 + ω²h²/4)/(1 + ch/2 + ω²h²/4), c = a_M + a_K ω², to the sum
    // of its two exponents; the map's determinant on (q, q̇) is their product.
    let k = system.stiffness();
    let (a, b, c) = (
        system.m[0] * system.m[1],
        -(k[0][0] * system.m[1] + k[1][1] * system.m[0]),
        k[0][0] * k[1][1] - k[0][1] * k[1][0],
    );
    let roots = [
        (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a),
        (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a),
    ];
    let mode_sums: Vec<f64> = roots
        .iter()
        .map(|&w2| {
            let damping = system.rayleigh.0 + system.rayleigh.1 * w2;
            ((1.0 - damping * h / 2.0 + w2 * h * h / 4.0)
                / (1.0 + damping * h / 2.0 + w2 * h * h / 4.0))
                .ln()
                / h
        })
        .collect();
    let expected: f64 = mode_sums.iter().sum();
    let sum: f64 = exponents.iter().sum();
    println!("exponents {exponents:?}, sum {sum:.10} vs {expected:.10}; mode pairs {mode_sums:?}");
    // The volume growth of the whole space: exact in every interval, round-off only.
    assert!(
        (sum / expected - 1.0).abs() < 1e-6,
        "sum {sum} vs {expected}"
    );
    // QR keeps the slowest mode's plane first: the first two exponents sum to its
    // (1/h) ln|ρ|², the last two to the other's. (Within a pair the two exponents
    // converge only like 1/T, as the vectors turn in the mode's plane.)
    let (slow, fast) = (
        mode_sums[0].max(mode_sums[1]),
        mode_sums[0].min(mode_sums[1]),
    );
    assert!(
        ((exponents[0] + exponents[1]) / slow - 1.0).abs() < 1e-6,
        "slow pair {slow}"
    );
    assert!(
        ((exponents[2] + exponents[3]) / fast - 1.0).abs() < 1e-6,
        "fast pair {fast}"
    );
}

#[test]
fn the_twin_trajectory_agrees_with_the_tangent_method_on_chaotic_and_periodic_duffing() {
    use kedsweep::solve::twin::{Twin, TwinSettings};
    // Both estimates ride the same integration (3000 periods of x'' + 0.2x' − x + x³ =
    // F cos t, h = 2π/200) over the same window, the twin re-based on the nominal state at
    // every renormalisation: they differ only by the twin's finite d0 (1e−8) and its Newton
    // tolerance, so they agree far inside the 3 % the issue asks: 1e−3 asserted
    // (measured: 1e−5 or better).
    let h = 2.0 * std::f64::consts::PI / 200.0;
    let transient = 100.0 * 2.0 * std::f64::consts::PI;
    for (forcing, tolerance) in [(0.3, 1e-3), (0.1, 1e-3)] {
        let mut system = DuffingSystem {
            params: DuffingParams {
                forcing_amplitude: forcing,
                ..DuffingParams::default()
            },
            nonlinear: true,
        };
        let (settings, mut ws) = one_step_units(&system, h, 200 * 3000);
        let mut tangents = Tangents::new(
            1,
            1,
            TangentSettings {
                renorm_steps: 10,
                transient,
                seed: 7,
            },
        );
        let mut twin = Twin::new(
            1,
            TwinSettings {
                renorm_steps: 10,
                transient,
                d0: 1e-8,
                seed: 7,
            },
        );
        let (outcome, _) = newmark::integrate_with_riders(
            &mut system,
            &settings,
            &mut ws,
            &mut NoObserver,
            Some((&[1.0], &[0.0])),
            &mut [&mut tangents, &mut twin],
        );
        assert_eq!(outcome, Outcome::Completed);
        assert_eq!(twin.failed, None);
        let (tangent, twin_lle) = (tangents.estimate().unwrap(), twin.estimate().unwrap());
        println!(
            "F = {forcing}: tangent {tangent:.5}, twin {twin_lle:.5} 1/s over {:.0} s (Newton ≤ {} solves)",
            twin.window(),
            twin.max_solves
        );
        assert!(
            (twin_lle / tangent - 1.0).abs() < tolerance,
            "F = {forcing}: twin {twin_lle} vs tangent {tangent}"
        );
        assert_eq!(twin.window(), tangents.window(), "the same window");
    }
}

/// λ₁ of the chaotic Duffing oscillator (F = 0.3, h = 2π/200) from x(0) = `x0` over
/// `periods` forcing periods after a 20 s transient, from tangent seed `seed`.
fn duffing_tangents(periods: u64, seed: u64, x0: f64) -> Tangents {
    let h = 2.0 * std::f64::consts::PI / 200.0;
    let mut system = DuffingSystem {
        params: DuffingParams::default(),
        nonlinear: true,
    };
    let (settings, mut ws) = one_step_units(&system, h, 200 * periods);
    let mut tangents = Tangents::new(
        1,
        1,
        TangentSettings {
            renorm_steps: 10,
            transient: 20.0,
            seed,
        },
    );
    let (outcome, _) = newmark::integrate_with_tangents(
        &mut system,
        &settings,
        &mut ws,
        &mut NoObserver,
        Some((&[x0], &[0.0])),
        &mut tangents,
    );
    assert_eq!(outcome, Outcome::Completed);
    tangents
}

#[test]
fn the_batch_means_interval_covers_the_duffing_exponent_over_independent_seeds() {
    // 20 tangent seeds, each with its own initial state (x(0) from the seed: independent
    // windows of the attractor), 1000 periods each. The 95 % interval λ₁ ± t_{B−1} SE
    // should cover 0.158 (the Newmark map's 0.1578–0.1581) in ~19 of 20; fewer than 16
    // has probability < 0.3 % for a true 95 % interval, so the test fails on a real
    // underestimate of the error, not on chance.
    let h = 2.0 * std::f64::consts::PI / 200.0;
    let mut covered = 0;
    let (mut estimates, mut errors) = (Vec::new(), Vec::new());
    for seed in 0..20u64 {
        let tangents = duffing_tangents(1000, seed, 0.1 * seed as f64 - 1.0);
        let lle = tangents.estimate().unwrap();
        let se = batch_means(&tangents.growth_logs, 10.0 * h).unwrap();
        covered += ((lle - 0.158).abs() <= se.half_width_95) as usize;
        estimates.push(lle);
        errors.push(se.standard_error);
        println!(
            "seed {seed}: λ₁ = {lle:.4} ± {:.4} ({} batches)",
            se.half_width_95, se.batches
        );
    }
    assert!(
        covered >= 16,
        "the 95 % interval covered 0.158 in {covered} of 20"
    );
    // The standard error is the spread of independent estimates: the mean SE against the
    // sample standard deviation over the 20 seeds (itself uncertain by ~16 %: 0.6–1.6).
    let mean = estimates.iter().sum::<f64>() / 20.0;
    let spread = (estimates.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / 19.0).sqrt();
    let se = errors.iter().sum::<f64>() / 20.0;
    println!("covered {covered}/20; spread {spread:.5}, mean standard error {se:.5}");
    assert!(
        (0.6..1.6).contains(&(se / spread)),
        "SE {se} against spread {spread}"
    );
}

#[test]
fn a_short_window_has_a_wide_error_bar_and_is_never_converged() {
    // 30 periods (188 s after the transient: 10/0.158 = 63 s, so the window rule holds,
    // but not the drift one necessarily) against 3000: the interval is several times
    // wider, and 5 periods (31 s < 63 s) are window_short whatever the drift.
    let h = 2.0 * std::f64::consts::PI / 200.0;
    let interval = 10.0 * h;
    let short = duffing_tangents(30, 3, 1.0);
    let long = duffing_tangents(3000, 3, 1.0);
    let (s, l) = (
        batch_means(&short.growth_logs, interval).unwrap(),
        batch_means(&long.growth_logs, interval).unwrap(),
    );
    println!(
        "30 periods: ± {:.4}; 3000 periods: ± {:.4}",
        s.half_width_95, l.half_width_95
    );
    assert!(s.half_width_95 > 5.0 * l.half_width_95, "{s:?} vs {l:?}");
    let tiny = duffing_tangents(5, 3, 1.0);
    let n = tiny.growth_logs.len();
    assert_eq!(
        status(tiny.estimate(), n, interval, &tiny.running),
        LleStatus::WindowShort
    );
    assert_eq!(
        status(
            long.estimate(),
            long.growth_logs.len(),
            interval,
            &long.running
        ),
        LleStatus::Converged
    );
}

/// Every displacement of a run (the initial one first).
struct Displacements(Vec<f64>);

impl<S: ?Sized> Observer<S> for Displacements {
    fn initial(&mut self, s: &State, _: &S) {
        self.0.push(s.q[0]);
    }
    fn step(&mut self, _: u64, _: f64, s: &State, _: &S) {
        self.0.push(s.q[0]);
    }
}

/// The growth logs of a Duffing tangent vector by the closed form of the one-DOF
/// linearised step along the run's own displacements `q`:
/// δq' = rhs / (k1 + 3 k3 q'² + a0 m + a1 c), Step 7, renormalised every `renorm` steps in κ δq² + m δv² (MODEL.md §9), from
/// the seeded start `Tangents::new` draws (δq, δv uniform in [−1, 1], δa consistent); the
/// first renormalisation starts the window.
fn closed_form_growth_logs(
    p: &DuffingParams,
    q: &[f64],
    h: f64,
    renorm: usize,
    seed: u64,
) -> Vec<f64> {
    let k = NewmarkConstants::new(h, 0.5, 0.25);
    let a = k.a;
    let mut rng = SplitMix64::new(seed);
    let (mut dq, mut dv) = (2.0 * rng.next_f64() - 1.0, 2.0 * rng.next_f64() - 1.0);
    let k_t = |x: f64| p.linear_stiffness + 3.0 * p.cubic_stiffness * x * x;
    let (m, c, kappa) = (p.mass, p.damping, p.linear_stiffness.abs());
    let mut da = -(c * dv + k_t(q[0]) * dq) / m;
    let mut logs = Vec::new();
    let normalise = |dq: &mut f64, dv: &mut f64, da: &mut f64| {
        let r = (kappa * *dq * *dq + m * *dv * *dv).sqrt();
        (*dq, *dv, *da) = (*dq / r, *dv / r, *da / r);
        r.ln()
    };
    normalise(&mut dq, &mut dv, &mut da);
    for n in 0..q.len() - 1 {
        let rhs = m * (a[0] * dq + a[2] * dv + a[3] * da) + c * (a[1] * dq + a[4] * dv + a[5] * da);
        let dq_next = rhs / (k_t(q[n + 1]) + a[0] * m + a[1] * c);
        (dv, da) = k.step7(dq, dv, da, dq_next);
        dq = dq_next;
        if (n + 1) % renorm == 0 {
            logs.push(normalise(&mut dq, &mut dv, &mut da));
        }
    }
    logs.remove(0); // the window starts at the first renormalisation
    logs
}

/// The tangent's refinement solves the exact linearised step (MODEL.md §9) whatever the
/// factorisation it refines on: a forced Duffing with fresh units (K* each step), stale
/// 50-step units (|ΔK| ≈ 1e−3 of K*: 3–9 corrections a step, so a wrong sign on a later
/// correction shows) and a stiffer one whose stale units turn to full Newton (the tangent
/// then solved on the refactorised K*), each against the closed form along its own
/// trajectory. Tolerance 1e−8 on each growth log: the refinement stops at 1e−12 relative
/// per step, and 120 steps of a 2-D map with |λ| dt ≈ 0.01 grow that at most ≈ 100× (seen:
/// ≤ 1e−9); the errors found were 4e−7 relative per step (the sign) and O(1) (full Newton).
#[test]
fn the_tangent_of_a_duffing_step_is_its_closed_form_linearisation() {
    for (k3, f, steps_per_unit, full_newton) in [
        (5.0, 2.0, 1, false),
        (5.0, 2.0, 50, false),
        (50.0, 40.0, 50, true),
    ] {
        let params = DuffingParams {
            cubic_stiffness: k3,
            linear_stiffness: -1.0,
            forcing_amplitude: f,
            initial_displacement: 1.5,
            ..DuffingParams::default()
        };
        let mut system = DuffingSystem {
            params: params.clone(),
            nonlinear: true,
        };
        let h = 0.05;
        let (mut settings, mut ws) = one_step_units(&system, h, 120);
        settings.steps_per_unit = steps_per_unit;
        let mut tangents = Tangents::new(
            1,
            1,
            TangentSettings {
                renorm_steps: 5,
                transient: 0.0,
                seed: 3,
            },
        );
        let mut displacements = Displacements(Vec::new());
        let (outcome, stats) = newmark::integrate_with_tangents(
            &mut system,
            &settings,
            &mut ws,
            &mut displacements,
            Some((&[1.5], &[0.0])),
            &mut tangents,
        );
        assert_eq!(outcome, Outcome::Completed);
        let what = format!("k3 = {k3}, F = {f}, {steps_per_unit}-step units");
        assert_eq!(
            stats.full_newton_steps > 0,
            full_newton,
            "{what}: {stats:?}"
        );
        assert!(
            tangents.max_refinements >= 2 || steps_per_unit == 1,
            "{what}: corrections"
        );
        let expected = closed_form_growth_logs(&params, &displacements.0, h, 5, 3);
        assert_eq!(tangents.growth_logs.len(), expected.len(), "{what}");
        let worst = tangents
            .growth_logs
            .iter()
            .zip(&expected)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        println!(
            "{what}: {} growth logs, worst difference {worst:.1e}",
            expected.len()
        );
        assert!(worst < 1e-8, "{what}: growth logs differ by {worst:e}");
    }
}
