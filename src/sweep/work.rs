//! The sweep's units of work: a case alone, or a batch of cases that share a batch key
//! ([`crate::case::batch`]) run in lockstep. Batches form in case-index order: a batch is
//! emitted once `lanes` cases of its key have come; what is left of a key at the end runs
//! as the widest smaller batch that fits, then alone. The grouping changes only the time:
//! every case's numbers are its run alone.

use std::collections::HashMap;

use crate::case::batch::{LaneWorkspaces, batch_key, run_batch};
use crate::case::integrate::Shared;
use crate::case::result::CaseResult;
use crate::case::{self, Asked};
use crate::solve::newmark::Workspace;
use crate::study::ResolvedCase;

/// The lockstep widths a batch can have (`run --lanes`).
pub const LANE_WIDTHS: [usize; 4] = [1, 2, 4, 8];
/// `run --lanes`' default (W = 4 f64 lanes of AVX2; docs/LOCKSTEP.md).
pub const DEFAULT_LANES: usize = 4;

/// One task of a worker.
#[derive(Debug, Clone)]
pub enum Work<'a> {
    One(&'a ResolvedCase),
    /// 2, 4 or 8 cases of one batch key.
    Batch(Vec<&'a ResolvedCase>),
}

impl Work<'_> {
    /// The cases this runs.
    pub fn cases(&self) -> &[&ResolvedCase] {
        match self {
            Work::One(case) => std::slice::from_ref(case),
            Work::Batch(cases) => cases,
        }
    }

    /// How many cases this runs in lockstep.
    pub fn in_lockstep(&self) -> usize {
        match self {
            Work::One(_) => 0,
            Work::Batch(cases) => cases.len(),
        }
    }
}

/// The cases `todo` (in index order) as work for batches of `lanes`.
pub fn group<'a>(todo: &[&'a ResolvedCase], asked: &Asked, lanes: usize) -> Vec<Work<'a>> {
    let mut work = Vec::new();
    if lanes < 2 {
        return todo.iter().map(|c| Work::One(c)).collect();
    }
    let mut pending: HashMap<String, Vec<&'a ResolvedCase>> = HashMap::new();
    let mut keys = Vec::new(); // first appearance order: deterministic leftovers
    for case in todo {
        let Some(key) = batch_key(case, asked) else {
            work.push(Work::One(case));
            continue;
        };
        let group = pending.entry(key.clone()).or_insert_with(|| {
            keys.push(key);
            Vec::new()
        });
        group.push(case);
        if group.len() == lanes {
            work.push(Work::Batch(std::mem::take(group)));
        }
    }
    for key in keys {
        let mut rest = &pending[&key][..];
        for width in LANE_WIDTHS.iter().rev().filter(|&&w| w < lanes && w >= 2) {
            while rest.len() >= *width {
                work.push(Work::Batch(rest[..*width].to_vec()));
                rest = &rest[*width..];
            }
        }
        work.extend(rest.iter().map(|c| Work::One(c)));
    }
    work
}

/// Runs one unit of work into its cases' results.
pub fn run(
    work: &Work,
    asked: Asked,
    workspace: &mut Option<Workspace>,
    lanes: &mut LaneWorkspaces,
    shared: &Shared,
) -> Vec<CaseResult> {
    match work {
        Work::One(case) => vec![case::run(case, asked, workspace, shared)],
        Work::Batch(cases) => match cases.len() {
            2 => run_batch::<2>(cases[..].try_into().expect("2"), asked, lanes, shared),
            4 => run_batch::<4>(cases[..].try_into().expect("4"), asked, lanes, shared),
            8 => run_batch::<8>(cases[..].try_into().expect("8"), asked, lanes, shared),
            _ => cases
                .iter()
                .map(|case| case::run(case, asked, workspace, shared))
                .collect(),
        },
    }
}
