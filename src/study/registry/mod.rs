//! The table of every case parameter: its dotted path (as in the study file, the grid
//! and `plan --json`), unit, valid range, and how to read and set it. One table serves
//! the grid, validation, case identity and every output. The table itself is in
//! `table.rs`.

mod declared;
mod table;

pub use declared::Registry;
pub use table::PARAMS;

use super::params::{CaseParams, ModelKind};
use super::value::Value;
use crate::fem::damping::DampingMode;

/// What values a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Check {
    /// A number > 0.
    Positive,
    /// A number ≥ 0.
    NonNegative,
    /// Any finite number.
    Finite,
    /// A number in `[lo, hi]` (`open_lo`: lo excluded).
    Range {
        lo: f64,
        hi: f64,
        open_lo: bool,
    },
    /// An integer in `[lo, hi]`.
    Integer {
        lo: i64,
        hi: i64,
    },
    /// One of the listed words.
    OneOf(&'static [&'static str]),
    /// A name looked up among the study's materials or trajectories.
    Name,
    Bool,
    /// `n` finite numbers.
    Reals(usize),
}

/// How a parameter enters the case id (`study::identity::case_id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Identity {
    /// By its canonical value.
    Value,
    /// By what its name means (the material's constants, the trajectory's motion).
    Resolved,
    /// Folded into the Rayleigh coefficients (a_M, a_K) it gives, unless damping is modal
    /// (then by its value): the same damping written two ways is one case.
    Rayleigh,
    /// Not at all: it does not change the simulated motion (solver, validity limits),
    /// though it may change a row (round-off, the `valid` flag).
    Excluded,
    /// Not at all, and no computed value either: it only decides whether a case finishes
    /// (`simulation.max_wall_time`; its own column records the limit a row ran under), so
    /// runs under different limits may share a directory.
    Limit,
}

/// Where a damping parameter means something.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingUse {
    /// The damping modes it applies in.
    pub modes: &'static [DampingMode],
    /// What to write instead, for the error when it is given in another mode.
    pub hint: &'static str,
}

/// A value a parameter does not take, and what it takes.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected {valid}")]
pub struct NotAdmitted {
    pub valid: String,
}

/// One case parameter.
pub struct Param {
    /// Canonical dotted path: `diameter`, `simulation.dt`, `damping.ratio`, …
    pub path: &'static str,
    /// Where it is written outside a grid (`mechanism.diameter`).
    pub toml_path: &'static str,
    /// The model it belongs to; `None`: every model.
    pub model: Option<ModelKind>,
    pub check: Check,
    pub unit: &'static str,
    pub doc: &'static str,
    /// How it enters the case id.
    pub identity: Identity,
    /// For a damping parameter: the modes it applies in (`None`: every mode).
    pub damping: Option<DampingUse>,
    /// Whether the value in these params is a derived default (the piston diameter
    /// following the limb's, the inertia following the mass): written out, it would stop
    /// following its source.
    pub derived: Option<fn(&CaseParams) -> bool>,
    pub access: Access,
}

impl std::fmt::Debug for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Param({})", self.path)
    }
}

/// Where a parameter's value is kept in [`CaseParams`].
pub enum Access {
    /// A field of the params, read and written by these.
    Field {
        get: fn(&CaseParams) -> Value,
        set: fn(&mut CaseParams, Value),
    },
    /// A parameter the study's trajectory `trajectory` declares: its value is
    /// `mechanism.trajectory_parameters[key]` (`key` = `trajectory.name`), else `default`.
    Declared {
        trajectory: &'static str,
        key: &'static str,
        default: f64,
    },
}

impl Param {
    /// Its value in these params.
    pub fn get(&self, p: &CaseParams) -> Value {
        match &self.access {
            Access::Field { get, .. } => get(p),
            Access::Declared { key, default, .. } => Value::Real(
                p.mechanism
                    .trajectory_parameters
                    .get(*key)
                    .copied()
                    .unwrap_or(*default),
            ),
        }
    }

    /// Sets its value (already admitted) in these params.
    pub fn set(&self, p: &mut CaseParams, value: Value) {
        match &self.access {
            Access::Field { set, .. } => set(p, value),
            Access::Declared { key, .. } => {
                let x = match value {
                    Value::Real(x) => x,
                    Value::Integer(i) => i as f64,
                    _ => f64::NAN,
                };
                p.mechanism.trajectory_parameters.insert(key.to_string(), x);
            }
        }
    }

    /// The trajectory that declares it, for a declared parameter.
    pub fn declared_by(&self) -> Option<&str> {
        match &self.access {
            Access::Declared { trajectory, .. } => Some(trajectory),
            Access::Field { .. } => None,
        }
    }

    pub fn applies_to(&self, model: ModelKind) -> bool {
        self.model.is_none_or(|m| m == model)
    }

    /// Whether it means something with damping given in `mode`.
    pub fn applies_in(&self, mode: DampingMode) -> bool {
        self.damping.is_none_or(|d| d.modes.contains(&mode))
    }

    /// Whether it means something for these params (model and damping mode).
    pub fn applies(&self, params: &CaseParams) -> bool {
        self.applies_to(params.model)
            && self.applies_in(params.damping.mode)
            && self
                .declared_by()
                .is_none_or(|t| t == params.mechanism.trajectory)
    }

    /// Whether its value in `params` is a derived default.
    pub fn is_derived(&self, params: &CaseParams) -> bool {
        self.derived.is_some_and(|derived| derived(params))
    }

    /// Checks a value against the parameter's kind and range; `Err` says what is valid.
    pub fn admits(&self, value: &Value) -> Result<Value, NotAdmitted> {
        let valid = self.valid_text();
        let number = match value {
            Value::Real(x) => Some(*x),
            Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        let ok = match (self.check, value) {
            (Check::Positive, _) => number.is_some_and(|x| x.is_finite() && x > 0.0),
            (Check::NonNegative, _) => number.is_some_and(|x| x.is_finite() && x >= 0.0),
            (Check::Finite, _) => number.is_some_and(f64::is_finite),
            (Check::Range { lo, hi, open_lo }, _) => number.is_some_and(|x| {
                x.is_finite() && x <= hi && if open_lo { x > lo } else { x >= lo }
            }),
            (Check::Integer { lo, hi }, Value::Integer(i)) => (lo..=hi).contains(i),
            (Check::OneOf(words), Value::Text(s)) => words.contains(&s.as_str()),
            (Check::Name, Value::Text(_)) | (Check::Bool, Value::Bool(_)) => true,
            (Check::Reals(n), Value::Reals(v)) => v.len() == n && v.iter().all(|x| x.is_finite()),
            _ => false,
        };
        if !ok {
            return Err(NotAdmitted { valid });
        }
        // Numbers are stored as reals where reals are expected.
        Ok(match (self.check, number) {
            (Check::Integer { .. }, _) | (_, None) => value.clone(),
            (_, Some(x)) => Value::Real(x),
        })
    }

    /// What a valid value looks like, for messages.
    pub fn valid_text(&self) -> String {
        let what = match self.check {
            Check::Positive => "a number > 0".to_string(),
            Check::NonNegative => "a number ≥ 0".to_string(),
            Check::Finite => "a finite number".to_string(),
            Check::Range {
                lo,
                hi,
                open_lo: false,
            } => format!("a number in [{lo}, {hi}]"),
            Check::Range {
                lo,
                hi,
                open_lo: true,
            } => format!("a number in ({lo}, {hi}]"),
            Check::Integer { lo, hi } => format!("an integer from {lo} to {hi}"),
            Check::OneOf(words) => format!("one of {}", quoted(words)),
            Check::Name => "a name".to_string(),
            Check::Bool => "true or false".to_string(),
            Check::Reals(n) => format!("an array of {n} numbers"),
        };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(", in {}", self.unit)
        };
        format!("{what} ({}{unit})", self.doc)
    }
}

fn quoted(words: &[&str]) -> String {
    words
        .iter()
        .map(|w| format!("\"{w}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

pub fn damping_mode_name(mode: DampingMode) -> &'static str {
    match mode {
        DampingMode::Rayleigh => "rayleigh",
        DampingMode::Coefficients => "coefficients",
        DampingMode::Modal => "modal",
    }
}

/// The parameters that mean something for these params (model and damping mode).
pub fn applicable(params: &CaseParams) -> impl Iterator<Item = &'static Param> + '_ {
    PARAMS.iter().filter(move |p| p.applies(params))
}

/// Finds a parameter by canonical path or by where it is written (`mechanism.diameter`).
pub fn find(path: &str) -> Option<(usize, &'static Param)> {
    PARAMS
        .iter()
        .enumerate()
        .find(|(_, p)| p.path == path || p.toml_path == path)
}

/// The index of a parameter the code names by path; panics on a path the registry does
/// not have (a misspelt path in the code, never input: input goes through [`find`]).
pub fn index_of(path: &str) -> usize {
    match find(path) {
        Some((i, _)) => i,
        None => panic!("`{path}` is not a registry parameter"),
    }
}

/// Every name a grid may use, for "did you mean".
pub fn all_names() -> impl Iterator<Item = &'static str> {
    PARAMS.iter().flat_map(|p| [p.path, p.toml_path])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_reads_back_what_it_sets() {
        for model in [ModelKind::Mechanism, ModelKind::Duffing] {
            let base = CaseParams::defaults_for(model);
            for param in PARAMS.iter().filter(|p| p.applies_to(model)) {
                let mut value = param.get(&base);
                if param.is_derived(&base) && matches!(value, Value::Real(x) if !x.is_finite()) {
                    // A material override not set reads NaN, no wall-clock limit ∞: set one.
                    value = Value::Real(1e9);
                }
                let admitted = param.admits(&value).unwrap_or_else(|e| {
                    let valid = e.valid;
                    panic!("default of {} = {value} refused: {valid}", param.path)
                });
                let mut p = base.clone();
                param.set(&mut p, admitted.clone());
                assert_eq!(param.get(&p), admitted, "{}", param.path);
            }
        }
    }

    #[test]
    fn damping_parameters_apply_in_their_modes_only() {
        let applies = |path: &str, mode| find(path).unwrap().1.applies_in(mode);
        assert!(applies("damping.ratio", DampingMode::Modal));
        assert!(!applies("damping.ratio", DampingMode::Coefficients));
        assert!(applies("damping.a_m", DampingMode::Coefficients));
        assert!(!applies("damping.a_k", DampingMode::Rayleigh));
        assert!(!applies("damping.frequency_a_hz", DampingMode::Modal));
        assert!(applies("damping.f_min_hz", DampingMode::Modal));
        assert!(!applies("damping.f_min_hz", DampingMode::Rayleigh));
        assert!(applies("diameter", DampingMode::Coefficients));
    }

    #[test]
    #[should_panic(expected = "not a registry parameter")]
    fn a_misspelt_path_in_the_code_is_refused_not_read_as_parameter_zero() {
        index_of("simulation.dtt");
    }

    #[test]
    fn paths_are_unique() {
        let mut names: Vec<&str> = PARAMS.iter().map(|p| p.path).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), PARAMS.len());
    }

    #[test]
    fn ranges_refuse_what_is_outside() {
        let (_, beta) = find("simulation.newmark_beta").unwrap();
        assert!(beta.admits(&Value::Real(0.0)).is_err());
        assert!(beta.admits(&Value::Real(0.25)).is_ok());
        let (_, n) = find("mechanism.cylinder_elements").unwrap();
        assert!(
            n.admits(&Value::Real(3.0)).is_err(),
            "elements must be integers"
        );
        assert!(n.admits(&Value::Integer(0)).is_err());
    }
}
