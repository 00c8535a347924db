//! The load Q(t) of W mechanisms of one mesh at once (MODEL.md §6;
//! [`super::model::MechanismModel::load`] on lanes): each lane's pose is its own; the
//! element accelerations from it, the products M_e w_e and their scatter into Q run on W
//! lanes, each lane in the scalar order of operations; each lane's hidden masses, platform
//! and end-node loads follow per lane in the scalar order. So lane l's Q and
//! [`JointLoads`] are bit for bit case l's own (the lockstep integrator's per-step load,
//! docs/LOCKSTEP.md).

use super::element::GROUPS;
use super::element_lanes::{ElementLanes, group_mul};
use super::ends::{JointLoads, end_of, node_rows};
use super::force_lanes::MechanismLanes;
use super::joint::to_global;
use super::load::hidden_load;
use super::pass_lanes::LimbLanes;
use super::system::MechanismSystem;
use crate::mechanism::geometry::LIMBS;
use crate::mechanism::kinematics::Pose;
use crate::solve::lanes::{Lanes, array_of};
use crate::vec3;

type Vec12<const W: usize> = [Lanes<W>; 12];

impl<const W: usize> LimbLanes<W> {
    /// `out += Σ_e A_eᵀ M_e w_e` on every lane (the scalar load's element pass, `w[e]` the
    /// element's accelerations); returns the end elements' local loads at their end nodes.
    /// On x86-64 with AVX2 the loops are compiled for it (no FMA: the scalar code's bits).
    pub(super) fn add_element_loads(
        &self,
        w: &[Vec12<W>],
        out: &mut [Lanes<W>],
    ) -> [[Lanes<W>; 6]; 2] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.add_element_loads_avx2(w, out) };
        }
        self.add_element_loads_any(w, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn add_element_loads_avx2(&self, w: &[Vec12<W>], out: &mut [Lanes<W>]) -> [[Lanes<W>; 6]; 2] {
        self.add_element_loads_any(w, out)
    }

    #[inline(always)]
    fn add_element_loads_any(&self, w: &[Vec12<W>], out: &mut [Lanes<W>]) -> [[Lanes<W>; 6]; 2] {
        let count = self.elements.len();
        let mut ends = [[[0.0; W]; 6]; 2];
        let mut carry = [[0.0; W]; 6];
        for (e, element) in self.elements.iter().enumerate() {
            let f = group_mul(&element.mass, &GROUPS, &w[e]);
            if let Some(j) = end_of(e, count) {
                ends[j] = array_of(|i| f[node_rows(j).start + i]);
            }
            let node_force: [Lanes<W>; 6] = array_of(|i| array_of(|l| carry[i][l] + f[i][l]));
            self.scatter(&self.nodes[e], &node_force, out);
            carry.copy_from_slice(&f[6..]);
        }
        self.scatter(&self.nodes[count], &carry, out);
        ends
    }
}

/// One limb's rigid motion on lanes, as the scalar `element_accelerations` reads it.
struct MotionLanes<const W: usize> {
    /// g, ë and l̈ e + 2 l̇ ė (the piston's share beyond s ë), global.
    gravity: [Lanes<W>; 3],
    axis_acceleration: [Lanes<W>; 3],
    piston: [Lanes<W>; 3],
    /// −ω̇ in the limb frame.
    alpha: [Lanes<W>; 3],
}

impl<const W: usize> MotionLanes<W> {
    fn of(i: usize, systems: [&MechanismSystem; W], poses: [&Pose; W]) -> Self {
        let mut m = MotionLanes {
            gravity: [[0.0; W]; 3],
            axis_acceleration: [[0.0; W]; 3],
            piston: [[0.0; W]; 3],
            alpha: [[0.0; W]; 3],
        };
        for l in 0..W {
            let (motion, limb) = (&poses[l].limbs[i], &systems[l].frozen.limbs[i]);
            let piston = vec3::add(
                vec3::scale(motion.length_acceleration, motion.axis),
                vec3::scale(2.0 * motion.length_rate, motion.axis_rate),
            );
            let minus = vec3::scale(-1.0, motion.angular_acceleration);
            for k in 0..3 {
                m.gravity[k][l] = systems[l].model.gravity[k];
                m.axis_acceleration[k][l] = motion.axis_acceleration[k];
                m.piston[k][l] = piston[k];
                m.alpha[k][l] = vec3::dot(limb.frame[k], minus);
            }
        }
        m
    }

    /// `w = g_e − δ̈_r,e` of the element `e` on every lane, in the limb frame `frame`:
    /// the scalar `element_accelerations`, each lane in its order of operations
    /// (a = s ë, plus l̈ e + 2 l̇ ė on the piston; then g − a in the frame).
    #[inline(always)]
    fn element_accelerations(&self, frame: &[[Lanes<W>; 3]; 3], e: &ElementLanes<W>) -> Vec12<W> {
        let mut w = [[0.0; W]; 12];
        for node in 0..2 {
            let mut v = [[0.0; W]; 3];
            for l in 0..W {
                let (s, piston) = (e.node_positions[node][l], e.piston[l]);
                for k in 0..3 {
                    let a = s * self.axis_acceleration[k][l];
                    let a = if piston { a + self.piston[k][l] } else { a };
                    v[k][l] = self.gravity[k][l] - a;
                }
            }
            for r in 0..3 {
                for l in 0..W {
                    w[6 * node + r][l] = frame[r][0][l] * v[0][l]
                        + frame[r][1][l] * v[1][l]
                        + frame[r][2][l] * v[2][l];
                }
                w[6 * node + 3 + r] = self.alpha[r];
            }
        }
        w
    }
}

impl<const W: usize> MechanismLanes<W> {
    /// Lane l of `q_load` = lane l's Q at `poses[l]` for every lane, and each lane's
    /// end-node loads (what `MechanismModel::load` gives case l alone, bit for bit).
    pub fn load(&mut self, systems: [&MechanismSystem; W], poses: [&Pose; W]) -> [JointLoads; W] {
        let out = &mut self.q_load;
        out.fill([0.0; W]);
        let mut loads = [[[[0.0; 6]; 2]; LIMBS]; W];
        for i in 0..LIMBS {
            let count = self.limbs[i].elements.len();
            self.accelerations.resize(count, [[0.0; W]; 12]);
            let motion = MotionLanes::of(i, systems, poses);
            let limb = &self.limbs[i];
            for (w, e) in self.accelerations.iter_mut().zip(&limb.elements) {
                *w = motion.element_accelerations(&limb.frame, e);
            }
            let ends = self.limbs[i].add_element_loads(&self.accelerations, out);
            for (l, system) in systems.iter().enumerate() {
                let limb = &system.frozen.limbs[i];
                if limb.joints.is_some() {
                    for j in 0..2 {
                        let local: [f64; 6] = array_of(|r| ends[j][r][l]);
                        loads[l][i][j] = to_global(&limb.frame, &local);
                    }
                }
                for (d, value) in hidden_load(limb, &poses[l].limbs[i], system.model.gravity) {
                    out[d][l] += value;
                }
            }
        }
        for (l, system) in systems.iter().enumerate() {
            for (d, value) in system.model.platform_load(&system.frozen, poses[l]) {
                out[d][l] += value;
            }
        }
        loads
    }
}
