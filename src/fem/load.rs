//! The load Q(t) of the mechanism (MODEL.md §6): rigid inertia and gravity on the frozen
//! matrices, at the rigid accelerations of the pose at a step time. Each element's load
//! is `M_e w_e` with `w_e = g_e − δ̈_r,e` its nodes' accelerations in the limb frame; the
//! pistons' hidden lumped masses and the platform add theirs.

use super::element::{Vec12, group_mul_from};
use super::ends::{JointLoads, at_end, end_of};
use super::joint::to_global;
use super::limb::{FrozenElement, FrozenLimb, Part};
use super::model::{Frozen, MechanismModel};
use crate::mechanism::geometry::LIMBS;
use crate::mechanism::kinematics::{LimbMotion, Pose};
use crate::vec3::{self, V3, cross, mat_vec, sub};

impl MechanismModel {
    /// `out = Q`: rigid inertia and gravity (MODEL.md §6) with the frozen matrices and
    /// the rigid accelerations of `pose` (a step time within the unit).
    /// Returns each limb's own load at its end nodes (the second-order joint map's
    /// [`JointLoads`], zeros for limbs without it), taken from the same pass.
    pub fn load(&self, frozen: &Frozen, pose: &Pose, out: &mut [f64]) -> JointLoads {
        out.fill(0.0);
        let g = self.gravity;
        let mut loads = [[[0.0; 6]; 2]; LIMBS];
        for ((limb, motion), ends) in frozen.limbs.iter().zip(&pose.limbs).zip(&mut loads) {
            let (count, second_order) = (limb.elements.len(), limb.joints.is_some());
            let mut k = 0;
            limb.element_pass([], out, |e, []| {
                let f = group_mul_from::<0>(&e.mass, &element_accelerations(limb, e, motion, g));
                if let (true, Some(j)) = (second_order, end_of(k, count)) {
                    ends[j] = to_global(&limb.frame, &at_end(&f, j));
                }
                k += 1;
                f
            });
            for (d, value) in hidden_load(limb, motion, g) {
                out[d] += value;
            }
        }
        for (d, value) in self.platform_load(frozen, pose) {
            out[d] += value;
        }
        loads
    }

    /// Each limb's own load Q_i at its node 0 and node N, global (u, θ): what the
    /// second-order joint map needs of the load at `pose` (zeros when the limbs have no
    /// second-order map).
    pub fn joint_loads(&self, frozen: &Frozen, pose: &Pose) -> JointLoads {
        self.load(frozen, pose, &mut vec![0.0; self.n_dof()])
    }

    /// The platform's load at its six DOFs, as [`hidden_load`] gives the hidden masses':
    /// (DOF, value) with its translational share m (g − a) and the moment
    /// I_A α + ω × I_A ω that Q takes away from its rotations (added negated: x + (−m) is
    /// x − m bit for bit).
    pub(super) fn platform_load(&self, frozen: &Frozen, pose: &Pose) -> [(usize, f64); 6] {
        let (g, pm, i_a) = (self.gravity, &pose.platform, &frozen.platform_inertia);
        let force: V3 = std::array::from_fn(|k| self.platform_mass * (g[k] - pm.acceleration[k]));
        let moment = vec3::add(
            mat_vec(i_a, pm.angular_acceleration),
            cross(pm.angular_velocity, mat_vec(i_a, pm.angular_velocity)),
        );
        let p = self.layout.platform().start;
        std::array::from_fn(|k| match k {
            0..3 => (p + k, force[k]),
            _ => (p + k, -moment[k - 3]),
        })
    }
}

/// An element's rigid-inertia and gravity accelerations `w = g_e − δ̈_r,e` in the limb
/// frame (its load is `M_e w`, MODEL.md §6).
fn element_accelerations(
    limb: &FrozenLimb,
    e: &FrozenElement,
    motion: &LimbMotion,
    g: V3,
) -> Vec12 {
    let [x, y, z] = limb.frame;
    let local = |v: V3| [vec3::dot(x, v), vec3::dot(y, v), vec3::dot(z, v)];
    let alpha = local(vec3::scale(-1.0, motion.angular_acceleration));
    let mut w = [0.0; 12];
    for (node, &s) in e.node_positions.iter().enumerate() {
        let a = match e.part {
            Part::Cylinder => motion.cylinder_acceleration(s),
            Part::Piston => motion.piston_acceleration(s),
        };
        w[6 * node..6 * node + 3].copy_from_slice(&local(sub(g, a)));
        w[6 * node + 3..6 * node + 6].copy_from_slice(&alpha);
    }
    w
}

/// The hidden lumped mass's load at the piston's hidden DOFs: (DOF, m_h (g − a)).
pub(super) fn hidden_load(limb: &FrozenLimb, motion: &LimbMotion, g: V3) -> [(usize, f64); 3] {
    let a = motion.piston_acceleration(limb.hidden_position);
    std::array::from_fn(|k| (limb.hidden_dofs[k], limb.hidden_mass * (g[k] - a[k])))
}
