//! The elements' axial forces and stresses of W cases of one mesh at a converged state,
//! each value a lane: what the sweep's recorder reads at every step ([`super::observed`]),
//! prepared by a lockstep batch. The gather of each element's local displacements δ_e =
//! A_e q (plus the second-order ends' offsets), N and the stresses run on lanes in the
//! scalar `visit_locals`, `axial_force` and `stress_at` order (IEEE division and square
//! root are correctly rounded in either; `hypot` is the scalar call per lane), so every
//! value is bit for bit the case's own.

use super::element_lanes::ElementLanes;
use super::pass_lanes::LimbLanes;
use super::stress::ElementStress;
use crate::solve::lanes::Lanes;

/// One element's N and stresses (|N|/A + E c |κ|, T c/J, von Mises) on lanes.
#[derive(Debug, Clone, Copy)]
pub struct StressLanes<const W: usize> {
    pub n: Lanes<W>,
    pub normal: Lanes<W>,
    pub shear: Lanes<W>,
    pub equivalent: Lanes<W>,
}

impl<const W: usize> StressLanes<W> {
    pub const ZERO: Self = StressLanes {
        n: [0.0; W],
        normal: [0.0; W],
        shear: [0.0; W],
        equivalent: [0.0; W],
    };

    /// Lane l as the scalar code's (N, stresses).
    pub fn lane(&self, l: usize) -> (f64, ElementStress) {
        let stress = ElementStress {
            normal: self.normal[l],
            shear: self.shear[l],
            equivalent: self.equivalent[l],
        };
        (self.n[l], stress)
    }
}

impl<const W: usize> LimbLanes<W> {
    /// `out[e]` = N_e and the stresses of each element on every lane at δ_e = A_e q plus
    /// `ends[j]` (limb frame) at the end nodes under the second-order joint map. On
    /// x86-64 with AVX2 the loops are compiled for it (no FMA: the bits stay the scalar
    /// code's).
    pub fn element_stresses(
        &self,
        q: &[Lanes<W>],
        ends: Option<&[[Lanes<W>; 6]; 2]>,
        out: &mut [StressLanes<W>],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.element_stresses_avx2(q, ends, out) };
        }
        self.element_stresses_any(q, ends, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn element_stresses_avx2(
        &self,
        q: &[Lanes<W>],
        ends: Option<&[[Lanes<W>; 6]; 2]>,
        out: &mut [StressLanes<W>],
    ) {
        self.element_stresses_any(q, ends, out)
    }

    #[inline(always)]
    fn element_stresses_any(
        &self,
        q: &[Lanes<W>],
        ends: Option<&[[Lanes<W>; 6]; 2]>,
        out: &mut [StressLanes<W>],
    ) {
        let last = self.elements.len() - 1;
        let mut left = self.gather(&self.nodes[0], q);
        for (e, (element, slot)) in self.elements.iter().zip(out.iter_mut()).enumerate() {
            let right = self.gather(&self.nodes[e + 1], q);
            let mut d = [[0.0; W]; 12];
            d[..6].copy_from_slice(&left);
            d[6..].copy_from_slice(&right);
            // As the scalar `FrozenLimb::visit_locals`: the first element's first node,
            // then the last element's second node.
            if let Some(offsets) = ends {
                if e == 0 {
                    (0..6).for_each(|i| (0..W).for_each(|w| d[i][w] += offsets[0][i][w]));
                }
                if e == last {
                    (0..6).for_each(|i| (0..W).for_each(|w| d[6 + i][w] += offsets[1][i][w]));
                }
            }
            let (n, _) = element.axial_force_and_g_delta(&d);
            *slot = stresses(element, &d, n);
            left = right;
        }
    }
}

/// The scalar `ElementMatrices::stress_at` on lanes, operation for operation (its
/// `curvature` at ξ = 0 and 1, `hypot` per lane, the larger end from 0).
#[inline(always)]
fn stresses<const W: usize>(
    e: &ElementLanes<W>,
    d: &[Lanes<W>; 12],
    n: Lanes<W>,
) -> StressLanes<W> {
    let l = e.length;
    let mut bending = [0.0; W];
    for xi in [0.0, 1.0] {
        let (a, b, c, f) = (
            -6.0 + 12.0 * xi,
            -4.0 + 6.0 * xi,
            6.0 - 12.0 * xi,
            -2.0 + 6.0 * xi,
        );
        let mut curvature = [[0.0; W]; 2];
        for w in 0..W {
            let (b, f) = (b * l[w], f * l[w]);
            let v = a * d[1][w] + b * d[5][w] + c * d[7][w] + f * d[11][w];
            let u = a * d[2][w] - b * d[4][w] + c * d[8][w] - f * d[10][w];
            curvature[0][w] = v / (l[w] * l[w]);
            curvature[1][w] = u / (l[w] * l[w]);
        }
        for w in 0..W {
            bending[w] = f64::max(bending[w], curvature[0][w].hypot(curvature[1][w]));
        }
    }
    let mut out = StressLanes {
        n,
        ..StressLanes::ZERO
    };
    for w in 0..W {
        let c = e.outer_radius[w];
        let axial = n[w].abs() / e.area[w];
        let normal = axial + e.youngs_modulus[w] * c * bending[w];
        let shear = e.shear_modulus[w] * c * ((d[9][w] - d[3][w]) / l[w]).abs();
        out.normal[w] = normal;
        out.shear[w] = shear;
        out.equivalent[w] = (normal * normal + 3.0 * shear * shear).sqrt();
    }
    out
}
