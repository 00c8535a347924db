//! What the verdict rules read of one case's row of the cases table: label, K, sections,
//! λ₁ with its status and interval, the notes, and the validity.

use crate::output::run::{AXES, Run};
use crate::output::schema::cases;

/// The indicators of one case that the rules use.
#[derive(Debug, Clone)]
pub struct Evidence {
    pub label: Option<String>,
    pub k01: Option<f64>,
    pub sections: Option<f64>,
    pub lle_per_s: Option<f64>,
    pub lle_converged: Option<bool>,
    /// `converged | window_short | drifting | off` (none in runs written before it).
    pub lle_status: Option<String>,
    /// Half-width of λ₁'s 95 % interval, 1/s.
    pub lle_ci95_per_s: Option<f64>,
    pub lle_window_s: Option<f64>,
    /// The cases table's `indicator_notes`.
    pub notes: Option<String>,
    /// Whether the run stayed inside the model's validity (MODEL.md: joint displacement
    /// and rotation limits); `None` if not recorded.
    pub valid: Option<bool>,
    pub max_joint_displacement_ratio: Option<f64>,
    /// The cases table's `invalid_reason` (none in runs written before it).
    pub invalid_reason: Option<String>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Evidence {
    pub fn of(run: &Run, row: usize, axis: usize) -> Evidence {
        let a = AXES[axis].2;
        let label = run.text(&cases::label(a), row);
        Evidence {
            label: (!label.is_empty()).then(|| label.to_string()),
            k01: finite(run.number(&cases::k01(a), row)),
            sections: finite(run.number(&cases::sections(a), row)),
            lle_per_s: finite(run.number(cases::LLE_PER_S, row)),
            lle_converged: run.cases.bools(cases::LLE_CONVERGED).and_then(|v| v[row]),
            lle_status: Some(run.text(cases::LLE_STATUS, row))
                .filter(|s| !s.is_empty())
                .map(str::to_string),
            lle_ci95_per_s: finite(run.number(cases::LLE_CI95_PER_S, row)),
            lle_window_s: finite(run.number(cases::LLE_WINDOW_S, row)),
            notes: Some(run.text(cases::INDICATOR_NOTES, row))
                .filter(|s| !s.is_empty())
                .map(str::to_string),
            valid: run.cases.bools(cases::VALID).and_then(|v| v[row]),
            max_joint_displacement_ratio: finite(
                run.number(cases::MAX_JOINT_DISPLACEMENT_RATIO, row),
            ),
            invalid_reason: Some(run.text(cases::INVALID_REASON, row))
                .filter(|s| !s.is_empty())
                .map(str::to_string),
        }
    }

    pub(super) fn exponent(&self) -> String {
        match self.lle_per_s {
            None => "λ₁ not computed".into(),
            Some(l) => {
                let window = self
                    .lle_window_s
                    .map_or(String::new(), |w| format!(" over {w:.2} s"));
                let error = self
                    .lle_ci95_per_s
                    .map_or(String::new(), |e| format!(" ± {e:.3} (95 %)"));
                let converged = match (self.converged(), self.lle_status.as_deref()) {
                    (true, _) => "converged".to_string(),
                    (false, Some(status)) => format!("{status}: a finite-time rate"),
                    (false, None) => "finite-time, not converged".into(),
                };
                format!("λ₁ = {l:.3}{error} 1/s{window} ({converged})")
            }
        }
    }

    pub(super) fn converged(&self) -> bool {
        self.lle_converged == Some(true)
    }

    /// This coordinate's notes of the cases table (`x: …`), or all of them.
    pub(super) fn notes_on(&self, axis: &str) -> Option<String> {
        let notes = self.notes.as_deref()?;
        let mine: Vec<&str> = notes
            .split("; ")
            .filter(|n| n.starts_with(&format!("{axis}: ")))
            .collect();
        (!mine.is_empty()).then(|| mine.join("; "))
    }

    pub(super) fn k(&self) -> String {
        self.k01.map_or(
            "0–1 test not computed (too few samples at 1/8 of the mean period)".into(),
            |k| format!("K = {k:.2}"),
        )
    }
}
