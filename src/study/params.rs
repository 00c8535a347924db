//! The resolved parameters of one case, with the defaults of MODEL.md. SI units.

/// Which built-in model a study simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// The 4-UPS-UPU parallel mechanism (MODEL.md §1–§8).
    Mechanism,
    /// The Duffing reference oscillator (MODEL.md §10).
    Duffing,
}

impl ModelKind {
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Mechanism => "4-ups-upu",
            ModelKind::Duffing => "duffing",
        }
    }
}

/// Geometry, section, mesh and platform of the mechanism (MODEL.md §1, §3, §5).
#[derive(Debug, Clone, PartialEq)]
pub struct MechanismParams {
    /// Trajectory name (built-in `eq21`, `eq22`, `eq23` or a study's own).
    pub trajectory: String,
    /// Limb material name (built-in `steel`, `aluminium` or a study's own).
    pub material: String,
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
            material: "steel".into(),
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

/// `m x'' + c x' + k1 x + k3 x³ = F cos(Ω t)` (MODEL.md §10).
#[derive(Debug, Clone, PartialEq)]
pub struct DuffingParams {
    /// m, kg (1).
    pub mass: f64,
    /// c, N·s/m (0.2).
    pub damping: f64,
    /// k1, N/m (−1).
    pub linear_stiffness: f64,
    /// k3, N/m³ (1).
    pub cubic_stiffness: f64,
    /// F, N (0.3).
    pub forcing_amplitude: f64,
    /// Ω, rad/s (1).
    pub forcing_frequency: f64,
    /// x(0), m (0).
    pub initial_displacement: f64,
    /// x'(0), m/s (0).
    pub initial_velocity: f64,
}

impl Default for DuffingParams {
    fn default() -> Self {
        DuffingParams {
            mass: 1.0,
            damping: 0.2,
            linear_stiffness: -1.0,
            cubic_stiffness: 1.0,
            forcing_amplitude: 0.3,
            forcing_frequency: 1.0,
            initial_displacement: 0.0,
            initial_velocity: 0.0,
        }
    }
}

/// How the integration starts (MODEL.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// q solves f_int(q) = Q(0), q̇ = 0 (the default).
    Static,
    /// q = q̇ = 0, a suddenly applied load (the paper's most likely reading).
    Rest,
}

/// Which linear solver factorises the effective stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    Sparse,
    Dense,
}

/// Time integration settings (MODEL.md §8).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationParams {
    /// Simulated time, s (1 for the mechanism).
    pub duration: f64,
    /// Newmark step, s (1e−4 for the mechanism).
    pub dt: f64,
    /// Length of a time unit with frozen matrices, s (1e−3; a whole multiple of dt).
    pub time_unit: f64,
    /// Newmark γ = λ1 (1/2).
    pub newmark_gamma: f64,
    /// Newmark β = λ2 (1/4).
    pub newmark_beta: f64,
    pub initial: Initial,
    /// Geometric nonlinearity of the limbs (MODEL.md §4).
    pub nonlinear: bool,
    /// Gravity in {A}, m/s² ((−9.81, 0, 0): x is the base normal).
    pub gravity: Vec<f64>,
    pub solver: Solver,
    /// End a mechanism case at its first limb yield (false): its motion beyond cannot
    /// happen in an elastic limb.
    pub stop_on_yield: bool,
}

impl SimulationParams {
    pub fn defaults_for(model: ModelKind) -> Self {
        let mechanism = SimulationParams {
            duration: 1.0,
            dt: 1e-4,
            time_unit: 1e-3,
            newmark_gamma: 0.5,
            newmark_beta: 0.25,
            initial: Initial::Static,
            nonlinear: true,
            gravity: vec![-9.81, 0.0, 0.0],
            solver: Solver::Sparse,
            stop_on_yield: false,
        };
        match model {
            ModelKind::Mechanism => mechanism,
            // Our choice: h = 2π/200 (MODEL.md §11), 100 forcing periods, from rest (the
            // double well has no unique static state), matrices refreshed every step.
            ModelKind::Duffing => SimulationParams {
                duration: 200.0 * std::f64::consts::PI,
                dt: 2.0 * std::f64::consts::PI / 200.0,
                time_unit: 2.0 * std::f64::consts::PI / 200.0,
                initial: Initial::Rest,
                gravity: vec![0.0, 0.0, 0.0],
                ..mechanism
            },
        }
    }

    /// Number of steps: t_n = n·dt for n = 0..=steps, the last step time ≤ duration.
    pub fn steps(&self) -> u64 {
        (self.duration / self.dt * (1.0 + 1e-12)).floor() as u64
    }

    /// Steps per time unit, `round(time_unit / dt)`, at least 1.
    pub fn steps_per_unit(&self) -> u64 {
        ((self.time_unit / self.dt).round() as u64).max(1)
    }
}

/// How damping is given (MODEL.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DampingMode {
    /// ζ at two fixed frequencies (the default: 0.02 at 5 Hz and 200 Hz).
    Rayleigh,
    /// a_M and a_K directly.
    Coefficients,
    /// ζ at the case's own two lowest natural frequencies above `f_min_hz`.
    Modal,
}

/// Rayleigh damping `C = a_M M + a_K K_L`.
#[derive(Debug, Clone, PartialEq)]
pub struct DampingParams {
    pub mode: DampingMode,
    /// ζ (0.02).
    pub ratio: f64,
    /// First fixed frequency, Hz (5).
    pub frequency_a_hz: f64,
    /// Second fixed frequency, Hz (200).
    pub frequency_b_hz: f64,
    /// a_M, 1/s (coefficients mode).
    pub a_m: f64,
    /// a_K, s (coefficients mode).
    pub a_k: f64,
    /// Lowest natural frequency counted in modal mode, Hz (1).
    pub f_min_hz: f64,
}

impl Default for DampingParams {
    fn default() -> Self {
        DampingParams {
            mode: DampingMode::Rayleigh,
            ratio: 0.02,
            frequency_a_hz: 5.0,
            frequency_b_hz: 200.0,
            a_m: 0.0,
            a_k: 0.0,
            f_min_hz: 1.0,
        }
    }
}

impl DampingParams {
    /// (a_M, a_K) for the fixed-frequency and coefficient modes; `None` in modal mode,
    /// whose coefficients depend on the case's natural frequencies.
    pub fn coefficients(&self) -> Option<(f64, f64)> {
        match self.mode {
            DampingMode::Coefficients => Some((self.a_m, self.a_k)),
            DampingMode::Rayleigh => {
                let (wa, wb) = (
                    2.0 * std::f64::consts::PI * self.frequency_a_hz,
                    2.0 * std::f64::consts::PI * self.frequency_b_hz,
                );
                Some((
                    2.0 * self.ratio * wa * wb / (wa + wb),
                    2.0 * self.ratio / (wa + wb),
                ))
            }
            DampingMode::Modal => None,
        }
    }
}

/// Everything that defines one case (the physics, the integration, the damping).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseParams {
    pub model: ModelKind,
    pub mechanism: MechanismParams,
    pub duffing: DuffingParams,
    pub simulation: SimulationParams,
    pub damping: DampingParams,
}

impl CaseParams {
    pub fn defaults_for(model: ModelKind) -> Self {
        CaseParams {
            model,
            mechanism: MechanismParams::default(),
            duffing: DuffingParams::default(),
            simulation: SimulationParams::defaults_for(model),
            damping: DampingParams::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_rayleigh_coefficients_follow_model_md_section_7() {
        // ζ = 0.02 at 5 and 200 Hz: a_M = 2ζ ωa ωb/(ωa+ωb), a_K = 2ζ/(ωa+ωb).
        let (a_m, a_k) = DampingParams::default().coefficients().unwrap();
        let (wa, wb) = (10.0 * std::f64::consts::PI, 400.0 * std::f64::consts::PI);
        assert!((a_m - 0.04 * wa * wb / (wa + wb)).abs() < 1e-15 * a_m);
        assert!((a_k - 0.04 / (wa + wb)).abs() < 1e-15 * a_k);
        assert!(
            (a_m - 1.2261).abs() < 1e-3,
            "a_M ≈ 1.2 1/s as MODEL.md §6 says: {a_m}"
        );
    }

    #[test]
    fn step_counts_do_not_lose_the_last_step_to_rounding() {
        let sim = SimulationParams::defaults_for(ModelKind::Mechanism);
        assert_eq!(sim.steps(), 10_000);
        assert_eq!(sim.steps_per_unit(), 10);
    }
}
