//! Holding the paper's claims against the indicators of a run: a verdict per claim
//! (agrees, disagrees, not decidable) with its reason, by the rules in
//! `docs/REPRODUCTION.md`.

pub use super::evidence::Evidence;
use super::paper::{Claim, Figure, Motion};
use crate::output::run::{AXES, Run};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verdict {
    Agrees,
    NotDecidable,
    Disagrees,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Disagrees => "disagrees",
            Verdict::NotDecidable => "not decidable",
        }
    }
}

/// A verdict and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Judgement {
    pub verdict: Verdict,
    pub reason: String,
}

fn judge(verdict: Verdict, reason: String) -> Judgement {
    Judgement { verdict, reason }
}

/// Not decidable: the case left the model's validity, so its motion says nothing.
fn invalid(e: &Evidence) -> Option<Judgement> {
    (e.valid == Some(false)).then(|| {
        let ratio = match (&e.invalid_reason, e.max_joint_displacement_ratio) {
            (Some(why), _) => format!(" ({why})"),
            (None, Some(r)) => format!(" (max joint displacement ratio {r:.3})"),
            (None, None) => String::new(),
        };
        judge(
            Verdict::NotDecidable,
            format!("the case leaves the model's validity{ratio}: the small-deflection elastic model does not hold there"),
        )
    })
}

/// The verdict on "the motion is `expected`" for one case's coordinate.
pub fn judge_motion(expected: Motion, e: &Evidence, axis: &str) -> Judgement {
    if let Some(invalid) = invalid(e) {
        return invalid;
    }
    if expected == Motion::Chaotic
        && e.label.as_deref() != Some("chaotic")
        && e.converged()
        && e.lle_per_s.is_some_and(|l| l < 0.0)
    {
        let label = e.label.as_deref().unwrap_or("none");
        return judge(
            Verdict::Disagrees,
            format!(
                "{} (< 0: nearby motions converge); label {label}; {}",
                e.exponent(),
                e.k()
            ),
        );
    }
    let Some(label) = e.label.as_deref() else {
        let why = e.notes_on(axis).unwrap_or_else(|| {
            let n = e.sections.map_or("no".into(), |n| format!("{n}"));
            format!("{n} velocity-zero section points in the window")
        });
        return judge(
            Verdict::NotDecidable,
            format!("no label ({why}); {}", e.exponent()),
        );
    };
    if label == "unstable" {
        return judge(
            Verdict::NotDecidable,
            "label unstable: the amplitude grows through the window (a start-up transient, not yet a motion with a class)".into(),
        );
    }
    let regular = matches!(
        label,
        "periodic" | "quasi-periodic" | "regular" | "decaying"
    );
    let evidence = format!("label {label}; {}; {}", e.k(), e.exponent());
    let verdict = match expected {
        Motion::Chaotic if label == "chaotic" => Verdict::Agrees,
        // Every other label rests on positive evidence of regular motion (the decision
        // table of docs/INDICATORS.md): it contradicts chaos.
        Motion::Chaotic if regular => Verdict::Disagrees,
        Motion::Chaotic => {
            if e.k01.is_some_and(|k| k < 0.5) {
                Verdict::Disagrees
            } else {
                Verdict::NotDecidable
            }
        }
        Motion::Regular if regular => Verdict::Agrees,
        Motion::Periodic | Motion::QuasiPeriodic if label == expected.word() => Verdict::Agrees,
        _ => Verdict::Disagrees,
    };
    judge(verdict, evidence)
}

/// The relative RMS distance of two equally sampled series (0 equal, up to 2).
pub fn relative_distance(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len().min(b.len());
    if n == 0 {
        return None;
    }
    let rms =
        |f: &dyn Fn(usize) -> f64| ((0..n).map(|i| f(i).powi(2)).sum::<f64>() / n as f64).sqrt();
    let scale = rms(&|i| a[i]).max(rms(&|i| b[i]));
    (scale > 0.0).then(|| rms(&|i| a[i] - b[i]) / scale)
}

/// A figure's two cases in one run: rows in the cases table and their x, y, z series.
pub struct Pair<'a> {
    pub run: &'a Run,
    pub rows: [usize; 2],
    pub phases: [[crate::output::run::Phase; 3]; 2],
}

impl Pair<'_> {
    /// The compared parameter's effect per coordinate: the relative RMS distance of the
    /// two displacement series.
    pub fn effects(&self) -> [Option<f64>; 3] {
        std::array::from_fn(|k| {
            relative_distance(
                &self.phases[0][k].displacement,
                &self.phases[1][k].displacement,
            )
        })
    }
}

fn combine(parts: Vec<(String, Judgement)>) -> Judgement {
    let verdict = parts
        .iter()
        .map(|(_, j)| j.verdict)
        .max()
        .unwrap_or(Verdict::NotDecidable);
    let reason = parts
        .iter()
        .map(|(who, j)| format!("{who}: {}", j.reason))
        .collect::<Vec<_>>()
        .join("; ");
    judge(verdict, reason)
}

/// The verdict on one claim of `figure` from the pair of cases of one run.
pub fn judge_claim(figure: &Figure, claim: &Claim, pair: &Pair) -> Judgement {
    match *claim {
        Claim::Motion {
            axis,
            variant,
            motion,
        } => {
            let which: Vec<usize> = variant.map_or(vec![0, 1], |v| vec![v]);
            combine(
                which
                    .into_iter()
                    .map(|v| {
                        let e = Evidence::of(pair.run, pair.rows[v], axis);
                        (
                            figure.variants[v].legend.to_string(),
                            judge_motion(motion, &e, AXES[axis].2),
                        )
                    })
                    .collect(),
            )
        }
        Claim::Effect(strength) => {
            let invalid: Vec<(String, Judgement)> = (0..2)
                .filter_map(|v| {
                    invalid(&Evidence::of(pair.run, pair.rows[v], 0))
                        .map(|j| (figure.variants[v].legend.to_string(), j))
                })
                .collect();
            if !invalid.is_empty() {
                return combine(invalid);
            }
            let effects = pair.effects();
            let largest = effects.iter().flatten().fold(f64::NAN, |m, &e| m.max(e));
            if largest.is_nan() {
                return judge(Verdict::NotDecidable, "no series to compare".into());
            }
            let listed = effects
                .iter()
                .zip(AXES)
                .map(|(e, (_, _, a))| {
                    e.map_or(format!("{a} –"), |e| format!("{a} {:.0} %", 100.0 * e))
                })
                .collect::<Vec<_>>()
                .join(", ");
            let verdict = if largest >= strength.threshold() {
                Verdict::Agrees
            } else {
                Verdict::Disagrees
            };
            judge(
                verdict,
                format!(
                    "relative RMS distance of the two series: {listed} (\"{}\" needs ≥ {:.0} %)",
                    strength.words(),
                    100.0 * strength.threshold()
                ),
            )
        }
    }
}

/// A claim in words, for tables.
pub fn claim_words(figure: &Figure, claim: &Claim) -> String {
    match *claim {
        Claim::Motion {
            axis,
            variant,
            motion,
        } => {
            let who = variant.map_or("both".to_string(), |v| {
                figure.variants[v].legend.to_string()
            });
            format!("{} {} ({who})", AXES[axis].2, motion.word())
        }
        Claim::Effect(s) => format!("{} has {}", figure.compares, s.words()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evidence(label: Option<&str>, k01: Option<f64>, lle: Option<f64>) -> Evidence {
        Evidence {
            label: label.map(str::to_string),
            k01,
            sections: Some(20.0),
            lle_per_s: lle,
            lle_converged: Some(false),
            lle_status: Some("window_short".into()),
            lle_ci95_per_s: Some(0.3),
            lle_window_s: Some(0.9),
            notes: Some(
                "lle: window short; x: k01: needs ≥ 100 samples; y: label: not decidable".into(),
            ),
            valid: Some(true),
            max_joint_displacement_ratio: Some(0.01),
            invalid_reason: None,
        }
    }

    #[test]
    fn motion_rules() {
        let chaotic = evidence(Some("chaotic"), Some(0.95), Some(0.4));
        assert_eq!(
            judge_motion(Motion::Chaotic, &chaotic, "x").verdict,
            Verdict::Agrees
        );
        assert_eq!(
            judge_motion(Motion::Regular, &chaotic, "x").verdict,
            Verdict::Disagrees
        );
        // A finite-time λ₁ < 0 (window_short) refutes nothing; a converged one refutes chaos.
        let mut quasi = evidence(Some("quasi-periodic"), None, Some(-1.6));
        let j = judge_motion(Motion::Chaotic, &quasi, "x");
        assert_eq!(
            j.verdict,
            Verdict::Disagrees,
            "a line spectrum is not chaos: {}",
            j.reason
        );
        assert!(
            j.reason.contains("window_short: a finite-time rate"),
            "{}",
            j.reason
        );
        assert_eq!(
            judge_motion(Motion::QuasiPeriodic, &quasi, "x").verdict,
            Verdict::Agrees
        );
        assert_eq!(
            judge_motion(Motion::Periodic, &quasi, "x").verdict,
            Verdict::Disagrees
        );
        assert_eq!(
            judge_motion(Motion::Regular, &quasi, "x").verdict,
            Verdict::Agrees
        );
        let regular = evidence(Some("regular"), None, Some(-0.6));
        assert_eq!(
            judge_motion(Motion::Regular, &regular, "x").verdict,
            Verdict::Agrees
        );
        // Without a label a finite-time exponent decides nothing; the reason is the note.
        let mut none = evidence(None, None, Some(-1.0));
        let j = judge_motion(Motion::Chaotic, &none, "x");
        assert_eq!(j.verdict, Verdict::NotDecidable);
        assert!(
            j.reason.contains("x: k01: needs ≥ 100 samples") && !j.reason.contains("y:"),
            "{}",
            j.reason
        );
        none.lle_converged = Some(true);
        none.lle_status = Some("converged".into());
        let j = judge_motion(Motion::Chaotic, &none, "x");
        assert_eq!(j.verdict, Verdict::Disagrees, "{}", j.reason);
        assert!(j.reason.contains("(converged)"), "{}", j.reason);
        assert_eq!(
            judge_motion(Motion::Periodic, &none, "x").verdict,
            Verdict::NotDecidable
        );
        quasi.lle_converged = Some(true);
        assert_eq!(
            judge_motion(Motion::Chaotic, &quasi, "x").verdict,
            Verdict::Disagrees
        );
        let none = evidence(None, None, None);
        assert_eq!(
            judge_motion(Motion::Chaotic, &none, "x").verdict,
            Verdict::NotDecidable
        );
        // Outside the model's validity nothing is decided, not even by a positive λ₁.
        let mut outside = evidence(Some("chaotic"), Some(0.95), Some(2.8));
        outside.valid = Some(false);
        let j = judge_motion(Motion::Chaotic, &outside, "x");
        assert_eq!(j.verdict, Verdict::NotDecidable);
        assert!(j.reason.contains("validity"), "{}", j.reason);
        outside.invalid_reason = Some("limb 1 yields at 0.0210 s".into());
        let j = judge_motion(Motion::Chaotic, &outside, "x");
        assert!(
            j.reason.contains("(limb 1 yields at 0.0210 s)"),
            "{}",
            j.reason
        );
    }

    #[test]
    fn distance_of_series() {
        let a = [1.0, -1.0, 1.0, -1.0];
        assert_eq!(relative_distance(&a, &a), Some(0.0));
        let b = a.map(|x| 2.0 * x);
        // rms(a − b) = 1, max rms = 2.
        assert!((relative_distance(&a, &b).unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(relative_distance(&[0.0; 3], &[0.0; 3]), None);
    }
}
