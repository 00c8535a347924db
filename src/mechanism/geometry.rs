//! The mechanism's fixed geometry (MODEL.md §1, §3): base and platform joint centres,
//! the base tangents that orient the limb frames, limb kinds and the limb stroke.

use super::params::MechanismParams;
use crate::vec3::V3;

/// Limb 1 is the UPU limb (its platform Hooke joint passes torsion); limbs 2–5 are UPS.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimbKind {
    Upu,
    Ups,
}

/// Number of limbs.
pub const LIMBS: usize = 5;

#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Base Hooke-joint centres B_i in {A}, m.
    pub base_joints: [V3; LIMBS],
    /// Platform joint centres p_i in the platform frame {B}, m.
    pub platform_joints: [V3; LIMBS],
    /// Base tangents t_i = (0, −sin φ_i, cos φ_i) that fix the limb frames' y axes.
    pub base_tangents: [V3; LIMBS],
    pub kinds: [LimbKind; LIMBS],
    /// l_c, m.
    pub cylinder_length: f64,
    /// l_p, m.
    pub piston_length: f64,
}

impl Geometry {
    pub fn new(p: &MechanismParams) -> Self {
        let deg = std::f64::consts::PI / 180.0;
        let base_joints = std::array::from_fn(|i| {
            let r = if i == 0 {
                p.base_radius_upu
            } else {
                p.base_radius_ups
            };
            let phi = p.base_angles_deg[i] * deg;
            [0.0, r * phi.cos(), r * phi.sin()]
        });
        let platform_joints = std::array::from_fn(|i| {
            let psi = p.platform_angles_deg[i] * deg;
            [
                0.0,
                p.platform_radius * psi.cos(),
                p.platform_radius * psi.sin(),
            ]
        });
        let base_tangents = std::array::from_fn(|i| {
            let phi = p.base_angles_deg[i] * deg;
            [0.0, -phi.sin(), phi.cos()]
        });
        Geometry {
            base_joints,
            platform_joints,
            base_tangents,
            kinds: std::array::from_fn(|i| if i == 0 { LimbKind::Upu } else { LimbKind::Ups }),
            cylinder_length: p.cylinder_length,
            piston_length: p.piston_length,
        }
    }

    /// The limb lengths the stroke allows: `max(l_p, l_c) ≤ l ≤ l_c + l_p`.
    pub fn stroke(&self) -> (f64, f64) {
        (
            self.piston_length.max(self.cylinder_length),
            self.cylinder_length + self.piston_length,
        )
    }
}
