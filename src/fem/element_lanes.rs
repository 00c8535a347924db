//! One beam element's matrices on W lanes (`[f64; W]`, a case per lane) and its kernels:
//! the group products, N and Gδ, the nonlinear internal force and the restoring force
//! with D pre-summed, each lane in the scalar [`super::element::ElementMatrices`] /
//! [`super::frozen_element::FrozenElement`] order of operations (sums from −0.0, left to
//! right), so that every lane is bit for bit its case's scalar kernel.

use super::element::{AXIAL_SELECTOR, BeamElement, GROUPS};
use crate::solve::lanes::{Lanes, array_of};
use crate::solve::system::Dynamic;

type Vec12<const W: usize> = [Lanes<W>; 12];

/// One element's K_b and G on W lanes, and EA, L.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
pub(super) struct ElementLanes<const W: usize> {
    pub(super) k_b: [[Lanes<W>; 12]; 12],
    pub(super) g: [[Lanes<W>; 12]; 12],
    /// M_e and K_L (the unit's assembly).
    pub(super) mass: [[Lanes<W>; 12]; 12],
    pub(super) k_l: [[Lanes<W>; 12]; 12],
    /// D_e = d_m M_e + d_k K_L and K_b + D_e as each lane's element pre-summed them
    /// (the restoring force: `super::frozen_element::Presummed`).
    pub(super) dynamic: [[Lanes<W>; 12]; 12],
    pub(super) restoring: [[Lanes<W>; 12]; 12],
    pub(super) length: Lanes<W>,
    pub(super) axial_rigidity: Lanes<W>,
    /// A, the outer radius c, E and G, for the stresses (`fem::stress_lanes`).
    pub(super) area: Lanes<W>,
    pub(super) outer_radius: Lanes<W>,
    pub(super) youngs_modulus: Lanes<W>,
    pub(super) shear_modulus: Lanes<W>,
    /// Its nodes' distances from the base joint and whether it is piston material, for
    /// the load's rigid accelerations (`fem::load_lanes`; written every unit).
    pub(super) node_positions: [Lanes<W>; 2],
    pub(super) piston: [bool; W],
    /// The element and D each lane's values were copied from: all of the above are
    /// functions of them, so a refresh skips a lane whose pair is unchanged (a cylinder
    /// element's, every unit).
    pub(super) copied: [Option<(BeamElement, Option<Dynamic>)>; W],
}

/// `m v` on the entries within `groups`, per lane (the scalar `group_mul_from`'s order:
/// each entry from −0.0 over its group in order).
#[inline(always)]
pub(super) fn group_mul<const W: usize>(
    m: &[[Lanes<W>; 12]; 12],
    groups: &[&[usize]],
    v: &Vec12<W>,
) -> Vec12<W> {
    let mut out = [[0.0; W]; 12];
    for group in groups {
        for &i in *group {
            let mut sum = [-0.0; W];
            for &j in *group {
                for w in 0..W {
                    sum[w] += m[i][j][w] * v[j][w];
                }
            }
            out[i] = sum;
        }
    }
    out
}

/// `f + N (s_ax + Gδ)` per lane: the nonlinear internal force's axial part added to a
/// group product.
#[inline(always)]
fn plus_axial_part<const W: usize>(mut f: Vec12<W>, n: Lanes<W>, gd: &Vec12<W>) -> Vec12<W> {
    for i in 0..12 {
        for w in 0..W {
            f[i][w] += n[w] * (AXIAL_SELECTOR[i] + gd[i][w]);
        }
    }
    f
}

impl<const W: usize> ElementLanes<W> {
    /// f_int(δ) = K_b δ + N (s_ax + Gδ), N = EA (ε_lin + δᵀGδ / 2L), per lane.
    #[inline(always)]
    pub(super) fn internal_force(&self, delta: &Vec12<W>) -> Vec12<W> {
        let (n, gd) = self.axial_force_and_g_delta(delta);
        self.internal_force_with(delta, n, &gd)
    }

    /// The nonlinear f_int(δ) = K_b δ + N (s_ax + Gδ) from N and Gδ already computed
    /// per lane (the scalar `nonlinear_internal_force`).
    #[inline(always)]
    pub(super) fn internal_force_with(
        &self,
        delta: &Vec12<W>,
        n: Lanes<W>,
        gd: &Vec12<W>,
    ) -> Vec12<W> {
        plus_axial_part(group_mul(&self.k_b, &GROUPS[1..], delta), n, gd)
    }

    /// f_int(δ) + D_e δ = (K_b + D_e) δ + N (s_ax + Gδ) from N and Gδ per lane, for δ the
    /// linear map's (the scalar `FrozenElement::restoring_force` pre-summed).
    #[inline(always)]
    pub(super) fn restoring_force_with(
        &self,
        delta: &Vec12<W>,
        n: Lanes<W>,
        gd: &Vec12<W>,
    ) -> Vec12<W> {
        plus_axial_part(group_mul(&self.restoring, &GROUPS, delta), n, gd)
    }

    /// N and Gδ per lane (the scalar `axial_force_and_g_delta`).
    #[inline(always)]
    pub(super) fn axial_force_and_g_delta(&self, delta: &Vec12<W>) -> (Lanes<W>, Vec12<W>) {
        let gd = group_mul(&self.g, &GROUPS[2..], delta);
        let mut dot = [-0.0; W];
        for i in 0..12 {
            for w in 0..W {
                dot[w] += delta[i][w] * gd[i][w];
            }
        }
        let n = array_of(|w| {
            let length = self.length[w];
            let linear_strain = (delta[6][w] - delta[0][w]) / length;
            let strain = linear_strain + dot[w] / (2.0 * length);
            self.axial_rigidity[w] * strain
        });
        (n, gd)
    }
}
