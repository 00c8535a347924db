//! A platform trajectory: the pose X, Y, Z, α, β as exact jets in t (MODEL.md §2).

use super::expression::{Expression, ExpressionError, MAX_PARAMETERS, RESERVED};
use super::presets::TrajectoryText;

/// Pose coordinate jets at one time: `[value, first, second derivative]` of each of
/// X, Y, Z (m) and α, β (rad).
pub type PoseJets = [[f64; 3]; 5];

/// A parameter a trajectory declares: its name, default and unit (`""` when not given).
#[derive(Debug, Clone, PartialEq)]
pub struct Declared {
    pub name: String,
    pub default: f64,
    pub unit: String,
}

/// Why a trajectory was refused; the study names the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("{1}")]
    Component(&'static str, ExpressionError),
    #[error("parameter `{0}` is used by no expression of the trajectory")]
    Unused(String),
    #[error("parameter `{0}` has the name of a built-in (time, constant or function)")]
    Reserved(String),
    #[error("parameter name `{0}` is not a name (a letter, then letters, digits or _)")]
    NotAName(String),
    #[error("parameter `{0}` has the non-finite default {1}")]
    NotFinite(String, f64),
    #[error("{0} parameters are more than the {MAX_PARAMETERS} a trajectory may declare")]
    TooMany(usize),
}

/// The parsed expressions and declared parameters, shared by every binding.
#[derive(Debug)]
struct Shape {
    components: [Expression; 5],
    parameters: Vec<Declared>,
}

/// A trajectory with its parameters bound (MODEL.md §2, docs/MODEL.md "Trajectory
/// parameters"): the pose is `X(t) = X(0) + a·(x(s·t) − x(0))` for each of the five
/// components x, with time scale s > 0 (the motion run s times faster) and amplitude
/// a ≥ 0 (the deviation from the start pose scaled); derivatives by the chain rule,
/// `a·s·x'(s·t)` and `a·s²·x''(s·t)`, exact. At s = a = 1 it is `x(t)` itself.
#[derive(Debug, Clone)]
pub struct Trajectory {
    pub name: String,
    shape: std::sync::Arc<Shape>,
    /// The declared parameters' values, in declaration order.
    values: Vec<f64>,
    /// s.
    pub time_scale: f64,
    /// a.
    pub amplitude: f64,
    /// x(0) of each component at these values.
    start: [f64; 5],
}

impl Trajectory {
    /// Parses the five components (no parameters); the error names the component.
    pub fn parse(
        name: &str,
        text: &TrajectoryText,
    ) -> Result<Self, (&'static str, ExpressionError)> {
        Self::declare(name, text, Vec::new()).map_err(|e| match e {
            TrajectoryError::Component(c, e) => (c, e),
            other => unreachable!("no parameters, yet {other}"),
        })
    }

    /// Parses the five components in `t`, `pi` and the declared parameters, bound to
    /// their defaults, at s = a = 1. Every declared parameter must be used.
    pub fn declare(
        name: &str,
        text: &TrajectoryText,
        parameters: Vec<Declared>,
    ) -> Result<Self, TrajectoryError> {
        if parameters.len() > MAX_PARAMETERS {
            return Err(TrajectoryError::TooMany(parameters.len()));
        }
        for p in &parameters {
            let mut chars = p.name.chars();
            let is_name = chars.next().is_some_and(|c| c.is_ascii_alphabetic())
                && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !is_name {
                return Err(TrajectoryError::NotAName(p.name.clone()));
            }
            if RESERVED.contains(&p.name.as_str()) {
                return Err(TrajectoryError::Reserved(p.name.clone()));
            }
            if !p.default.is_finite() {
                return Err(TrajectoryError::NotFinite(p.name.clone(), p.default));
            }
        }
        let names: Vec<&str> = parameters.iter().map(|p| p.name.as_str()).collect();
        let parse = |(component, text): (&'static str, &str)| {
            Expression::parse_with(text, &names)
                .map_err(|e| TrajectoryError::Component(component, e))
        };
        let [x, y, z, alpha, beta] = text.components();
        let components = [parse(x)?, parse(y)?, parse(z)?, parse(alpha)?, parse(beta)?];
        let used: std::collections::HashSet<usize> = components
            .iter()
            .flat_map(Expression::parameters_used)
            .collect();
        if let Some(p) = (0..parameters.len()).find(|i| !used.contains(i)) {
            return Err(TrajectoryError::Unused(parameters[p].name.clone()));
        }
        let values = parameters.iter().map(|p| p.default).collect();
        let shape = std::sync::Arc::new(Shape {
            components,
            parameters,
        });
        Ok(Self::bound(name, shape, values, 1.0, 1.0))
    }

    fn bound(
        name: &str,
        shape: std::sync::Arc<Shape>,
        values: Vec<f64>,
        time_scale: f64,
        amplitude: f64,
    ) -> Self {
        let start = std::array::from_fn(|k| shape.components[k].jet_with(0.0, &values)[0]);
        Trajectory {
            name: name.to_string(),
            shape,
            values,
            time_scale,
            amplitude,
            start,
        }
    }

    /// The same expressions with these parameter values (declaration order), time scale
    /// and amplitude.
    pub fn bind(&self, values: Vec<f64>, time_scale: f64, amplitude: f64) -> Self {
        Self::bound(
            &self.name,
            self.shape.clone(),
            values,
            time_scale,
            amplitude,
        )
    }

    /// The declared parameters (defaults as declared).
    pub fn declared(&self) -> &[Declared] {
        &self.shape.parameters
    }

    /// The bound values of the declared parameters, in declaration order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// What tells two bindings apart: the name and the exact bits of every bound number.
    pub fn key(&self) -> String {
        let mut key = self.name.clone();
        for x in self
            .values
            .iter()
            .chain([&self.time_scale, &self.amplitude])
        {
            key.push_str(&format!(":{:016x}", x.to_bits()));
        }
        key
    }

    /// Jets of X, Y, Z, α, β at time t.
    pub fn jets(&self, t: f64) -> PoseJets {
        let (s, a) = (self.time_scale, self.amplitude);
        let tau = s * t;
        std::array::from_fn(|k| {
            let [v, d1, d2] = self.shape.components[k].jet_with(tau, &self.values);
            if a == 1.0 {
                // Exactly x(s·t): no round trip through the start pose.
                [v, s * d1, s * s * d2]
            } else {
                let x0 = self.start[k];
                [x0 + a * (v - x0), a * s * d1, a * s * s * d2]
            }
        })
    }

    /// The components, in pose order.
    pub fn components(&self) -> &[Expression; 5] {
        &self.shape.components
    }

    /// Evaluates the jets at every step time: `Ok` with a fingerprint of their exact bits
    /// (the model samples a trajectory only at step times, so equal fingerprints mean the
    /// same motion, however the expressions are spelled), or `Err` with the first time and
    /// component whose value or derivatives are not finite.
    pub fn fingerprint(
        &self,
        step_times: impl Iterator<Item = f64>,
    ) -> Result<String, (f64, &'static str)> {
        const NAMES: [&str; 5] = ["x", "y", "z", "alpha", "beta"];
        let mut hasher = blake3::Hasher::new();
        for t in step_times {
            for (jet, name) in self.jets(t).iter().zip(NAMES) {
                if jet.iter().any(|v| !v.is_finite()) {
                    return Err((t, name));
                }
                for v in jet {
                    // -0 and 0 are the same motion.
                    hasher.update(&(v + 0.0).to_bits().to_le_bytes());
                }
            }
        }
        Ok(hasher.finalize().to_hex()[..32].to_string())
    }
}

/// The jets of a trajectory at every step time `t_n = n·dt`, computed once and shared
/// read-only by every case that runs the same trajectory with the same steps.
#[derive(Debug)]
pub struct JetTable {
    pub dt: f64,
    pub jets: Vec<PoseJets>,
}

impl JetTable {
    pub fn new(trajectory: &Trajectory, dt: f64, steps: u64) -> Self {
        JetTable {
            dt,
            jets: (0..=steps)
                .map(|n| trajectory.jets(n as f64 * dt))
                .collect(),
        }
    }

    /// The jets at t if t is a step time of the table.
    pub fn at(&self, t: f64) -> Option<&PoseJets> {
        let n = (t / self.dt).round();
        (n >= 0.0 && n * self.dt == t)
            .then(|| self.jets.get(n as usize))
            .flatten()
    }
}

/// Jet tables by (trajectory binding, dt bits, steps), shared across the cases and
/// workers of a sweep.
#[derive(Debug, Default)]
pub struct KinematicsCache {
    tables:
        std::sync::Mutex<std::collections::HashMap<(String, u64, u64), std::sync::Arc<JetTable>>>,
}

impl KinematicsCache {
    pub fn get(&self, trajectory: &Trajectory, dt: f64, steps: u64) -> std::sync::Arc<JetTable> {
        let key = (trajectory.key(), dt.to_bits(), steps);
        let mut tables = self.tables.lock().unwrap_or_else(|e| e.into_inner());
        tables
            .entry(key)
            .or_insert_with(|| std::sync::Arc::new(JetTable::new(trajectory, dt, steps)))
            .clone()
    }

    pub fn len(&self) -> usize {
        self.tables.lock().map(|t| t.len()).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
