//! System DOF numbering (MODEL.md §5): limb by limb, node by node, the platform's six
//! DOFs last. Each limb owns a contiguous block that couples to the other limbs only
//! through the platform block: the matrices are block-arrow, and this type says which
//! DOFs are which so the solvers can use it.

use std::ops::Range;

use crate::mechanism::geometry::{LIMBS, LimbKind};

/// The independent DOFs one node of a limb owns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeDofs {
    /// Base Hooke joint: two rotations (a, b) about the limb frame's y and z; no translation.
    BaseJoint,
    /// Interior node: three translations and three rotations in {A}.
    Free,
    /// Platform spherical joint (UPS): three rotations; translation follows the platform.
    Spherical,
    /// Platform Hooke joint (UPU): two rotations (a, b); translation and the torsion
    /// about the limb axis follow the platform.
    PlatformHooke,
}

impl NodeDofs {
    pub fn count(self) -> usize {
        match self {
            NodeDofs::BaseJoint | NodeDofs::PlatformHooke => 2,
            NodeDofs::Free => 6,
            NodeDofs::Spherical => 3,
        }
    }
}

/// One limb's DOFs: node kinds and where each node's own DOFs start.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbDofs {
    pub range: Range<usize>,
    pub nodes: Vec<NodeDofs>,
    pub node_start: Vec<usize>,
}

/// The DOF layout of the whole mechanism.
#[derive(Debug, Clone, PartialEq)]
pub struct DofLayout {
    pub cylinder_elements: usize,
    pub piston_elements: usize,
    pub limbs: Vec<LimbDofs>,
    pub n_dof: usize,
}

impl DofLayout {
    pub fn new(
        cylinder_elements: usize,
        piston_elements: usize,
        kinds: &[LimbKind; LIMBS],
    ) -> Self {
        let n = cylinder_elements + piston_elements;
        let mut next = 0;
        let limbs = kinds
            .iter()
            .map(|kind| {
                let start = next;
                let nodes: Vec<NodeDofs> = (0..=n)
                    .map(|k| match (k, kind) {
                        (0, _) => NodeDofs::BaseJoint,
                        (k, LimbKind::Ups) if k == n => NodeDofs::Spherical,
                        (k, LimbKind::Upu) if k == n => NodeDofs::PlatformHooke,
                        _ => NodeDofs::Free,
                    })
                    .collect();
                let node_start = nodes
                    .iter()
                    .map(|d| {
                        let s = next;
                        next += d.count();
                        s
                    })
                    .collect();
                LimbDofs {
                    range: start..next,
                    nodes,
                    node_start,
                }
            })
            .collect();
        DofLayout {
            cylinder_elements,
            piston_elements,
            limbs,
            n_dof: next + 6,
        }
    }

    /// Elements per limb, N = n_c + n_p.
    pub fn elements_per_limb(&self) -> usize {
        self.cylinder_elements + self.piston_elements
    }

    /// The platform's DOFs: u_0 (3) then θ_0 (3), the last six.
    pub fn platform(&self) -> Range<usize> {
        self.n_dof - 6..self.n_dof
    }

    /// Limb i's own DOFs (0-based limb index).
    pub fn limb(&self, i: usize) -> Range<usize> {
        self.limbs[i].range.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KINDS: [LimbKind; 5] = [
        LimbKind::Upu,
        LimbKind::Ups,
        LimbKind::Ups,
        LimbKind::Ups,
        LimbKind::Ups,
    ];

    #[test]
    fn three_plus_three_elements_give_the_180_dofs_of_model_md() {
        let layout = DofLayout::new(3, 3, &KINDS);
        assert_eq!(layout.limb(0).len(), 34, "UPU limb");
        for i in 1..5 {
            assert_eq!(layout.limb(i).len(), 35, "UPS limb {}", i + 1);
        }
        assert_eq!(layout.n_dof, 180);
        assert_eq!(layout.platform(), 174..180);
        assert_eq!(
            layout.limb(4).end,
            174,
            "limb blocks are contiguous, platform last"
        );
    }
}
