//! The internal-force element pass of W limbs of one structure at once, each value a lane
//! (`[f64; W]`): W cases that share a mesh (element counts, hence node maps of the same
//! shape) run [`super::pass::element_pass`] with the element kernel
//! [`super::element::ElementMatrices::internal_force`] (nonlinear, the first-order joint
//! map) as one pass whose every scalar operation is done on W lanes. Each lane follows the
//! scalar code's order of operations (sums from −0.0, left to right), so lane k's force
//! is bit for bit the scalar pass's force of limb k. Issue 18's go/no-go kernel, with
//! [`crate::solve::row_llt::lanes`] (`benches/lanes.rs`, docs/PERFORMANCE.md).

use super::element::GROUPS;
use super::element_lanes::{ElementLanes, group_mul};
use super::ends::{end_of, node_rows};
use super::frozen_element::{Part, Presummed};
use super::limb::FrozenLimb;
use super::pass::{LocalNode, MAX_NODE_COLS};
use super::states::StatesLanes;
use crate::solve::lanes::{Lanes, array_of};

/// One node's map on W lanes (on a cache line, as the other lane types: see
/// `solve::lanes::LaneVec`).
#[derive(Debug, Clone)]
#[repr(align(64))]
pub(super) enum NodeLanes<const W: usize> {
    Free {
        start: usize,
    },
    Joint {
        cols: [usize; MAX_NODE_COLS],
        n: usize,
        r: [[Lanes<W>; MAX_NODE_COLS]; 6],
    },
}

/// W frozen limbs of one shape, lane by lane.
#[derive(Debug, Clone)]
#[repr(align(64))]
pub struct LimbLanes<const W: usize> {
    pub(super) frame: [[Lanes<W>; 3]; 3],
    pub(super) nodes: Vec<NodeLanes<W>>,
    pub(super) elements: Vec<ElementLanes<W>>,
}

impl<const W: usize> LimbLanes<W> {
    /// The limbs `limbs[w]` as lanes; `None` when their shapes differ (element counts,
    /// node kinds or joint columns).
    pub fn of(limbs: [&FrozenLimb; W]) -> Option<Self> {
        let first = limbs[0];
        let zero = [[0.0; W]; 12];
        let mut lanes = LimbLanes {
            frame: [[[0.0; W]; 3]; 3],
            nodes: first
                .nodes
                .iter()
                .map(|node| match node {
                    LocalNode::Free { start } => NodeLanes::Free { start: *start },
                    LocalNode::Joint { cols, n, .. } => NodeLanes::Joint {
                        cols: *cols,
                        n: *n,
                        r: [[[0.0; W]; MAX_NODE_COLS]; 6],
                    },
                })
                .collect(),
            elements: vec![
                ElementLanes {
                    k_b: [zero; 12],
                    g: [zero; 12],
                    mass: [zero; 12],
                    k_l: [zero; 12],
                    dynamic: [zero; 12],
                    restoring: [zero; 12],
                    length: [0.0; W],
                    axial_rigidity: [0.0; W],
                    area: [0.0; W],
                    outer_radius: [0.0; W],
                    youngs_modulus: [0.0; W],
                    shear_modulus: [0.0; W],
                    node_positions: [[0.0; W]; 2],
                    piston: [false; W],
                    copied: [None; W],
                };
                first.elements.len()
            ],
        };
        lanes.refresh(limbs).then_some(lanes)
    }

    /// Writes the limbs `limbs[w]` into these lanes in place (a new time unit); false
    /// when a limb's shape is not these lanes' (element count, node kinds, joint columns).
    pub fn refresh(&mut self, limbs: [&FrozenLimb; W]) -> bool {
        let same = limbs.iter().all(|l| {
            l.elements.len() == self.elements.len()
                && l.nodes.len() == self.nodes.len()
                && l.nodes.iter().zip(&self.nodes).all(|pair| match pair {
                    (LocalNode::Free { start: a }, NodeLanes::Free { start: b }) => a == b,
                    (
                        LocalNode::Joint { cols: a, n: m, .. },
                        NodeLanes::Joint { cols: b, n, .. },
                    ) => a == b && m == n,
                    _ => false,
                })
        });
        if !same {
            return false;
        }
        for (w, limb) in limbs.iter().enumerate() {
            for row in 0..3 {
                for k in 0..3 {
                    self.frame[row][k][w] = limb.frame[row][k];
                }
            }
            for (node, from) in self.nodes.iter_mut().zip(&limb.nodes) {
                if let (NodeLanes::Joint { r, .. }, LocalNode::Joint { r: from, .. }) = (node, from)
                {
                    for row in 0..6 {
                        for c in 0..MAX_NODE_COLS {
                            r[row][c][w] = from[row][c];
                        }
                    }
                }
            }
            for (e, from) in self.elements.iter_mut().zip(&limb.elements) {
                e.node_positions[0][w] = from.node_positions[0];
                e.node_positions[1][w] = from.node_positions[1];
                e.piston[w] = from.part == Part::Piston;
                let m = &from.matrices;
                let copied = Some((m.element, from.presummed.d));
                if e.copied[w] == copied {
                    continue;
                }
                e.copied[w] = copied;
                // Not pre-summed (no D said yet): zeros, which the restoring force, the
                // only reader, refuses (`MechanismLanes::restoring_force` checks each D).
                let p = match from.presummed.d {
                    Some(_) => &from.presummed,
                    None => &Presummed::ZERO,
                };
                // Only the entries within a DOF group: the lane kernels read no others
                // (`group_mul`), and they are 40 of 144 (the rest stay zero).
                for group in GROUPS {
                    for &i in group {
                        for &j in group {
                            e.k_b[i][j][w] = m.k_b[i][j];
                            e.g[i][j][w] = m.g[i][j];
                            e.mass[i][j][w] = from.mass[i][j];
                            e.k_l[i][j][w] = m.k_l[i][j];
                            e.dynamic[i][j][w] = p.dynamic[i][j];
                            e.restoring[i][j][w] = p.restoring[i][j];
                        }
                    }
                }
                e.length[w] = m.element.length;
                e.axial_rigidity[w] = m.element.axial_rigidity();
                e.area[w] = m.element.section.area;
                e.outer_radius[w] = m.element.section.outer_radius();
                e.youngs_modulus[w] = m.element.youngs_modulus;
                e.shear_modulus[w] = m.element.shear_modulus;
            }
        }
        true
    }

    #[inline(always)]
    pub(super) fn gather(&self, node: &NodeLanes<W>, q: &[Lanes<W>]) -> [Lanes<W>; 6] {
        let f = &self.frame;
        match node {
            NodeLanes::Free { start } => {
                let u = &q[*start..*start + 6];
                let mut out = [[0.0; W]; 6];
                for row in 0..3 {
                    for w in 0..W {
                        out[row][w] = f[row][0][w] * u[0][w]
                            + f[row][1][w] * u[1][w]
                            + f[row][2][w] * u[2][w];
                        out[3 + row][w] = f[row][0][w] * u[3][w]
                            + f[row][1][w] * u[4][w]
                            + f[row][2][w] * u[5][w];
                    }
                }
                out
            }
            NodeLanes::Joint { cols, n, r } => array_of(|row| {
                let mut sum = [-0.0; W];
                for c in 0..*n {
                    for w in 0..W {
                        sum[w] += r[row][c][w] * q[cols[c]][w];
                    }
                }
                sum
            }),
        }
    }

    #[inline(always)]
    pub(super) fn scatter(&self, node: &NodeLanes<W>, f: &[Lanes<W>; 6], out: &mut [Lanes<W>]) {
        let fr = &self.frame;
        match node {
            NodeLanes::Free { start } => {
                let o = &mut out[*start..*start + 6];
                for m in 0..3 {
                    for w in 0..W {
                        o[m][w] +=
                            fr[0][m][w] * f[0][w] + fr[1][m][w] * f[1][w] + fr[2][m][w] * f[2][w];
                        o[3 + m][w] +=
                            fr[0][m][w] * f[3][w] + fr[1][m][w] * f[4][w] + fr[2][m][w] * f[5][w];
                    }
                }
            }
            NodeLanes::Joint { cols, n, r } => {
                for c in 0..*n {
                    let mut sum = [-0.0; W];
                    for row in 0..6 {
                        for w in 0..W {
                            sum[w] += r[row][c][w] * f[row][w];
                        }
                    }
                    for w in 0..W {
                        out[cols[c]][w] += sum[w];
                    }
                }
            }
        }
    }

    /// `out += Σ_e A_eᵀ f_int,e(A_e q)` on every lane (nonlinear internal force). On
    /// x86-64 with AVX2 the loops are compiled for it (no FMA: the bits stay the scalar
    /// code's).
    pub fn add_internal_force(&self, q: &[Lanes<W>], out: &mut [Lanes<W>]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.add_internal_force_avx2(q, out) };
        }
        self.add_internal_force_any(q, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn add_internal_force_avx2(&self, q: &[Lanes<W>], out: &mut [Lanes<W>]) {
        self.add_internal_force_any(q, out)
    }

    // This loop and `add_restoring_force_any`'s are the scalar `element_pass` written out
    // twice: one lane `element_pass` over a kernel closure (tried) made the batched step
    // 17.5 → 18.5 ms, the closure not compiled with the AVX2 body.
    #[inline(always)]
    fn add_internal_force_any(&self, q: &[Lanes<W>], out: &mut [Lanes<W>]) {
        let mut left = self.gather(&self.nodes[0], q);
        let mut carry = [[0.0; W]; 6];
        for (e, element) in self.elements.iter().enumerate() {
            let right = self.gather(&self.nodes[e + 1], q);
            let mut d = [[0.0; W]; 12];
            d[..6].copy_from_slice(&left);
            d[6..].copy_from_slice(&right);
            let f = element.internal_force(&d);
            let node_force: [Lanes<W>; 6] = array_of(|i| array_of(|w| carry[i][w] + f[i][w]));
            self.scatter(&self.nodes[e], &node_force, out);
            carry.copy_from_slice(&f[6..]);
            left = right;
        }
        self.scatter(&self.nodes[self.elements.len()], &carry, out);
    }

    /// `out += Σ_e A_eᵀ (f_int,e(δ_e) + D_e A_e q)` on every lane (D_e = d_m M_e + d_k K_L
    /// as each lane's element pre-summed it): the
    /// element part of the restoring force ([`super::model::MechanismModel::
    /// restoring_force`]), δ_e = A_e q plus `ends.offsets[j]` (limb frame) at the end
    /// nodes under the second-order joint map; returns the end elements' local forces at
    /// their end nodes before D is added (for f_net), when `ends` is given. With
    /// `states`, each element's N and b recorded there as the current state.
    pub(super) fn add_restoring_force(
        &self,
        q: &[Lanes<W>],
        ends: Option<&[[Lanes<W>; 6]; 2]>,
        out: &mut [Lanes<W>],
        states: Option<&mut [StatesLanes<W>]>,
    ) -> [[Lanes<W>; 6]; 2] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.add_restoring_force_avx2(q, ends, out, states) };
        }
        self.add_restoring_force_any(q, ends, out, states)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn add_restoring_force_avx2(
        &self,
        q: &[Lanes<W>],
        ends: Option<&[[Lanes<W>; 6]; 2]>,
        out: &mut [Lanes<W>],
        states: Option<&mut [StatesLanes<W>]>,
    ) -> [[Lanes<W>; 6]; 2] {
        self.add_restoring_force_any(q, ends, out, states)
    }

    #[inline(always)]
    fn add_restoring_force_any(
        &self,
        q: &[Lanes<W>],
        ends: Option<&[[Lanes<W>; 6]; 2]>,
        out: &mut [Lanes<W>],
        mut states: Option<&mut [StatesLanes<W>]>,
    ) -> [[Lanes<W>; 6]; 2] {
        let count = self.elements.len();
        let mut end_forces = [[[0.0; W]; 6]; 2];
        let mut left = self.gather(&self.nodes[0], q);
        let mut carry = [[0.0; W]; 6];
        for (e, element) in self.elements.iter().enumerate() {
            let right = self.gather(&self.nodes[e + 1], q);
            let mut linear = [[0.0; W]; 12];
            linear[..6].copy_from_slice(&left);
            linear[6..].copy_from_slice(&right);
            let end = ends.and_then(|offsets| end_of(e, count).map(|j| (j, offsets)));
            let mut delta = linear;
            if let Some((j, offsets)) = end {
                for (i, r) in node_rows(j).enumerate() {
                    for w in 0..W {
                        delta[r][w] += offsets[j][i][w];
                    }
                }
            }
            let (n, gd) = element.axial_force_and_g_delta(&delta);
            if let Some(states) = states.as_deref_mut() {
                states[e].set_now(n, &gd);
            }
            // The scalar `FrozenElement::restoring_force` where δ is the linear map's,
            // f_int and then D_e on the linear δ at an end element.
            let f = match end {
                None => element.restoring_force_with(&delta, n, &gd),
                Some((j, _)) => {
                    let mut f = element.internal_force_with(&delta, n, &gd);
                    end_forces[j] = array_of(|i| f[node_rows(j).start + i]);
                    let m = group_mul(&element.dynamic, &GROUPS, &linear);
                    for i in 0..12 {
                        for w in 0..W {
                            f[i][w] += m[i][w];
                        }
                    }
                    f
                }
            };
            let node_force: [Lanes<W>; 6] = array_of(|i| array_of(|w| carry[i][w] + f[i][w]));
            self.scatter(&self.nodes[e], &node_force, out);
            carry.copy_from_slice(&f[6..]);
            left = right;
        }
        self.scatter(&self.nodes[count], &carry, out);
        end_forces
    }
}
