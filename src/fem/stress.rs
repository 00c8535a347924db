//! Stresses in a beam element from its own fields (docs/MODEL.md §4, "Stresses"):
//!
//! - normal: σ = |N|/A + E c |κ|, κ = (v'', w'') the curvature of the element's cubic
//!   Hermite field and c the outer radius (the resultant moment's fibre of a circular
//!   section: bending about any axis is bending about the resultant);
//! - torsional shear: τ = G c θ' = T c/J, θ' = (θx₂ − θx₁)/L;
//! - equivalent: von Mises √(σ² + 3τ²), at the outer fibre where σ and τ both peak (the
//!   transverse shear, zero there, is left out: of order d/L of the bending stress).
//!
//! The curvature of a cubic is linear in ξ = x/L, so |κ(ξ)| = √(κ_v² + κ_w²) is convex
//! and its largest value over the element is at an end: evaluating both ends is exact for
//! the element field (`the_largest_stress_of_the_field_is_at_an_end` samples it).

use super::element::{ElementMatrices, Vec12};

/// The stresses of one element at its more stressed end, Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementStress {
    /// |N|/A + E c |κ|.
    pub normal: f64,
    /// T c/J.
    pub shear: f64,
    /// √(σ² + 3τ²).
    pub equivalent: f64,
}

/// (κ_v, κ_w) at ξ ∈ [0, 1] of the local deformation δ (θz = v', θy = −w').
pub fn curvature(delta: &Vec12, length: f64, xi: f64) -> [f64; 2] {
    let l = length;
    // Second derivatives of the Hermite shape functions in ξ, divided by L².
    let n = [
        -6.0 + 12.0 * xi,
        (-4.0 + 6.0 * xi) * l,
        6.0 - 12.0 * xi,
        (-2.0 + 6.0 * xi) * l,
    ];
    let v = n[0] * delta[1] + n[1] * delta[5] + n[2] * delta[7] + n[3] * delta[11];
    let w = n[0] * delta[2] - n[1] * delta[4] + n[2] * delta[8] - n[3] * delta[10];
    [v / (l * l), w / (l * l)]
}

impl ElementMatrices {
    /// The element's stresses at the deformation δ: N as the element computes it (with
    /// the nonlinear strain when `nonlinear`), bending at both ends.
    pub fn stress(&self, delta: &Vec12, nonlinear: bool) -> ElementStress {
        self.stress_at(delta, self.axial_force(delta, nonlinear))
    }

    /// The same with the axial force N already computed (the recorder has it).
    pub fn stress_at(&self, delta: &Vec12, axial_force: f64) -> ElementStress {
        let e = &self.element;
        let c = e.section.outer_radius();
        let axial = axial_force.abs() / e.section.area;
        let bending = [0.0, 1.0]
            .map(|xi| {
                let [kv, kw] = curvature(delta, e.length, xi);
                kv.hypot(kw)
            })
            .into_iter()
            .fold(0.0, f64::max);
        let normal = axial + e.youngs_modulus * c * bending;
        let shear = e.shear_modulus * c * ((delta[9] - delta[3]) / e.length).abs();
        ElementStress {
            normal,
            shear,
            equivalent: (normal * normal + 3.0 * shear * shear).sqrt(),
        }
    }
}
