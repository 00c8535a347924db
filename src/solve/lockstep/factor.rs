//! The time unit's factorisation of a batch: one row-run LLᵀ of the W K* in lanes, and
//! per lane the case's own factorisation slot where the lanes cannot serve it — its K*
//! met a pivot ≤ 0 (its slot then takes faer's fallbacks exactly as a case alone does),
//! or full Newton refactorised its K* within the unit. Which lanes use their own slot is
//! reset at every unit start. Lane solves are bit for bit the scalar row-run solves.

use std::sync::Arc;

use super::products::interleave_values;
use crate::solve::factor::{LltError, LltKind, LltSymbolic};
use crate::solve::lanes::{LaneVec, map_lanes};
use crate::solve::row_llt::lanes::RowLltLanes;
use crate::solve::workspace::Workspace;

/// The batch's factorisation of the unit's K*.
#[derive(Debug)]
pub struct LaneFactor<const W: usize> {
    symbolic: Arc<LltSymbolic>,
    factor: RowLltLanes<W>,
    values: LaneVec<W>,
    rhs: LaneVec<W>,
    /// The second right-hand sides of a paired solve ([`Self::solve_paired`]).
    rhs2: LaneVec<W>,
    /// Lanes whose solves go to their own workspace's slot until the next unit.
    pub own: [bool; W],
}

impl<const W: usize> LaneFactor<W> {
    pub fn new(symbolic: Arc<LltSymbolic>, nnz: usize, n: usize) -> Self {
        LaneFactor {
            factor: RowLltLanes::new(&symbolic.rows),
            symbolic,
            values: LaneVec::zeros(nnz),
            rhs: LaneVec::zeros(n),
            rhs2: LaneVec::zeros(n),
            own: [false; W],
        }
    }

    /// Factorises the K* (`ws.effective`) of the lanes in `live`; the result of each, as
    /// its own slot's `factorise` would give it (`None` for a lane not live). A lane whose
    /// K* is not positive definite for the row-run LLᵀ is factorised by its own slot and
    /// the others again without it (their factors are the same: each lane is its own).
    pub fn factorise_unit(
        &mut self,
        lanes: &mut [&mut Workspace; W],
        live: [bool; W],
    ) -> [Option<Result<LltKind, LltError>>; W] {
        let matrices = std::array::from_fn(|l| &lanes[l].effective);
        interleave_values(matrices, &mut self.values);
        self.factorise_values(lanes, live)
    }

    /// The lane K* values, for a unit assembled in lanes ([`Self::factorise_values`]).
    pub(super) fn values_mut(&mut self) -> &mut LaneVec<W> {
        &mut self.values
    }

    /// [`Self::factorise_unit`] of the K* already in the lane values (lane l's as
    /// `lanes[l].effective` holds it, which a lane's own slot factorises).
    pub(super) fn factorise_values(
        &mut self,
        lanes: &mut [&mut Workspace; W],
        live: [bool; W],
    ) -> [Option<Result<LltKind, LltError>>; W] {
        let mut results = [const { None }; W];
        let mut serve = live;
        self.own = [false; W];
        while let Some(donor) = serve.iter().position(|&s| s) {
            // A lane not served holds a served lane's K*: positive definite, and unread.
            if serve.contains(&false) {
                for v in self.values.iter_mut() {
                    for l in (0..W).filter(|&l| !serve[l]) {
                        v[l] = v[donor];
                    }
                }
            }
            match self.factor.factorise(&self.symbolic.rows, &self.values) {
                Ok(()) => break,
                Err((l, _)) => {
                    serve[l] = false;
                    self.own[l] = true;
                    results[l] = Some(lanes[l].factor.factorise(&lanes[l].effective));
                }
            }
        }
        for l in 0..W {
            if serve[l] {
                results[l] = Some(Ok(LltKind::Llt));
            }
        }
        results
    }

    /// Solves K*_l x = b_l in place for each lane l in `which`, `b_l = vector(lane l)`:
    /// in lanes, or by the lane's own slot.
    pub fn solve(
        &mut self,
        lanes: &mut [&mut Workspace; W],
        which: [bool; W],
        vector: impl Fn(&mut Workspace) -> &mut Vec<f64>,
    ) {
        self.solve_paired(lanes, which, vector, [const { None }; W]);
    }

    /// Solves K*_l x = b_l in place for each lane l with `b_l = vectors[l]` given (vectors
    /// outside the workspaces: the tangent vectors'), in lanes or by the lane's own slot.
    pub fn solve_each(
        &mut self,
        lanes: &mut [&mut Workspace; W],
        vectors: [Option<&mut [f64]>; W],
    ) {
        let mut own: [Option<&mut [f64]>; W] = [const { None }; W];
        let in_lanes = map_lanes(vectors, |l, v| match self.own[l] {
            true => {
                own[l] = v;
                None
            }
            false => v,
        });
        self.solve_in_lanes(in_lanes);
        for (ws, v) in lanes.iter_mut().zip(own) {
            if let Some(v) = v {
                ws.factor.solve(v);
            }
        }
    }

    /// [`Self::solve`], and beside it the vectors `second[l]` of the lanes that solve in
    /// lanes (the tangent's first solve with Newton's, as the scalar step pairs them):
    /// one sweep over the factor for both, each result bit for bit its own solve. Returns
    /// which second vectors were solved (not those of a lane on its own slot).
    pub fn solve_paired(
        &mut self,
        lanes: &mut [&mut Workspace; W],
        which: [bool; W],
        vector: impl Fn(&mut Workspace) -> &mut Vec<f64>,
        mut second: [Option<&mut [f64]>; W],
    ) -> [bool; W] {
        let own = self.own;
        let paired: [bool; W] = std::array::from_fn(|l| which[l] && !own[l] && second[l].is_some());
        let mut firsts = map_lanes(lanes.each_mut(), |l, ws| {
            (which[l] && !own[l]).then(|| &mut vector(ws)[..])
        });
        if paired.contains(&true) {
            for (v, paired) in second.iter_mut().zip(paired) {
                if !paired {
                    *v = None;
                }
            }
            interleave(&firsts, &mut self.rhs);
            interleave(&second, &mut self.rhs2);
            self.factor
                .solve_two(&self.symbolic.rows, &mut self.rhs, &mut self.rhs2);
            deinterleave(&self.rhs, &mut firsts);
            deinterleave(&self.rhs2, &mut second);
        } else {
            self.solve_in_lanes(firsts);
        }
        for (l, ws) in lanes.iter_mut().enumerate() {
            if which[l] && own[l] {
                let mut v = std::mem::take(vector(ws));
                ws.factor.solve(&mut v);
                *vector(ws) = v;
            }
        }
        paired
    }

    /// The lane solve of every given vector (lanes not given solve zeros, unread).
    fn solve_in_lanes(&mut self, mut vectors: [Option<&mut [f64]>; W]) {
        if vectors.iter().all(Option::is_none) {
            return;
        }
        interleave(&vectors, &mut self.rhs);
        self.factor.solve(&self.symbolic.rows, &mut self.rhs);
        deinterleave(&self.rhs, &mut vectors);
    }
}

/// Lane l of `rhs` = `vectors[l]`, zeros where none is given.
fn interleave<const W: usize>(vectors: &[Option<&mut [f64]>; W], rhs: &mut LaneVec<W>) {
    for (l, v) in vectors.iter().enumerate() {
        match v {
            Some(b) => rhs.iter_mut().zip(b.iter()).for_each(|(r, b)| r[l] = *b),
            None => rhs.iter_mut().for_each(|r| r[l] = 0.0),
        }
    }
}

/// Each given `vectors[l]` = lane l of `rhs`.
fn deinterleave<const W: usize>(rhs: &LaneVec<W>, vectors: &mut [Option<&mut [f64]>; W]) {
    for (l, v) in vectors.iter_mut().enumerate() {
        if let Some(b) = v {
            b.iter_mut().zip(rhs.iter()).for_each(|(b, r)| *b = r[l]);
        }
    }
}
