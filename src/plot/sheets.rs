//! Per-case phase-diagram sheets (`kedsweep figures --case`) and the captions every sheet
//! writes from the cases table: each axis's label, K and frequency, and the case's λ₁
//! with its interval and status, and its validity.

use std::path::Path;

use super::phase::{COLOURS, Row, draw_sheet};
use super::{FiguresError, FiguresSummary};
use crate::output::run::{AXES, Run};
use crate::output::schema::cases;

/// An axis's caption: its label, K and dominant frequency.
pub fn note(run: &Run, row: usize, axis: usize) -> String {
    let a = AXES[axis].2;
    let label = run.text(&cases::label(a), row);
    let label = if label.is_empty() { "no label" } else { label };
    let k = run.number(&cases::k01(a), row);
    let f = run.number(&cases::dominant_freq(a), row);
    let mut s = label.to_string();
    if k.is_finite() {
        s.push_str(&format!(", K = {k:.2}"));
    }
    if f.is_finite() {
        s.push_str(&format!(", f = {f:.2} Hz"));
    }
    s
}

/// A case's caption: λ₁ with its interval and status, then the validity when the case left it.
pub fn case_text(run: &Run, row: usize) -> String {
    let mut text = lle_text(run, row);
    if run.cases.bools(cases::VALID).and_then(|v| v[row]) == Some(false) {
        let why = run.text(cases::INVALID_REASON, row);
        text.push_str(&format!(
            "; OUTSIDE THE VALIDITY{}",
            if why.is_empty() {
                String::new()
            } else {
                format!(": {why}")
            }
        ));
    }
    text
}

fn lle_text(run: &Run, row: usize) -> String {
    let l = run.number(cases::LLE_PER_S, row);
    if !l.is_finite() {
        return String::new();
    }
    let converged = run.cases.bools(cases::LLE_CONVERGED).and_then(|v| v[row]) == Some(true);
    let ci = run.number(cases::LLE_CI95_PER_S, row);
    let error = if ci.is_finite() {
        format!(" ± {ci:.2}")
    } else {
        String::new()
    };
    let status = run.text(cases::LLE_STATUS, row);
    let why = match (converged, status.is_empty()) {
        (true, _) => String::new(),
        (false, true) => " (not converged)".into(),
        (false, false) => format!(" ({status})"),
    };
    format!(", λ₁ = {l:.2}{error} 1/s{why}")
}

/// Draws one sheet per `--case` key (index or case id).
pub fn case_sheets(run: &Run, keys: &[String], dir: &Path) -> Result<FiguresSummary, FiguresError> {
    let mut summary = FiguresSummary::default();
    for key in keys {
        let row = run.find_case(key).ok_or_else(|| {
            let count = run.manifest.case_count;
            FiguresError::Input(format!(
                "--case {key}: {} has no case with that index or case id (it has {count} cases, indices 0…{})",
                run.root.display(),
                count.saturating_sub(1),
            ))
        })?;
        let phases = run.phases(row)?;
        let label = &run.labels()[row];
        let rows = [Row {
            title: format!("{label} ({}){}", run.case_ids()[row], case_text(run, row)),
            colour: COLOURS[0],
            phases: &phases,
            notes: std::array::from_fn(|k| note(run, row, k)),
        }];
        let index = run.number(cases::INDEX, row);
        let path = dir.join(format!("case-{index}-{label}.png"));
        let recorded = || phases.iter().filter(|p| p.recorded());
        let dots = if recorded().any(|p| p.section_kind == Some("stroboscopic")) {
            "; Poincaré maps of the stroboscopic section"
        } else if recorded().any(|p| p.section_kind.is_some()) {
            "; dots: velocity-zero section"
        } else {
            ""
        };
        let title = format!(
            "{} case {index}: phase diagrams{dots}",
            run.manifest.study_name
        );
        draw_sheet(&path, &title, &rows)?;
        summary.files.push(path);
    }
    Ok(summary)
}
