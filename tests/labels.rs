//! Every row of the label decision table (docs/INDICATORS.md "Labels", `chaos::label`)
//! on the test signals of issue 19: from a series alone (`analyze`'s path) and from a
//! sweep, where the tangent λ₁ enters only when it converged.

mod common;

use std::f64::consts::{PI, SQRT_2};

use kedsweep::chaos::label::Label;
use kedsweep::chaos::series::{SeriesIndicators, analyze_series};
use kedsweep::output::read::read_table;
use kedsweep::reference::{logistic, lorenz_x};
use kedsweep::rng::SplitMix64;
use ndarray::Array1;

fn analyse(x: Array1<f64>, dt: f64) -> SeriesIndicators {
    let t = Array1::from_iter((0..x.len()).map(|i| i as f64 * dt));
    analyze_series(t.view(), x.view(), None, 1).unwrap()
}

fn signal(f: impl Fn(f64) -> f64, n: usize, dt: f64) -> Array1<f64> {
    Array1::from_iter((0..n).map(|i| f(i as f64 * dt)))
}

fn assert_label(name: &str, found: &SeriesIndicators, expected: Option<Label>) {
    assert_eq!(
        found.label,
        expected,
        "{name}: K {:?}, {} section points, lines {:?}, Rosenstein {:?}, notes {:?}",
        found.k01,
        found.section_points,
        found.lines,
        found.lle.as_ref().map(|l| l.lle_per_s),
        found.notes
    );
}

#[test]
fn series_signals_get_the_label_their_evidence_supports() {
    let dt = 0.01;
    let sine = analyse(signal(|t| (2.0 * PI * 1.3 * t).sin(), 20_000, dt), dt);
    assert_label("sine", &sine, Some(Label::Periodic));
    // 1 % noise (of the amplitude) scatters the velocity-zero points and makes spurious
    // maxima, but the lines still hold > 99 % of the power.
    let mut rng = SplitMix64::new(11);
    let noisy = signal(|t| (2.0 * PI * 1.3 * t).sin(), 20_000, dt)
        .mapv(|x| x + 0.02 * (rng.next_f64() - 0.5) * 3f64.sqrt());
    assert_label(
        "sine + 1 % noise",
        &analyse(noisy, dt),
        Some(Label::Periodic),
    );
    let tones = analyse(
        signal(
            |t| (2.0 * t).sin() + 0.7 * (2.0 * SQRT_2 * t).sin(),
            20_000,
            dt,
        ),
        dt,
    );
    assert_label(
        "two incommensurate tones",
        &tones,
        Some(Label::QuasiPeriodic),
    );
    // The logistic map, one sample per iterate: period 4 at r = 3.5, chaos at r = 4.
    assert_label(
        "logistic r = 3.5",
        &analyse(logistic(3.5, 4000), 1.0),
        Some(Label::Periodic),
    );
    assert_label(
        "logistic r = 4",
        &analyse(logistic(4.0, 4000), 1.0),
        Some(Label::Chaotic),
    );
    assert_label(
        "Lorenz x",
        &analyse(lorenz_x(8000), 0.01),
        Some(Label::Chaotic),
    );
    let decay = analyse(
        signal(|t| (-0.05 * t).exp() * (3.0 * t).sin(), 20_000, dt),
        dt,
    );
    assert_label("damped free decay", &decay, Some(Label::Decaying));
    // A decaying vibration riding on a slow drift (the paper cases' start-up transient):
    // one harmonic line explains it, but its amplitude falls to 0.26 between the first and
    // last quarter: not steady, so neither periodic nor quasi-periodic.
    let riding = analyse(
        signal(
            |t| -0.003 * t + 0.02 * (-0.1 * t).exp() * (2.0 * PI * 2.0 * t).sin(),
            2000,
            dt,
        ),
        dt,
    );
    assert!(
        riding.lines.as_ref().is_some_and(|l| l.explain())
            && riding.label != Some(Label::Periodic)
            && riding.label != Some(Label::QuasiPeriodic),
        "a decaying vibration on a drift: {:?}, lines {:?}",
        riding.label,
        riding.lines
    );
}

#[test]
fn a_series_too_short_for_any_evidence_says_why() {
    // 300 samples of a slow tone: 0.9 cycles, no lines at ≥ 4 cycles per window, too
    // few samples at 1/8 of the period for the 0–1 test, too short for Rosenstein.
    let short = analyse(signal(|t| (2.0 * PI * 0.3 * t).sin(), 300, 0.01), 0.01);
    assert_label("0.9 cycles", &short, None);
    let notes = short.notes.join("\n");
    for needle in [
        "k01: needs ≥ 100 samples",
        "lle_series: Rosenstein needs",
        "label: not decidable",
    ] {
        assert!(notes.contains(needle), "{needle} missing from {notes}");
    }
}

/// Runs `toml` as a study and returns its cases table.
fn sweep(toml: &str) -> kedsweep::output::read::Table {
    let (_dir, out) = common::run_study_text(toml);
    read_table(&out.join("cases")).unwrap()
}

#[test]
fn duffing_labels_and_lle_status_follow_the_tangent_exponent() {
    // F = 0.1: a period-1 orbit, λ₁ = −c/2m = −0.1 1/s, converged over 600 periods
    // (3770 s ≫ 10/0.1); F = 0.3: chaos, λ₁ ≈ 0.158. The default transient: min(2/(c/2m),
    // duration/2) = 20 s.
    let cases = sweep(
        r#"
name = "labels-duffing"
model = "duffing"
[simulation]
dt = 0.031415926535897934
time_unit = 0.031415926535897934
duration = 3769.9111843077517
initial = "rest"
[[grid]]
duffing.forcing_amplitude = [0.1, 0.3]
"#,
    );
    let labels = cases.texts("label_x").unwrap();
    let status = cases.texts("lle_status").unwrap();
    let lle = cases.numbers("lle_per_s").unwrap();
    let transient = cases.numbers("lle_transient_s").unwrap();
    assert_eq!(labels, ["periodic", "chaotic"], "λ₁ {lle:?}");
    assert_eq!(status, ["converged", "converged"], "λ₁ {lle:?}");
    assert!(
        (lle[0] + 0.1).abs() < 1e-3 && (lle[1] - 0.158).abs() < 0.01,
        "{lle:?}"
    );
    assert_eq!(transient, [20.0, 20.0]);
}

#[test]
fn a_damped_forced_eq22_response_is_regular_or_periodic_never_quasi_periodic() {
    // eq22 with ζ = 0.1 (at 5 and 200 Hz): ζ₁ω₁ ≈ 3.1 1/s, so the default transient is
    // 2/(ζ₁ω₁) ≈ 0.64 s and 10/|λ₁| ≈ 3 s fits in a 4.5 s run: λ₁ converges (< 0), the
    // 0–1 test cannot run on 4 s of a 0.5 Hz motion, and no coordinate may be called
    // quasi-periodic or chaotic (issue 19: every one was `quasi-periodic` before).
    let cases = sweep(
        r#"
name = "labels-eq22"
[mechanism]
trajectory = "eq22"
[damping]
ratio = 0.1
[simulation]
duration = 4.5
dt = 1e-3
time_unit = 1e-2
[output]
every = 1
"#,
    );
    let lle = cases.numbers("lle_per_s").unwrap()[0];
    let transient = cases.numbers("lle_transient_s").unwrap()[0];
    assert_eq!(
        cases.texts("lle_status").unwrap()[0],
        "converged",
        "λ₁ {lle}"
    );
    assert!(
        lle < 0.0 && (0.5..0.8).contains(&transient),
        "λ₁ {lle}, transient {transient}"
    );
    for axis in ["x", "y", "z"] {
        let label = &cases.texts(&format!("label_{axis}")).unwrap()[0];
        assert!(
            label == "regular" || label == "periodic",
            "{axis}: {label}; notes {:?}",
            cases.texts("indicator_notes")
        );
    }
}
