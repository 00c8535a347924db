//! The load Q(t) of W mechanisms of one mesh at once (MODEL.md §6, [`super::load`]), each
//! value a lane: every lane's rigid accelerations from its own pose (the scalar code),
//! the elements' loads `M_e w_e` and their scatter as one lane pass per limb, and the
//! hidden masses' and the platform's shares added per lane where the scalar sum adds
//! them. Every addition happens in the scalar order, so lane l is bit for bit system l's
//! `load` (tests/lanes.rs), end-node loads included.

use super::element::GROUPS;
use super::element_lanes::group_mul;
use super::ends::{JointLoads, at_end, end_of};
use super::force_lanes::MechanismLanes;
use super::joint::to_global;
use super::load::{element_accelerations, hidden_load};
use super::pass_lanes::LimbLanes;
use super::system::MechanismSystem;
use crate::mechanism::geometry::LIMBS;
use crate::solve::lanes::Lanes;

type Vec12<const W: usize> = [Lanes<W>; 12];

impl<const W: usize> LimbLanes<W> {
    /// `out += Σ_e A_eᵀ M_e w_e` on every lane, `w[e]` element e's accelerations in the
    /// limb frame; returns the first and the last element's local loads (the end nodes'
    /// share of the second-order joint map). On x86-64 with AVX2 compiled for it (no
    /// FMA: the same bits).
    pub(super) fn add_load(&self, w: &[Vec12<W>], out: &mut [Lanes<W>]) -> [Vec12<W>; 2] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.add_load_avx2(w, out) };
        }
        self.add_load_any(w, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn add_load_avx2(&self, w: &[Vec12<W>], out: &mut [Lanes<W>]) -> [Vec12<W>; 2] {
        self.add_load_any(w, out)
    }

    // The scalar `element_pass` with the kernel `group_mul_from::<0>(M_e, w_e)`.
    #[inline(always)]
    fn add_load_any(&self, w: &[Vec12<W>], out: &mut [Lanes<W>]) -> [Vec12<W>; 2] {
        let count = self.elements.len();
        let mut ends = [[[0.0; W]; 12]; 2];
        let mut carry = [[0.0; W]; 6];
        for (e, element) in self.elements.iter().enumerate() {
            let f = group_mul(&element.mass, &GROUPS[..], &w[e]);
            if let Some(j) = end_of(e, count) {
                ends[j] = f;
            }
            let node_force: [Lanes<W>; 6] =
                std::array::from_fn(|i| std::array::from_fn(|l| carry[i][l] + f[i][l]));
            self.scatter(&self.nodes[e], &node_force, out);
            carry.copy_from_slice(&f[6..]);
        }
        self.scatter(&self.nodes[count], &carry, out);
        ends
    }
}

impl<const W: usize> MechanismLanes<W> {
    /// `out[l]` = system l's `load(t)` for every lane with `out[l]` given, each of those
    /// systems keeping its end-node loads as its `load` does.
    pub fn load(
        &mut self,
        mut systems: [&mut MechanismSystem; W],
        t: f64,
        mut out: [Option<&mut [f64]>; W],
    ) {
        let poses = systems.each_ref().map(|s| s.model.pose(t));
        let (limbs, lanes, accelerations) = self.load_parts();
        lanes.fill([0.0; W]);
        let mut loads: [JointLoads; W] = [[[[0.0; 6]; 2]; LIMBS]; W];
        for (i, limb) in limbs.iter().enumerate() {
            accelerations.resize(limb.elements.len(), [[0.0; W]; 12]);
            for (l, system) in systems.iter().enumerate() {
                let (frozen, motion) = (&system.frozen.limbs[i], &poses[l].limbs[i]);
                for (e, w) in frozen.elements.iter().zip(accelerations.iter_mut()) {
                    let a = element_accelerations(frozen, e, motion, system.model.gravity);
                    for (w, a) in w.iter_mut().zip(a) {
                        w[l] = a;
                    }
                }
            }
            let ends = limb.add_load(accelerations, lanes);
            for (l, system) in systems.iter().enumerate() {
                let (frozen, motion) = (&system.frozen.limbs[i], &poses[l].limbs[i]);
                if frozen.joints.is_some() {
                    for (j, end) in ends.iter().enumerate() {
                        let f: [f64; 12] = std::array::from_fn(|r| end[r][l]);
                        loads[l][i][j] = to_global(&frozen.frame, &at_end(&f, j));
                    }
                }
                for (d, value) in hidden_load(frozen, motion, system.model.gravity) {
                    lanes[d][l] += value;
                }
            }
        }
        let p = systems[0].model.layout.platform().start;
        for (l, system) in systems.iter().enumerate() {
            let (force, moment) = system.model.platform_load(&system.frozen, &poses[l]);
            for k in 0..3 {
                lanes[p + k][l] += force[k];
                lanes[p + 3 + k][l] -= moment[k];
            }
        }
        for (l, (system, out)) in systems.iter_mut().zip(out.iter_mut()).enumerate() {
            if let Some(out) = out {
                for (o, v) in out.iter_mut().zip(lanes.iter()) {
                    *o = v[l];
                }
                system.keep_joint_loads(loads[l]);
            }
        }
    }
}
