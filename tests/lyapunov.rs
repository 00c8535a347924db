//! The tangent-method λ₁ through the real Newmark integrator (MODEL.md §9, §11).

use std::sync::Arc;

use kedsweep::duffing::DuffingSystem;
use kedsweep::solve::factor::SymbolicCache;
use kedsweep::solve::newmark::{self, NewmarkSettings, NoObserver, Outcome, Workspace};
use kedsweep::solve::tangent::{TangentSettings, Tangents};
use kedsweep::study::params::{DuffingParams, Initial, Solver};

/// Mean and standard error of the rate from blocks of the growth logarithms.
fn rate_with_error(logs: &[f64], interval: f64, blocks: usize) -> (f64, f64) {
    let per = logs.len() / blocks;
    let rates: Vec<f64> = (0..blocks)
        .map(|b| logs[b * per..(b + 1) * per].iter().sum::<f64>() / (per as f64 * interval))
        .collect();
    let mean = rates.iter().sum::<f64>() / blocks as f64;
    let var = rates.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (blocks - 1) as f64;
    (mean, (var / blocks as f64).sqrt())
}

#[test]
fn chaotic_duffing_gives_the_published_exponent_within_two_percent() {
    // x'' + 0.2x' − x + x³ = 0.3 cos t, h = 2π/200 (MODEL.md §10: 0.1578–0.1581 for the
    // Newmark map at this h; 0.158 ± 2 % asked).
    let h = 2.0 * std::f64::consts::PI / 200.0;
    let periods = 15_000u64;
    let settings = NewmarkSettings {
        dt: h,
        steps: 200 * periods,
        steps_per_unit: 1,
        gamma: 0.5,
        beta: 0.25,
        initial: Initial::Rest,
        solver: Solver::Sparse,
    };
    let mut system = DuffingSystem {
        params: DuffingParams::default(),
        nonlinear: true,
    };
    let mut ws = Workspace::new(
        Arc::new(newmark::pattern_of(&system)),
        Solver::Sparse,
        &SymbolicCache::default(),
    );
    let transient = 100.0 * 2.0 * std::f64::consts::PI;
    let mut tangents = Tangents::new(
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
    let (mean, error) = rate_with_error(&tangents.growth_logs, 10.0 * h, 25);
    println!(
        "λ1 = {lambda:.5} 1/s over {:.0} s; block mean {mean:.5} ± {error:.5} (standard error, 25 blocks); refinements ≤ {}",
        tangents.window(),
        tangents.max_refinements
    );
    assert!(
        error < 0.01 * lambda,
        "standard error {error} not under 1 % of {lambda}"
    );
    assert!((lambda / 0.158 - 1.0).abs() < 0.02, "λ1 = {lambda}");
}
