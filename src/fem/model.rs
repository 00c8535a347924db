//! The 4-UPS-UPU kineto-elastodynamic model of one case (MODEL.md §3–§6): the constant
//! data (geometry, DOF layout, sections, platform), the configuration frozen at a time
//! unit's start ([`Frozen`]), and the assembly of M, K_L, K_T, f_int and the rigid
//! inertia and gravity load Q onto the system DOFs.

use std::sync::Arc;

use super::dofs::DofLayout;
use super::element::{GROUPS, Section, Vec12, group_mul};
use super::limb::{self, Accumulate, FrozenLimb, LimbSections, Part};
use crate::mechanism::geometry::{Geometry, LIMBS};
use crate::mechanism::kinematics::{self, Pose};
use crate::mechanism::trajectory::{JetTable, Trajectory};
use crate::solve::system::Dynamic;
use crate::study::Case;
use crate::vec3::{self, M3, V3, cross, mat_vec, sub};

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
    /// g in {A}, m/s².
    pub gravity: V3,
    pub trajectory: Arc<Trajectory>,
    /// The trajectory's jets at every step time, when shared by a sweep.
    pub jets: Option<Arc<JetTable>>,
}

/// Why a case has no mechanism model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("case {0} is not a 4-ups-upu case")]
    NotMechanism(String),
}

impl MechanismModel {
    pub fn new(case: &Case) -> Result<Self, ModelError> {
        let (Some(material), Some(trajectory)) = (case.material, case.trajectory.clone()) else {
            return Err(ModelError::NotMechanism(case.label.clone()));
        };
        let m = &case.params.mechanism;
        let geometry = Geometry::new(m);
        let inertia = m.effective_platform_inertia();
        let layout = DofLayout::new(
            m.cylinder_elements as usize,
            m.piston_elements as usize,
            &geometry.kinds,
        );
        let g = &case.params.simulation.gravity;
        Ok(MechanismModel {
            sections: LimbSections {
                material,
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
            nonlinear: case.params.simulation.nonlinear,
            gravity: [g[0], g[1], g[2]],
            trajectory,
            jets: None,
        })
    }

    pub fn n_dof(&self) -> usize {
        self.layout.n_dof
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
        let limbs =
            std::array::from_fn(|i| limb::freeze(&self.layout, i, &pose.limbs[i], &self.sections));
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
        for (i, limb) in frozen.limbs.iter_mut().enumerate() {
            limb::refreeze(limb, &self.layout, i, &pose.limbs[i], &self.sections);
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
            for &d in &limb.hidden_dofs {
                sink.add(d, d, limb.hidden_mass);
            }
        }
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

    /// `sink += K_T(q)` (K_L when the case is linear).
    pub fn tangent<A: Accumulate + ?Sized>(&self, frozen: &Frozen, q: &[f64], sink: &mut A) {
        for limb in &frozen.limbs {
            limb.visit_locals(q, |e, d| {
                let (k, rank_one) = e.matrices.tangent_parts(d, self.nonlinear);
                let rank_one = rank_one.as_ref().map(|(s, b)| (*s, b));
                e.scatter_matrix(&limb.products, &k, rank_one, sink);
            });
        }
    }

    /// `out = f_int(q)`.
    pub fn internal_force(&self, frozen: &Frozen, q: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for limb in &frozen.limbs {
            limb.element_pass([q], out, |e, [d]| {
                e.matrices.internal_force(d, self.nonlinear).0
            });
        }
    }

    /// `out = K_T(q) x`, element by element, without assembling K_T.
    pub fn tangent_mul(&self, frozen: &Frozen, q: &[f64], x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for limb in &frozen.limbs {
            limb.element_pass([q, x], out, |e, [d, y]| {
                e.matrices.tangent_mul(d, y, self.nonlinear)
            });
        }
    }

    /// `out = f_int(q) + D q` with D = d_m M + d_k K_L, in one element pass (the Newton
    /// residual of MODEL.md §8 without an assembled product).
    pub fn restoring_force(&self, frozen: &Frozen, q: &[f64], d: Dynamic, out: &mut [f64]) {
        out.fill(0.0);
        for limb in &frozen.limbs {
            limb.element_pass([q], out, |e, [delta]| {
                let (mut f, _) = e.matrices.internal_force(delta, self.nonlinear);
                add_dynamic(e, d, delta, &mut f);
                f
            });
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

    /// `out = Q`: rigid inertia and gravity (MODEL.md §6) with the frozen matrices and
    /// the rigid accelerations of `pose` (a step time within the unit).
    pub fn load(&self, frozen: &Frozen, pose: &Pose, out: &mut [f64]) {
        out.fill(0.0);
        let g = self.gravity;
        for (limb, motion) in frozen.limbs.iter().zip(&pose.limbs) {
            let [x, y, z] = limb.frame;
            let local = |v: V3| [vec3::dot(x, v), vec3::dot(y, v), vec3::dot(z, v)];
            let alpha = local(vec3::scale(-1.0, motion.angular_acceleration));
            limb.element_pass([], out, |e, []| {
                let mut w = [0.0; 12];
                for (node, &s) in e.node_positions.iter().enumerate() {
                    let a = match e.part {
                        Part::Cylinder => motion.cylinder_acceleration(s),
                        Part::Piston => motion.piston_acceleration(s),
                    };
                    w[6 * node..6 * node + 3].copy_from_slice(&local(sub(g, a)));
                    w[6 * node + 3..6 * node + 6].copy_from_slice(&alpha);
                }
                group_mul(&e.mass, &GROUPS, &w)
            });
            let a = motion.piston_acceleration(limb.hidden_position);
            for (k, &d) in limb.hidden_dofs.iter().enumerate() {
                out[d] += limb.hidden_mass * (g[k] - a[k]);
            }
        }
        let p = self.layout.platform().start;
        let pm = &pose.platform;
        let i_a = &frozen.platform_inertia;
        let moment = vec3::add(
            mat_vec(i_a, pm.angular_acceleration),
            cross(pm.angular_velocity, mat_vec(i_a, pm.angular_velocity)),
        );
        for k in 0..3 {
            out[p + k] += self.platform_mass * (g[k] - pm.acceleration[k]);
            out[p + 3 + k] -= moment[k];
        }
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
}

/// `f += (d_m M_e + d_k K_L) y` for one element.
fn add_dynamic(e: &limb::FrozenElement, d: Dynamic, y: &Vec12, f: &mut Vec12) {
    let m = group_mul(&e.mass, &GROUPS, y);
    let k = group_mul(&e.matrices.k_l, &GROUPS, y);
    for i in 0..12 {
        f[i] += d.d_m * m[i] + d.d_k * k[i];
    }
}
