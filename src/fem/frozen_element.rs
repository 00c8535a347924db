//! One element of a limb frozen for a time unit: its part (cylinder or piston), node
//! positions, matrices and map, how its matrices are assembled onto the system
//! (interior elements by frame products, the others through their map; MODEL.md §5), and
//! its share of the Newton restoring force with D = d_m M + d_k K_L summed into its
//! matrices once per unit.

use super::element::{Coupling, ElementMatrices, Mat12, Vec12, group_mul_from, plus_axial_part};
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
    /// D_e and K_b + D_e summed for the run's D ([`FrozenElement::presum`]), in place:
    /// for no D until then and again whenever the element's matrices change.
    pub presummed: Presummed,
}

/// An element's linear restoring matrices for one D = d_m M + d_k K_L (MODEL.md §8: D
/// acts on the linear map's δ), summed once per unit instead of at every Newton residual:
/// D_e = d_m M_e + d_k K_L and K_b + D_e, both within the element's DOF groups.
#[derive(Debug, Clone)]
pub struct Presummed {
    /// The D they are summed for; none: not summed (the matrices mean nothing).
    pub d: Option<Dynamic>,
    pub dynamic: Mat12,
    /// K_b + D_e: with N (s_ax + Gδ) the whole f_int(δ) + D_e δ where D acts on δ itself.
    pub restoring: Mat12,
}

impl Presummed {
    /// Not summed, all zero.
    pub const ZERO: Presummed = Presummed {
        d: None,
        dynamic: [[0.0; 12]; 12],
        restoring: [[0.0; 12]; 12],
    };
}

impl FrozenElement {
    /// Sums D_e and K_b + D_e for `d` in place, unless they are held for it already.
    pub fn presum(&mut self, d: Dynamic) {
        if self.presummed.d == Some(d) {
            return;
        }
        let (m, k, p) = (&self.mass, &self.matrices, &mut self.presummed);
        for i in 0..12 {
            for j in 0..12 {
                p.dynamic[i][j] = d.d_m * m[i][j] + d.d_k * k.k_l[i][j];
                p.restoring[i][j] = k.k_b[i][j] + p.dynamic[i][j];
            }
        }
        p.d = Some(d);
    }

    /// The pre-summed matrices, when they are for `d`.
    fn presummed_for(&self, d: Dynamic) -> Option<&Presummed> {
        (self.presummed.d == Some(d)).then_some(&self.presummed)
    }

    /// The nonlinear `f_int(δ) + D_e δ` from N and Gδ already computed, for an element whose
    /// δ is the linear map's (D acts on the same vector): `(K_b + D_e) δ + N (s_ax + Gδ)`
    /// in one group product when pre-summed for `d`.
    pub fn restoring_force(&self, d: Dynamic, delta: &Vec12, n: f64, gd: &Vec12) -> Vec12 {
        let Some(p) = self.presummed_for(d) else {
            let mut f = self.matrices.nonlinear_internal_force(delta, n, gd);
            self.add_dynamic(d, delta, &mut f);
            return f;
        };
        plus_axial_part(group_mul_from::<0>(&p.restoring, delta), n, gd)
    }

    /// `f += (d_m M_e + d_k K_L) y`: the element's share of D = a0 M + a1 C.
    pub fn add_dynamic(&self, d: Dynamic, y: &Vec12, f: &mut Vec12) {
        if let Some(p) = self.presummed_for(d) {
            let m = group_mul_from::<0>(&p.dynamic, y);
            for i in 0..12 {
                f[i] += m[i];
            }
            return;
        }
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
