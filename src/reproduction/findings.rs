//! The Findings section of `REPRODUCTION.md`: per run, what its figure cases computed
//! (exponents, validity, the lowest modes and their damping), then the reading of those
//! numbers; every number in it comes from the runs.

use std::fmt::Write;

use super::source::{Source, number};
use crate::output::run::AXES;
use crate::output::schema::cases;

/// The exponents of every figure case per run: the range, and how many are positive.
pub(super) fn findings(sources: &[Source]) -> String {
    let mut out = String::new();
    let (mut positive, mut positive_outside) = (0, 0);
    for s in sources {
        let mut rows: Vec<usize> = s.pairs.iter().flatten().flat_map(|p| p.rows).collect();
        rows.sort_unstable();
        rows.dedup();
        let lle: Vec<f64> = rows
            .iter()
            .map(|&r| s.run.number(cases::LLE_PER_S, r))
            .filter(|l| l.is_finite())
            .collect();
        let converged = rows
            .iter()
            .filter(|&&r| s.run.cases.bools(cases::LLE_CONVERGED).and_then(|v| v[r]) == Some(true))
            .count();
        let valid = |r: usize| s.run.cases.bools(cases::VALID).and_then(|v| v[r]) != Some(false);
        let positive_invalid = rows
            .iter()
            .filter(|&&r| s.run.number(cases::LLE_PER_S, r) > 0.0 && !valid(r))
            .count();
        let invalid = rows.iter().filter(|&&r| !valid(r)).count();
        let (lo, hi) = lle
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &l| {
                (a.min(l), b.max(l))
            });
        let k_computed = rows
            .iter()
            .flat_map(|&r| AXES.map(|(_, _, a)| s.run.number(&cases::k01(a), r)))
            .filter(|k| k.is_finite())
            .count();
        let invalid_rows: Vec<usize> = rows.iter().copied().filter(|&r| !valid(r)).collect();
        let span = |column: &str| {
            invalid_rows
                .iter()
                .map(|&r| s.run.number(column, r))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(x), b.max(x))
                })
        };
        let outside = if invalid_rows.is_empty() {
            String::new()
        } else {
            let (r0, r1) = span(cases::MAX_ROTATION_RAD);
            let (j0, j1) = span(cases::MAX_JOINT_DISPLACEMENT_RATIO);
            let labels: Vec<&str> = invalid_rows
                .iter()
                .map(|&r| s.run.labels()[r].as_str())
                .collect();
            let yielded = invalid_rows
                .iter()
                .filter(|&&r| s.run.cases.bools(cases::YIELDED).and_then(|v| v[r]) == Some(true))
                .count();
            format!(
                " Outside the validity: {} (platform rotation {}–{} rad, joint displacement {}–{} % of the shortest limb; {yielded} with a yielded limb).",
                labels.join(", "),
                number(r0, 3),
                number(r1, 3),
                number(100.0 * j0, 1),
                number(100.0 * j1, 1)
            )
        };
        let margin = rows
            .iter()
            .map(|&r| s.run.number(cases::MIN_YIELD_MARGIN, r))
            .filter(|m| m.is_finite())
            .fold(f64::INFINITY, f64::min);
        let margin = if margin.is_finite() {
            format!(
                " The smallest yield margin σ_y/σ_eq over the limbs is {}.",
                number(margin, 2)
            )
        } else {
            String::new()
        };
        let rosenstein = rows
            .iter()
            .map(|&r| s.run.number(cases::LLE_SERIES_PER_S, r))
            .filter(|l| l.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        positive += lle.iter().filter(|&&l| l > 0.0).count();
        positive_outside += positive_invalid;
        let range = |values: Vec<f64>| {
            values
                .into_iter()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(x), b.max(x))
                })
        };
        let (f_lo, f_hi) = range(
            rows.iter()
                .map(|&r| s.run.number(&cases::frequency(1), r))
                .collect(),
        );
        // The lowest mode's decay rate under C = a_M M + a_K K_L: ζω = (a_M + a_K ω²)/2.
        let (rate_lo, rate_hi) = range(
            rows.iter()
                .map(|&r| {
                    let w = 2.0 * std::f64::consts::PI * s.run.number(&cases::frequency(1), r);
                    0.5 * (s.run.number(cases::A_M_PER_S, r)
                        + s.run.number(cases::A_K_S, r) * w * w)
                })
                .collect(),
        );
        let modes = if f_lo.is_finite() {
            format!(
                " The lowest natural frequency (K_L at t = 0) is {}–{} Hz, its damping rate (a_M + a_K ω₁²)/2 {}–{} 1/s.",
                number(f_lo, 2),
                number(f_hi, 2),
                number(rate_lo, 2),
                number(rate_hi, 2)
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "- {}: {} cases ({invalid} outside the model's validity); tangent λ₁ from {} to {} 1/s, {} of them positive ({positive_invalid} of those outside the validity), {} converged; the 0–1 test computable on {} of {} coordinates; Rosenstein's λ₁ up to {}.{modes}{margin}{outside}",
            s.name,
            rows.len(),
            number(lo, 3),
            number(hi, 3),
            lle.iter().filter(|&&l| l > 0.0).count(),
            converged,
            k_computed,
            3 * rows.len(),
            if rosenstein.is_finite() {
                format!("{rosenstein:.1} 1/s")
            } else {
                "– (not computed)".into()
            },
        );
    }
    out.push_str(
        "\nOur reading of such numbers (what a negative λ₁, the slow drift and the time unit's \
         ripple mean here) is hand-written in docs/INDICATORS.md, “Reading the paper study”, \
         with the runs it was written from.\n\n",
    );
    let exponents = match (positive, positive - positive_outside) {
        (0, _) => "No case of these runs has a positive exponent.".to_string(),
        (_, 0) => "Cases outside the model's validity are the only ones with positive exponents."
            .to_string(),
        (_, inside) => format!("{inside} cases inside the validity have positive exponents."),
    };
    let _ = writeln!(out, "{exponents} {VALIDITY}");
    out
}

/// What the validity flag means for the verdicts (after the computed count of positive
/// exponents).
const VALIDITY: &str = "The validity limits (MODEL.md: joint displacements up to \
`validity_limit` of the shortest limb, platform rotations up to `rotation_limit_rad`, and no \
limb above its yield strength: the model is elastic) bound where the small-deflection model \
is meant to hold: a case beyond them keeps running and is \
flagged, and every claim about it is \"not decidable\" — for the diameter figures that \
includes the effect claim.
";
