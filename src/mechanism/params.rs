//! The mechanism's parameters with the defaults of MODEL.md §1, §3, §5: geometry, limb
//! section and mesh, platform, validity limits. SI units.

use super::presets::Material;

/// Geometry, section, mesh and platform of the mechanism (MODEL.md §1, §3, §5).
#[derive(Debug, Clone, PartialEq)]
pub struct MechanismParams {
    /// Trajectory name (built-in `eq21`, `eq22`, `eq23` or a study's own).
    pub trajectory: String,
    /// Values of the trajectories' declared parameters by `trajectory.parameter`
    /// (absent: the declared default).
    pub trajectory_parameters: std::collections::BTreeMap<String, f64>,
    /// Time scale s of the trajectory: the motion run s times faster, x(s·t) (1).
    pub trajectory_time_scale: f64,
    /// Amplitude factor a of the trajectory: the deviation from the start pose scaled (1).
    pub trajectory_amplitude: f64,
    /// Limb material name (built-in `steel`, `aluminium` or a study's own).
    pub material: String,
    /// The material's constants overridden (`None`: the named material's): E, G (Pa),
    /// ρ (kg/m³), σ_y (Pa).
    pub material_override: MaterialOverride,
    /// Base Hooke-joint radius of the UPU limb 1, m (0.780).
    pub base_radius_upu: f64,
    /// Base Hooke-joint radius of the UPS limbs 2–5, m (0.720).
    pub base_radius_ups: f64,
    /// Platform joint radius, m (0.200).
    pub platform_radius: f64,
    /// Base joint angles φ_i, degrees ((i−1)·72).
    pub base_angles_deg: Vec<f64>,
    /// Platform joint angles ψ_i, degrees (0, 102, 154, 206, 258).
    pub platform_angles_deg: Vec<f64>,
    /// Cylinder (oscillating rod) length l_c, m (0.76).
    pub cylinder_length: f64,
    /// Piston (expansion link) length l_p, m (0.88).
    pub piston_length: f64,
    /// Limb (cylinder) section diameter d, m (0.020).
    pub diameter: f64,
    /// Piston section diameter, m; `None`: the same as `diameter`.
    pub piston_diameter: Option<f64>,
    /// Elements on the cylinder n_c (3).
    pub cylinder_elements: i64,
    /// Elements on the exposed piston n_p (3).
    pub piston_elements: i64,
    /// Platform mass m_0, kg (36.64).
    pub platform_mass: f64,
    /// Platform inertia I_B about its centre of mass in {B}, kg·m², row-major;
    /// `None`: the paper's I_B scaled by `platform_mass / 36.64`.
    pub platform_inertia: Option<[f64; 9]>,
    /// Validity limit of the largest platform-joint displacement, as a fraction of the
    /// shortest limb (0.01).
    pub validity_limit: f64,
    /// Validity limit of the platform rotation |θ_0|, rad (0.05).
    pub rotation_limit: f64,
}

/// Material constants set over the named material's (`None`: the material's own).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MaterialOverride {
    pub youngs_modulus: Option<f64>,
    pub shear_modulus: Option<f64>,
    pub density: Option<f64>,
    pub yield_strength: Option<f64>,
}

impl MaterialOverride {
    /// The named material with these constants set over it.
    pub fn apply(&self, m: Material) -> Material {
        Material {
            youngs_modulus: self.youngs_modulus.unwrap_or(m.youngs_modulus),
            shear_modulus: self.shear_modulus.unwrap_or(m.shear_modulus),
            density: self.density.unwrap_or(m.density),
            yield_strength: self.yield_strength.unwrap_or(m.yield_strength),
        }
    }
}

/// The paper's platform inertia (Eq. 16 / §4.1), kg·m², row-major.
pub const PAPER_PLATFORM_INERTIA: [f64; 9] = [
    0.948, 0.81e-8, 0.56e-2, 0.81e-8, 0.66424, 1.166e-7, 0.56e-2, 1.166e-7, 0.64,
];
/// The paper's platform mass, kg.
pub const PAPER_PLATFORM_MASS: f64 = 36.64;

impl Default for MechanismParams {
    fn default() -> Self {
        MechanismParams {
            trajectory: "eq21".into(),
            trajectory_parameters: Default::default(),
            trajectory_time_scale: 1.0,
            trajectory_amplitude: 1.0,
            material: "steel".into(),
            material_override: MaterialOverride::default(),
            base_radius_upu: 0.780,
            base_radius_ups: 0.720,
            platform_radius: 0.200,
            base_angles_deg: vec![0.0, 72.0, 144.0, 216.0, 288.0],
            platform_angles_deg: vec![0.0, 102.0, 154.0, 206.0, 258.0],
            cylinder_length: 0.76,
            piston_length: 0.88,
            diameter: 0.020,
            piston_diameter: None,
            cylinder_elements: 3,
            piston_elements: 3,
            platform_mass: PAPER_PLATFORM_MASS,
            platform_inertia: None,
            validity_limit: 0.01,
            rotation_limit: 0.05,
        }
    }
}

impl MechanismParams {
    /// The piston diameter in effect.
    pub fn effective_piston_diameter(&self) -> f64 {
        self.piston_diameter.unwrap_or(self.diameter)
    }

    /// The platform inertia in effect (explicit, or the paper's scaled by mass).
    pub fn effective_platform_inertia(&self) -> [f64; 9] {
        // The scale first, so the paper's mass gives the paper's inertia exactly.
        let scale = self.platform_mass / PAPER_PLATFORM_MASS;
        self.platform_inertia
            .unwrap_or_else(|| PAPER_PLATFORM_INERTIA.map(|x| x * scale))
    }
}
