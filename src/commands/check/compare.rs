//! Comparing a run with its golden set: per case the indicators within stated tolerances
//! and the phase series within a relative RMS tolerance, as a table of what moved.
//!
//! Tolerances (why): kedsweep is deterministic, so re-running unchanged code gives the
//! golden numbers bit for bit; the tolerances leave room for round-off-level changes
//! (a refactored sum order moves a response by ~1e−12 relative) and for the indicators'
//! discrete steps, while a physical change — 1 % in a stiffness, mass or damping — moves
//! the deflections by ~1e−2 relative and fails.

use std::fmt::Write;

use super::golden::{GoldenCase, GoldenSet, SERIES, TEXTS};
use crate::output::schema::cases;

/// |now − golden| ≤ abs + rel·|golden| (NaN = NaN counts as equal: both not computed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    pub abs: f64,
    pub rel: f64,
}

/// The compared numbers and their tolerances.
pub const NUMBERS: [(&str, Tolerance); 24] = {
    const DEFLECTION: Tolerance = Tolerance {
        abs: 0.0,
        rel: 1e-4,
    };
    const FREQUENCY: Tolerance = Tolerance {
        abs: 0.01,
        rel: 0.02,
    };
    const K01: Tolerance = Tolerance { abs: 0.1, rel: 0.0 };
    [
        // The finite-time tangent exponent: seeded, deterministic; 0.05 1/s is far below
        // what separates a contracting motion from a chaotic one.
        (
            cases::LLE_PER_S,
            Tolerance {
                abs: 0.05,
                rel: 0.05,
            },
        ),
        // Its 95 % half-width: a spread of batch rates, as stable as the rate itself.
        (
            cases::LLE_CI95_PER_S,
            Tolerance {
                abs: 0.05,
                rel: 0.1,
            },
        ),
        // The default transient: min(2/(ζ₁ω₁), duration/2), from the modes at t = 0.
        (
            cases::LLE_TRANSIENT_S,
            Tolerance {
                abs: 0.0,
                rel: 1e-6,
            },
        ),
        // Rosenstein on a 1 s series: a slope fitted over an automatic region.
        (cases::LLE_SERIES_PER_S, Tolerance { abs: 0.5, rel: 0.1 }),
        ("k01_x", K01),
        ("k01_y", K01),
        ("k01_z", K01),
        ("dominant_freq_x_hz", FREQUENCY),
        ("dominant_freq_y_hz", FREQUENCY),
        ("dominant_freq_z_hz", FREQUENCY),
        ("sections_x", Tolerance { abs: 2.0, rel: 0.0 }),
        ("sections_y", Tolerance { abs: 2.0, rel: 0.0 }),
        ("sections_z", Tolerance { abs: 2.0, rel: 0.0 }),
        ("rms_x_m", DEFLECTION),
        ("rms_y_m", DEFLECTION),
        ("rms_z_m", DEFLECTION),
        ("max_abs_x_m", DEFLECTION),
        ("max_abs_y_m", DEFLECTION),
        ("max_abs_z_m", DEFLECTION),
        (cases::MAX_ROTATION_RAD, DEFLECTION),
        (cases::MAX_JOINT_DISPLACEMENT_RATIO, DEFLECTION),
        // σ_y / max σ_eq: a stress, as stable as the deflections it comes from.
        (cases::MIN_YIELD_MARGIN, DEFLECTION),
        // The modal analysis at t = 0: a linear eigenproblem, round-off only.
        (
            "f1_hz",
            Tolerance {
                abs: 0.0,
                rel: 1e-6,
            },
        ),
        (
            cases::END_TIME_S,
            Tolerance {
                abs: 1e-12,
                rel: 0.0,
            },
        ),
    ]
};

/// The series tolerance: RMS(now − golden) ≤ 1e−3 · RMS(golden) per column.
pub const SERIES_RELATIVE_RMS: f64 = 1e-3;

/// One compared value that moved.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    pub case: String,
    pub quantity: String,
    pub golden: String,
    pub now: String,
    /// The change in the tolerance's terms ("+3.2e-5 rel", "rms 2e-4").
    pub change: String,
    pub tolerance: String,
    pub drifted: bool,
}

/// The outcome of a comparison.
#[derive(Debug, Clone, Default)]
pub struct Comparison {
    pub compared: usize,
    pub changes: Vec<Change>,
    /// Cases in the golden set missing from the run, and new ones.
    pub missing: Vec<String>,
    pub new: Vec<String>,
}

impl Comparison {
    pub fn drifted(&self) -> usize {
        self.changes.iter().filter(|c| c.drifted).count() + self.missing.len() + self.new.len()
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn compare_number(case: &str, name: &str, golden: f64, now: f64, tol: Tolerance) -> Option<Change> {
    if same(golden, now) {
        return None;
    }
    let diff = now - golden;
    let allowed = tol.abs + tol.rel * golden.abs();
    let drifted = golden.is_nan() != now.is_nan() || diff.abs() > allowed || diff.is_nan();
    let change = if golden != 0.0 && golden.is_finite() && now.is_finite() {
        format!("{diff:+.3e} ({:+.2e} rel)", diff / golden.abs())
    } else {
        format!("{diff:+.3e}")
    };
    let mut tolerance = Vec::new();
    if tol.abs > 0.0 {
        tolerance.push(format!("{:e}", tol.abs));
    }
    if tol.rel > 0.0 {
        tolerance.push(format!("{:e} rel", tol.rel));
    }
    Some(Change {
        case: case.into(),
        quantity: name.into(),
        golden: format!("{golden:.6e}"),
        now: format!("{now:.6e}"),
        change,
        tolerance: tolerance.join(" + "),
        drifted,
    })
}

fn relative_rms(golden: &[f64], now: &[f64]) -> f64 {
    if golden.len() != now.len() {
        return f64::INFINITY;
    }
    let n = golden.len().max(1) as f64;
    let rms = |f: &dyn Fn(usize) -> f64| {
        ((0..golden.len()).map(|i| f(i).powi(2)).sum::<f64>() / n).sqrt()
    };
    let scale = rms(&|i| golden[i]);
    let diff = rms(&|i| now[i] - golden[i]);
    if diff == 0.0 { 0.0 } else { diff / scale }
}

fn compare_case(g: &GoldenCase, now: &GoldenCase, out: &mut Comparison) {
    for t in TEXTS {
        out.compared += 1;
        // A quantity the golden set predates is a change too (and --update records it).
        let absent = "(not in the golden set)".to_string();
        let (a, b) = (g.texts.get(t).unwrap_or(&absent), &now.texts[t]);
        if a != b {
            out.changes.push(Change {
                case: g.label.clone(),
                quantity: t.into(),
                golden: a.clone(),
                now: b.clone(),
                change: "changed".into(),
                tolerance: "equal".into(),
                drifted: true,
            });
        }
    }
    for (name, tol) in NUMBERS {
        let (Some(&a), Some(&b)) = (g.numbers.get(name), now.numbers.get(name)) else {
            continue;
        };
        out.compared += 1;
        out.changes
            .extend(compare_number(&g.label, name, a, b, tol));
    }
    for s in SERIES {
        out.compared += 1;
        let (a, b) = (&g.series[s], &now.series[s]);
        let r = relative_rms(a, b);
        if r != 0.0 {
            out.changes.push(Change {
                case: g.label.clone(),
                quantity: format!("series {s}"),
                golden: format!("{} points", a.len()),
                now: format!("{} points", b.len()),
                change: format!("rms {r:.2e} rel"),
                tolerance: format!("{SERIES_RELATIVE_RMS:e} rel"),
                drifted: r.is_nan() || r > SERIES_RELATIVE_RMS,
            });
        }
    }
}

/// Compares `now` with `golden`, matching cases by label.
pub fn compare(golden: &GoldenSet, now: &GoldenSet) -> Comparison {
    let mut out = Comparison::default();
    for g in &golden.cases {
        match now.cases.iter().find(|c| c.label == g.label) {
            Some(c) => compare_case(g, c, &mut out),
            None => out.missing.push(g.label.clone()),
        }
    }
    for c in &now.cases {
        if !golden.cases.iter().any(|g| g.label == c.label) {
            out.new.push(c.label.clone());
        }
    }
    out
}

/// The table of what drifted (`all`: of everything that moved), and a summary line.
pub fn to_text(c: &Comparison, all: bool) -> String {
    let mut out = String::new();
    let shown: Vec<&Change> = c.changes.iter().filter(|ch| all || ch.drifted).collect();
    if !shown.is_empty() {
        let rows: Vec<[String; 7]> = shown
            .iter()
            .map(|ch| {
                [
                    ch.case.clone(),
                    ch.quantity.clone(),
                    ch.golden.clone(),
                    ch.now.clone(),
                    ch.change.clone(),
                    ch.tolerance.clone(),
                    if ch.drifted { "DRIFT" } else { "ok" }.into(),
                ]
            })
            .collect();
        let head = [
            "case",
            "quantity",
            "golden",
            "now",
            "change",
            "tolerance",
            "",
        ]
        .map(String::from);
        let widths: Vec<usize> = (0..7)
            .map(|k| {
                rows.iter()
                    .chain([&head])
                    .map(|r| r[k].chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        for r in std::iter::once(&head).chain(&rows) {
            let cells: Vec<String> = r
                .iter()
                .zip(&widths)
                .map(|(cell, w)| format!("{cell:<w$}"))
                .collect();
            let _ = writeln!(out, "{}", cells.join("  ").trim_end());
        }
    }
    for m in &c.missing {
        let _ = writeln!(
            out,
            "DRIFT: case {m} is in the golden set but not in this run"
        );
    }
    for n in &c.new {
        let _ = writeln!(
            out,
            "DRIFT: case {n} is in this run but not in the golden set"
        );
    }
    let moved = c.changes.len();
    let _ = writeln!(
        out,
        "{} quantities compared: {} identical, {} moved within tolerance, {} drifted",
        c.compared,
        c.compared - moved.min(c.compared),
        c.changes.iter().filter(|ch| !ch.drifted).count(),
        c.drifted()
    );
    let within = c.changes.len() - shown.len();
    if !all && within > 0 {
        let _ = writeln!(
            out,
            "({within} moved within tolerance are not listed: --all lists every quantity that moved)"
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_compared_quantity_is_a_column_the_writer_defines() {
        // A misspelt name would read as NaN on both sides and never drift.
        let fields: Vec<String> = crate::output::tables::case_fields(&[])
            .iter()
            .map(|f| f.name().clone())
            .collect();
        for name in NUMBERS.iter().map(|(n, _)| *n).chain(TEXTS) {
            assert!(
                fields.iter().any(|f| f == name),
                "{name} is not a cases column"
            );
        }
        for name in SERIES {
            assert!(
                crate::output::schema::series::STATE.contains(&name),
                "{name}"
            );
        }
    }

    #[test]
    fn numbers_move_within_or_beyond_their_tolerance() {
        let tol = Tolerance {
            abs: 0.0,
            rel: 1e-4,
        };
        assert!(compare_number("c", "q", 1.0, 1.0, tol).is_none());
        assert!(compare_number("c", "q", f64::NAN, f64::NAN, tol).is_none());
        assert!(!compare_number("c", "q", 1.0, 1.00005, tol).unwrap().drifted);
        assert!(compare_number("c", "q", 1.0, 1.0002, tol).unwrap().drifted);
        assert!(
            compare_number("c", "q", 1.0, f64::NAN, tol)
                .unwrap()
                .drifted
        );
        assert_eq!(relative_rms(&[1.0, -1.0], &[1.0, -1.0]), 0.0);
        assert!((relative_rms(&[1.0, -1.0], &[1.1, -1.1]) - 0.1).abs() < 1e-12);
        assert_eq!(relative_rms(&[1.0], &[1.0, 2.0]), f64::INFINITY);
    }
}
