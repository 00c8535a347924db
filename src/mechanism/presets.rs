//! Built-in materials and trajectories (MODEL.md §2, §3).

/// Limb material constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// E, Pa.
    pub youngs_modulus: f64,
    /// G, Pa.
    pub shear_modulus: f64,
    /// ρ, kg/m³.
    pub density: f64,
    /// σ_y, Pa: the stress of the limbs' yield check (docs/MODEL.md §4, "Stresses").
    pub yield_strength: f64,
}

/// `(name, material)`: steel from the paper §4.1, aluminium our choice (a typical
/// wrought alloy). Yield strengths are specified minimums: steel as S355 (EN 10025-2,
/// R_eH = 355 MPa for t ≤ 16 mm), aluminium as 6061-T6 (ASTM B221, 240 MPa) — the
/// values a designer checks against, not typical test values (≈ 10–15 % higher).
pub const MATERIALS: [(&str, Material); 2] = [
    (
        "steel",
        Material {
            youngs_modulus: 2.1e11,
            shear_modulus: 8.0e10,
            density: 7801.0,
            yield_strength: 355e6,
        },
    ),
    (
        "aluminium",
        Material {
            youngs_modulus: 7.0e10,
            shear_modulus: 2.6e10,
            density: 2700.0,
            yield_strength: 240e6,
        },
    ),
];

/// A trajectory as five expressions in `t`: X, Y, Z (m), α, β (rad); γ ≡ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryText {
    pub x: String,
    pub y: String,
    pub z: String,
    pub alpha: String,
    pub beta: String,
}

impl TrajectoryText {
    pub fn new(x: &str, y: &str, z: &str, alpha: &str, beta: &str) -> Self {
        let s = |e: &str| e.to_string();
        TrajectoryText {
            x: s(x),
            y: s(y),
            z: s(z),
            alpha: s(alpha),
            beta: s(beta),
        }
    }

    /// The five expressions with their names, in pose order.
    pub fn components(&self) -> [(&'static str, &str); 5] {
        [
            ("x", &self.x),
            ("y", &self.y),
            ("z", &self.z),
            ("alpha", &self.alpha),
            ("beta", &self.beta),
        ]
    }
}

/// The paper's trajectories, Eqs. (21)–(23), for 0 ≤ t ≤ 1 s.
pub fn paper_trajectories() -> [(&'static str, TrajectoryText); 3] {
    [
        (
            "eq21",
            TrajectoryText::new(
                "1.20",
                "-0.15*cos(2*t)",
                "0.15*sin(2*t)",
                "-pi/36 + pi*t/72",
                "-pi/36 + pi*t/72",
            ),
        ),
        (
            "eq22",
            TrajectoryText::new(
                "0.95 + 0.09*t",
                "-0.15*cos(pi*t)",
                "0.15*sin(pi*t)",
                "0",
                "0",
            ),
        ),
        (
            "eq23",
            TrajectoryText::new("1.25", "0.16*t", "0.16*t^2", "0", "0"),
        ),
    ]
}
