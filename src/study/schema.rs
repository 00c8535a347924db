//! The serde mirror of a study file: exactly what may be written, nothing validated yet
//! beyond types. `deny_unknown_fields` everywhere, so a misspelled key is an error.
//! Grid, case and sample tables are kept as TOML tables: their keys are parameter paths,
//! checked against the registry with "did you mean".

use std::collections::BTreeMap;

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStudy {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub model: RawModel,
    pub mechanism: Option<RawMechanism>,
    pub duffing: Option<RawDuffing>,
    pub simulation: Option<RawSimulation>,
    pub damping: Option<RawDamping>,
    #[serde(default)]
    pub materials: BTreeMap<String, RawMaterial>,
    #[serde(default)]
    pub trajectories: BTreeMap<String, RawTrajectory>,
    pub indicators: Option<RawIndicators>,
    pub output: Option<RawOutput>,
    #[serde(default)]
    pub grid: Vec<toml::Table>,
    #[serde(default)]
    pub case: Vec<toml::Table>,
    pub sample: Option<RawSample>,
    /// Plausibility warnings the study silences (`study::plausible`), by key.
    #[serde(default)]
    pub accept: Vec<String>,
}

#[derive(Debug, Default, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum RawModel {
    #[default]
    #[serde(rename = "4-ups-upu")]
    Mechanism,
    #[serde(rename = "duffing")]
    Duffing,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMechanism {
    pub trajectory: Option<String>,
    pub trajectory_time_scale: Option<f64>,
    pub trajectory_amplitude: Option<f64>,
    /// Values of trajectories' declared parameters, `trajectories.NAME.PARAMETER = x`.
    pub trajectories: Option<toml::Table>,
    pub material: Option<String>,
    pub youngs_modulus: Option<f64>,
    pub shear_modulus: Option<f64>,
    pub density: Option<f64>,
    pub yield_strength: Option<f64>,
    pub base_radius_upu: Option<f64>,
    pub base_radius_ups: Option<f64>,
    pub platform_radius: Option<f64>,
    pub base_angles_deg: Option<Vec<f64>>,
    pub platform_angles_deg: Option<Vec<f64>>,
    pub cylinder_length: Option<f64>,
    pub piston_length: Option<f64>,
    pub diameter: Option<f64>,
    pub piston_diameter: Option<f64>,
    pub cylinder_elements: Option<i64>,
    pub piston_elements: Option<i64>,
    pub platform_mass: Option<f64>,
    pub platform_inertia: Option<[[f64; 3]; 3]>,
    pub validity_limit: Option<f64>,
    pub rotation_limit: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDuffing {
    pub mass: Option<f64>,
    pub damping: Option<f64>,
    pub linear_stiffness: Option<f64>,
    pub cubic_stiffness: Option<f64>,
    pub forcing_amplitude: Option<f64>,
    pub forcing_frequency: Option<f64>,
    pub initial_displacement: Option<f64>,
    pub initial_velocity: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulation {
    pub duration: Option<f64>,
    pub dt: Option<f64>,
    pub time_unit: Option<f64>,
    pub newmark_gamma: Option<f64>,
    pub newmark_beta: Option<f64>,
    pub initial: Option<String>,
    pub nonlinear: Option<bool>,
    pub gravity: Option<Vec<f64>>,
    pub gravity_magnitude: Option<f64>,
    pub solver: Option<String>,
    pub stop_on_yield: Option<bool>,
    pub max_wall_time: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDamping {
    pub mode: Option<String>,
    pub ratio: Option<f64>,
    pub frequency_a_hz: Option<f64>,
    pub frequency_b_hz: Option<f64>,
    pub a_m: Option<f64>,
    pub a_k: Option<f64>,
    pub f_min_hz: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    pub youngs_modulus: f64,
    pub shear_modulus: f64,
    pub density: f64,
    /// Required, but read as optional so that its absence gets our own message.
    pub yield_strength: Option<f64>,
}

/// A pose component: an expression in `t`, or a plain number.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum RawExpression {
    Number(f64),
    Text(String),
}

impl RawExpression {
    pub fn text(&self) -> String {
        match self {
            RawExpression::Number(x) => format!("{x:?}"),
            RawExpression::Text(s) => s.clone(),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrajectory {
    /// Named parameters with their defaults, `{ radius = 0.05, frequency = 1.0 }`.
    pub parameters: Option<toml::Table>,
    /// Their units, `{ radius = "m", frequency = "Hz" }` (named in columns and messages).
    pub units: Option<BTreeMap<String, String>>,
    pub x: RawExpression,
    pub y: RawExpression,
    pub z: RawExpression,
    pub alpha: Option<RawExpression>,
    pub beta: Option<RawExpression>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawIndicators {
    pub lyapunov: Option<RawLyapunov>,
    pub sections: Option<Vec<RawSection>>,
    pub zero_one: Option<RawZeroOne>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLyapunov {
    pub enabled: Option<bool>,
    pub vectors: Option<i64>,
    pub renorm_steps: Option<i64>,
    pub transient: Option<f64>,
    pub twin: Option<bool>,
    pub d0: Option<f64>,
    pub series: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSection {
    pub kind: String,
    pub coordinate: Option<String>,
    pub level: Option<f64>,
    pub direction: Option<String>,
    pub period: Option<f64>,
    pub after: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawZeroOne {
    pub c_count: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    pub every: Option<i64>,
    pub series: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSample {
    pub n: i64,
    pub method: Option<String>,
    pub seed: Option<i64>,
    pub ranges: toml::Table,
}
