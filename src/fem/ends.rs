//! A limb's two end elements under the second-order joint map (MODEL.md §5): element 0
//! (node 0, the base Hooke joint) and the last element (node N, the platform joint), the
//! only ones whose map `d = R q + e(q)` is not linear. They run through the same node
//! passes as the interior elements, with three additions at the end node:
//! - the state's deformation gets Λ e(q), a direction x gets Λ (H q) x (J = R + H q);
//! - the force there goes back through (H q)ᵀ as well as Rᵀ;
//! - the joint geometric stiffness `H : f_net`, with f_net = f_int,e − Q_node the end
//!   node's internal force less the limb's own load there ([`JointLoads`]).

use std::ops::Range;

use super::element::{Coupling, Mat12, Vec12};
use super::element_map::ElementMap;
use super::joint::{JointQuadratic, MAX_JOINT_VARS, to_global, to_local};
use super::limb::{Accumulate, FrozenLimb};
use super::states::{AxialState, ForceStates};
pub use super::states::{EndState, JointLoads};
use crate::solve::system::Dynamic;

/// The joint stiffness `H : f` of one end over its variables.
pub type JointStiffness = [[f64; MAX_JOINT_VARS]; MAX_JOINT_VARS];

/// Which end element k of `count` is: 0 (element 0, its first node), 1 (the last
/// element, its second node) or neither.
pub fn end_of(k: usize, count: usize) -> Option<usize> {
    if k == 0 {
        Some(0)
    } else if k + 1 == count {
        Some(1)
    } else {
        None
    }
}

/// The rows of an end element's 12 local DOFs that belong to its end node.
pub fn node_rows(end: usize) -> Range<usize> {
    if end == 0 { 0..6 } else { 6..12 }
}

/// `v[rows of end] += add`.
pub fn add_at_end(v: &mut Vec12, end: usize, add: &[f64; 6]) {
    for (i, r) in node_rows(end).enumerate() {
        v[r] += add[i];
    }
}

/// `v[rows of end]`.
pub fn at_end(v: &Vec12, end: usize) -> [f64; 6] {
    std::array::from_fn(|i| v[node_rows(end).start + i])
}

impl FrozenLimb {
    /// The ends at state q.
    pub fn end_state(&self, joints: &[JointQuadratic; 2], q: &[f64]) -> EndState {
        debug_assert!(self.elements.len() >= 2, "a limb has at least two elements");
        let at = [joints[0].at(q), joints[1].at(q)];
        let offset = at.map(|a| to_local(&self.frame, &a.offset));
        EndState { at, offset }
    }

    /// f_net at an end node (global) from the end element's local force there.
    fn net_force(&self, local: &[f64; 6], load: &[f64; 6]) -> [f64; 6] {
        let f = to_global(&self.frame, local);
        std::array::from_fn(|i| f[i] - load[i])
    }

    /// The joint stiffness of both ends from the end elements' local forces there.
    pub fn joint_stiffness(
        &self,
        joints: &[JointQuadratic; 2],
        end_forces: &[[f64; 6]; 2],
        loads: &[[f64; 6]; 2],
    ) -> [JointStiffness; 2] {
        std::array::from_fn(|j| joints[j].contract(&self.net_force(&end_forces[j], &loads[j])))
    }

    /// `out += Σ_e J_eᵀ f_int,e(δ_e(q)) − Σ (H q)ᵀ Q_node` over the limb's elements, and
    /// `D A_e q` per element when `dynamic` is given (damping acts on the linear map);
    /// with `states`, the elements' N and b and the ends recorded there on the way.
    pub fn add_force(
        &self,
        joints: &[JointQuadratic; 2],
        q: &[f64],
        loads: &[[f64; 6]; 2],
        dynamic: Option<Dynamic>,
        out: &mut [f64],
        mut states: Option<&mut ForceStates>,
    ) {
        let state = self.end_state(joints, q);
        let count = self.elements.len();
        let mut end_forces = [[0.0; 6]; 2];
        let mut k = 0;
        self.element_pass([q], out, |e, [linear]| {
            let end = end_of(k, count);
            k += 1;
            let mut delta = *linear;
            if let Some(j) = end {
                add_at_end(&mut delta, j, &state.offset[j]);
            }
            // internal_force's own two parts, N and Gδ kept when recording.
            let (n, gd) = e.matrices.axial_force_and_g_delta(&delta);
            if let Some(states) = states.as_deref_mut() {
                states.axial.push(AxialState::of(n, &gd));
            }
            match (end, dynamic) {
                // δ is the linear map's: f_int and D in one product where pre-summed.
                (None, Some(d)) => e.restoring_force(d, &delta, n, &gd),
                _ => {
                    let mut f = e.matrices.nonlinear_internal_force(&delta, n, &gd);
                    if let Some(j) = end {
                        end_forces[j] = at_end(&f, j);
                    }
                    if let Some(d) = dynamic {
                        e.add_dynamic(d, linear, &mut f);
                    }
                    f
                }
            }
        });
        for j in 0..2 {
            let f_net = self.net_force(&end_forces[j], &loads[j]);
            joints[j].add_jacobian_transpose(&state.at[j], &f_net, out);
        }
        if let Some(states) = states {
            states.ends.push(Some((state, end_forces)));
        }
    }

    /// `out += (Σ_e J_eᵀ K_T,e(δ_e) J_e + Σ H : f_net) x`.
    pub fn add_tangent_mul(
        &self,
        joints: &[JointQuadratic; 2],
        q: &[f64],
        loads: &[[f64; 6]; 2],
        x: &[f64],
        out: &mut [f64],
    ) {
        let state = self.end_state(joints, q);
        let px: [[f64; 6]; 2] = std::array::from_fn(|j| {
            to_local(&self.frame, &joints[j].jacobian_mul(&state.at[j], x))
        });
        let count = self.elements.len();
        let (mut products, mut forces) = ([[0.0; 6]; 2], [[0.0; 6]; 2]);
        let mut k = 0;
        self.element_pass([q, x], out, |e, [linear, y]| {
            let end = end_of(k, count);
            k += 1;
            let (mut delta, mut y) = (*linear, *y);
            if let Some(j) = end {
                add_at_end(&mut delta, j, &state.offset[j]);
                add_at_end(&mut y, j, &px[j]);
                forces[j] = at_end(&e.matrices.internal_force(&delta, true).0, j);
            }
            let f = e.matrices.tangent_mul(&delta, &y, true);
            if let Some(j) = end {
                products[j] = at_end(&f, j);
            }
            f
        });
        let stiffness = self.joint_stiffness(joints, &forces, loads);
        for j in 0..2 {
            let f = to_global(&self.frame, &products[j]);
            joints[j].add_jacobian_transpose(&state.at[j], &f, out);
            joints[j].add_contracted_mul(&stiffness[j], x, out);
        }
    }

    /// `sink += Σ_ends J_eᵀ K_T,e(δ_e) J_e + H : f_net` for the two end elements
    /// (exactly symmetric); the interior elements are the caller's.
    pub fn add_end_tangent<A: Accumulate + ?Sized>(
        &self,
        joints: &[JointQuadratic; 2],
        q: &[f64],
        loads: &[[f64; 6]; 2],
        sink: &mut A,
    ) {
        let parts = self.end_tangent(joints, q, loads);
        for (map, k) in parts.maps.iter().zip(&parts.matrices) {
            map.scatter_matrix(k, Coupling::Tangent, sink);
        }
        add_joint_stiffness(joints, &parts.stiffness, sink);
    }

    /// The parts of [`Self::add_end_tangent`]: each end element's map A_J = Λ (R + H q)
    /// and full K_T,e(δ_e), and both ends' joint stiffness.
    pub fn end_tangent(
        &self,
        joints: &[JointQuadratic; 2],
        q: &[f64],
        loads: &[[f64; 6]; 2],
    ) -> EndTangent {
        let mut parts = EndTangent::empty();
        self.end_tangent_into(joints, q, loads, &mut parts);
        parts
    }

    /// [`Self::end_tangent`] written over `parts` (a batch keeps one per lane: no
    /// maps made and moved per limb and unit).
    pub fn end_tangent_into(
        &self,
        joints: &[JointQuadratic; 2],
        q: &[f64],
        loads: &[[f64; 6]; 2],
        parts: &mut EndTangent,
    ) {
        let state = self.end_state(joints, q);
        let count = self.elements.len();
        let mut forces = [[0.0; 6]; 2];
        let mut k = 0;
        self.visit_locals(q, |e, delta| {
            let Some(j) = end_of(k, count) else {
                k += 1;
                return;
            };
            k += 1;
            forces[j] = at_end(&e.matrices.internal_force(delta, true).0, j);
            // A_J = Λ (R + H q): the element map with H q added at the end node's rows.
            let map = &mut parts.maps[j];
            map.clone_from(&e.map);
            let joint = &joints[j];
            for v in 0..joint.n {
                let Some(c) = map.cols[..map.n].iter().position(|&c| c == joint.cols[v]) else {
                    unreachable!("an end's variables are among its element's columns");
                };
                let column: [f64; 6] = std::array::from_fn(|r| state.at[j].jacobian[r][v]);
                let local = to_local(&self.frame, &column);
                for (i, r) in node_rows(j).enumerate() {
                    map.a[r][c] += local[i];
                }
            }
            map.index_columns();
            let (kb, rank_one) = e.matrices.tangent_parts(delta, true);
            parts.matrices[j] = match rank_one {
                Some((s, b)) => {
                    std::array::from_fn(|i| std::array::from_fn(|l| kb[i][l] + s * b[i] * b[l]))
                }
                None => kb,
            };
        });
        parts.stiffness = self.joint_stiffness(joints, &forces, loads);
    }
}

/// The end elements' share of K_T at one state ([`FrozenLimb::end_tangent`]).
#[derive(Debug, Clone)]
pub struct EndTangent {
    /// Each end element's A_J = Λ (R + H q).
    pub maps: [ElementMap; 2],
    /// Each end element's K_T,e(δ_e) with its rank-one term (`Coupling::Tangent`).
    pub matrices: [Mat12; 2],
    /// Each end's `H : f_net` over its variables.
    pub stiffness: [JointStiffness; 2],
}

impl EndTangent {
    /// Zero maps, matrices and stiffness, to be written over.
    pub fn empty() -> Self {
        EndTangent {
            maps: [ElementMap::empty(), ElementMap::empty()],
            matrices: [[[0.0; 12]; 12]; 2],
            stiffness: [[[0.0; MAX_JOINT_VARS]; MAX_JOINT_VARS]; 2],
        }
    }
}

/// `sink += H : f_net` of both ends over their variables (the last additions of
/// [`FrozenLimb::add_end_tangent`]).
pub fn add_joint_stiffness<A: Accumulate + ?Sized>(
    joints: &[JointQuadratic; 2],
    stiffness: &[JointStiffness; 2],
    sink: &mut A,
) {
    for (joint, s) in joints.iter().zip(stiffness) {
        for a in 0..joint.n {
            for b in a..joint.n {
                if s[a][b] != 0.0 {
                    sink.add_symmetric(joint.cols[a], joint.cols[b], s[a][b]);
                }
            }
        }
    }
}
