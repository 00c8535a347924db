//! What a map needs of each case, read from the cases table by column projection: its
//! id, the plotted and faceted parameters, status and validity, λ₁ (converged or not) and
//! the spectrum, the λ₁ transient, and its regime — the one word a map colours by.

use std::collections::BTreeMap;
use std::path::Path;

use super::axes::Axes;
use crate::output::read::{ReadError, Table, read_table_columns};
use crate::output::schema::{AXES, CASE_ID, cases};

/// How the labels of a case's coordinates rank when they are merged into one regime: the
/// most complex motion any coordinate shows.
const RANK: [&str; 6] = [
    "unstable",
    "chaotic",
    "quasi-periodic",
    "periodic",
    "regular",
    "decaying",
];

/// The regime of a case that ran: the highest-ranked label of its coordinates, written
/// "period p" when a periodic coordinate's stroboscopic section has a period; "undecided"
/// when no coordinate has a label.
pub fn regime(labels: &[&str], periods: &[f64]) -> String {
    let best = RANK
        .iter()
        .find(|r| labels.contains(r))
        .copied()
        .unwrap_or("undecided");
    if best == "periodic" {
        let p = labels
            .iter()
            .zip(periods)
            .filter(|(l, p)| **l == "periodic" && p.is_finite())
            .map(|(_, p)| *p)
            .fold(f64::NAN, f64::max);
        if p.is_finite() {
            return format!("period {p}");
        }
    }
    best.to_string()
}

/// One case as a map sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct MapCase {
    pub case_id: String,
    pub label: String,
    pub x: f64,
    pub y: f64,
    /// The facet values, as text (`eq21`, `0.01`).
    pub facet: Vec<String>,
    /// `ok | buckled | diverged | failed`.
    pub status: String,
    /// Inside the model's validity (MODEL.md §4); true when the model has no limits (the
    /// Duffing oscillator: a null `valid`).
    pub valid: bool,
    pub lle_per_s: f64,
    pub lle_converged: bool,
    /// λ₁ … λ_k (empty unless the run wrote them).
    pub spectrum: Vec<f64>,
    pub transient_s: f64,
    /// The regime (`regime`), or the status when the case did not run through.
    pub regime: String,
}

impl MapCase {
    pub fn ok(&self) -> bool {
        self.status == "ok"
    }
}

fn text_of(table: &Table, column: &str, row: usize) -> String {
    if let Some(v) = table.texts(column) {
        return v[row].clone();
    }
    if let Some(v) = table.numbers(column) {
        return format!("{}", v[row]);
    }
    table
        .bools(column)
        .and_then(|v| v[row])
        .map_or_else(String::new, |b| b.to_string())
}

/// Every case of the run in `dir` (the cases table), in index order.
pub fn read(dir: &Path, axes: &Axes) -> Result<Vec<MapCase>, ReadError> {
    let mut wanted: Vec<String> = [
        CASE_ID,
        cases::INDEX,
        cases::LABEL,
        cases::STATUS,
        cases::VALID,
        cases::LLE_PER_S,
        cases::LLE_CONVERGED,
        cases::LLE_TRANSIENT_S,
        cases::LYAPUNOV_SPECTRUM_PER_S,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    wanted.extend(
        AXES.iter()
            .flat_map(|a| [cases::label(a), cases::period(a)]),
    );
    wanted.push(axes.x.column.clone());
    wanted.extend(axes.y.iter().map(|y| y.column.clone()));
    wanted.extend(axes.facets.iter().map(|f| f.column.clone()));
    let names: Vec<&str> = wanted.iter().map(String::as_str).collect();
    let table = read_table_columns(dir, Some(&names))?.sorted_by(cases::INDEX);
    let number = |column: &str, row: usize| table.numbers(column).map_or(f64::NAN, |v| v[row]);
    let mut out = Vec::with_capacity(table.rows);
    for row in 0..table.rows {
        let status = text_of(&table, cases::STATUS, row);
        let labels: Vec<String> = AXES
            .iter()
            .map(|a| text_of(&table, &cases::label(a), row))
            .collect();
        let periods: Vec<f64> = AXES
            .iter()
            .map(|a| number(&cases::period(a), row))
            .collect();
        let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
        let regime = if status == "ok" {
            regime(&labels, &periods)
        } else {
            status.clone()
        };
        out.push(MapCase {
            case_id: text_of(&table, CASE_ID, row),
            label: text_of(&table, cases::LABEL, row),
            x: number(&axes.x.column, row),
            y: axes.y.as_ref().map_or(f64::NAN, |y| number(&y.column, row)),
            facet: axes
                .facets
                .iter()
                .map(|f| text_of(&table, &f.column, row))
                .collect(),
            valid: table
                .bools(cases::VALID)
                .and_then(|v| v[row])
                .unwrap_or(true),
            lle_per_s: number(cases::LLE_PER_S, row),
            lle_converged: table
                .bools(cases::LLE_CONVERGED)
                .and_then(|v| v[row])
                .unwrap_or(false),
            spectrum: table
                .lists(cases::LYAPUNOV_SPECTRUM_PER_S)
                .and_then(|v| v[row].clone())
                .unwrap_or_default(),
            transient_s: number(cases::LLE_TRANSIENT_S, row),
            status,
            regime,
        });
    }
    Ok(out)
}

/// The cases grouped by facet values (sorted; one group when nothing is faceted): the
/// positions into `cases`.
pub fn facets(cases: &[MapCase]) -> BTreeMap<Vec<String>, Vec<usize>> {
    let mut out: BTreeMap<Vec<String>, Vec<usize>> = BTreeMap::new();
    for (i, c) in cases.iter().enumerate() {
        out.entry(c.facet.clone()).or_default().push(i);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_regime_is_the_most_complex_label_of_the_coordinates() {
        let nan = [f64::NAN; 3];
        assert_eq!(regime(&["periodic", "chaotic", "regular"], &nan), "chaotic");
        assert_eq!(regime(&["regular", "", "decaying"], &nan), "regular");
        assert_eq!(regime(&["", "", ""], &nan), "undecided");
        assert_eq!(
            regime(&["periodic", "", ""], &[2.0, f64::NAN, f64::NAN]),
            "period 2"
        );
        assert_eq!(regime(&["periodic", "", ""], &nan), "periodic");
    }
}
