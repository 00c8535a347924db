//! A label per coordinate, `periodic | quasi-periodic | chaotic | regular | decaying |
//! unstable`, from the indicators by the decision table of docs/INDICATORS.md, the first
//! row that holds:
//!
//! | # | evidence | label |
//! |---|---|---|
//! | 1 | the half-range of the last quarter exceeds 10× that of the first | `unstable` |
//! | 2 | it is below 0.1× that of the first (or the series is flat) | `decaying` |
//! | 3 | 0–1 K > 0.8 and no exponent says λ₁ ≤ 0; or a converged λ₁ > 0 and no K | `chaotic` |
//! | 4 | no converged λ₁ > 0, a steady amplitude (the velocity's half-range over the last quarter ≥ 0.5× the first's: the velocity, so that a slow drift of the displacement does not hide a decaying vibration), and ≥ 8 velocity-zero points on ≤ 4 values (to 1e−3 of the range) or lines holding ≥ 90 % of the oscillation, all harmonics of one f₀ | `periodic` |
//! | 5 | a converged λ₁ < 0 (an asymptotically stable forced response) | `regular` |
//! | 6 | no converged λ₁ > 0, a steady amplitude, lines holding ≥ 90 % of the oscillation, not harmonics of one f₀ | `quasi-periodic` |
//! | 7 | no converged λ₁ > 0, and K < 0.2 | `regular` |
//! | 8 | otherwise | none: not decidable |
//!
//! "Converged" is `chaos::convergence`'s rule; an exponent that is not converged (the
//! series' Rosenstein estimate in `analyze`) only vetoes row 3.

use std::fmt;

use super::lines::Lines;

/// The last quarter's half-range at least this share of the first's: a steady amplitude.
pub const STEADY: f64 = 0.5;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    Periodic,
    QuasiPeriodic,
    Chaotic,
    /// Neither periodic nor quasi-periodic by positive evidence, but not chaotic: a
    /// converged λ₁ < 0 or a 0–1 K near 0.
    Regular,
    Decaying,
    Unstable,
}

impl Label {
    pub fn name(self) -> &'static str {
        match self {
            Label::Periodic => "periodic",
            Label::QuasiPeriodic => "quasi-periodic",
            Label::Chaotic => "chaotic",
            Label::Regular => "regular",
            Label::Decaying => "decaying",
            Label::Unstable => "unstable",
        }
    }
}

impl fmt::Display for Label {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The exponent the rules may use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Exponent {
    None,
    /// Converged by `chaos::convergence`'s rule: rows 3–7.
    Converged(f64),
    /// Not converged (or of unknown quality): a veto on row 3 only.
    Estimate(f64),
}

/// What the rules look at.
#[derive(Debug, Clone, PartialEq)]
pub struct Evidence<'a> {
    /// Half-ranges of the first and last quarter of the series (after its transient).
    pub first_quarter_half_range: f64,
    pub last_quarter_half_range: f64,
    /// Half-ranges of the velocity over the first and last quarter.
    pub first_quarter_velocity_half_range: f64,
    pub last_quarter_velocity_half_range: f64,
    /// The velocity-zero section values of the coordinate.
    pub section_values: &'a [f64],
    /// The series' range (max − min).
    pub range: f64,
    pub k01: Option<f64>,
    pub lle: Exponent,
    pub lines: Option<&'a Lines>,
}

/// How many values differ from their sorted predecessor by more than `tolerance`.
pub fn distinct(values: &[f64], tolerance: f64) -> usize {
    let mut sorted: Vec<f64> = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut count = 0;
    let mut last = f64::NEG_INFINITY;
    for v in sorted {
        if v - last > tolerance {
            count += 1;
            last = v;
        }
    }
    count
}

/// The label by the table above.
pub fn label(e: &Evidence) -> Option<Label> {
    let (first, last) = (e.first_quarter_half_range, e.last_quarter_half_range);
    if first > 0.0 && last > 10.0 * first {
        return Some(Label::Unstable);
    }
    if last < 0.1 * first || e.range == 0.0 {
        return Some(Label::Decaying);
    }
    let (positive, negative) = match e.lle {
        Exponent::Converged(l) => (l > 0.0, l < 0.0),
        _ => (false, false),
    };
    let vetoed = match e.lle {
        Exponent::Converged(l) | Exponent::Estimate(l) => l <= 0.0,
        Exponent::None => false,
    };
    if (e.k01.is_some_and(|k| k > 0.8) && !vetoed) || (positive && e.k01.is_none()) {
        return Some(Label::Chaotic);
    }
    if positive {
        return None; // λ₁ > 0 with a K that does not agree
    }
    // A periodic or quasi-periodic motion keeps its amplitude; one that loses half of it
    // in the window is a transient (a start-up vibration), whatever its spectrum.
    let steady = e.last_quarter_velocity_half_range >= STEADY * e.first_quarter_velocity_half_range;
    let returns = e.section_values.len() >= 8 && distinct(e.section_values, 1e-3 * e.range) <= 4;
    let explained = e.lines.filter(|l| l.explain());
    let harmonic = explained.is_some_and(|l| l.fundamental_hz().is_some());
    if steady && (returns || harmonic) {
        return Some(Label::Periodic);
    }
    if negative {
        return Some(Label::Regular);
    }
    if steady && explained.is_some() {
        return Some(Label::QuasiPeriodic);
    }
    e.k01.is_some_and(|k| k < 0.2).then_some(Label::Regular)
}
