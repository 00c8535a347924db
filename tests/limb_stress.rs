//! Limb stresses and yield (docs/MODEL.md §4 "Stresses", issue 20): closed forms through
//! the element code, then through a sweep.

mod common;

use kedsweep::fem::element::{BeamElement, ElementMatrices, Section};
use kedsweep::fem::stress::curvature;
use kedsweep::output::read::read_table;
use kedsweep::rng::SplitMix64;

const L: f64 = 0.4;
const D: f64 = 0.02;

fn element() -> ElementMatrices {
    ElementMatrices::new(BeamElement {
        length: L,
        youngs_modulus: 2.1e11,
        shear_modulus: 8.0e10,
        density: 7801.0,
        section: Section::solid_circle(D),
    })
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn closed_forms_of_a_cantilever_a_bar_a_shaft_and_their_combination() {
    // A cubic element is exact for a cantilever under a tip load (no distributed load):
    // v(L) = F L³/3EI, v'(L) = F L²/2EI, and σ_max = F L c/I at the root. Likewise
    // u(L) = N L/EA → σ = N/A, θx(L) = T L/GJ → τ = T c/J. Tolerance 1e−9: round-off.
    let e = element();
    let s = Section::solid_circle(D);
    let (ei, c) = (2.1e11 * s.second_moment, D / 2.0);
    let (f, n, t) = (300.0, 2.0e4, 40.0);
    let mut bend_v = [0.0; 12];
    bend_v[7] = f * L.powi(3) / (3.0 * ei);
    bend_v[11] = f * L * L / (2.0 * ei);
    let mut bend_w = [0.0; 12];
    bend_w[8] = f * L.powi(3) / (3.0 * ei);
    bend_w[10] = -f * L * L / (2.0 * ei); // θy = −w'
    let bending = f * L * c / s.second_moment;
    for (name, delta) in [("v–θz", bend_v), ("w–θy", bend_w)] {
        let found = e.stress(&delta, false);
        assert!(
            relative(found.normal, bending) < 1e-9,
            "{name}: {found:?} vs {bending}"
        );
        assert_eq!(found.shear, 0.0);
        // The tip carries no moment.
        assert!(
            curvature(&delta, L, 1.0)
                .iter()
                .all(|k| k.abs() < 1e-12 * bending)
        );
    }
    let mut axial = [0.0; 12];
    axial[6] = n * L / (2.1e11 * s.area);
    let found = e.stress(&axial, false);
    assert!(relative(found.normal, n / s.area) < 1e-9, "{found:?}");
    let mut twist = [0.0; 12];
    twist[9] = t * L / (8.0e10 * s.polar_moment);
    let found = e.stress(&twist, false);
    assert!(
        relative(found.shear, t * c / s.polar_moment) < 1e-9,
        "{found:?}"
    );
    assert!(relative(found.equivalent, 3f64.sqrt() * found.shear) < 1e-12);
    let combined: [f64; 12] = std::array::from_fn(|i| bend_v[i] + axial[i] + twist[i]);
    let found = e.stress(&combined, false);
    let (sigma, tau) = (n / s.area + bending, t * c / s.polar_moment);
    let mises = (sigma * sigma + 3.0 * tau * tau).sqrt();
    assert!(
        relative(found.equivalent, mises) < 1e-9,
        "{found:?} vs {mises}"
    );
}

#[test]
fn the_largest_stress_of_the_field_is_at_an_end() {
    // The curvature of the cubic field is linear in ξ, so |κ| (both planes) is convex:
    // 1001 points along 200 random deformations never exceed the larger end value.
    let e = element();
    let c = D / 2.0;
    let mut rng = SplitMix64::new(5);
    for _ in 0..200 {
        let delta: [f64; 12] = std::array::from_fn(|_| 1e-4 * (2.0 * rng.next_f64() - 1.0));
        let at_ends = e.stress(&delta, false).normal;
        let axial = e.axial_force(&delta, false).abs() / e.element.section.area;
        let sampled = (0..=1000)
            .map(|k| {
                let [kv, kw] = curvature(&delta, L, k as f64 / 1000.0);
                axial + 2.1e11 * c * kv.hypot(kw)
            })
            .fold(0.0, f64::max);
        assert!(sampled <= at_ends * (1.0 + 1e-12), "{sampled} > {at_ends}");
        assert!(
            sampled >= at_ends * (1.0 - 1e-12),
            "the ends are sampled too"
        );
    }
}

type Tables = (kedsweep::output::read::Table, kedsweep::output::read::Table);

/// The quick study (eq21, steel, d = 20 and 40 mm, 20 ms) with `extra` appended.
fn quick(extra: &str) -> Tables {
    sweep(&(std::fs::read_to_string("studies/quick.toml").unwrap() + extra))
}

/// Runs the study `text`: its cases and limbs tables.
fn sweep(text: &str) -> Tables {
    let (_dir, out) = common::run_study_text(text);
    (
        read_table(&out.join("cases")).unwrap(),
        read_table(&out.join("limbs")).unwrap(),
    )
}

#[test]
fn a_sweep_reports_stresses_margins_and_a_yield_as_invalid() {
    // Steel (S355): the 20 ms start has a margin far above 1. A user material with the
    // same constants and a yield strength of half the smallest case's peak stress
    // yields in every case, and the case is invalid with the limb and time in its reason.
    let (cases, limbs) = quick("");
    let margins = cases.numbers("min_yield_margin").unwrap();
    assert!(margins.iter().all(|&m| m > 10.0), "{margins:?}");
    assert!(
        cases
            .bools("yielded")
            .unwrap()
            .iter()
            .all(|y| *y == Some(false))
    );
    let (sigma, tau, mises) = (
        limbs.numbers("max_stress_pa").unwrap(),
        limbs.numbers("max_shear_stress_pa").unwrap(),
        limbs.numbers("max_equivalent_stress_pa").unwrap(),
    );
    for k in 0..sigma.len() {
        // At every instant σ ≤ σ_eq and √3 τ ≤ σ_eq ≤ √(σ² + 3τ²); so for the maxima
        // over the run (each at its own time) max σ_eq ≥ max σ, ≥ √3 max τ, and
        // ≤ √(max σ² + 3 max τ²).
        let (s, t, m) = (sigma[k], tau[k], mises[k]);
        assert!(
            m >= s * (1.0 - 1e-12) && m >= 3f64.sqrt() * t * (1.0 - 1e-12),
            "{m} {s} {t}"
        );
        assert!(
            m <= (s * s + 3.0 * t * t).sqrt() * (1.0 + 1e-12),
            "{m} {s} {t}"
        );
        assert!(m > 0.0);
    }
    let low = 0.5 * mises.iter().copied().fold(f64::INFINITY, f64::min);
    let soft = format!(
        "\n[materials.soft]\nyoungs_modulus = 2.1e11\nshear_modulus = 8.0e10\ndensity = 7801\nyield_strength = {low:e}\n[mechanism]\nmaterial = \"soft\"\n"
    );
    let (cases, limbs) = quick(&soft);
    assert!(
        cases
            .bools("yielded")
            .unwrap()
            .iter()
            .all(|y| *y == Some(true))
    );
    assert!(
        cases
            .bools("valid")
            .unwrap()
            .iter()
            .all(|v| *v == Some(false))
    );
    let reasons = cases.texts("invalid_reason").unwrap();
    let times = cases.numbers("first_yield_time_s").unwrap();
    for (reason, t) in reasons.iter().zip(times) {
        assert!(reason.contains(&format!("yields at {t:.4} s")), "{reason}");
    }
    let margins = limbs.numbers("min_yield_margin").unwrap();
    let mises = limbs.numbers("max_equivalent_stress_pa").unwrap();
    for (m, s) in margins.iter().zip(mises) {
        assert!(relative(*m, low / s) < 1e-12);
    }
}

#[test]
fn stop_on_yield_ends_the_case_at_the_first_yield_with_its_reason() {
    // The soft material of the test above, `simulation.stop_on_yield = true`: each case
    // ends ok at its first yield, before the 20 ms, and says so.
    let (steel, limbs) = quick("");
    let low = 0.5
        * limbs
            .numbers("max_equivalent_stress_pa")
            .unwrap()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
    assert!(
        steel
            .numbers("end_time_s")
            .unwrap()
            .iter()
            .all(|&t| t > 0.0199)
    );
    let soft = format!(
        "\n[materials.soft]\nyoungs_modulus = 2.1e11\nshear_modulus = 8.0e10\ndensity = 7801\nyield_strength = {low:e}\n[mechanism]\nmaterial = \"soft\"\n"
    );
    let stopping = std::fs::read_to_string("studies/quick.toml")
        .unwrap()
        .replace("[simulation]\n", "[simulation]\nstop_on_yield = true\n")
        + &soft;
    let (cases, _) = sweep(&stopping);
    let status = cases.texts("status").unwrap();
    let messages = cases.texts("message").unwrap();
    let ends = cases.numbers("end_time_s").unwrap();
    let first = cases.numbers("first_yield_time_s").unwrap();
    for k in 0..status.len() {
        assert_eq!(status[k], "ok", "{}", messages[k]);
        assert!(
            messages[k].contains("stopped at the first yield"),
            "{}",
            messages[k]
        );
        assert_eq!(ends[k], first[k], "it ends at the step that yielded");
        assert_eq!(cases.bools("yielded").unwrap()[k], Some(true));
        assert!(ends[k] < 0.02);
    }
}

#[test]
fn a_mechanism_that_buckles_under_its_own_load_is_buckled_not_failed() {
    // eq21, steel, d = 12 mm, 120 kg from the static start: the tangent stiffness is
    // indefinite at the static state (the slender UPU limb under the heavy platform).
    let (cases, _) = sweep(
        "name = \"buckle\"\n[mechanism]\ntrajectory = \"eq21\"\ndiameter = 0.012\nplatform_mass = 120.0\n[simulation]\nduration = 0.01\ninitial = \"static\"\n",
    ); // exit code 0: a finding, not a failure
    assert_eq!(cases.texts("status").unwrap()[0], "buckled");
    let message = &cases.texts("message").unwrap()[0];
    assert!(
        message.contains("lowest eigenvalue -") && message.contains("limb "),
        "{message}"
    );
}
