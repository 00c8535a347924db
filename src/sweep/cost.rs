//! What a study will cost before it runs (`plan`), and what a unit of the sweep's work
//! costs (its schedule): cases, time steps, simulated seconds, an estimate of core-hours
//! and of the output's size. The estimate is a model calibrated on the project machine
//! (AMD EPYC VM, docs/PERFORMANCE.md "the sweep's schedule"; hosts of this kind differ by
//! 2×): a nonlinear step of the default mesh (3 + 3 elements a limb) costs ≈ 32 µs with
//! everything a case does around it, a linear one ≈ 20 µs, both in proportion to the
//! elements per limb; the tangent λ₁ multiplies that by 1.7 (its vectors ride along);
//! cases that share a batch key run `--lanes` (default 4) at a time at the measured
//! lockstep gain of their width; each recorded sample costs ≈ 1.5 µs of indicators and
//! ≈ 116 bytes of series; each case ≈ 60 kB of the other tables. The Duffing
//! oscillator's step is ≈ 1 µs.

use super::schedule;
use super::work::{DEFAULT_LANES, Work, group};
use crate::case::Asked;
use crate::study::{ModelKind, ResolvedCase, Study};

/// The estimate for a whole study.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cost {
    pub cases: usize,
    pub steps: u128,
    pub simulated_s: f64,
    pub core_hours: f64,
    pub output_bytes: f64,
}

const NONLINEAR_STEP_S: f64 = 32e-6;
const LINEAR_STEP_S: f64 = 20e-6;
const DUFFING_STEP_S: f64 = 1e-6;
const TANGENT_FACTOR: f64 = 1.7;
const SAMPLE_S: f64 = 1.5e-6;
const SERIES_ROW_BYTES: f64 = 116.0;
const CASE_BYTES: f64 = 60e3;

/// Per-core speed of a batch of W cases in lockstep against the W cases in turn, for
/// widths 1, 2, 4 and 8 (`--lanes`): with the tangent λ₁ (its vectors ride the batch) and
/// without. Measured on the project machine, the paper study on one thread, release
/// build (medians of 5 alternating pairs against `--lanes 1`; W = 8 scaled from a quick
/// build's 8 against 4): docs/PERFORMANCE.md, "the sweep's schedule".
const LOCKSTEP_GAIN_TANGENT: [f64; 4] = [1.0, 1.25, 1.39, 1.25];
const LOCKSTEP_GAIN_PLAIN: [f64; 4] = [1.0, 1.23, 1.53, 1.47];

/// The estimate of `study`, run with `run`'s default `--lanes`.
pub fn estimate(study: &Study) -> Cost {
    let tangent = study.indicators.lyapunov.enabled;
    let every = study.output.every;
    let mut cost = Cost {
        cases: study.cases.len(),
        ..Cost::default()
    };
    let core_s: f64 = default_units(study)
        .iter()
        .map(|w| batch_core_s(w.cases(), tangent, every))
        .sum();
    for case in &study.cases {
        let sim = &case.params.simulation;
        let samples = samples(case, every);
        cost.steps += sim.steps() as u128;
        cost.simulated_s += sim.duration;
        cost.output_bytes += CASE_BYTES
            + if study.output.series {
                samples * SERIES_ROW_BYTES
            } else {
                0.0
            };
    }
    cost.core_hours = core_s / 3600.0;
    cost
}

/// The estimated wall time of `study` on `cores` workers at the default `--lanes`: the
/// sweep's own schedule of its units ([`schedule::order`]), not core-seconds over cores
/// (a short study cannot use more cores than it has units).
pub fn wall_s(study: &Study, cores: usize) -> f64 {
    let (tangent, every) = (study.indicators.lyapunov.enabled, study.output.every);
    let cost = |w: &Work| batch_core_s(w.cases(), tangent, every);
    let units = schedule::order(default_units(study), cores, cost);
    let costs: Vec<f64> = units.iter().map(cost).collect();
    schedule::makespan(&costs, cores)
}

/// `study`'s units of work as `run` groups them at its default `--lanes`.
fn default_units(study: &Study) -> Vec<Work<'_>> {
    let asked = Asked {
        indicators: &study.indicators,
        every: study.output.every,
        cancel: None,
        time_limit_s: None,
    };
    let all: Vec<&ResolvedCase> = study.cases.iter().collect();
    group(&all, &asked, DEFAULT_LANES)
}

/// The estimated core-seconds of `cases` run in lockstep as one batch (one case: alone):
/// the batch integrates as long as its longest case, at the width's gain, and each case's
/// indicators follow on its own.
pub fn batch_core_s(cases: &[&ResolvedCase], tangent: bool, every: usize) -> f64 {
    let width = cases.len();
    let gain = match (tangent, width) {
        (_, 0 | 1) => 1.0,
        (true, w) => LOCKSTEP_GAIN_TANGENT[(w.ilog2() as usize).min(3)],
        (false, w) => LOCKSTEP_GAIN_PLAIN[(w.ilog2() as usize).min(3)],
    };
    let longest = cases
        .iter()
        .map(|c| integration_core_s(c, tangent))
        .fold(0.0, f64::max);
    let indicators: f64 = cases.iter().map(|c| samples(c, every) * SAMPLE_S).sum();
    width as f64 * longest / gain + indicators
}

/// The recorded samples of `case` at `every`.
fn samples(case: &ResolvedCase, every: usize) -> f64 {
    case.params.simulation.steps() as f64 / every.max(1) as f64 + 1.0
}

/// The estimated core-seconds of `case`'s integration alone (with its tangent vectors).
fn integration_core_s(case: &ResolvedCase, tangent: bool) -> f64 {
    let sim = &case.params.simulation;
    let step_s = match case.params.model {
        ModelKind::Duffing => DUFFING_STEP_S,
        ModelKind::Mechanism => {
            let m = &case.params.mechanism;
            let elements = (m.cylinder_elements + m.piston_elements) as f64 / 6.0;
            elements
                * if sim.nonlinear {
                    NONLINEAR_STEP_S
                } else {
                    LINEAR_STEP_S
                }
        }
    };
    let factor = if tangent { TANGENT_FACTOR } else { 1.0 };
    sim.steps() as f64 * step_s * factor
}

impl Cost {
    /// `18 cases, 180,000 steps (18 s simulated): ≈ 0.002 core-hours (≈ 4 s on 2 cores), ≈ 3.1 MB of output`,
    /// `wall_s` the estimate on those cores ([`wall_s`]).
    pub fn text(&self, cores: usize, wall_s: f64) -> String {
        format!(
            "{} case{}, {} time steps ({} s simulated): ≈ {:.3} core-hours (≈ {} on {cores} core{}), ≈ {} of output — an estimate from this project's machine (docs/PERFORMANCE.md)",
            self.cases,
            if self.cases == 1 { "" } else { "s" },
            self.steps,
            short(self.simulated_s),
            self.core_hours,
            duration(wall_s),
            if cores == 1 { "" } else { "s" },
            bytes(self.output_bytes)
        )
    }
}

fn short(x: f64) -> String {
    if x >= 1e4 {
        format!("{x:.3e}")
    } else {
        format!("{}", (x * 1e3).round() / 1e3)
    }
}

/// Seconds as `42 s`, `7 min`, `3.2 h`, `4.1 days`.
fn duration(s: f64) -> String {
    match s {
        s if s < 120.0 => format!("{s:.0} s"),
        s if s < 7200.0 => format!("{:.0} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.1} days", s / 86_400.0),
    }
}

/// Bytes as `850 kB`, `3.1 MB`, `12 GB`.
fn bytes(b: f64) -> String {
    match b {
        b if b < 1e6 => format!("{:.0} kB", b / 1e3),
        b if b < 1e9 => format!("{:.1} MB", b / 1e6),
        b if b < 1e12 => format!("{:.1} GB", b / 1e9),
        b => format!("{:.1} TB", b / 1e12),
    }
}
