//! The parameters a study declares itself — each user trajectory's named parameters
//! (`trajectories.orbit.frequency`) — as registry entries beside the built-in table, and
//! the study's [`Registry`]: the table followed by its declared entries, one index space.
//!
//! Every registry entry is a `&'static Param`, so that the grid, validation, identity and
//! every output handle built-in and declared parameters alike. Declared entries are
//! interned: a process keeps one entry per distinct declaration (path, unit, default) it
//! has read, however often it reads the study.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use super::{Access, Check, Identity, PARAMS, Param};
use crate::mechanism::trajectory::Trajectory;
use crate::study::params::ModelKind;

/// The parameters of one study: the built-in table, then what its trajectories declare.
#[derive(Debug, Clone, Default)]
pub struct Registry {
    declared: Vec<&'static Param>,
}

impl Registry {
    /// The registry of a study with these trajectories (built-in and the study's own).
    pub fn of_trajectories(trajectories: &BTreeMap<String, Arc<Trajectory>>) -> Self {
        let declared = trajectories
            .iter()
            .flat_map(|(name, t)| t.declared().iter().map(move |d| (name, d)))
            .map(|(name, d)| intern(name, &d.name, &d.unit, d.default))
            .collect();
        Registry { declared }
    }

    /// Entry `i`: the built-in table's first, then the declared ones.
    pub fn param(&self, i: usize) -> &'static Param {
        match PARAMS.get(i) {
            Some(p) => p,
            None => self.declared[i - PARAMS.len()],
        }
    }

    /// Every entry with its index.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &'static Param)> + '_ {
        PARAMS
            .iter()
            .chain(self.declared.iter().copied())
            .enumerate()
    }

    /// The declared entries.
    pub fn declared(&self) -> &[&'static Param] {
        &self.declared
    }

    /// Finds an entry by canonical path or by where it is written.
    pub fn find(&self, path: &str) -> Option<(usize, &'static Param)> {
        self.iter()
            .find(|(_, p)| p.path == path || p.toml_path == path)
    }

    /// Every name a grid may use, for "did you mean".
    pub fn all_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.iter().flat_map(|(_, p)| [p.path, p.toml_path])
    }
}

/// The declared entries seen so far in this process.
static INTERNED: Mutex<Vec<&'static Param>> = Mutex::new(Vec::new());

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// The entry of parameter `name` of trajectory `trajectory`.
fn intern(trajectory: &str, name: &str, unit: &str, default: f64) -> &'static Param {
    let path = format!("trajectories.{trajectory}.{name}");
    let mut interned = INTERNED.lock().unwrap_or_else(|e| e.into_inner());
    let same = |p: &&&'static Param| {
        p.path == path
            && p.unit == unit
            && matches!(p.access, Access::Declared { default: d, .. } if d.to_bits() == default.to_bits())
    };
    if let Some(p) = interned.iter().find(same) {
        return p;
    }
    let param: &'static Param = Box::leak(Box::new(Param {
        toml_path: leak(format!("mechanism.{path}")),
        model: Some(ModelKind::Mechanism),
        check: Check::Finite,
        unit: leak(unit.to_string()),
        doc: leak(format!("parameter `{name}` of trajectory \"{trajectory}\"")),
        // It enters the case id through the motion it gives.
        identity: Identity::Resolved,
        damping: None,
        derived: None,
        access: Access::Declared {
            trajectory: leak(trajectory.to_string()),
            key: leak(format!("{trajectory}.{name}")),
            default,
        },
        path: leak(path),
    }));
    interned.push(param);
    param
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanism::presets::TrajectoryText;
    use crate::mechanism::trajectory::Declared;

    fn orbit() -> BTreeMap<String, Arc<Trajectory>> {
        let text = TrajectoryText::new("1.2", "r*sin(2*pi*f*t)", "r*cos(2*pi*f*t) - r", "0", "0");
        let declared = vec![
            Declared {
                name: "r".into(),
                default: 0.05,
                unit: "m".into(),
            },
            Declared {
                name: "f".into(),
                default: 1.0,
                unit: "Hz".into(),
            },
        ];
        let t = Trajectory::declare("orbit", &text, declared).unwrap();
        BTreeMap::from([("orbit".to_string(), Arc::new(t))])
    }

    #[test]
    fn declared_parameters_follow_the_table_and_apply_to_their_trajectory_only() {
        let registry = Registry::of_trajectories(&orbit());
        let (i, f) = registry.find("trajectories.orbit.f").unwrap();
        assert_eq!(i, PARAMS.len() + 1);
        assert_eq!(
            registry.find("mechanism.trajectories.orbit.f").unwrap().0,
            i
        );
        let mut p = crate::study::params::CaseParams::defaults_for(ModelKind::Mechanism);
        assert!(!f.applies(&p), "a case of eq21 has no orbit frequency");
        p.mechanism.trajectory = "orbit".into();
        assert!(f.applies(&p));
        assert_eq!(f.get(&p), crate::study::value::Value::Real(1.0));
        f.set(&mut p, crate::study::value::Value::Real(2.5));
        assert_eq!(f.get(&p), crate::study::value::Value::Real(2.5));
        // Read twice, the study gets the same entries.
        let again = Registry::of_trajectories(&orbit());
        assert!(std::ptr::eq(again.param(i), f));
    }
}
