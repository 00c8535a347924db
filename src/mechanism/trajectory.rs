//! A platform trajectory: the pose X, Y, Z, α, β as exact jets in t (MODEL.md §2).

use super::expression::{Expression, ExpressionError};
use super::presets::TrajectoryText;

/// Pose coordinate jets at one time: `[value, first, second derivative]` of each of
/// X, Y, Z (m) and α, β (rad).
pub type PoseJets = [[f64; 3]; 5];

/// Five parsed expressions of a trajectory.
#[derive(Debug, Clone)]
pub struct Trajectory {
    pub name: String,
    components: [Expression; 5],
}

impl Trajectory {
    /// Parses the five components; the error names the component (x, y, z, alpha, beta).
    pub fn parse(
        name: &str,
        text: &TrajectoryText,
    ) -> Result<Self, (&'static str, ExpressionError)> {
        let parse = |(component, text): (&'static str, &str)| {
            Expression::parse(text).map_err(|e| (component, e))
        };
        let [x, y, z, alpha, beta] = text.components();
        Ok(Trajectory {
            name: name.to_string(),
            components: [parse(x)?, parse(y)?, parse(z)?, parse(alpha)?, parse(beta)?],
        })
    }

    /// Jets of X, Y, Z, α, β at time t.
    pub fn jets(&self, t: f64) -> PoseJets {
        self.components.each_ref().map(|c| c.jet(t))
    }

    /// The components, in pose order.
    pub fn components(&self) -> &[Expression; 5] {
        &self.components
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

/// Jet tables by (trajectory, dt bits, steps), shared across the cases and workers of a
/// sweep.
#[derive(Debug, Default)]
pub struct KinematicsCache {
    tables:
        std::sync::Mutex<std::collections::HashMap<(String, u64, u64), std::sync::Arc<JetTable>>>,
}

impl KinematicsCache {
    pub fn get(&self, trajectory: &Trajectory, dt: f64, steps: u64) -> std::sync::Arc<JetTable> {
        let key = (trajectory.name.clone(), dt.to_bits(), steps);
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
