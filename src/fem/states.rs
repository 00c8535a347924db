//! The elements' states at one q, as the tangent refinement's ΔK products need them
//! ([`super::tangent_change`]): each element's axial force N and b = s_ax + Gδ, each
//! second-order limb's ends (e, H q, Λ e) and its end elements' forces there, and the key
//! of the state (q and its end-node loads).
//!
//! The restoring force computes all of them on its way (the same functions, so the same
//! bits), and the Newton iterate a step converges at is the last one whose restoring force
//! was evaluated (the residual test ends every converged step, solve::step). So the
//! force pass records them ([`ForceStates`], [`StatesLanes`]) once a tangent vector asks
//! for them, and the refinement's first product of a step finds its state cached instead
//! of computing it again.

use super::element::{AXIAL_SELECTOR, Vec12};
use super::joint::JointAt;
use crate::mechanism::geometry::LIMBS;
use crate::solve::lanes::Lanes;

/// The limb's own load vector Q_i (MODEL.md §6) at its two end nodes, global (u, θ):
/// `[limb][0]` node 0, `[limb][1]` node N. Only what the joint map's quadratic part
/// multiplies: the load's share `(H_i q)ᵀ Q_i` of `Q(q) = Σ J_iᵀ Q_i + R_0ᵀ Q_0`. Part of
/// a state's key: the joint stiffness `H : f_net` moves with it.
pub type JointLoads = [[[f64; 6]; 2]; LIMBS];

/// A limb's ends at one state q: e and H q, and Λ e in the limb frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndState {
    pub at: [JointAt; 2],
    pub offset: [[f64; 6]; 2],
}

/// One element's axial force and b at one state.
#[derive(Debug, Clone, Copy)]
pub(super) struct AxialState {
    pub(super) n: f64,
    pub(super) b: Vec12,
}

impl AxialState {
    /// From N and Gδ: b = s_ax + Gδ.
    pub(super) fn of(n: f64, gd: &Vec12) -> Self {
        AxialState {
            n,
            b: std::array::from_fn(|i| AXIAL_SELECTOR[i] + gd[i]),
        }
    }
}

/// One state's cache key: the state and its end-node loads.
#[derive(Debug, Clone, Default)]
pub(super) struct Key {
    q: Vec<f64>,
    loads: Option<JointLoads>,
}

impl Key {
    pub(super) fn holds(&self, q: &[f64], loads: &JointLoads) -> bool {
        same_bits(&self.q, q)
            && self.loads.as_ref().is_some_and(|l| {
                same_bits(
                    l.as_flattened().as_flattened(),
                    loads.as_flattened().as_flattened(),
                )
            })
    }

    /// No state held (its storage kept).
    pub(super) fn clear(&mut self) {
        self.q.clear();
        self.loads = None;
    }

    pub(super) fn set(&mut self, q: &[f64], loads: &JointLoads) {
        self.set_from(q.iter().copied(), loads);
    }

    /// [`Self::set`] from the state's values in order (one lane of a lane vector).
    pub(super) fn set_from(&mut self, q: impl Iterator<Item = f64>, loads: &JointLoads) {
        self.q.clear();
        self.q.extend(q);
        self.loads = Some(*loads);
    }
}

/// Whether `a` and `b` hold the same numbers bit for bit (a cache key: the state cached
/// or another), compared as their bit patterns in one memory comparison.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    as_bits(a) == as_bits(b)
}

/// The bit patterns of `v`, as `f64::to_bits` gives them one by one.
fn as_bits(v: &[f64]) -> &[u64] {
    // SAFETY: f64 and u64 have the same size and alignment and every bit pattern is a
    // valid u64; the slice borrows `v` for its lifetime.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u64>(), v.len()) }
}

/// Every element's state and each limb's ends at one state q (the key), as a force pass
/// or a fresh ΔK product left them.
#[derive(Debug, Clone, Default)]
pub struct ForceStates {
    pub(super) key: Key,
    /// Element by element, limb by limb.
    pub(super) axial: Vec<AxialState>,
    /// Per limb, under the second-order map: its ends and its end elements' local forces
    /// at their end nodes (before damping), from which the joint stiffness follows.
    pub(super) ends: Vec<Option<(EndState, [[f64; 6]; 2])>>,
}

impl ForceStates {
    /// No state held (a new unit), the storage kept.
    pub(super) fn clear(&mut self) {
        self.key.clear();
        self.axial.clear();
        self.ends.clear();
    }

    /// A pass at (q, its loads) begins: nothing of the last state kept.
    pub(super) fn begin(&mut self, q: &[f64], loads: &JointLoads) {
        self.key.set(q, loads);
        self.axial.clear();
        self.ends.clear();
    }
}

/// One element's N and b at both states of the refinement (the current and the
/// factorisation's), and its EA/L, on W lanes.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
pub(super) struct StatesLanes<const W: usize> {
    pub(super) now_b: [Lanes<W>; 12],
    pub(super) then_b: [Lanes<W>; 12],
    pub(super) now_n: Lanes<W>,
    pub(super) then_n: Lanes<W>,
    pub(super) ea_l: Lanes<W>,
}

impl<const W: usize> StatesLanes<W> {
    pub(super) const ZERO: Self = StatesLanes {
        now_b: [[0.0; W]; 12],
        then_b: [[0.0; W]; 12],
        now_n: [0.0; W],
        then_n: [0.0; W],
        ea_l: [0.0; W],
    };

    /// The current state from N and Gδ per lane: b = s_ax + Gδ (the scalar
    /// [`AxialState::of`]).
    #[inline(always)]
    pub(super) fn set_now(&mut self, n: Lanes<W>, gd: &[Lanes<W>; 12]) {
        self.now_n = n;
        for i in 0..12 {
            for w in 0..W {
                self.now_b[i][w] = AXIAL_SELECTOR[i] + gd[i][w];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::same_bits;

    /// A key compares bit patterns: −0 is not 0, a NaN equals its own bits, and the
    /// lengths must agree.
    #[test]
    fn keys_compare_bit_patterns() {
        let q = [1.5, -0.0, f64::NAN, 3e-300];
        assert!(same_bits(&q, &q.clone()));
        assert!(!same_bits(&q, &[1.5, 0.0, f64::NAN, 3e-300]));
        assert!(!same_bits(&q, &q[..3]));
        let mut moved = q;
        moved[3] = f64::from_bits(moved[3].to_bits() + 1);
        assert!(!same_bits(&q, &moved));
    }
}
