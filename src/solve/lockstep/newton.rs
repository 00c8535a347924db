//! Modified Newton of a batch: every lane runs the scalar iteration's own tests and
//! updates ([`crate::solve::step`]'s `newton_residual`, `newton_refactorisation`,
//! `newton_update`, in the scalar order); only the solves are shared. A lane that has
//! converged or diverged is masked: its state no longer changes while the others iterate,
//! so its solve count and its bits are its own. A lane whose step turns to full Newton
//! refactorises its own slot and solves there until the unit ends.

use super::factor::LaneFactor;
use crate::solve::outcome::Outcome;
use crate::solve::stats::IntegrationStats;
use crate::solve::step::{newton_refactorisation, newton_residual, newton_update};
use crate::solve::system::System;
use crate::solve::workspace::Workspace;

/// Newton from each live lane's predictor (`ws.next.q`) with its residual floor; per lane
/// the solves taken or how the step failed (`None` for a lane not live).
pub fn newton<const W: usize, S: System>(
    systems: &[&mut S; W],
    lanes: &mut [&mut Workspace; W],
    factor: &mut LaneFactor<W>,
    live: [bool; W],
    floors: [f64; W],
    stats: &mut [IntegrationStats; W],
    t: f64,
) -> [Option<Result<u32, Outcome>>; W] {
    let mut results = [const { None }; W];
    let mut solves = [0u32; W];
    let mut active = live;
    loop {
        for l in 0..W {
            if !active[l] {
                continue;
            }
            let (system, ws) = (&*systems[l], &mut *lanes[l]);
            let done = match newton_residual(system, ws, floors[l], solves[l], t) {
                Ok(true) => Some(Ok(solves[l])),
                Ok(false) => {
                    match newton_refactorisation(system, ws, solves[l], &mut stats[l], t) {
                        Ok(refactorised) => {
                            factor.own[l] |= refactorised;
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
        factor.solve(lanes, active, |ws| &mut ws.residual);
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
