//! One limb frozen at the start of a time unit (MODEL.md §3, §5, §8): its mesh (node
//! positions along the limb, element lengths and sections), its frame, for every
//! element the map `A = Λ R_i` from the system DOFs it touches to its local DOFs, and,
//! in the nonlinear model, the second-order joint map of its two end nodes ([`joint`]).

use super::dofs::{DofLayout, NodeDofs};
use super::element::{BeamElement, ElementMatrices, Section, Vec12};
pub use super::element_map::{ElementMap, MAX_ELEMENT_COLS};
pub use super::frozen_element::{FrozenElement, Part, Presummed};
use super::interior::FrameProducts;
use super::joint::{self, JointQuadratic};
use super::pass::{self, LocalNode};
use crate::mechanism::kinematics::LimbMotion;
use crate::mechanism::presets::Material;
pub use crate::solve::matrix::Accumulate;
use crate::vec3::{V3, cross};

/// A limb frozen at a time unit's start.
#[derive(Debug, Clone)]
pub struct FrozenLimb {
    /// Limb frame T_i (x_i, y_i, z_i in {A}).
    pub frame: [V3; 3],
    pub elements: Vec<FrozenElement>,
    /// Node by node, the limb-local DOFs from the system vector (the per-step passes).
    pub nodes: Vec<LocalNode>,
    /// The frame's products for the interior elements' assembly.
    pub products: FrameProducts,
    /// The hidden piston's lumped mass ρ A_p h_i, kg, at node n_c.
    pub hidden_mass: f64,
    /// Its three translational system DOFs.
    pub hidden_dofs: [usize; 3],
    /// Its distance from the base joint, l_c, m.
    pub hidden_position: f64,
    /// The limb length l_i and platform joint offset s_i = R p_i at the unit's start.
    pub length: f64,
    pub joint_offset: V3,
    /// The quadratic part of the joint map at node 0 and node N (MODEL.md §5), or none:
    /// a linear case, or the first-order map ([`super::model::JointMap`]).
    pub joints: Option<[JointQuadratic; 2]>,
}

impl FrozenLimb {
    /// `out += Σ_e A_eᵀ kernel(e, A_e x_1, …)` over the limb's elements ([`pass`]).
    pub fn element_pass<const K: usize>(
        &self,
        inputs: [&[f64]; K],
        out: &mut [f64],
        kernel: impl FnMut(&FrozenElement, &[Vec12; K]) -> Vec12,
    ) {
        pass::element_pass(
            &self.frame,
            &self.nodes,
            &self.elements,
            inputs,
            out,
            kernel,
        );
    }

    /// `sink += ` the hidden piston's lumped mass on its three translations (after the
    /// limb's elements in M).
    pub fn add_hidden_mass<A: Accumulate + ?Sized>(&self, sink: &mut A) {
        for &d in &self.hidden_dofs {
            sink.add(d, d, self.hidden_mass);
        }
    }

    /// `visit(e, δ_e(q))` for each element in order ([`pass`]): the element's local
    /// deformation at the state q, `A_e q`, plus Λ e at the end nodes when the limb has
    /// the second-order joint map.
    pub fn visit_locals(&self, q: &[f64], mut visit: impl FnMut(&FrozenElement, &Vec12)) {
        let Some(joints) = &self.joints else {
            pass::visit_locals(&self.frame, &self.nodes, &self.elements, q, visit);
            return;
        };
        let offsets: [[f64; 6]; 2] =
            std::array::from_fn(|j| joint::to_local(&self.frame, &joints[j].at(q).offset));
        let last = self.elements.len() - 1;
        let mut k = 0;
        pass::visit_locals(&self.frame, &self.nodes, &self.elements, q, |e, d| {
            let mut d = *d;
            if k == 0 {
                (0..6).for_each(|i| d[i] += offsets[0][i]);
            }
            if k == last {
                (0..6).for_each(|i| d[6 + i] += offsets[1][i]);
            }
            k += 1;
            visit(e, &d)
        });
    }
}

/// The global DOFs (u, θ in {A}) of one node as `r · q[cols]`.
struct NodeMap {
    cols: [usize; 9],
    n: usize,
    r: [[f64; 9]; 6],
}

fn node_map(layout: &DofLayout, limb: usize, node: usize, frame: &[V3; 3], offset: V3) -> NodeMap {
    let own = layout.limbs[limb].node_start[node];
    let mut m = NodeMap {
        cols: [0; 9],
        n: 0,
        r: [[0.0; 9]; 6],
    };
    let mut push = |m: &mut NodeMap, col: usize, column: [f64; 6]| {
        m.cols[m.n] = col;
        for (row, v) in column.iter().enumerate() {
            m.r[row][m.n] = *v;
        }
        m.n += 1;
    };
    let [x, y, z] = *frame;
    let rotation = |v: V3| [0.0, 0.0, 0.0, v[0], v[1], v[2]];
    let unit = |k: usize| std::array::from_fn::<f64, 6, _>(|i| if i == k { 1.0 } else { 0.0 });
    let platform = layout.platform().start;
    let platform_translation =
        |m: &mut NodeMap, push: &mut dyn FnMut(&mut NodeMap, usize, [f64; 6])| {
            // u = u_0 + θ_0 × s = u_0 − [s]× θ_0 (Eq. 15).
            for k in 0..3 {
                push(m, platform + k, unit(k));
            }
            for k in 0..3 {
                let e = std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 });
                let c = cross(e, offset);
                push(m, platform + 3 + k, [c[0], c[1], c[2], 0.0, 0.0, 0.0]);
            }
        };
    match layout.limbs[limb].nodes[node] {
        NodeDofs::BaseJoint => {
            push(&mut m, own, rotation(y));
            push(&mut m, own + 1, rotation(z));
        }
        NodeDofs::Free => {
            for k in 0..6 {
                push(&mut m, own + k, unit(k));
            }
        }
        NodeDofs::Spherical => {
            for k in 0..3 {
                push(&mut m, own + k, unit(3 + k));
            }
            platform_translation(&mut m, &mut push);
        }
        NodeDofs::PlatformHooke => {
            push(&mut m, own, rotation(y));
            push(&mut m, own + 1, rotation(z));
            platform_translation(&mut m, &mut push);
            // Torsion follows the platform: θ += (x·θ_0) x.
            for k in 0..3 {
                let col = m.cols[..m.n]
                    .iter()
                    .position(|&c| c == platform + 3 + k)
                    .unwrap_or(0);
                for i in 0..3 {
                    m.r[3 + i][col] += x[i] * x[k];
                }
            }
        }
    }
    m
}

/// The element map A = Λ [R_k; R_k+1] of the element between nodes k and k + 1, or only
/// its columns when not `values` (an interior element: its passes and assembly go through
/// the nodes' frames, and its columns never change).
/// (Filled in place: the map is 3.5 kB, and a unit re-freezes every element's.)
fn fill_element_map(
    map: &mut ElementMap,
    first: &NodeMap,
    second: &NodeMap,
    frame: &[V3; 3],
    values: bool,
) {
    if !values {
        map.indexed = false;
        map.n = 0;
        for nm in [first, second] {
            map.cols[map.n..map.n + nm.n].copy_from_slice(&nm.cols[..nm.n]);
            map.n += nm.n;
        }
        return;
    }
    map.n = 0;
    for row in map.a.iter_mut() {
        row.fill(0.0);
    }
    for (node, nm) in [first, second].into_iter().enumerate() {
        for c in 0..nm.n {
            let col = map.n;
            map.cols[col] = nm.cols[c];
            map.n += 1;
            for block in 0..2 {
                for r in 0..3 {
                    // Local component r of the block: frame[r] · global block.
                    map.a[6 * node + 3 * block + r][col] =
                        (0..3).map(|m| frame[r][m] * nm.r[3 * block + m][c]).sum();
                }
            }
        }
    }
    map.index_columns();
}

/// The limb's section and material for its two parts.
#[derive(Debug, Clone, Copy)]
pub struct LimbSections {
    pub material: Material,
    pub cylinder: Section,
    pub piston: Section,
    pub cylinder_length: f64,
    pub piston_length: f64,
}

/// Freezes limb `limb` at the configuration `motion` (MODEL.md §3 mesh, §5 maps), with
/// the second-order joint map when `second_order`.
pub fn freeze(
    layout: &DofLayout,
    limb: usize,
    motion: &LimbMotion,
    sections: &LimbSections,
    second_order: bool,
) -> FrozenLimb {
    let mut frozen = FrozenLimb {
        frame: motion.frame,
        elements: Vec::new(),
        nodes: Vec::new(),
        products: FrameProducts::new(&motion.frame),
        hidden_mass: 0.0,
        hidden_dofs: [0; 3],
        hidden_position: 0.0,
        length: 0.0,
        joint_offset: [0.0; 3],
        joints: None,
    };
    refreeze(
        &mut frozen,
        layout,
        limb,
        motion,
        sections,
        second_order,
        true,
    );
    frozen
}

/// Re-freezes `frozen` (limb `limb`, frozen before) at `motion`, in place: frames and
/// maps anew, element matrices only where the element's length changed (the cylinder's
/// never does), no allocation after the first time. Unless `interior_maps`, the interior
/// elements' maps keep only their columns ([`ElementMap::indexed`]: what a unit needs);
/// [`freeze`] fills every map.
pub fn refreeze(
    frozen: &mut FrozenLimb,
    layout: &DofLayout,
    limb: usize,
    motion: &LimbMotion,
    sections: &LimbSections,
    second_order: bool,
    interior_maps: bool,
) {
    let (n_c, n_p) = (layout.cylinder_elements, layout.piston_elements);
    let l_c = sections.cylinder_length;
    let exposed = motion.length - l_c;
    let position = |k: usize| {
        if k <= n_c {
            l_c * k as f64 / n_c as f64
        } else {
            l_c + exposed * (k - n_c) as f64 / n_p as f64
        }
    };
    let frame = motion.frame;
    let kinds = &layout.limbs[limb].nodes;
    // Node maps one at a time: element k needs nodes k and k + 1 (no list of them).
    let map_of = |k: usize| {
        let nm = node_map(layout, limb, k, &frame, motion.joint_offset);
        let local = match kinds[k] {
            NodeDofs::Free => LocalNode::Free { start: nm.cols[0] },
            _ => LocalNode::joint(&nm.cols[..nm.n], &nm.r, &frame),
        };
        (nm, local)
    };
    frozen.nodes.clear();
    let (mut first, local) = map_of(0);
    frozen.nodes.push(local);
    let m = &sections.material;
    frozen.elements.truncate(n_c + n_p);
    for k in 0..n_c + n_p {
        let (second, local) = map_of(k + 1);
        frozen.nodes.push(local);
        let (part, section) = if k < n_c {
            (Part::Cylinder, sections.cylinder)
        } else {
            (Part::Piston, sections.piston)
        };
        let element = BeamElement {
            length: position(k + 1) - position(k),
            youngs_modulus: m.youngs_modulus,
            shear_modulus: m.shear_modulus,
            density: m.density,
            section,
        };
        let node_positions = [position(k), position(k + 1)];
        if frozen.elements.len() == k {
            frozen.elements.push(FrozenElement {
                part,
                node_positions,
                matrices: ElementMatrices::new(element),
                mass: element.mass(),
                map: ElementMap::empty(),
                interior: kinds[k] == NodeDofs::Free && kinds[k + 1] == NodeDofs::Free,
                presummed: Presummed::ZERO,
            });
        }
        let e = &mut frozen.elements[k];
        if e.matrices.element != element {
            e.matrices.refill(element);
            e.mass = element.mass();
            e.presummed.d = None;
        }
        (e.part, e.node_positions) = (part, node_positions);
        let values = interior_maps || !e.interior;
        fill_element_map(&mut e.map, &first, &second, &frame, values);
        first = second;
    }
    let hidden = sections.piston_length - exposed;
    let start = layout.limbs[limb].node_start[n_c];
    frozen.frame = frame;
    frozen.products = FrameProducts::new(&frame);
    frozen.hidden_mass = m.density * sections.piston.area * hidden;
    frozen.hidden_dofs = [start, start + 1, start + 2];
    frozen.hidden_position = l_c;
    frozen.length = motion.length;
    frozen.joint_offset = motion.joint_offset;
    frozen.joints = second_order.then(|| end_joints(layout, limb, &frame, motion.joint_offset));
}

/// The quadratic joint maps of limb `limb`'s node 0 and node N (MODEL.md §5).
fn end_joints(layout: &DofLayout, limb: usize, frame: &[V3; 3], offset: V3) -> [JointQuadratic; 2] {
    let dofs = &layout.limbs[limb];
    let n = dofs.nodes.len() - 1;
    let (base, tip) = (dofs.node_start[0], dofs.node_start[n]);
    let p = layout.platform().start;
    let theta = [p + 3, p + 4, p + 5];
    let top = match dofs.nodes[n] {
        NodeDofs::PlatformHooke => {
            JointQuadratic::platform_hooke(tip, tip + 1, theta, offset, *frame)
        }
        _ => JointQuadratic::spherical(theta, offset),
    };
    [JointQuadratic::base_hooke(base, base + 1, frame[0]), top]
}
