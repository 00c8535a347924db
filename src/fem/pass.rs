//! Element passes over a frozen limb, the per-step kernels' common shape: gather each
//! node's six DOFs in the limb frame once, hand each element its 12 local DOFs, and
//! scatter the element vectors back node by node. A node shared by two elements is
//! gathered and scattered once (the element map `A = Λ R` of [`super::limb`] does the
//! same per element, twice per shared node and through its general column lists).
//!
//! An interior node's map is the limb frame's rotation of its own six DOFs; a joint node
//! keeps its (at most nine) system columns with the rotation applied (MODEL.md §5).

use super::element::Vec12;
use super::frozen_element::FrozenElement;
use crate::vec3::V3;

/// Most system DOFs one node's local DOFs depend on: 3 own rotations + 6 platform DOFs.
pub const MAX_NODE_COLS: usize = 9;

/// One node's local DOFs (u, θ in the limb frame) as a function of the system vector.
/// (Unboxed: a limb's nodes sit in one Vec, read every step; 520 bytes for the few
/// interior nodes cost less than a pointer chase per joint node.)
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum LocalNode {
    /// An interior node: its six DOFs in {A} from `start`, rotated into the limb frame.
    Free { start: usize },
    /// A joint node: `local = r · q[cols[..n]]`.
    Joint {
        cols: [usize; MAX_NODE_COLS],
        n: usize,
        r: [[f64; MAX_NODE_COLS]; 6],
    },
}

impl LocalNode {
    /// A joint node whose global DOFs (u, θ in {A}) are `global · q[cols]`.
    pub fn joint(cols: &[usize], global: &[[f64; MAX_NODE_COLS]; 6], frame: &[V3; 3]) -> Self {
        let mut r = [[0.0; MAX_NODE_COLS]; 6];
        for c in 0..cols.len() {
            for block in 0..2 {
                for row in 0..3 {
                    r[3 * block + row][c] = (0..3)
                        .map(|m| frame[row][m] * global[3 * block + m][c])
                        .sum();
                }
            }
        }
        let mut padded = [0; MAX_NODE_COLS];
        padded[..cols.len()].copy_from_slice(cols);
        LocalNode::Joint {
            cols: padded,
            n: cols.len(),
            r,
        }
    }

    /// The node's six local DOFs.
    fn gather(&self, frame: &[V3; 3], q: &[f64]) -> [f64; 6] {
        match self {
            LocalNode::Free { start } => {
                let u = &q[*start..*start + 6];
                let mut out = [0.0; 6];
                for row in 0..3 {
                    let f = frame[row];
                    out[row] = f[0] * u[0] + f[1] * u[1] + f[2] * u[2];
                    out[3 + row] = f[0] * u[3] + f[1] * u[4] + f[2] * u[5];
                }
                out
            }
            LocalNode::Joint { cols, n, r } => {
                std::array::from_fn(|row| (0..*n).map(|c| r[row][c] * q[cols[c]]).sum::<f64>())
            }
        }
    }

    /// `out += mapᵀ f` for a local node vector f.
    fn scatter(&self, frame: &[V3; 3], f: &[f64; 6], out: &mut [f64]) {
        match self {
            LocalNode::Free { start } => {
                let o = &mut out[*start..*start + 6];
                for m in 0..3 {
                    o[m] += frame[0][m] * f[0] + frame[1][m] * f[1] + frame[2][m] * f[2];
                    o[3 + m] += frame[0][m] * f[3] + frame[1][m] * f[4] + frame[2][m] * f[5];
                }
            }
            LocalNode::Joint { cols, n, r } => {
                for c in 0..*n {
                    out[cols[c]] += (0..6).map(|row| r[row][c] * f[row]).sum::<f64>();
                }
            }
        }
    }
}

/// `visit(e, A_e q)` for each of a limb's elements in order: the gathers of a pass
/// without its scatter (axial forces of every element, every step).
pub fn visit_locals(
    frame: &[V3; 3],
    nodes: &[LocalNode],
    elements: &[FrozenElement],
    q: &[f64],
    mut visit: impl FnMut(&FrozenElement, &Vec12),
) {
    let mut left = nodes[0].gather(frame, q);
    for (e, element) in elements.iter().enumerate() {
        let right = nodes[e + 1].gather(frame, q);
        let mut d = [0.0; 12];
        d[..6].copy_from_slice(&left);
        d[6..].copy_from_slice(&right);
        visit(element, &d);
        left = right;
    }
}

/// `out += Σ_e A_eᵀ kernel(e, A_e x_1, …, A_e x_K)` over a limb's elements in order
/// (element e joins nodes e and e + 1), for K input vectors.
pub fn element_pass<const K: usize>(
    frame: &[V3; 3],
    nodes: &[LocalNode],
    elements: &[FrozenElement],
    inputs: [&[f64]; K],
    out: &mut [f64],
    mut kernel: impl FnMut(&FrozenElement, &[Vec12; K]) -> Vec12,
) {
    let gather = |node: &LocalNode| inputs.map(|x| node.gather(frame, x));
    let mut left = gather(&nodes[0]);
    // The force on node e from element e − 1, waiting for element e's share.
    let mut carry = [0.0; 6];
    for (e, element) in elements.iter().enumerate() {
        let right = gather(&nodes[e + 1]);
        let local: [Vec12; K] = std::array::from_fn(|k| {
            let mut d = [0.0; 12];
            d[..6].copy_from_slice(&left[k]);
            d[6..].copy_from_slice(&right[k]);
            d
        });
        let f = kernel(element, &local);
        let node_force: [f64; 6] = std::array::from_fn(|i| carry[i] + f[i]);
        nodes[e].scatter(frame, &node_force, out);
        carry.copy_from_slice(&f[6..]);
        left = right;
    }
    nodes[elements.len()].scatter(frame, &carry, out);
}
