//! The change of the tangent stiffness within a time unit, ΔK x = (K_T(q) − K_T(q_ref)) x,
//! element by element (MODEL.md §9: a tangent vector's step solves K*_exact δq' = rhs on
//! the unit's factorisation of K_T(q_ref) + D, i.e. (F + ΔK) δq' = rhs; the refinement
//! needs only ΔK, every step, two or three times).
//!
//! Per element, K_T(δ) = K_b + N(δ) G + (EA/L) b bᵀ with b = s_ax + G δ, so K_b (and D)
//! cancel: ΔK_e y = (N − N_ref) G y + (EA/L) (b (bᵀy) − b_ref (b_refᵀy)). N and b are
//! cached per state (the current q and the reference q_ref of the factorisation); the
//! first product at a new q computes them in the same pass, unless the restoring force
//! recorded them at that q ([`super::states`]: a converged step's last Newton iterate).
//!
//! With the second-order joint map (MODEL.md §5) the two end elements of a limb have a
//! map J = R + H q that moves with q: there `J_qᵀ K_q J_q − J_rᵀ K_r J_r` keeps K_b, and
//! the joint stiffness H : f_net moves with q and with the load. Each state keeps its end
//! state and joint stiffness with its own end-node loads (part of its cache key).

use super::element::{AXIAL_SELECTOR, Vec12, dot, group_mul_from};
use super::ends::{EndState, JointLoads, JointStiffness, add_at_end, at_end, end_of};
use super::joint::{to_global, to_local};
use super::limb::FrozenElement;
use super::model::{Frozen, MechanismModel};
use super::states::{AxialState, ForceStates, Key};

/// An element's reference state and its EA/L.
#[derive(Debug, Clone, Copy)]
pub(super) struct ElementChange {
    pub(super) reference: AxialState,
    pub(super) ea_l: f64,
}

/// A second-order limb's ends at one state.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ends {
    pub(super) state: EndState,
    pub(super) stiffness: [JointStiffness; 2],
}

/// ΔK of one time unit between the reference state and the last state it was applied at
/// (or the last restoring force was evaluated at, once recording: [`states`]).
#[derive(Debug, Clone, Default)]
pub struct TangentChange {
    /// The unit (its frozen time) the entries belong to.
    unit: Option<f64>,
    reference: Key,
    elements: Vec<ElementChange>,
    reference_ends: Vec<Option<Ends>>,
    /// The current state: its elements' N and b, its ends and end forces.
    current: ForceStates,
    /// Each limb's joint stiffness at the current state (none: no second-order map),
    /// computed from `current`'s end forces when `stiffness_due`.
    current_stiffness: Vec<Option<[JointStiffness; 2]>>,
    stiffness_due: bool,
    /// Whether the restoring force records its states here (set by the first product).
    recording: bool,
    /// Products that computed their state afresh (what the recording saves: tests).
    fresh_passes: u64,
}

fn axial_state(e: &FrozenElement, delta: &Vec12) -> AxialState {
    let (n, gd) = e.matrices.axial_force_and_g_delta(delta);
    AxialState::of(n, &gd)
}

/// ΔK_e y of an element whose map is the same at both states (K_b cancels).
fn change_mul(now: &AxialState, entry: &ElementChange, e: &FrozenElement, y: &Vec12) -> Vec12 {
    let then = &entry.reference;
    let gy = group_mul_from::<2>(&e.matrices.g, y);
    let (by, by_ref) = (entry.ea_l * dot(&now.b, y), entry.ea_l * dot(&then.b, y));
    let dn = now.n - then.n;
    std::array::from_fn(|i| dn * gy[i] + (by * now.b[i] - by_ref * then.b[i]))
}

/// K_T,e y = K_b y + N G y + (EA/L) b (bᵀy) at one state.
fn tangent_mul(state: &AxialState, ea_l: f64, e: &FrozenElement, y: &Vec12) -> Vec12 {
    let mut out = group_mul_from::<1>(&e.matrices.k_b, y);
    let gy = group_mul_from::<2>(&e.matrices.g, y);
    let by = ea_l * dot(&state.b, y);
    for i in 0..12 {
        out[i] += state.n * gy[i] + by * state.b[i];
    }
    out
}

impl TangentChange {
    /// Forgets everything (a new time unit: new element matrices).
    pub fn invalidate(&mut self) {
        self.unit = None;
    }

    /// A new unit: element slots, no state cached.
    fn begin(&mut self, frozen: &Frozen) {
        self.elements.clear();
        self.elements
            .extend(frozen.elements().map(|e| ElementChange {
                reference: AxialState {
                    n: 0.0,
                    b: AXIAL_SELECTOR,
                },
                ea_l: e.matrices.element.axial_rigidity() / e.matrices.element.length,
            }));
        self.unit = Some(frozen.time);
        self.current.clear();
        self.reference.clear();
    }

    /// Where a restoring force of `frozen`'s unit at (q, its loads) records its states,
    /// once a product has asked for them (a run without tangent vectors records nothing):
    /// they are the current state from then on, the joint stiffness due from their forces.
    pub(super) fn recorder(
        &mut self,
        frozen: &Frozen,
        q: &[f64],
        loads: &JointLoads,
    ) -> Option<&mut ForceStates> {
        if !self.recording {
            return None;
        }
        if self.unit != Some(frozen.time) {
            self.begin(frozen);
        }
        self.current.begin(q, loads);
        self.stiffness_due = true;
        Some(&mut self.current)
    }

    /// N and b of every element, and each limb's ends, at the reference state.
    fn set_reference(&mut self, frozen: &Frozen, q_ref: &[f64], loads: &JointLoads) {
        self.reference_ends.clear();
        let mut k = 0;
        for (i, limb) in frozen.limbs.iter().enumerate() {
            let (first, count) = (k, limb.elements.len());
            let mut forces = [[0.0; 6]; 2];
            limb.visit_locals(q_ref, |e, delta| {
                self.elements[k].reference = axial_state(e, delta);
                if let (Some(_), Some(j)) = (&limb.joints, end_of(k - first, count)) {
                    forces[j] = at_end(&e.matrices.internal_force(delta, true).0, j);
                }
                k += 1;
            });
            self.reference_ends
                .push(limb.joints.as_ref().map(|joints| Ends {
                    state: limb.end_state(joints, q_ref),
                    stiffness: limb.joint_stiffness(joints, &forces, &loads[i]),
                }));
        }
        self.reference.set(q_ref, loads);
    }

    /// The reference state of `frozen`'s unit at (q_ref, its loads), set here when it is
    /// not what is cached (the lane kernel reads it: `fem::tangent_change_lanes`); true
    /// when it was set anew.
    pub(super) fn reference_at(
        &mut self,
        frozen: &Frozen,
        q_ref: &[f64],
        loads_ref: &JointLoads,
    ) -> bool {
        if self.unit != Some(frozen.time) {
            self.begin(frozen);
        }
        if self.reference.holds(q_ref, loads_ref) {
            return false;
        }
        self.set_reference(frozen, q_ref, loads_ref);
        true
    }

    /// How many products computed their current state afresh, not from the cache or a
    /// restoring force's record.
    pub fn fresh_passes(&self) -> u64 {
        self.fresh_passes
    }

    /// Every element's entry (limb by limb) and each limb's reference ends.
    pub(super) fn reference(&self) -> (&[ElementChange], &[Option<Ends>]) {
        (&self.elements, &self.reference_ends)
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
        self.recording = true;
        self.reference_at(frozen, q_ref, loads_ref);
        let fresh = !self.current.key.holds(q, loads);
        if fresh {
            self.fresh_passes += 1;
            self.current.begin(q, loads);
            self.current_stiffness.clear();
        } else if self.stiffness_due {
            self.current_stiffness.clear();
            for (i, (limb, ends)) in frozen.limbs.iter().zip(&self.current.ends).enumerate() {
                self.current_stiffness.push(
                    limb.joints
                        .as_ref()
                        .zip(ends.as_ref())
                        .map(|(joints, (_, forces))| {
                            limb.joint_stiffness(joints, forces, &loads[i])
                        }),
                );
            }
        }
        self.stiffness_due = false;
        let mut k = 0;
        for (i, limb) in frozen.limbs.iter().enumerate() {
            let (first, count) = (k, limb.elements.len());
            let ForceStates { axial, ends, .. } = &mut self.current;
            // The ends at both states, and J x's quadratic share there (second order).
            let computed = match (fresh, &limb.joints) {
                (true, Some(joints)) => Some(limb.end_state(joints, q)),
                _ => None,
            };
            let now: Option<&EndState> = match fresh {
                true => computed.as_ref(),
                false => ends[i].as_ref().map(|(state, _)| state),
            };
            let then = self.reference_ends[i].as_ref().map(|c| &c.state);
            let px = |state: Option<&EndState>, j: usize| match (state, &limb.joints) {
                (Some(s), Some(joints)) => {
                    to_local(&limb.frame, &joints[j].jacobian_mul(&s.at[j], x))
                }
                _ => [0.0; 6],
            };
            let px_now = [px(now, 0), px(now, 1)];
            let px_then = [px(then, 0), px(then, 1)];
            let (mut forces, mut products) = ([[0.0; 6]; 2], [[[0.0; 6]; 2]; 2]);
            let elements = &self.elements;
            let mut kernel = |e: &FrozenElement, linear: Option<&Vec12>, y: &Vec12| -> Vec12 {
                let entry = &elements[k];
                let end = now.and(end_of(k - first, count));
                if let Some(linear) = linear {
                    // The state's N and b in the same pass as the product.
                    let mut delta = *linear;
                    if let (Some(j), Some(s)) = (end, now) {
                        add_at_end(&mut delta, j, &s.offset[j]);
                    }
                    let (n, gd) = e.matrices.axial_force_and_g_delta(&delta);
                    if let (Some(j), Some(_)) = (end, now) {
                        // The end force from the same N and Gδ (computed once).
                        let f = e.matrices.nonlinear_internal_force(&delta, n, &gd);
                        forces[j] = at_end(&f, j);
                    }
                    axial.push(AxialState::of(n, &gd));
                }
                let state = &axial[k];
                k += 1;
                let Some(j) = end else {
                    return change_mul(state, entry, e, y);
                };
                let (mut y_now, mut y_then) = (*y, *y);
                add_at_end(&mut y_now, j, &px_now[j]);
                add_at_end(&mut y_then, j, &px_then[j]);
                let f_now = tangent_mul(state, entry.ea_l, e, &y_now);
                let f_then = tangent_mul(&entry.reference, entry.ea_l, e, &y_then);
                products[0][j] = at_end(&f_now, j);
                products[1][j] = at_end(&f_then, j);
                std::array::from_fn(|r| f_now[r] - f_then[r])
            };
            if fresh {
                limb.element_pass([q, x], out, |e, [d, y]| kernel(e, Some(d), y));
                let joints = limb.joints.as_ref();
                self.current_stiffness
                    .push(joints.map(|joints| limb.joint_stiffness(joints, &forces, &loads[i])));
                ends.push(computed.map(|state| (state, forces)));
            } else {
                limb.element_pass([x], out, |e, [y]| kernel(e, None, y));
            }
            let (Some(joints), Some((now, _)), Some(stiffness), Some(then)) = (
                &limb.joints,
                &self.current.ends[i],
                &self.current_stiffness[i],
                &self.reference_ends[i],
            ) else {
                continue;
            };
            for j in 0..2 {
                let f_now = to_global(&limb.frame, &products[0][j]);
                let f_then = to_global(&limb.frame, &products[1][j]).map(|v| -v);
                joints[j].add_jacobian_transpose(&now.at[j], &f_now, out);
                joints[j].add_jacobian_transpose(&then.state.at[j], &f_then, out);
                let s: JointStiffness = std::array::from_fn(|a| {
                    std::array::from_fn(|b| stiffness[j][a][b] - then.stiffness[j][a][b])
                });
                joints[j].add_contracted_mul(&s, x, out);
            }
        }
    }
}
