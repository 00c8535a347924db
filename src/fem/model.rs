//! The 4-UPS-UPU kineto-elastodynamic model of one case (MODEL.md §3–§6): the constant
//! data (geometry, DOF layout, sections, platform), the configuration frozen at a time
//! unit's start ([`Frozen`]), and the assembly of M, K_L, K_T, f_int and the rigid
//! inertia and gravity load Q onto the system DOFs.

use std::sync::Arc;

use super::dofs::DofLayout;
use super::element::{Coupling, Section};
use super::limb::{self, Accumulate, FrozenLimb, LimbSections, Part};
use crate::mechanism::geometry::{Geometry, LIMBS};
use crate::mechanism::kinematics::{self, Pose};
use crate::mechanism::trajectory::{JetTable, Trajectory};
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
        let r = &pose.platform.rotation;
        let rotated = vec3::mat_mul(
            &vec3::mat_mul(r, &self.platform_inertia_body),
            &vec3::transpose(r),
        );
        // Exactly symmetric, as I_A is (the products round the two triangles apart).
        let inertia =
            std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (rotated[i][j] + rotated[j][i])));
        Frozen {
            time: pose.time,
            limbs,
            platform_inertia: inertia,
        }
    }

    /// `sink += M` (limb elements, hidden piston masses, platform).
    pub fn mass<A: Accumulate + ?Sized>(&self, frozen: &Frozen, sink: &mut A) {
        for limb in &frozen.limbs {
            for e in &limb.elements {
                e.map.scatter_matrix(&e.mass, Coupling::Groups, sink);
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
        for e in frozen.elements() {
            e.map
                .scatter_matrix(&e.matrices.k_l, Coupling::Groups, sink);
        }
    }

    /// `sink += K_T(q)` (K_L when the case is linear).
    pub fn tangent<A: Accumulate + ?Sized>(&self, frozen: &Frozen, q: &[f64], sink: &mut A) {
        for e in frozen.elements() {
            let k = e.matrices.tangent(&e.map.local(q), self.nonlinear);
            let coupling = if self.nonlinear {
                Coupling::Tangent
            } else {
                Coupling::Groups
            };
            e.map.scatter_matrix(&k, coupling, sink);
        }
    }

    /// `out = f_int(q)`.
    pub fn internal_force(&self, frozen: &Frozen, q: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for e in frozen.elements() {
            let (f, _) = e.matrices.internal_force(&e.map.local(q), self.nonlinear);
            e.map.scatter_force(&f, out);
        }
    }

    /// `out = K_T(q) x`, element by element, without assembling K_T.
    pub fn tangent_mul(&self, frozen: &Frozen, q: &[f64], x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for e in frozen.elements() {
            let y = e
                .matrices
                .tangent_mul(&e.map.local(q), &e.map.local(x), self.nonlinear);
            e.map.scatter_force(&y, out);
        }
    }

    /// Axial force N of every element, limb by limb, N (tension positive).
    pub fn axial_forces(&self, frozen: &Frozen, q: &[f64]) -> Vec<Vec<f64>> {
        frozen
            .limbs
            .iter()
            .map(|l| {
                l.elements
                    .iter()
                    .map(|e| e.matrices.axial_force(&e.map.local(q), self.nonlinear))
                    .collect()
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
            for e in &limb.elements {
                let mut w = [0.0; 12];
                for (node, &s) in e.node_positions.iter().enumerate() {
                    let a = match e.part {
                        Part::Cylinder => motion.cylinder_acceleration(s),
                        Part::Piston => motion.piston_acceleration(s),
                    };
                    w[6 * node..6 * node + 3].copy_from_slice(&local(sub(g, a)));
                    w[6 * node + 3..6 * node + 6].copy_from_slice(&alpha);
                }
                let f = super::element::group_mul(&e.mass, &super::element::GROUPS, &w);
                e.map.scatter_force(&f, out);
            }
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
