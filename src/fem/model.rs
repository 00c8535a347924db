//! The 4-UPS-UPU kineto-elastodynamic model of one case (MODEL.md §3–§6): the constant
//! data (geometry, DOF layout, sections, platform), the configuration frozen at a time
//! unit's start ([`Frozen`]), and the assembly of M, K_L, K_T and f_int onto the system
//! DOFs (the load Q: [`super::load`]).
//!
//! Nonlinear cases use the second-order joint map `d_i = R_i q + e_i(q)` (MODEL.md §5):
//! the interior elements run through the linear passes, the two end elements of each
//! limb through [`super::ends`]. The load Q is assembled with R_i (the rigid
//! configuration's load); its part that moves with q, `Σ (H_i q)ᵀ Q_i`, is taken to the
//! other side with f_int, so `internal_force` returns `f_int(q) − (Q(q) − Q)` and the
//! end-node loads it needs come from [`MechanismModel::joint_loads`].

use std::sync::Arc;

use super::dofs::DofLayout;
use super::element::Section;
use super::ends::{JointLoads, end_of};
use super::limb::{self, Accumulate, FrozenLimb, LimbSections};
use super::states::{AxialState, ForceStates};
use crate::mechanism::geometry::{Geometry, LIMBS};
use crate::mechanism::kinematics::{self, Pose};
use crate::mechanism::params::MechanismParams;
use crate::mechanism::presets::Material;
use crate::mechanism::trajectory::{JetTable, Trajectory};
use crate::solve::system::Dynamic;
use crate::vec3::{self, M3, V3};

/// The model of one mechanism case: everything that does not change in time.
#[derive(Debug, Clone)]
pub struct MechanismModel {
    pub geometry: Geometry,
    pub layout: DofLayout,
    pub sections: LimbSections,
    /// m_0, kg.
    pub platform_mass: f64,
    /// I_B about the centre of mass in {B}, kg·m².
    pub platform_inertia_body: M3,
    pub nonlinear: bool,
    /// The joint map of a nonlinear case: second order (MODEL.md §5) unless a test
    /// switches it back to the first-order map `d_i = R_i q`.
    pub joint_map: JointMap,
    /// g in {A}, m/s².
    pub gravity: V3,
    pub trajectory: Arc<Trajectory>,
    /// The trajectory's jets at every step time, when shared by a sweep.
    pub jets: Option<Arc<JetTable>>,
}

/// The joint map of the nonlinear model (MODEL.md §5). Linear cases always use R_i.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JointMap {
    /// `d_i = R_i q`, the model before the 2026-12-17 revision (a test switch: with
    /// e_i = 0 the model is that one bit for bit).
    FirstOrder,
    /// `d_i = R_i q + ½ H_i[q, q]`.
    #[default]
    SecondOrder,
}

/// What a mechanism model is built from: the mechanism's parameters, its limb material
/// and trajectory, and the two settings of the integration that the model itself uses.
#[derive(Debug, Clone)]
pub struct MechanismInputs<'a> {
    pub mechanism: &'a MechanismParams,
    pub material: Material,
    pub trajectory: Arc<Trajectory>,
    /// g in {A}, m/s².
    pub gravity: V3,
    /// Geometric nonlinearity of the limbs (MODEL.md §4).
    pub nonlinear: bool,
}

impl MechanismModel {
    pub fn new(inputs: &MechanismInputs) -> Self {
        let m = inputs.mechanism;
        let geometry = Geometry::new(m);
        let inertia = m.effective_platform_inertia();
        let layout = DofLayout::new(
            m.cylinder_elements as usize,
            m.piston_elements as usize,
            &geometry.kinds,
        );
        MechanismModel {
            sections: LimbSections {
                material: inputs.material,
                cylinder: Section::solid_circle(m.diameter),
                piston: Section::solid_circle(m.effective_piston_diameter()),
                cylinder_length: m.cylinder_length,
                piston_length: m.piston_length,
            },
            geometry,
            layout,
            platform_mass: m.platform_mass,
            platform_inertia_body: [
                [inertia[0], inertia[1], inertia[2]],
                [inertia[3], inertia[4], inertia[5]],
                [inertia[6], inertia[7], inertia[8]],
            ],
            nonlinear: inputs.nonlinear,
            joint_map: JointMap::default(),
            gravity: inputs.gravity,
            trajectory: inputs.trajectory.clone(),
            jets: None,
        }
    }

    pub fn n_dof(&self) -> usize {
        self.layout.n_dof
    }

    /// Whether the limbs carry the second-order joint map.
    pub fn second_order(&self) -> bool {
        self.nonlinear && self.joint_map == JointMap::SecondOrder
    }

    /// The rigid motion at time t.
    pub fn pose(&self, t: f64) -> Pose {
        match self.jets.as_ref().and_then(|table| table.at(t)) {
            Some(jets) => kinematics::pose(&self.geometry, t, jets),
            None => kinematics::pose(&self.geometry, t, &self.trajectory.jets(t)),
        }
    }

    /// The configuration frozen at `pose` (a time unit's start).
    pub fn freeze(&self, pose: &Pose) -> Frozen {
        let second_order = self.second_order();
        let limbs = std::array::from_fn(|i| {
            limb::freeze(
                &self.layout,
                i,
                &pose.limbs[i],
                &self.sections,
                second_order,
            )
        });
        Frozen {
            time: pose.time,
            limbs,
            platform_inertia: self.platform_inertia(pose),
        }
    }

    /// I_A = R I_B Rᵀ at `pose`.
    fn platform_inertia(&self, pose: &Pose) -> M3 {
        let r = &pose.platform.rotation;
        let rotated = vec3::mat_mul(
            &vec3::mat_mul(r, &self.platform_inertia_body),
            &vec3::transpose(r),
        );
        // Exactly symmetric, as I_A is (the products round the two triangles apart).
        std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (rotated[i][j] + rotated[j][i])))
    }

    /// Re-freezes `frozen` at `pose` in place (the same result as [`Self::freeze`]).
    pub fn refreeze(&self, frozen: &mut Frozen, pose: &Pose) {
        let second_order = self.second_order();
        for (i, limb) in frozen.limbs.iter_mut().enumerate() {
            limb::refreeze(
                limb,
                &self.layout,
                i,
                &pose.limbs[i],
                &self.sections,
                second_order,
                false,
            );
        }
        frozen.time = pose.time;
        frozen.platform_inertia = self.platform_inertia(pose);
    }

    /// `sink += M` (limb elements, hidden piston masses, platform).
    pub fn mass<A: Accumulate + ?Sized>(&self, frozen: &Frozen, sink: &mut A) {
        for limb in &frozen.limbs {
            for e in &limb.elements {
                e.scatter_matrix(&limb.products, &e.mass, None, sink);
            }
            limb.add_hidden_mass(sink);
        }
        self.add_platform_mass(frozen, sink);
    }

    /// `sink += ` the platform's m_0 and I (the last term of `mass`).
    pub fn add_platform_mass<A: Accumulate + ?Sized>(&self, frozen: &Frozen, sink: &mut A) {
        let p = self.layout.platform().start;
        for k in 0..3 {
            sink.add(p + k, p + k, self.platform_mass);
            for j in 0..3 {
                sink.add(p + 3 + k, p + 3 + j, frozen.platform_inertia[k][j]);
            }
        }
    }

    /// `sink += K_L`.
    pub fn linear_stiffness<A: Accumulate + ?Sized>(&self, frozen: &Frozen, sink: &mut A) {
        for limb in &frozen.limbs {
            for e in &limb.elements {
                e.scatter_matrix(&limb.products, &e.matrices.k_l, None, sink);
            }
        }
    }

    /// `sink += K_T(q)` (K_L when the case is linear): Σ J_iᵀ K_T,i J_i + Σ H_i : f_net,i,
    /// the joint terms with the end-node loads `loads` (MODEL.md §5).
    pub fn tangent<A: Accumulate + ?Sized>(
        &self,
        frozen: &Frozen,
        q: &[f64],
        loads: &JointLoads,
        sink: &mut A,
    ) {
        for (i, limb) in frozen.limbs.iter().enumerate() {
            let (count, second_order) = (limb.elements.len(), limb.joints.is_some());
            let mut k = 0;
            limb.visit_locals(q, |e, d| {
                k += 1;
                if second_order && end_of(k - 1, count).is_some() {
                    return; // below
                }
                let (kt, rank_one) = e.matrices.tangent_parts(d, self.nonlinear);
                let rank_one = rank_one.as_ref().map(|(s, b)| (*s, b));
                e.scatter_matrix(&limb.products, &kt, rank_one, sink);
            });
            if let Some(joints) = &limb.joints {
                limb.add_end_tangent(joints, q, &loads[i], sink);
            }
        }
    }

    /// `out = f_int(q) − (Q(q) − Q)`: the internal force Σ J_iᵀ f_int,i(d_i(q)) less the
    /// share of the load that moves with q, Σ (H_i q)ᵀ Q_i (zero in the first-order and
    /// linear models), with the end-node loads `loads`.
    pub fn internal_force(&self, frozen: &Frozen, q: &[f64], loads: &JointLoads, out: &mut [f64]) {
        out.fill(0.0);
        for (i, limb) in frozen.limbs.iter().enumerate() {
            match &limb.joints {
                Some(joints) => limb.add_force(joints, q, &loads[i], None, out, None),
                None => limb.element_pass([q], out, |e, [d]| {
                    e.matrices.internal_force(d, self.nonlinear).0
                }),
            }
        }
    }

    /// `out = K_T(q) x`, element by element, without assembling K_T.
    pub fn tangent_mul(
        &self,
        frozen: &Frozen,
        q: &[f64],
        loads: &JointLoads,
        x: &[f64],
        out: &mut [f64],
    ) {
        out.fill(0.0);
        for (i, limb) in frozen.limbs.iter().enumerate() {
            match &limb.joints {
                Some(joints) => limb.add_tangent_mul(joints, q, &loads[i], x, out),
                None => limb.element_pass([q, x], out, |e, [d, y]| {
                    e.matrices.tangent_mul(d, y, self.nonlinear)
                }),
            }
        }
    }

    /// `out = f_int(q) − (Q(q) − Q) + D q` with D = d_m M + d_k K_L, in one element pass
    /// (the Newton residual of MODEL.md §8 without an assembled product). D acts on the
    /// linear map's δ = A_e q (damping is linear, MODEL.md §7). With `states` (begun at
    /// q), every element's N and b and each limb's ends recorded there on the way.
    pub fn restoring_force(
        &self,
        frozen: &Frozen,
        q: &[f64],
        loads: &JointLoads,
        d: Dynamic,
        out: &mut [f64],
        states: Option<&mut ForceStates>,
    ) {
        out.fill(0.0);
        // Only a nonlinear state has an N and b to record (ΔK = 0 when linear).
        let mut states = states.filter(|_| self.nonlinear);
        for (i, limb) in frozen.limbs.iter().enumerate() {
            let states = states.as_deref_mut();
            match &limb.joints {
                Some(joints) => limb.add_force(joints, q, &loads[i], Some(d), out, states),
                None => {
                    let mut axial = states.map(|s| {
                        s.ends.push(None);
                        &mut s.axial
                    });
                    limb.element_pass([q], out, |e, [delta]| {
                        if !self.nonlinear {
                            let mut f = e.matrices.internal_force(delta, false).0;
                            e.add_dynamic(d, delta, &mut f);
                            return f;
                        }
                        let (n, gd) = e.matrices.axial_force_and_g_delta(delta);
                        if let Some(axial) = axial.as_deref_mut() {
                            axial.push(AxialState::of(n, &gd));
                        }
                        e.restoring_force(d, delta, n, &gd)
                    })
                }
            }
        }
        self.lumped_mass_mul(frozen, d.d_m, q, out);
    }

    /// `out += scale · M_lumped x`: the hidden piston masses and the platform's mass and
    /// inertia, the part of M outside the elements.
    pub(super) fn lumped_mass_mul(&self, frozen: &Frozen, scale: f64, x: &[f64], out: &mut [f64]) {
        for limb in &frozen.limbs {
            for &h in &limb.hidden_dofs {
                out[h] += scale * limb.hidden_mass * x[h];
            }
        }
        let p = self.layout.platform().start;
        for k in 0..3 {
            out[p + k] += scale * self.platform_mass * x[p + k];
            let i = &frozen.platform_inertia[k];
            out[p + 3 + k] += scale * (i[0] * x[p + 3] + i[1] * x[p + 4] + i[2] * x[p + 5]);
        }
    }

    /// Axial force N of every element, limb by limb, N (tension positive).
    pub fn axial_forces(&self, frozen: &Frozen, q: &[f64]) -> Vec<Vec<f64>> {
        frozen
            .limbs
            .iter()
            .map(|l| {
                let mut forces = Vec::with_capacity(l.elements.len());
                l.visit_locals(q, |e, d| {
                    forces.push(e.matrices.axial_force(d, self.nonlinear))
                });
                forces
            })
            .collect()
    }
}

/// The configuration of one time unit: frozen limbs and the platform inertia I_A = R I_B Rᵀ.
#[derive(Debug, Clone)]
pub struct Frozen {
    pub time: f64,
    pub limbs: [FrozenLimb; LIMBS],
    pub platform_inertia: M3,
}

impl Frozen {
    pub fn elements(&self) -> impl Iterator<Item = &limb::FrozenElement> {
        self.limbs.iter().flat_map(|l| l.elements.iter())
    }

    /// Every element's D_e and K_b + D_e for `d` ([`limb::FrozenElement::presum`]).
    pub fn presum(&mut self, d: Dynamic) {
        for e in self.limbs.iter_mut().flat_map(|l| l.elements.iter_mut()) {
            e.presum(d);
        }
    }
}
