//! A limb's two end elements under the second-order joint map (MODEL.md §5): element 0
//! (node 0, the base Hooke joint) and the last element (node N, the platform joint), the
//! only ones whose map `d = R q + e(q)` is not linear. At one state q they have
//! - the deformation δ = Λ (R q + e(q)) ([`EndsAt::delta`]),
//! - the Jacobian J = R + H q, so forces scatter by Jᵀ and directions gather by J,
//! - the joint geometric stiffness `H : f_net` with f_net = f_int,e − Q_node, the end
//!   node's internal force less the limb's own load there ([`JointLoads`]).
//!
//! The interior elements keep the linear passes of [`super::pass`]; the model adds what
//! is here on top ([`super::model`]).

use super::element::{Mat12, Vec12};
use super::joint::{JointAt, JointQuadratic, MAX_JOINT_VARS, to_global, to_local};
use super::limb::{Accumulate, FrozenLimb};
use crate::mechanism::geometry::LIMBS;

/// The limb's own load vector Q_i (MODEL.md §6) at its two end nodes, global (u, θ):
/// `[limb][0]` node 0, `[limb][1]` node N. Only what the joint map's quadratic part
/// multiplies: the load's share `(H_i q)ᵀ Q_i` of `Q(q) = Σ J_iᵀ Q_i + R_0ᵀ Q_0`.
pub type JointLoads = [[[f64; 6]; 2]; LIMBS];

/// A limb's ends at one state q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndsAt {
    /// e and H q at node 0 and node N.
    pub joint: [JointAt; 2],
    /// δ_lin = Λ R q of element 0 and the last element (what damping acts on).
    pub linear: [Vec12; 2],
    /// δ = δ_lin + Λ e at the end node.
    pub delta: [Vec12; 2],
    /// f_int,e(δ) of the two end elements, limb frame.
    pub force: [Vec12; 2],
    /// `H : f_net` at node 0 and node N, over each end's variables (zero unless asked
    /// for).
    pub stiffness: [[[f64; MAX_JOINT_VARS]; MAX_JOINT_VARS]; 2],
}

/// The rows of an end element's 12 local DOFs that belong to its end node.
fn node_rows(end: usize) -> std::ops::Range<usize> {
    if end == 0 { 0..6 } else { 6..12 }
}

impl FrozenLimb {
    /// The indices of the two end elements (element 0 and element N − 1).
    pub fn end_elements(&self) -> [usize; 2] {
        [0, self.elements.len() - 1]
    }

    /// The ends at state q with the limb's end-node loads `loads` (second order only);
    /// the joint stiffness H : f_net only `with_stiffness` (a force does not need it).
    pub fn ends_at(
        &self,
        joints: &[JointQuadratic; 2],
        q: &[f64],
        loads: &[[f64; 6]; 2],
        with_stiffness: bool,
    ) -> EndsAt {
        debug_assert!(self.elements.len() >= 2, "a limb has at least two elements");
        let mut ends = EndsAt {
            joint: [joints[0].at(q), joints[1].at(q)],
            linear: [[0.0; 12]; 2],
            delta: [[0.0; 12]; 2],
            force: [[0.0; 12]; 2],
            stiffness: [[[0.0; MAX_JOINT_VARS]; MAX_JOINT_VARS]; 2],
        };
        for (end, &k) in self.end_elements().iter().enumerate() {
            let e = &self.elements[k];
            ends.linear[end] = e.map.local(q);
            let offset = to_local(&self.frame, &ends.joint[end].offset);
            ends.delta[end] = ends.linear[end];
            for (i, r) in node_rows(end).enumerate() {
                ends.delta[end][r] += offset[i];
            }
            ends.force[end] = e.matrices.internal_force(&ends.delta[end], true).0;
            if with_stiffness {
                let f_net = self.net_node_force(&ends, end, loads);
                ends.stiffness[end] = joints[end].contract(&f_net);
            }
        }
        ends
    }

    /// f_net at an end node, global: the end element's force there less the load.
    fn net_node_force(&self, ends: &EndsAt, end: usize, loads: &[[f64; 6]; 2]) -> [f64; 6] {
        let f = to_global(&self.frame, &ends.force[end][node_rows(end)]);
        std::array::from_fn(|i| f[i] - loads[end][i])
    }

    /// `out += Σ_ends J_eᵀ f_int,e − (H q)ᵀ Q_node`: the end elements' share of the
    /// restoring force Σ J_iᵀ f_int,i − Σ (H_i q)ᵀ Q_i.
    pub fn add_end_forces(
        &self,
        joints: &[JointQuadratic; 2],
        ends: &EndsAt,
        loads: &[[f64; 6]; 2],
        out: &mut [f64],
    ) {
        for (end, &k) in self.end_elements().iter().enumerate() {
            self.elements[k].map.scatter_force(&ends.force[end], out);
            let f_net = self.net_node_force(ends, end, loads);
            joints[end].add_jacobian_transpose(&ends.joint[end], &f_net, out);
        }
    }

    /// `out += sign · (Σ_ends J_eᵀ K_T,e(δ) J_e + H : f_net) x`.
    pub fn add_end_tangent_mul(
        &self,
        joints: &[JointQuadratic; 2],
        ends: &EndsAt,
        x: &[f64],
        sign: f64,
        out: &mut [f64],
    ) {
        for (end, &k) in self.end_elements().iter().enumerate() {
            let e = &self.elements[k];
            let at = &ends.joint[end];
            let mut y = e.map.local(x);
            let extra = to_local(&self.frame, &joints[end].jacobian_mul(at, x));
            for (i, r) in node_rows(end).enumerate() {
                y[r] += extra[i];
            }
            let mut f = e.matrices.tangent_mul(&ends.delta[end], &y, true);
            for v in f.iter_mut() {
                *v *= sign;
            }
            e.map.scatter_force(&f, out);
            let f_node = to_global(&self.frame, &f[node_rows(end)]);
            joints[end].add_jacobian_transpose(at, &f_node, out);
            let s = ends.stiffness[end].map(|row| row.map(|v| sign * v));
            joints[end].add_contracted_mul(&s, x, out);
        }
    }

    /// `sink += Σ_ends J_eᵀ K_T,e(δ) J_e + H : f_net` (exactly symmetric).
    pub fn add_end_tangent<A: Accumulate + ?Sized>(
        &self,
        joints: &[JointQuadratic; 2],
        ends: &EndsAt,
        sink: &mut A,
    ) {
        for (end, &k) in self.end_elements().iter().enumerate() {
            let e = &self.elements[k];
            // A_J = Λ (R + H q): the element map with H q added at the end node's rows.
            let mut map = e.map.clone();
            let joint = &joints[end];
            for j in 0..joint.n {
                let Some(c) = map.cols[..map.n].iter().position(|&c| c == joint.cols[j]) else {
                    unreachable!("an end's variables are among its element's columns");
                };
                let column: [f64; 6] = std::array::from_fn(|r| ends.joint[end].jacobian[r][j]);
                let local = to_local(&self.frame, &column);
                for (i, r) in node_rows(end).enumerate() {
                    map.a[r][c] += local[i];
                }
            }
            map.index_columns();
            let (kb, rank_one) = e.matrices.tangent_parts(&ends.delta[end], true);
            let full: Mat12 = match rank_one {
                Some((scale, b)) => {
                    std::array::from_fn(|i| std::array::from_fn(|l| kb[i][l] + scale * b[i] * b[l]))
                }
                None => kb,
            };
            map.scatter_matrix(&full, super::element::Coupling::Tangent, sink);
            let s = &ends.stiffness[end];
            for a in 0..joint.n {
                for b in a..joint.n {
                    if s[a][b] != 0.0 {
                        sink.add_symmetric(joint.cols[a], joint.cols[b], s[a][b]);
                    }
                }
            }
        }
    }
}
