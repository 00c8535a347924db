//! Values that are valid but almost surely a unit slip — a limb diameter of 20 (meant as
//! mm), a modulus of 210 (meant as GPa), a platform of 40 t — as warnings that `plan` and
//! `run` print with the value and the unit expected, never a silent pass. A study that
//! means them says so with a top-level `accept = ["diameter", …]` (the warnings' keys).

use super::{ModelKind, Study};

/// One kind of suspicious value in a study: its key, the cases that have it, the first.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The parameter (`diameter`, `mechanism.youngs_modulus`, …): what `accept` names.
    pub key: &'static str,
    /// How many cases have such a value.
    pub cases: usize,
    /// The first one's index and label.
    pub index: usize,
    pub label: String,
    /// What is suspicious about its value and what unit was expected.
    pub message: String,
}

impl Warning {
    pub fn text(&self) -> String {
        let others = match self.cases {
            1 => String::new(),
            n => format!(" (and {} more cases)", n - 1),
        };
        format!(
            "case {} ({}){others}: {}; if it is meant, add `accept = [\"{}\"]` at the top of the study",
            self.index, self.label, self.message, self.key
        )
    }
}

/// A rule: the key, and the message for a case whose value it doubts.
type Rule = (
    &'static str,
    fn(&super::params::CaseParams, Option<&crate::mechanism::presets::Material>) -> Option<String>,
);

/// A value outside [lo, hi] of a quantity in `unit`, with an example of the unit.
fn outside(name: &str, x: f64, lo: f64, hi: f64, unit: &str, example: &str) -> Option<String> {
    (x < lo || x > hi).then(|| {
        format!("{name} = {x} {unit} is outside the plausible {lo:e}–{hi:e} {unit}: {name} is in {unit} ({example})")
    })
}

const RULES: [Rule; 8] = [
    ("diameter", |p, _| {
        let m = &p.mechanism;
        let shortest = m.piston_length.max(m.cylinder_length);
        (m.diameter > 0.1 * shortest).then(|| {
            format!(
                "diameter = {} m is more than a tenth of the shortest limb ({shortest} m): limb diameters are in m (20 mm = 0.02)",
                m.diameter
            )
        })
    }),
    ("piston_diameter", |p, _| {
        let m = &p.mechanism;
        let d = m.effective_piston_diameter();
        (m.piston_diameter.is_some() && d > 0.1 * m.piston_length).then(|| {
            format!(
                "piston_diameter = {d} m is more than a tenth of the piston ({} m): diameters are in m (20 mm = 0.02)",
                m.piston_length
            )
        })
    }),
    ("platform_mass", |p, _| {
        let m = p.mechanism.platform_mass;
        (m > 1000.0).then(|| format!("platform_mass = {m} kg is above a tonne: it is in kg"))
    }),
    ("mechanism.youngs_modulus", |_, m| {
        outside("E", m?.youngs_modulus, 1e9, 1e13, "Pa", "210 GPa = 2.1e11")
    }),
    ("mechanism.shear_modulus", |_, m| {
        outside("G", m?.shear_modulus, 1e8, 1e13, "Pa", "81 GPa = 8.1e10")
    }),
    ("mechanism.density", |_, m| {
        outside("ρ", m?.density, 100.0, 3e4, "kg/m³", "7.85 g/cm³ = 7850")
    }),
    ("mechanism.yield_strength", |_, m| {
        outside("σ_y", m?.yield_strength, 1e6, 1e10, "Pa", "250 MPa = 2.5e8")
    }),
    ("simulation.gravity_magnitude", |p, _| {
        let g = p.simulation.gravity_length();
        (g > 100.0).then(|| format!("|g| = {g} m/s² is above 10 g: gravity is in m/s²"))
    }),
];

/// The study's doubtful values, one warning per key, less those it `accept`s.
pub fn warnings(study: &Study, accepted: &[String]) -> Vec<Warning> {
    if study.model != ModelKind::Mechanism {
        return Vec::new();
    }
    let mut out: Vec<Warning> = Vec::new();
    for (key, rule) in RULES
        .iter()
        .filter(|(k, _)| !accepted.iter().any(|a| a == k))
    {
        for case in &study.cases {
            let Some(message) = rule(&case.params, case.material.as_ref()) else {
                continue;
            };
            match out.iter_mut().find(|w| w.key == *key) {
                Some(w) => w.cases += 1,
                None => out.push(Warning {
                    key,
                    cases: 1,
                    index: case.index,
                    label: case.label.clone(),
                    message,
                }),
            }
        }
    }
    out
}

/// The keys a study may `accept`.
pub fn keys() -> impl Iterator<Item = &'static str> {
    RULES.iter().map(|(k, _)| *k)
}
