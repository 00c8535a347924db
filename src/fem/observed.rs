//! What an observer reads of the mechanism at each converged state: every element's axial
//! force N and its stresses (MODEL.md §4), in limb and element order. The sweep's
//! recorder keeps their extremes at every step, and evaluating them is an element pass
//! of its own. A lockstep batch computes them for its W cases at once in lanes
//! ([`super::stress_lanes`]) and leaves each case's values here, tagged by the state they
//! belong to; a state without them is evaluated on demand by the scalar code. Both give
//! the same bits: the lanes run the scalar gather, N and `stress_at` operation for
//! operation.

use super::element::Vec12;
use super::model::Frozen;
use super::stress::ElementStress;

/// The elements' (N, stresses) at the state `q`, bit for bit; none while `q` is empty
/// (until set, and after a new time unit).
#[derive(Debug, Clone, Default)]
pub struct ObservedStresses {
    q: Vec<f64>,
    values: Vec<(f64, ElementStress)>,
}

impl ObservedStresses {
    /// Forgets the values (a new time unit's frozen elements).
    pub fn invalidate(&mut self) {
        self.q.clear();
    }

    /// Starts the values of state `q` (then [`Self::push`] each element's in order).
    pub fn begin(&mut self, q: impl Iterator<Item = f64>) {
        self.q.clear();
        self.q.extend(q);
        self.values.clear();
    }

    pub fn push(&mut self, n: f64, stress: ElementStress) {
        self.values.push((n, stress));
    }

    /// The values at `q` (bit for bit the state they were set at), if these are they.
    pub fn at(&self, q: &[f64]) -> Option<&[(f64, ElementStress)]> {
        let same = !self.q.is_empty()
            && self.q.len() == q.len()
            && self
                .q
                .iter()
                .zip(q)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        same.then_some(&self.values[..])
    }
}

/// `visit(limb, N, stresses)` for every element of `frozen` at `q`, limb by limb in
/// element order: from `cache` when it holds `q`, otherwise computed (N with the
/// nonlinear strain when `nonlinear`).
pub fn visit_element_stresses(
    frozen: &Frozen,
    nonlinear: bool,
    cache: &ObservedStresses,
    q: &[f64],
    mut visit: impl FnMut(usize, f64, ElementStress),
) {
    if let Some(values) = cache.at(q) {
        let mut values = values.iter();
        for (i, limb) in frozen.limbs.iter().enumerate() {
            // Elements first: zip then stops without taking the next limb's value.
            for (_, &(n, stress)) in limb.elements.iter().zip(values.by_ref()) {
                visit(i, n, stress);
            }
        }
        return;
    }
    for (i, limb) in frozen.limbs.iter().enumerate() {
        limb.visit_locals(q, |e, d: &Vec12| {
            let n = e.matrices.axial_force(d, nonlinear);
            visit(i, n, e.matrices.stress_at(d, n));
        });
    }
}
