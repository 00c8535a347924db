//! The change of the tangent stiffness within a time unit, ΔK x = (K_T(q) − K_T(q_ref)) x,
//! element by element (MODEL.md §9: a tangent vector's step solves K*_exact δq' = rhs on
//! the unit's factorisation of K_T(q_ref) + D, i.e. (F + ΔK) δq' = rhs; the refinement
//! needs only ΔK, every step, two or three times).
//!
//! Per element, K_T(δ) = K_b + N(δ) G + (EA/L) b bᵀ with b = s_ax + G δ, so K_b (and D)
//! cancel: ΔK_e y = (N − N_ref) G y + (EA/L) (b (bᵀy) − b_ref (b_refᵀy)). N and b are
//! cached per state (the current q and the reference q_ref of the factorisation); the
//! first product at a new q computes them in the same pass.
//!
//! With the second-order joint map (MODEL.md §5) the two end elements of each limb have a
//! map J = R + H q that moves with q, and the joint stiffness H : f_net moves with q and
//! with the load: there K_b does not cancel, so their share is the difference of the
//! two full products ([`super::ends`]), with each state's own end-node loads.

use super::element::{AXIAL_SELECTOR, GROUPS, Vec12, dot, group_mul};
use super::ends::{EndsAt, JointLoads};
use super::model::{Frozen, MechanismModel};

/// One element's axial force and b at one state.
#[derive(Debug, Clone, Copy)]
struct AxialState {
    n: f64,
    b: Vec12,
}

/// An element's states and its EA/L.
#[derive(Debug, Clone, Copy)]
struct ElementChange {
    current: AxialState,
    reference: AxialState,
    ea_l: f64,
}

/// ΔK of one time unit between the reference state and the last state it was applied at.
#[derive(Debug, Clone, Default)]
pub struct TangentChange {
    /// The unit (its frozen time) the entries belong to.
    unit: Option<f64>,
    current: Vec<f64>,
    reference: Vec<f64>,
    /// The end-node loads of each state (part of its key).
    current_loads: Option<JointLoads>,
    reference_loads: Option<JointLoads>,
    elements: Vec<ElementChange>,
    /// Each limb's ends at each state (second-order map only).
    current_ends: Vec<Option<EndsAt>>,
    reference_ends: Vec<Option<EndsAt>>,
}

/// Whether two load sets are the same bit for bit.
fn same_loads(a: &Option<JointLoads>, b: &JointLoads) -> bool {
    a.as_ref().is_some_and(|a| {
        same_bits(
            a.as_flattened().as_flattened(),
            b.as_flattened().as_flattened(),
        )
    })
}

fn axial_state(e: &super::limb::FrozenElement, delta: &Vec12) -> AxialState {
    let (n, gd) = e.matrices.axial_force_and_g_delta(delta);
    AxialState {
        n,
        b: std::array::from_fn(|i| AXIAL_SELECTOR[i] + gd[i]),
    }
}

/// Whether `a` and `b` hold the same numbers bit for bit (a cache key: the state cached
/// or another), in blocks without an early exit, so that it vectorises.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.chunks(8).zip(b.chunks(8)).all(|(x, y)| {
            x.iter()
                .zip(y)
                .fold(true, |same, (p, q)| same & (p.to_bits() == q.to_bits()))
        })
}

impl TangentChange {
    /// Forgets everything (a new time unit: new element matrices).
    pub fn invalidate(&mut self) {
        self.unit = None;
    }

    /// `out = (K_T(q) − K_T(q_ref)) x` at the unit `frozen` (0 when linear), each
    /// state's K_T with its own end-node loads (`loads`, `loads_ref`).
    #[allow(clippy::too_many_arguments)]
    pub fn mul(
        &mut self,
        model: &MechanismModel,
        frozen: &Frozen,
        q: &[f64],
        q_ref: &[f64],
        (loads, loads_ref): (&JointLoads, &JointLoads),
        x: &[f64],
        out: &mut [f64],
    ) {
        out.fill(0.0);
        if !model.nonlinear {
            return;
        }
        if self.unit != Some(frozen.time) {
            self.elements.clear();
            self.elements.extend(frozen.elements().map(|e| {
                let state = AxialState {
                    n: 0.0,
                    b: AXIAL_SELECTOR,
                };
                ElementChange {
                    current: state,
                    reference: state,
                    ea_l: e.matrices.element.axial_rigidity() / e.matrices.element.length,
                }
            }));
            self.unit = Some(frozen.time);
            self.current.clear();
            self.reference.clear();
            self.current_loads = None;
            self.reference_loads = None;
        }
        let ends_at = |q: &[f64], loads: &JointLoads| -> Vec<Option<EndsAt>> {
            let limbs = frozen.limbs.iter().enumerate();
            limbs
                .map(|(i, l)| l.joints.as_ref().map(|j| l.ends_at(j, q, &loads[i], true)))
                .collect()
        };
        if !same_bits(&self.reference, q_ref) || !same_loads(&self.reference_loads, loads_ref) {
            let mut k = 0;
            for limb in &frozen.limbs {
                limb.visit_locals(q_ref, |e, delta| {
                    self.elements[k].reference = axial_state(e, delta);
                    k += 1;
                });
            }
            self.reference.clear();
            self.reference.extend_from_slice(q_ref);
            self.reference_ends = ends_at(q_ref, loads_ref);
            self.reference_loads = Some(*loads_ref);
        }
        let fresh = !same_bits(&self.current, q) || !same_loads(&self.current_loads, loads);
        let product = |entry: &ElementChange, e: &super::limb::FrozenElement, y: &Vec12| -> Vec12 {
            let (now, then) = (&entry.current, &entry.reference);
            let gy = group_mul(&e.matrices.g, &GROUPS[2..], y);
            let (by, by_ref) = (entry.ea_l * dot(&now.b, y), entry.ea_l * dot(&then.b, y));
            let dn = now.n - then.n;
            std::array::from_fn(|i| dn * gy[i] + (by * now.b[i] - by_ref * then.b[i]))
        };
        let mut k = 0;
        for limb in &frozen.limbs {
            // The end elements of a second-order limb are not in this pass (below).
            let (first, ends) = (k, limb.end_elements());
            let skip = |k: usize| limb.joints.is_some() && ends.contains(&(k - first));
            if fresh {
                // The state's N and b in the same pass as the product.
                limb.element_pass([q, x], out, |e, [delta, y]| {
                    let entry = &mut self.elements[k];
                    k += 1;
                    entry.current = axial_state(e, delta);
                    if skip(k - 1) {
                        [0.0; 12]
                    } else {
                        product(entry, e, y)
                    }
                });
            } else {
                limb.element_pass([x], out, |e, [y]| {
                    k += 1;
                    if skip(k - 1) {
                        [0.0; 12]
                    } else {
                        product(&self.elements[k - 1], e, y)
                    }
                });
            }
        }
        if fresh {
            self.current.clear();
            self.current.extend_from_slice(q);
            self.current_ends = ends_at(q, loads);
            self.current_loads = Some(*loads);
        }
        for (i, limb) in frozen.limbs.iter().enumerate() {
            let (Some(joints), Some(now), Some(then)) =
                (&limb.joints, &self.current_ends[i], &self.reference_ends[i])
            else {
                continue;
            };
            limb.add_end_tangent_mul(joints, now, x, 1.0, out);
            limb.add_end_tangent_mul(joints, then, x, -1.0, out);
        }
    }
}
