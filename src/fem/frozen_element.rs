//! One element of a limb frozen for a time unit: its part (cylinder or piston), node
//! positions, matrices and map, and how its matrices are assembled onto the system
//! (interior elements by frame products, the others through their map; MODEL.md §5).

use super::element::{Coupling, ElementMatrices, Mat12, Vec12, group_mul_from};
use super::element_map::ElementMap;
use super::interior::{self, FrameProducts};
use crate::solve::matrix::Accumulate;
use crate::solve::system::Dynamic;

/// Which part of the limb an element is made of; it decides its rigid acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Cylinder,
    Piston,
}

/// One element of a frozen limb.
#[derive(Debug, Clone)]
pub struct FrozenElement {
    pub part: Part,
    /// Distances of its two nodes from the base joint, m.
    pub node_positions: [f64; 2],
    pub matrices: ElementMatrices,
    pub mass: Mat12,
    pub map: ElementMap,
    /// Both nodes free: `A` is the limb frame on each 3-vector ([`interior`]).
    pub interior: bool,
}

impl FrozenElement {
    /// `f += (d_m M_e + d_k K_L) y`: the element's share of D = a0 M + a1 C.
    pub fn add_dynamic(&self, d: Dynamic, y: &Vec12, f: &mut Vec12) {
        let m = group_mul_from::<0>(&self.mass, y);
        let k = group_mul_from::<0>(&self.matrices.k_l, y);
        for i in 0..12 {
            f[i] += d.d_m * m[i] + d.d_k * k[i];
        }
    }

    /// `sink += A_eᵀ (k + scale · b bᵀ) A_e` for a group-structured `k` (M_e, K_L,
    /// K_b + N G) and the tangent's rank-one part, if any: an interior element by frame
    /// outer products, the others through their map.
    pub fn scatter_matrix<A: Accumulate + ?Sized>(
        &self,
        products: &FrameProducts,
        k: &Mat12,
        rank_one: Option<(f64, &Vec12)>,
        sink: &mut A,
    ) {
        if self.interior {
            interior::scatter(products, k, rank_one, &self.map.cols[..12], sink);
            return;
        }
        match rank_one {
            None => self.map.scatter_matrix(k, Coupling::Groups, sink),
            Some((scale, b)) => {
                let full =
                    std::array::from_fn(|i| std::array::from_fn(|j| k[i][j] + scale * b[i] * b[j]));
                self.map.scatter_matrix(&full, Coupling::Tangent, sink);
            }
        }
    }
}
