//! Newmark (MODEL.md §8, §11) through the same integrator every case uses: closed forms,
//! convergence orders, energy, discrete modal decay, Duffing against RK4, determinism.

use kedsweep::case::integrate;
use kedsweep::duffing::DuffingParams;
use kedsweep::duffing::DuffingSystem;
use kedsweep::reference::{Oscillator, rk4_step};
use kedsweep::solve::factor::LltSymbolicCache;
use kedsweep::solve::newmark::{self, Observer, Outcome, State, Workspace};
use kedsweep::solve::settings::NewmarkSettings;
use kedsweep::solve::settings::{Initial, Solver};
use kedsweep::solve::system::System;

/// Records q[0] (and q̇[0]) at every step.
#[derive(Default)]
struct Trace {
    t: Vec<f64>,
    x: Vec<f64>,
    v: Vec<f64>,
}

impl<S: ?Sized> Observer<S> for Trace {
    fn step(&mut self, _: u64, t: f64, s: &State, _: &S) {
        self.t.push(t);
        self.x.push(s.q[0]);
        self.v.push(s.v[0]);
    }
}

fn settings(dt: f64, steps: u64) -> NewmarkSettings {
    NewmarkSettings {
        dt,
        steps,
        steps_per_unit: 1,
        gamma: 0.5,
        beta: 0.25,
        initial: Initial::Rest,
        solver: Solver::Sparse,
    }
}

fn run<S: System>(system: &mut S, s: &NewmarkSettings) -> (Outcome, Trace) {
    let mut trace = Trace::default();
    let mut ws = None;
    let (outcome, _) =
        integrate::integrate_system(system, s, &mut ws, &LltSymbolicCache::default(), &mut trace);
    (outcome, trace)
}

fn oscillator() -> Oscillator {
    Oscillator {
        mass: 2.0,
        damping: 0.3,
        stiffness: 2.0 * (2.0 * std::f64::consts::PI).powi(2),
        force: 5.0,
        omega: 3.0,
    }
}

#[test]
fn forced_damped_oscillator_converges_to_the_closed_form_at_second_order() {
    let total = 10.0;
    let mut errors = Vec::new();
    for steps in [1000u64, 2000, 4000] {
        let (outcome, trace) = run(&mut oscillator(), &settings(total / steps as f64, steps));
        assert_eq!(outcome, Outcome::Completed);
        let err = trace
            .t
            .iter()
            .zip(&trace.x)
            .map(|(&t, &x)| (x - oscillator().exact(t)).abs())
            .fold(0.0, f64::max);
        errors.push(err);
    }
    let amplitude = (0..1000)
        .map(|i| oscillator().exact(i as f64 * 0.01).abs())
        .fold(0.0, f64::max);
    println!("max errors {errors:?} of amplitude {amplitude}");
    // Average acceleration is second order: halving dt divides the error by 4 (±5 %).
    for w in errors.windows(2) {
        assert!((w[0] / w[1] - 4.0).abs() < 0.2, "ratio {}", w[0] / w[1]);
    }
    assert!(errors[2] < 1e-3 * amplitude);
}

#[test]
fn undamped_linear_free_vibration_conserves_energy_to_round_off() {
    let mut o = Oscillator {
        damping: 0.0,
        force: 0.0,
        ..oscillator()
    };
    let s = settings(1e-3, 20_000);
    let mut trace = Trace::default();
    let mut ws = Workspace::new(
        std::sync::Arc::new(newmark::pattern_of(&o)),
        Solver::Sparse,
        &LltSymbolicCache::default(),
    );
    let (outcome, _) = newmark::integrate_from(&mut o, &s, &mut ws, &mut trace, &[0.1], &[0.0]);
    assert_eq!(outcome, Outcome::Completed);
    let energy = |x: f64, v: f64| 0.5 * o.mass * v * v + 0.5 * o.stiffness * x * x;
    let e0 = energy(0.1, 0.0);
    let worst = trace
        .x
        .iter()
        .zip(&trace.v)
        .map(|(&x, &v)| (energy(x, v) / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    // The trapezoidal rule conserves the quadratic energy exactly, so only round-off is
    // left: at most 4ε per step over 20,000 steps (seen: 8e−12, about 2ε per step).
    assert!(
        worst < 4.0 * f64::EPSILON * 20_000.0,
        "relative energy drift {worst:e}"
    );
}

#[test]
fn duffing_matches_a_fine_rk4_reference_to_the_newmark_error() {
    let p = DuffingParams::default();
    let f = |t: f64, y: [f64; 2]| {
        [
            y[1],
            (p.forcing_amplitude * (p.forcing_frequency * t).cos()
                - p.damping * y[1]
                - p.linear_stiffness * y[0]
                - p.cubic_stiffness * y[0].powi(3))
                / p.mass,
        ]
    };
    // From x = 1 in the right-hand well (x = 0 is the saddle, which amplifies every error
    // by e^t). RK4 with 200,000 steps: its error, ∝ h⁴, is ~1e−13, far below the Newmark
    // errors compared.
    let total = 4.0 * std::f64::consts::PI;
    let mut y = [1.0, 0.0];
    let fine = 200_000;
    let h = total / fine as f64;
    for i in 0..fine {
        y = rk4_step(f, i as f64 * h, y, h);
    }
    let mut errors = Vec::new();
    for steps in [400u64, 800, 1600] {
        let mut system = DuffingSystem {
            params: p.clone(),
            nonlinear: true,
        };
        let s = settings(total / steps as f64, steps);
        let mut trace = Trace::default();
        let mut ws = Workspace::new(
            std::sync::Arc::new(newmark::pattern_of(&system)),
            Solver::Sparse,
            &LltSymbolicCache::default(),
        );
        let (outcome, _) =
            newmark::integrate_from(&mut system, &s, &mut ws, &mut trace, &[1.0], &[0.0]);
        assert_eq!(outcome, Outcome::Completed);
        errors.push((trace.x.last().unwrap() - y[0]).abs());
    }
    println!("Duffing x(4π) errors {errors:?}, reference {}", y[0]);
    for w in errors.windows(2) {
        assert!(
            (w[0] / w[1] - 4.0).abs() < 0.4,
            "second order: ratio {}",
            w[0] / w[1]
        );
    }
    assert!(errors[2] < 1e-4, "{errors:?}");
}

#[test]
fn a_runaway_case_ends_diverged_with_its_time_and_residual_not_a_panic() {
    // A softening spring pushed past its peak force has no equilibrium: Newton runs away.
    let params = DuffingParams {
        linear_stiffness: 1.0,
        cubic_stiffness: -1.0,
        forcing_amplitude: 50.0,
        forcing_frequency: 0.0,
        damping: 0.0,
        ..DuffingParams::default()
    };
    let mut system = DuffingSystem {
        params,
        nonlinear: true,
    };
    let (outcome, _) = run(&mut system, &settings(0.05, 2000));
    match outcome {
        Outcome::Diverged {
            time,
            residual,
            reason,
        } => {
            assert!(time > 0.0 && time <= 100.0, "{time}");
            assert!(!reason.is_empty());
            println!("diverged at t = {time} s, residual {residual:e}: {reason}");
        }
        other => panic!("expected divergence, got {other:?}"),
    }
}
