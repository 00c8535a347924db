//! The tangent vectors of a batch's cases (MODEL.md §9) riding the lockstep: each lane's
//! vectors step through the scalar [`Tangents`] code in its order — the right-hand sides
//! of the vectors after the first, the refinement's tests and updates, Step 7, the
//! renormalisation — while the first vector's right-hand side M u + C w, every solve (the
//! first one and each correction of the refinement) and the refinement's ΔK products (the
//! system's lane kernel, where it has one) run in lanes. A lane refines until its own test
//! passes; the others are masked. So each case's tangent is bit for bit its run alone.

use super::{Batch, LaneSystem, UnitForces};
use crate::solve::constants::NewmarkConstants;
use crate::solve::lanes::map_lanes;
use crate::solve::rider::Pending;
use crate::solve::tangent::Tangents;
use crate::solve::workspace::Workspace;

/// The lanes' tangent vectors (`None`: that case has none).
pub type LaneTangents<'a, const W: usize> = [Option<&'a mut Tangents>; W];

impl<const W: usize> Batch<W> {
    /// Before a step: each live lane's first vector's right-hand side rhs = M u + C w
    /// (the scalar step forms it beside its Q* product, `mul_two_paired`; each column
    /// is bit for bit its `mul_two`).
    pub(super) fn tangent_right_hand_sides(
        &mut self,
        tangents: &mut LaneTangents<W>,
        k: &NewmarkConstants,
        live: [bool; W],
    ) {
        let mut pending: [Option<Pending>; W] = map_lanes(tangents.each_mut(), |l, t| {
            let t = t.as_deref_mut().filter(|_| live[l])?;
            Some(t.prepare_first(k))
        });
        if pending.iter().all(Option::is_none) {
            return;
        }
        for (l, p) in pending.iter().enumerate() {
            for (i, (u, w)) in self.u.iter_mut().zip(self.w.iter_mut()).enumerate() {
                (u[l], w[l]) = p.as_ref().map_or((0.0, 0.0), |p| (p.u[i], p.w[i]));
            }
        }
        let (u, w) = (&self.u[..], &self.w[..]);
        self.unit
            .mul_two(&self.pattern, u, w, &mut self.m_u, &mut self.c_w);
        for (l, p) in pending.iter_mut().enumerate() {
            if let Some(p) = p {
                let m_u = self.m_u.iter().map(|m| m[l]);
                p.set_right_hand_side(m_u, self.c_w.iter().map(|c| c[l]));
            }
        }
    }

    /// After step `step` (from 0) converged in the live lanes to their `ws.next` at time
    /// t: each lane's vectors through the linearised step, the solves and the ΔK
    /// products in lanes.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn step_tangents<S: LaneSystem<W>>(
        &mut self,
        systems: [&S; W],
        lanes: &mut [&mut Workspace; W],
        tangents: &mut LaneTangents<W>,
        forces: &mut UnitForces<W, S>,
        k: &NewmarkConstants,
        live: [bool; W],
        step: u64,
        t: f64,
    ) {
        let on: [bool; W] = std::array::from_fn(|l| live[l] && tangents[l].is_some());
        let vectors = (0..W)
            .filter(|&l| on[l])
            .filter_map(|l| tangents[l].as_ref().map(|t| t.vectors()))
            .max();
        for v in 0..vectors.unwrap_or(0) {
            let mut first = [false; W];
            let mut targets = [0.0; W];
            let mut vector_of = [false; W];
            for l in (0..W).filter(|&l| on[l]) {
                let tangent = tangents[l].as_deref_mut().expect("on");
                vector_of[l] = v < tangent.vectors();
                first[l] = vector_of[l] && tangent.right_hand_side_of(lanes[l], k, v);
            }
            self.solve_tangents(lanes, tangents, first, true);
            change_products(systems, lanes, tangents, forces, vector_of, true);
            for l in (0..W).filter(|&l| vector_of[l]) {
                targets[l] = tangents[l].as_deref().expect("on").refinement_target();
            }
            let mut refinements = [0u32; W];
            let mut active = vector_of;
            loop {
                for l in 0..W {
                    active[l] &= tangents[l]
                        .as_deref()
                        .is_some_and(|t| t.needs_correction(targets[l], refinements[l]));
                }
                if !active.iter().any(|&a| a) {
                    break;
                }
                self.solve_tangents(lanes, tangents, active, false);
                for l in (0..W).filter(|&l| active[l]) {
                    let tangent = tangents[l].as_deref_mut().expect("active");
                    tangent.apply_correction(refinements[l]);
                    refinements[l] += 1;
                }
                change_products(systems, lanes, tangents, forces, active, false);
            }
            for l in (0..W).filter(|&l| vector_of[l]) {
                let tangent = tangents[l].as_deref_mut().expect("on");
                tangent.finish_vector(k, v, refinements[l]);
            }
        }
        for l in (0..W).filter(|&l| on[l]) {
            let tangent = tangents[l].as_deref_mut().expect("on");
            tangent.renormalise_when_due(systems[l], lanes[l], step + 1, t);
        }
    }

    /// The lane solve of the lanes in `which`: their first solves (`first`) or their
    /// corrections.
    fn solve_tangents(
        &mut self,
        lanes: &mut [&mut Workspace; W],
        tangents: &mut LaneTangents<W>,
        which: [bool; W],
        first: bool,
    ) {
        let vectors = map_lanes(tangents.each_mut(), |l, t| {
            let t = t.as_deref_mut().filter(|_| which[l])?;
            Some(t.solve_target(first))
        });
        self.factor.solve_each(lanes, vectors);
    }
}

/// The refinement's ΔK products of the lanes in `which` (their first residuals, or the
/// products after a correction): by the systems' lane kernel, else each lane's own.
fn change_products<const W: usize, S: LaneSystem<W>>(
    systems: [&S; W],
    lanes: &[&mut Workspace; W],
    tangents: &mut LaneTangents<W>,
    forces: &mut UnitForces<W, S>,
    which: [bool; W],
    first: bool,
) {
    let states = (
        std::array::from_fn(|l| &lanes[l].next.q[..]),
        std::array::from_fn(|l| &lanes[l].factored_at[..]),
    );
    if let Some(unit) = forces.lanes.as_mut() {
        let (mut x, mut out) = ([None; W], [const { None }; W]);
        for (l, t) in tangents.iter_mut().enumerate() {
            if let Some(t) = t.as_deref_mut().filter(|_| which[l]) {
                let (input, output, _) = t.product(first);
                (x[l], out[l]) = (Some(input), Some(output));
            }
        }
        if S::tangent_change_lanes(unit, systems, states, x, out) {
            return;
        }
    }
    for l in (0..W).filter(|&l| which[l]) {
        let tangent = tangents[l].as_deref_mut().expect("which");
        let (x, out, work) = tangent.product(first);
        systems[l].tangent_change_mul(states.0[l], states.1[l], x, out, work);
    }
}
