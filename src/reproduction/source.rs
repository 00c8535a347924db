//! One run as the reproduction report sees it (its name, its figure case pairs, where its
//! figures are) and the report's number format: shared by the report and its Findings.

use super::verdict::Pair;
use crate::output::run::Run;

/// The names of the runs in the report's columns.
pub const REST: &str = "from rest";
pub const STATIC: &str = "quasi-static start";
pub const LONG: &str = "longer run";

/// One run the report draws on, with the figure directory relative to the report.
pub struct Source<'a> {
    /// "from rest", "quasi-static start", "longer run".
    pub name: &'static str,
    pub run: &'a Run,
    /// Per figure (in FIGURES order), the pair of cases if the run has both.
    pub pairs: Vec<Option<Pair<'a>>>,
    /// Where its figures are, relative to the report (None: not drawn).
    pub figures: Option<String>,
}

/// `x` with `digits` decimals, or "–" when it is not a number.
pub(super) fn number(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "–".into()
    }
}
