//! K*_exact = K_T(q) + D applied element by element, with what does not change between
//! the products of one state cached (MODEL.md §9: a tangent vector's refinement applies
//! K*_exact at the converged q' two or three times per step, every step).
//!
//! Per element and time unit: `H = K_b + d_k K_L + d_m M_e` (group-structured); per
//! state q: the axial force N and `b = s_ax + Gδ`. A product is then
//! `H y + N G y + (EA/L) b (bᵀ y)` on one gathered vector, where the plain product
//! gathers two and rebuilds Gδ, N and D's two parts every time.

use super::element::{AXIAL_SELECTOR, GROUPS, Mat12, Vec12, dot, group_mul};
use super::model::{Frozen, MechanismModel};
use crate::solve::system::Dynamic;

/// One element's share of K*_exact.
#[derive(Debug, Clone)]
struct ElementEffective {
    h: Mat12,
    n: f64,
    ea_l: f64,
    b: Vec12,
}

/// K*_exact at one state of one time unit.
#[derive(Debug, Clone, Default)]
pub struct EffectiveCache {
    /// The unit (its frozen time), D and the state the entries hold, if any.
    unit: Option<(f64, Dynamic)>,
    q: Vec<f64>,
    elements: Vec<ElementEffective>,
}

impl EffectiveCache {
    /// Forgets everything (a new time unit: new element matrices).
    pub fn invalidate(&mut self) {
        self.unit = None;
    }

    /// Makes the entries hold K*_exact at (`frozen`, `d`, `q`).
    fn prepare(&mut self, model: &MechanismModel, frozen: &Frozen, q: &[f64], d: Dynamic) {
        if self.unit != Some((frozen.time, d)) {
            self.elements.clear();
            self.elements.extend(frozen.elements().map(|e| {
                let (k_b, k_l, m) = (&e.matrices.k_b, &e.matrices.k_l, &e.mass);
                ElementEffective {
                    h: std::array::from_fn(|i| {
                        std::array::from_fn(|j| k_b[i][j] + d.d_k * k_l[i][j] + d.d_m * m[i][j])
                    }),
                    n: 0.0,
                    ea_l: e.matrices.element.axial_rigidity() / e.matrices.element.length,
                    b: AXIAL_SELECTOR,
                }
            }));
            self.unit = Some((frozen.time, d));
            self.q.clear();
        }
        // Linear: N = 0 and b = s_ax at every state, as set above.
        if model.nonlinear && self.q != q {
            let mut k = 0;
            for limb in &frozen.limbs {
                limb.visit_locals(q, |e, delta| {
                    let entry = &mut self.elements[k];
                    let gd = group_mul(&e.matrices.g, &GROUPS[2..], delta);
                    entry.n = e.matrices.axial_force(delta, true);
                    entry.b = std::array::from_fn(|i| AXIAL_SELECTOR[i] + gd[i]);
                    k += 1;
                });
            }
            self.q.clear();
            self.q.extend_from_slice(q);
        }
    }

    /// `out = (K_T(q) + D) x`.
    pub fn mul(
        &mut self,
        model: &MechanismModel,
        frozen: &Frozen,
        q: &[f64],
        x: &[f64],
        d: Dynamic,
        out: &mut [f64],
    ) {
        self.prepare(model, frozen, q, d);
        out.fill(0.0);
        let mut k = 0;
        for limb in &frozen.limbs {
            limb.element_pass([x], out, |e, [y]| {
                let entry = &self.elements[k];
                k += 1;
                let mut f = group_mul(&entry.h, &GROUPS, y);
                let gy = group_mul(&e.matrices.g, &GROUPS[2..], y);
                let by = entry.ea_l * dot(&entry.b, y);
                for i in 0..12 {
                    f[i] += entry.n * gy[i] + by * entry.b[i];
                }
                f
            });
        }
        model.lumped_mass_mul(frozen, d.d_m, x, out);
    }
}
