//! Several cases per core in lockstep (issue 18, part 2; docs/LOCKSTEP.md): W cases of
//! one structure and one set of Newmark settings integrated together, step by step. Each
//! case keeps its own system, workspace and observer, and every scalar part of its step is
//! the scalar integrator's own code ([`crate::solve::newmark`], [`crate::solve::step`]);
//! what the lanes share is done once for W cases with every value a lane: the unit's
//! assembly (`unit`, by the system's lane kernel) and K* factorisation, the Newton and
//! linear solves, the Step-5 product M u, C w, the Newton restoring force and a step's load Q(t). Lanes never mix and follow the scalar operation order, so a
//! case's numbers are bit for bit those of its run alone, in any batch position and with
//! any partners.
//!
//! The tangent vectors of λ₁ ride a batch (`tangents`: their right-hand side, solves and
//! ΔK products in lanes); a twin does not yet, and its cases run alone.

pub mod factor;
pub mod newton;
pub mod products;
pub mod tangents;
pub mod unit;

use std::sync::Arc;
use std::time::Instant;

use self::factor::LaneFactor;
use self::products::UnitMatrices;
pub use self::tangents::LaneTangents;
use self::unit::{LaneMatrix, UnitAssembly};
use super::constants::NewmarkConstants;
use super::lanes::Lanes;
use super::lanes::{LaneVec, map_lanes};
use super::matrix::{Pattern, SymMatrix};
use super::newmark::{end_step, linear_finite, start, unit_due, unit_failed};
use super::outcome::{Observer, Outcome};
use super::rider::Rider;
use super::settings::NewmarkSettings;
use super::stats::IntegrationStats;
use super::step::{effective_load_and_predictor, linear_finish, linear_right_hand_side};
use super::system::{Dynamic, System};
use super::workspace::Workspace;

/// A system whose lockstep batches compute the Newton restoring force in lanes
/// (the scalar `System::restoring_force` of each lane, bit for bit); a system without a
/// lane kernel returns `None` from `unit_lanes` and each lane runs its own.
pub trait LaneSystem<const W: usize>: System + Sized {
    /// What the lane kernel needs of one time unit's frozen systems.
    type UnitLanes;
    /// After every lane's `begin_unit`: `slot` made to hold this unit's lane data (in
    /// place where it can), or `None` when these systems have no lane kernel.
    fn unit_lanes(slot: &mut Option<Self::UnitLanes>, systems: [&Self; W]);
    /// `out` = lane l's `restoring_force(q[..][l], d[l])` for every lane (the unit's lane
    /// data may keep what it computed on the way).
    fn restoring_force_lanes(
        unit: &mut Self::UnitLanes,
        systems: [&Self; W],
        q: &[Lanes<W>],
        d: [Dynamic; W],
        out: &mut [Lanes<W>],
    );
    /// Lane l of `mass`, `linear`, `tangent` += lane l's M, K_L and K_T(q[l]) for every
    /// lane, with every entry's additions in the scalar assembly's order (after every
    /// lane's `begin_unit` and `unit_lanes`); false, nothing added, when these systems
    /// have no lane kernel for it (each lane then assembles its own).
    fn assemble_unit_lanes(
        _unit: &mut Self::UnitLanes,
        _systems: [&Self; W],
        _q: [&[f64]; W],
        _matrices: (LaneMatrix<'_, W>, LaneMatrix<'_, W>, LaneMatrix<'_, W>),
    ) -> bool {
        false
    }
    /// `out[l]` = lane l's `tangent_change_mul(q[l], q_ref[l], x[l])` for every lane with
    /// `x[l]` and `out[l]` given (`states` = (q, q_ref)); false when these systems have no
    /// lane kernel for it (each lane then runs its own).
    fn tangent_change_lanes(
        _unit: &mut Self::UnitLanes,
        _systems: [&Self; W],
        _states: ([&[f64]; W], [&[f64]; W]),
        _x: [Option<&[f64]>; W],
        _out: [Option<&mut [f64]>; W],
    ) -> bool {
        false
    }
    /// `out[l]` = lane l's `load(t)` for every lane with `out[l]` given, as each system's
    /// own `load` gives it and keeps what it keeps of it; false when these systems have
    /// no lane kernel for it (each lane then computes its own).
    fn load_lanes(
        _unit: &mut Self::UnitLanes,
        _systems: &mut [&mut Self; W],
        _t: f64,
        _out: [Option<&mut [f64]>; W],
    ) -> bool {
        false
    }
    /// Before the observers that [`Observer::reads_prepared`] see the converged states
    /// (lane l of `q` for each `live[l]`): what they read of each system, prepared in
    /// lanes (the mechanism: every element's N and stresses, which the sweep's recorder
    /// keeps extremes of). Nothing by default.
    fn prepare_observation_lanes(
        _unit: &mut Self::UnitLanes,
        _systems: [&Self; W],
        _q: &[Lanes<W>],
        _live: [bool; W],
    ) {
    }
}

/// A unit's lane kernel data and its lane vectors.
pub struct UnitForces<const W: usize, S: LaneSystem<W>> {
    /// `None`: no lane kernel this unit (each lane its own restoring force).
    lanes: Option<S::UnitLanes>,
    q: LaneVec<W>,
    out: LaneVec<W>,
}

/// `q` = every lane's iterate `ws.next.q`, lane by lane.
fn gather_next_q<const W: usize>(q: &mut LaneVec<W>, lanes: &[&mut Workspace; W]) {
    for (l, ws) in lanes.iter().enumerate() {
        for (x, v) in q.iter_mut().zip(&ws.next.q) {
            x[l] = *v;
        }
    }
}

/// What a batch of W cases shares besides their workspaces: the lane factorisation, the
/// unit's M and C in lanes, and the lane vectors of the Step-5 product.
#[derive(Debug)]
pub struct Batch<const W: usize> {
    pattern: Arc<Pattern>,
    factor: LaneFactor<W>,
    unit: UnitMatrices<W>,
    assembly: UnitAssembly<W>,
    u: LaneVec<W>,
    w: LaneVec<W>,
    m_u: LaneVec<W>,
    c_w: LaneVec<W>,
}

impl<const W: usize> Batch<W> {
    /// The batch of these workspaces: `None` unless all are sparse on one structure.
    pub fn for_workspaces(workspaces: [&Workspace; W]) -> Option<Self> {
        let first = workspaces[0];
        let symbolic = first.factor.sparse_symbolic()?.clone();
        let same = workspaces.iter().all(|ws| {
            *ws.pattern == *first.pattern
                && matches!(ws.mass, SymMatrix::Sparse(_))
                && ws.factor.sparse_symbolic().is_some()
        });
        if !same {
            return None;
        }
        let (n, nnz) = (first.pattern.n, first.pattern.nnz());
        Some(Batch {
            pattern: first.pattern.clone(),
            factor: LaneFactor::new(symbolic, nnz, n),
            unit: UnitMatrices::new(nnz),
            assembly: UnitAssembly::new(nnz),
            u: LaneVec::zeros(n),
            w: LaneVec::zeros(n),
            m_u: LaneVec::zeros(n),
            c_w: LaneVec::zeros(n),
        })
    }

    /// Step 5's M u, C w of each live lane into its `ws.residual`, `ws.force` (u, w in
    /// its `ws.work`, `ws.work2`), as the scalar `mul_two` gives them.
    fn step5_products(&mut self, lanes: &mut [&mut Workspace; W], live: [bool; W]) {
        for (l, ws) in lanes.iter().enumerate() {
            let on = live[l];
            for ((u, w), (a, b)) in self
                .u
                .iter_mut()
                .zip(self.w.iter_mut())
                .zip(ws.work.iter().zip(&ws.work2))
            {
                (u[l], w[l]) = if on { (*a, *b) } else { (0.0, 0.0) };
            }
        }
        let (u, w) = (&self.u[..], &self.w[..]);
        self.unit
            .mul_two(&self.pattern, u, w, &mut self.m_u, &mut self.c_w);
        for (l, ws) in lanes.iter_mut().enumerate() {
            if live[l] {
                let pairs = ws.residual.iter_mut().zip(ws.force.iter_mut());
                for ((m, c), (mu, cw)) in pairs.zip(self.m_u.iter().zip(self.c_w.iter())) {
                    (*m, *c) = (mu[l], cw[l]);
                }
            }
        }
    }
}

/// Integrates W cases from t = 0 over `settings.steps` steps in lockstep (`batch` from
/// their workspaces); each case's outcome and statistics, as its run alone gives them
/// (its wall time is the batch's divided by W).
pub fn integrate<const W: usize, S: LaneSystem<W>, O: Observer<S>>(
    batch: &mut Batch<W>,
    settings: &NewmarkSettings,
    systems: [&mut S; W],
    lanes: [&mut Workspace; W],
    observers: [&mut O; W],
) -> [(Outcome, IntegrationStats); W] {
    let tangents = [const { None }; W];
    integrate_with_tangents(batch, settings, systems, lanes, observers, tangents)
}

/// [`integrate`] with each lane's tangent vectors (MODEL.md §9) where given, as
/// `newmark::integrate_with_tangents` propagates them for the case alone.
pub fn integrate_with_tangents<const W: usize, S: LaneSystem<W>, O: Observer<S>>(
    batch: &mut Batch<W>,
    settings: &NewmarkSettings,
    mut systems: [&mut S; W],
    mut lanes: [&mut Workspace; W],
    observers: [&mut O; W],
    mut tangents: LaneTangents<W>,
) -> [(Outcome, IntegrationStats); W] {
    let started = Instant::now();
    let k = NewmarkConstants::new(settings.dt, settings.gamma, settings.beta);
    let mut stats: [IntegrationStats; W] = std::array::from_fn(|_| IntegrationStats::default());
    let mut ended: [Option<Outcome>; W] = [const { None }; W];
    let riding = tangents.iter().any(Option::is_some);
    for l in 0..W {
        let (system, ws, observer) = (&mut *systems[l], &mut *lanes[l], &mut *observers[l]);
        let mut tangent = tangents[l].as_deref_mut().map(|t| t as &mut dyn Rider<S>);
        let riders = match &mut tangent {
            Some(t) => std::slice::from_mut(t),
            None => &mut [],
        };
        let begun = start(
            system,
            settings,
            ws,
            observer,
            &mut stats[l],
            None,
            riders,
            &k,
        );
        ended[l] = match begun {
            Err(outcome) => Some(outcome),
            Ok(true) => Some(Outcome::Completed),
            Ok(false) => None,
        };
    }
    let nonlinear = systems[0].nonlinear();
    let n = systems[0].n_dof();
    assert!(
        systems
            .iter()
            .all(|s| s.nonlinear() == nonlinear && s.n_dof() == n),
        "a batch's systems share their DOFs and their model (linear or nonlinear)"
    );
    let mut forces: UnitForces<W, S> = UnitForces {
        lanes: None,
        q: LaneVec::zeros(n),
        out: LaneVec::zeros(n),
    };
    for step in 0..settings.steps {
        let live: [bool; W] = std::array::from_fn(|l| ended[l].is_none());
        if !live.iter().any(|&b| b) {
            break;
        }
        let t_next = (step + 1) as f64 * settings.dt;
        if let Some(reason) = unit_due(settings, step) {
            let t = step as f64 * settings.dt;
            let results =
                batch.begin_unit(&mut systems, &mut lanes, &mut forces, &k, t, live, riding);
            for (l, result) in results.into_iter().enumerate() {
                match result {
                    Some(Ok(kind)) => {
                        stats[l].count_fallback(kind);
                        stats[l].count_refactorisation(reason);
                    }
                    Some(Err(e)) => ended[l] = Some(unit_failed(step, settings, e)),
                    None => {}
                }
            }
        }
        let live: [bool; W] = std::array::from_fn(|l| ended[l].is_none());
        let loads = map_lanes(lanes.each_mut(), |l, ws| {
            live[l].then_some(&mut ws.load[..])
        });
        let in_lanes = forces.lanes.as_mut();
        if !in_lanes.is_some_and(|unit| S::load_lanes(unit, &mut systems, t_next, loads)) {
            for l in (0..W).filter(|&l| live[l]) {
                systems[l].load(t_next, &mut lanes[l].load);
            }
        }
        if riding {
            batch.tangent_right_hand_sides(&mut tangents, &k, live);
        }
        let mut solves = [1u32; W];
        if nonlinear {
            for ws in lanes
                .iter_mut()
                .zip(live)
                .filter_map(|(ws, on)| on.then_some(ws))
            {
                let (q, v, a) = (&ws.state.q, &ws.state.v, &ws.state.a);
                k.step5(q, v, a, &mut ws.work, &mut ws.work2);
            }
            batch.step5_products(&mut lanes, live);
            let floors = std::array::from_fn(|l| {
                if live[l] {
                    effective_load_and_predictor(lanes[l], settings.dt)
                } else {
                    1.0
                }
            });
            let mut results = newton::newton(
                &systems,
                &mut lanes,
                &mut batch.factor,
                &mut forces,
                live,
                floors,
                &mut stats,
                &mut tangents,
                t_next,
            );
            for l in 0..W {
                match results[l].take() {
                    Some(Ok(s)) => solves[l] = s,
                    Some(Err(outcome)) => ended[l] = Some(outcome),
                    None => {}
                }
            }
        } else {
            let s: [f64; W] = std::array::from_fn(|l| {
                if live[l] {
                    linear_right_hand_side(lanes[l], &k)
                } else {
                    0.0
                }
            });
            batch.factor.solve(&mut lanes, live, |ws| &mut ws.next.q);
            for l in (0..W).filter(|&l| live[l]) {
                linear_finish(lanes[l], s[l]);
                if let Err(outcome) = linear_finite(lanes[l], t_next) {
                    ended[l] = Some(outcome);
                }
            }
        }
        if riding {
            let converged: [bool; W] = std::array::from_fn(|l| ended[l].is_none());
            let by_lane: [&S; W] = std::array::from_fn(|l| &*systems[l]);
            batch.step_tangents(
                by_lane,
                &mut lanes,
                &mut tangents,
                &mut forces,
                &k,
                converged,
                step,
                t_next,
            );
        }
        let reading: [bool; W] =
            std::array::from_fn(|l| ended[l].is_none() && observers[l].reads_prepared());
        if let (Some(data), true) = (forces.lanes.as_mut(), reading.iter().any(|&r| r)) {
            gather_next_q(&mut forces.q, &lanes);
            let by_lane: [&S; W] = std::array::from_fn(|l| &*systems[l]);
            S::prepare_observation_lanes(data, by_lane, &forces.q, reading);
        }
        for l in 0..W {
            if ended[l].is_some() {
                continue;
            }
            let (system, ws, observer) = (&*systems[l], &mut *lanes[l], &mut *observers[l]);
            if end_step(
                system,
                ws,
                &k,
                &mut [],
                &mut stats[l],
                solves[l],
                step,
                t_next,
                observer,
            ) {
                ended[l] = Some(Outcome::Completed);
            }
        }
    }
    let share = started.elapsed().as_secs_f64() / W as f64;
    std::array::from_fn(|l| {
        let mut s = std::mem::take(&mut stats[l]);
        s.wall_time_s = share;
        (ended[l].take().unwrap_or(Outcome::Completed), s)
    })
}
