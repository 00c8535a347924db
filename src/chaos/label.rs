//! A label per coordinate, `periodic | quasi-periodic | chaotic | decaying | unstable`,
//! from the indicators by the rules of docs/INDICATORS.md, in this order:
//!
//! 1. `unstable`: the half-range of the last quarter exceeds 10× that of the first;
//! 2. `decaying`: it is below 0.1× that of the first quarter;
//! 3. `periodic`: at least 8 velocity-zero section points, falling on at most 4 distinct
//!    values (to 1e−3 of the series' range) — a periodic orbit returns to a few points;
//! 4. `chaotic`: the 0–1 test's K > 0.8 and the exponent (if known) positive;
//! 5. `quasi-periodic`: otherwise, with at least 8 section points (K ≈ 0 for every
//!    regular motion, so K alone cannot tell periodic from quasi-periodic);
//! 6. none (not decidable): fewer than 8 section points and no chaos by K.

use std::fmt;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    Periodic,
    QuasiPeriodic,
    Chaotic,
    Decaying,
    Unstable,
}

impl Label {
    pub fn name(self) -> &'static str {
        match self {
            Label::Periodic => "periodic",
            Label::QuasiPeriodic => "quasi-periodic",
            Label::Chaotic => "chaotic",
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

/// What the rules look at.
#[derive(Debug, Clone, PartialEq)]
pub struct Evidence<'a> {
    /// Half-ranges of the first and last quarter of the series (after its transient).
    pub first_quarter_half_range: f64,
    pub last_quarter_half_range: f64,
    /// The velocity-zero section values of the coordinate.
    pub section_values: &'a [f64],
    /// The series' range (max − min).
    pub range: f64,
    pub k01: Option<f64>,
    pub lle_per_s: Option<f64>,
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

/// The label by the rules above.
pub fn label(e: &Evidence) -> Option<Label> {
    let (first, last) = (e.first_quarter_half_range, e.last_quarter_half_range);
    if first > 0.0 && last > 10.0 * first {
        return Some(Label::Unstable);
    }
    if last < 0.1 * first || e.range == 0.0 {
        return Some(Label::Decaying);
    }
    let enough = e.section_values.len() >= 8;
    if enough && distinct(e.section_values, 1e-3 * e.range) <= 4 {
        return Some(Label::Periodic);
    }
    if e.k01.is_some_and(|k| k > 0.8) && e.lle_per_s.is_none_or(|l| l > 0.0) {
        return Some(Label::Chaotic);
    }
    enough.then_some(Label::QuasiPeriodic)
}
