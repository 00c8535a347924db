//! Modified Newton of a batch: every lane runs the scalar iteration's own tests and
//! updates ([`crate::solve::step`]'s `newton_residual`, `newton_refactorisation`,
//! `newton_update`, in the scalar order); only the solves are shared. A lane that has
//! converged or diverged is masked: its state no longer changes while the others iterate,
//! so its solve count and its bits are its own. A lane whose step turns to full Newton
//! refactorises its own slot and solves there until the unit ends.

use super::factor::LaneFactor;
use super::{LaneSystem, LaneTangents, UnitForces};
use crate::solve::lanes::map_lanes;
use crate::solve::outcome::Outcome;
use crate::solve::stats::IntegrationStats;
use crate::solve::step::{newton_refactorisation, newton_residual, newton_update, residual_test};
use crate::solve::workspace::Workspace;

/// The restoring force of the active lanes at their iterates `ws.next.q` into their
/// `ws.force`, by the system's lane kernel.
fn restoring_force_lanes<const W: usize, S: LaneSystem<W>>(
    unit: &mut UnitForces<W, S>,
    systems: &[&mut S; W],
    lanes: &mut [&mut Workspace; W],
    active: [bool; W],
) {
    super::gather_next_q(&mut unit.q, lanes);
    let d = std::array::from_fn(|l| lanes[l].coefficients);
    let by_lane: [&S; W] = std::array::from_fn(|l| &*systems[l]);
    let data = unit.lanes.as_mut().expect("called with a lane kernel");
    S::restoring_force_lanes(data, by_lane, &unit.q, d, &mut unit.out);
    for (l, ws) in lanes.iter_mut().enumerate() {
        if active[l] {
            for (f, o) in ws.force.iter_mut().zip(unit.out.iter()) {
                *f = o[l];
            }
        }
    }
}

/// Newton from each live lane's predictor (`ws.next.q`) with its residual floor; per lane
/// the solves taken or how the step failed (`None` for a lane not live). A lane's tangent
/// right-hand side formed before the step is solved beside its first Newton solve, and
/// put back to be solved after the step when its lane refactorises (the scalar `newton`).
#[allow(clippy::too_many_arguments)]
pub fn newton<const W: usize, S: LaneSystem<W>>(
    systems: &[&mut S; W],
    lanes: &mut [&mut Workspace; W],
    factor: &mut LaneFactor<W>,
    forces: &mut UnitForces<W, S>,
    live: [bool; W],
    floors: [f64; W],
    stats: &mut [IntegrationStats; W],
    tangents: &mut LaneTangents<W>,
    t: f64,
) -> [Option<Result<u32, Outcome>>; W] {
    let mut results = [const { None }; W];
    let mut solves = [0u32; W];
    let mut active = live;
    loop {
        let in_lanes = forces.lanes.is_some();
        if in_lanes {
            restoring_force_lanes(forces, systems, lanes, active);
        }
        for l in 0..W {
            if !active[l] {
                continue;
            }
            let (system, ws) = (&*systems[l], &mut *lanes[l]);
            let test = match in_lanes {
                true => residual_test(ws, floors[l], solves[l], t),
                false => newton_residual(system, ws, floors[l], solves[l], t),
            };
            let done = match test {
                Ok(true) => Some(Ok(solves[l])),
                Ok(false) => {
                    match newton_refactorisation(system, ws, solves[l], &mut stats[l], t) {
                        Ok(refactorised) => {
                            factor.own[l] |= refactorised;
                            if let (true, Some(tangent)) = (refactorised, tangents[l].as_mut()) {
                                tangent.pending().unsolve();
                            }
                            None
                        }
                        Err(outcome) => Some(Err(outcome)),
                    }
                }
                Err(outcome) => Some(Err(outcome)),
            };
            if done.is_some() {
                results[l] = done;
                active[l] = false;
            }
        }
        if !active.iter().any(|&a| a) {
            return results;
        }
        let mut pending = map_lanes(tangents.each_mut(), |l, tangent| {
            let tangent = tangent
                .as_deref_mut()
                .filter(|_| active[l] && solves[l] == 0)?;
            Some(tangent.pending()).filter(|p| p.awaits_solve())
        });
        let second = pending.each_mut().map(|p| p.as_mut().map(|p| &mut p.x[..]));
        let paired = factor.solve_paired(lanes, active, |ws| &mut ws.residual, second);
        for (p, paired) in pending.iter_mut().zip(paired) {
            if let (Some(p), true) = (p, paired) {
                p.solved();
            }
        }
        for l in 0..W {
            if active[l] {
                solves[l] += 1;
                if newton_update(lanes[l]) {
                    results[l] = Some(Ok(solves[l]));
                    active[l] = false;
                }
            }
        }
    }
}
