//! Several cases per core in lockstep (issue 18, part 2): a case integrated in a batch of
//! W = 4 gives bit for bit the states and counts of its run alone, in any batch position
//! and with any partners; a lane that stops, fails its LLᵀ or turns to full Newton does so
//! alone. Compared with `to_bits`: the tolerance is zero (docs/LOCKSTEP.md, rule 2).

use kedsweep::duffing::{DuffingParams, DuffingSystem};
use kedsweep::fem::system::MechanismSystem;
use kedsweep::solve::factor::LltSymbolicCache;
use kedsweep::solve::lockstep::{self, Batch};
use kedsweep::solve::newmark::{self, Observer, Outcome, State, Workspace};
use kedsweep::solve::settings::{Initial, NewmarkSettings, Solver};
use kedsweep::solve::stats::IntegrationStats;
use kedsweep::solve::system::System;
use kedsweep::solve::tangent::{TangentSettings, Tangents};
use kedsweep::study::{LoadOptions, Study};
use std::path::Path;
use std::sync::Arc;

const W: usize = 4;

/// Every state's bits, and an optional step to stop after.
#[derive(Default, Clone, PartialEq, Debug)]
struct Bits {
    states: Vec<Vec<u64>>,
    stop_after: Option<u64>,
    steps: u64,
}

impl<S: ?Sized> Observer<S> for Bits {
    fn initial(&mut self, s: &State, _: &S) {
        self.states.push(bits(s));
    }
    fn step(&mut self, step: u64, _: f64, s: &State, _: &S) {
        self.steps = step;
        self.states.push(bits(s));
    }
    fn stop(&self) -> bool {
        self.stop_after.is_some_and(|s| self.steps >= s)
    }
}

fn bits(s: &State) -> Vec<u64> {
    s.q.iter()
        .chain(&s.v)
        .chain(&s.a)
        .map(|x| x.to_bits())
        .collect()
}

/// A run's outcome, counts without the wall time, and its states.
type Run = (Outcome, IntegrationStats, Bits);

fn without_time(mut s: IntegrationStats) -> IntegrationStats {
    s.wall_time_s = 0.0;
    s
}

fn alone<S: System>(mut system: S, settings: &NewmarkSettings, mut observer: Bits) -> Run {
    let cache = LltSymbolicCache::default();
    let pattern = Arc::new(newmark::pattern_of(&system));
    let mut ws = Workspace::new(pattern, settings.solver, &cache);
    let (outcome, stats) = newmark::integrate(&mut system, settings, &mut ws, &mut observer);
    (outcome, without_time(stats), observer)
}

fn batched<S: lockstep::LaneSystem<W>>(
    systems: [S; W],
    settings: &NewmarkSettings,
    observers: [Bits; W],
) -> [Run; W] {
    let cache = LltSymbolicCache::default();
    let mut systems = systems;
    let mut observers = observers;
    let mut lanes: [Workspace; W] = std::array::from_fn(|l| {
        let pattern = Arc::new(newmark::pattern_of(&systems[l]));
        Workspace::new(pattern, settings.solver, &cache)
    });
    let mut batch =
        Batch::<W>::for_workspaces(std::array::from_fn(|l| &lanes[l])).expect("one structure");
    let results = lockstep::integrate(
        &mut batch,
        settings,
        systems.each_mut(),
        lanes.each_mut(),
        observers.each_mut(),
    );
    let mut observers = observers.into_iter();
    results.map(|(o, s)| (o, without_time(s), observers.next().unwrap()))
}

/// Seven mechanism cases of one mesh, every element value different.
fn mechanism_cases(extra: &str) -> (Vec<MechanismSystem>, NewmarkSettings) {
    let cases = "[[case]]\ndiameter = 0.012\n[[case]]\ndiameter = 0.02\nplatform_mass = 60.0\n\
                 [[case]]\ndiameter = 0.031\nmaterial = \"aluminium\"\n[[case]]\ndiameter = 0.04\n\
                 [[case]]\ndiameter = 0.016\nplatform_mass = 90.0\n[[case]]\ntrajectory = \"eq22\"\n\
                 [[case]]\ntrajectory = \"eq23\"\nmaterial = \"aluminium\"\n";
    let text = format!("name = \"lockstep\"\n[simulation]\nduration = 0.012\n{extra}\n{cases}");
    let study = Study::from_text(Path::new("lockstep.toml"), text, &LoadOptions::default())
        .expect("a valid study");
    let settings = NewmarkSettings::from_simulation(&study.cases[0].params.simulation);
    let systems = study
        .cases
        .iter()
        .map(|c| MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).unwrap())
        .collect();
    (systems, settings)
}

fn take<const N: usize>(systems: &[MechanismSystem], picks: [usize; N]) -> [MechanismSystem; N] {
    picks.map(|i| {
        let s = &systems[i];
        MechanismSystem::with_rayleigh(s.model.clone(), (s.a_m, s.a_k))
    })
}

fn assert_same(batch: &Run, single: &Run, what: &str) {
    assert_eq!(batch.0, single.0, "{what}: outcome");
    assert_eq!(batch.1, single.1, "{what}: counts");
    assert_eq!(batch.2.states.len(), single.2.states.len(), "{what}: steps");
    for (i, (b, s)) in batch.2.states.iter().zip(&single.2.states).enumerate() {
        assert!(b == s, "{what}: state {i} differs in its bits");
    }
}

#[test]
fn a_mechanism_case_in_a_batch_has_its_own_bits_in_any_position_and_with_any_partners() {
    for extra in [
        "initial = \"rest\"",
        "initial = \"static\"",
        "initial = \"rest\"\nnonlinear = false",
    ] {
        let (systems, settings) = mechanism_cases(extra);
        let singles: Vec<Run> = (0..systems.len())
            .map(|i| {
                alone(
                    take(&systems, [i]).into_iter().next().unwrap(),
                    &settings,
                    Bits::default(),
                )
            })
            .collect();
        assert!(
            singles
                .iter()
                .all(|r| r.0 == Outcome::Completed && r.1.steps == settings.steps)
        );
        // The same case (0) in every position, with different partners each time.
        for picks in [[0, 1, 2, 3], [3, 0, 4, 1], [5, 6, 0, 2], [4, 5, 6, 0]] {
            let runs = batched(take(&systems, picks), &settings, Default::default());
            for (run, &i) in runs.iter().zip(&picks) {
                assert_same(
                    run,
                    &singles[i],
                    &format!("{extra}: case {i} in batch {picks:?}"),
                );
            }
        }
    }
}

#[test]
fn a_lane_whose_observer_stops_ends_there_and_its_partners_run_on() {
    let (systems, settings) = mechanism_cases("initial = \"rest\"");
    let stop = |s: u64| Bits {
        stop_after: Some(s),
        ..Bits::default()
    };
    let single = alone(
        take(&systems, [1]).into_iter().next().unwrap(),
        &settings,
        stop(37),
    );
    let full = alone(
        take(&systems, [2]).into_iter().next().unwrap(),
        &settings,
        Bits::default(),
    );
    let runs = batched(
        take(&systems, [0, 1, 2, 3]),
        &settings,
        [Bits::default(), stop(37), Bits::default(), stop(0)],
    );
    assert_eq!(runs[1].2.states.len(), 38, "initial state and 37 steps");
    assert_same(&runs[1], &single, "the stopped lane");
    assert_same(&runs[2], &full, "a partner");
    assert_eq!(runs[3].2.states.len(), 1, "stopped at the initial state");
}

/// Newmark settings with long frozen units (50 steps of 0.05 s) for the Duffing lanes.
fn stale_units() -> NewmarkSettings {
    NewmarkSettings {
        dt: 0.05,
        steps: 400,
        steps_per_unit: 50,
        gamma: 0.5,
        beta: 0.25,
        initial: Initial::Rest,
        solver: Solver::Sparse,
    }
}

/// Four Duffing lanes on those units: lane 1 so stiff that its modified Newton goes
/// stale (full Newton), lane 2 with k1 so negative that K* is indefinite (LDLᵀ).
fn stale_duffings() -> [DuffingSystem; W] {
    let duffing = |k3: f64, k1: f64, f: f64| DuffingSystem {
        params: DuffingParams {
            cubic_stiffness: k3,
            linear_stiffness: k1,
            forcing_amplitude: f,
            initial_displacement: 1.5,
            ..DuffingParams::default()
        },
        nonlinear: true,
    };
    [
        duffing(1.0, -1.0, 0.3),
        duffing(400.0, -1.0, 40.0),
        duffing(1.0, -3000.0, 0.3),
        duffing(5.0, 1.0, 2.0),
    ]
}

/// Duffing oscillators with long frozen units (the modified-Newton matrix goes stale), one
/// with k1 so negative that K* is not positive definite (its own slot's LDLᵀ serves it).
#[test]
fn lanes_that_turn_to_full_newton_or_need_the_ldlt_fallback_do_so_alone() {
    let (settings, systems) = (stale_units(), stale_duffings);
    let runs = batched(systems(), &settings, Default::default());
    for (l, (system, run)) in systems().into_iter().zip(&runs).enumerate() {
        let single = alone(system, &settings, Bits::default());
        assert_same(run, &single, &format!("Duffing lane {l}"));
    }
    assert!(
        runs[1].1.full_newton_steps > 0,
        "lane 1 needs full Newton: {:?}",
        runs[1].1
    );
    assert!(
        runs[2].1.ldlt_fallbacks > 0,
        "lane 2's K* is indefinite: {:?}",
        runs[2].1
    );
    assert_eq!(runs[0].1.full_newton_steps + runs[0].1.ldlt_fallbacks, 0);
}

/// A tangent vector's bits: its accumulated growth logs, running estimate and
/// refinement count.
type TangentBits = (Vec<u64>, Vec<(u64, u64)>, u32, Option<u64>);

fn tangent_bits(t: &Tangents) -> TangentBits {
    (
        t.growth_logs.iter().map(|x| x.to_bits()).collect(),
        t.running
            .iter()
            .map(|(a, b)| (a.to_bits(), b.to_bits()))
            .collect(),
        t.max_refinements,
        t.estimate().map(f64::to_bits),
    )
}

fn tangents_for(n: usize, seed: u64) -> Tangents {
    let settings = TangentSettings {
        renorm_steps: 5,
        transient: 0.0,
        seed,
    };
    Tangents::new(n, 1, settings)
}

fn alone_with_tangent<S: System>(
    mut system: S,
    settings: &NewmarkSettings,
    seed: u64,
) -> (Run, Tangents) {
    let cache = LltSymbolicCache::default();
    let pattern = Arc::new(newmark::pattern_of(&system));
    let mut ws = Workspace::new(pattern, settings.solver, &cache);
    let mut tangent = tangents_for(system.n_dof(), seed);
    let mut observer = Bits::default();
    let (outcome, stats) = newmark::integrate_with_tangents(
        &mut system,
        settings,
        &mut ws,
        &mut observer,
        None,
        &mut tangent,
    );
    ((outcome, without_time(stats), observer), tangent)
}

/// Lanes `with` carry a tangent vector seeded `seed + lane`.
fn batched_with_tangents<S: lockstep::LaneSystem<W>>(
    mut systems: [S; W],
    settings: &NewmarkSettings,
    with: [bool; W],
    seed: u64,
) -> [(Run, Option<Tangents>); W] {
    let cache = LltSymbolicCache::default();
    let mut observers: [Bits; W] = Default::default();
    let mut tangents: [Option<Tangents>; W] =
        std::array::from_fn(|l| with[l].then(|| tangents_for(systems[l].n_dof(), seed + l as u64)));
    let mut lanes: [Workspace; W] = std::array::from_fn(|l| {
        let pattern = Arc::new(newmark::pattern_of(&systems[l]));
        Workspace::new(pattern, settings.solver, &cache)
    });
    let mut batch =
        Batch::<W>::for_workspaces(std::array::from_fn(|l| &lanes[l])).expect("one structure");
    let results = lockstep::integrate_with_tangents(
        &mut batch,
        settings,
        systems.each_mut(),
        lanes.each_mut(),
        observers.each_mut(),
        tangents.each_mut().map(Option::as_mut),
    );
    let mut observers = observers.into_iter();
    let mut tangents = tangents.into_iter();
    results.map(|(o, s)| {
        let run = (o, without_time(s), observers.next().unwrap());
        (run, tangents.next().unwrap())
    })
}

/// The tangent λ₁ rides a batch: its growth logs, running estimate and refinement counts
/// are bit for bit the case's alone (and so is the case's own motion), with partners with
/// and without tangents, nonlinear and linear.
#[test]
fn a_tangent_vector_in_a_batch_has_its_own_bits() {
    for extra in [
        "initial = \"rest\"",
        "initial = \"rest\"\nnonlinear = false",
    ] {
        let (systems, settings) = mechanism_cases(extra);
        for (picks, with) in [
            ([0, 1, 2, 3], [true, true, true, true]),
            ([5, 0, 6, 1], [true, true, false, true]),
        ] {
            let runs = batched_with_tangents(take(&systems, picks), &settings, with, 7);
            for (l, ((run, tangent), &i)) in runs.iter().zip(&picks).enumerate() {
                let system = take(&systems, [i]).into_iter().next().unwrap();
                let what = format!("{extra}: case {i} in lane {l} of {picks:?}");
                if !with[l] {
                    assert_same(run, &alone(system, &settings, Bits::default()), &what);
                    continue;
                }
                let (single, single_tangent) = alone_with_tangent(system, &settings, 7 + l as u64);
                assert_same(run, &single, &what);
                let tangent = tangent.as_ref().expect("a tangent");
                assert!(
                    !single_tangent.growth_logs.is_empty(),
                    "{what}: logs counted"
                );
                assert!(
                    tangent_bits(tangent) == tangent_bits(&single_tangent),
                    "{what}: tangent bits"
                );
            }
        }
    }
}

/// A lane that turns to full Newton re-solves its tangent on its own refactorised slot
/// (its first solve was on the unit's factorisation), as alone; the LDLᵀ lane likewise.
#[test]
fn a_tangent_in_a_lane_with_full_newton_or_the_ldlt_fallback_has_its_own_bits() {
    let (settings, systems) = (stale_units(), stale_duffings);
    let runs = batched_with_tangents(systems(), &settings, [true; W], 11);
    assert!(
        runs[1].0.1.full_newton_steps > 0,
        "lane 1 needs full Newton"
    );
    assert!(runs[2].0.1.ldlt_fallbacks > 0, "lane 2's K* is indefinite");
    for (l, (system, (run, tangent))) in systems().into_iter().zip(&runs).enumerate() {
        let (single, single_tangent) = alone_with_tangent(system, &settings, 11 + l as u64);
        assert_same(run, &single, &format!("Duffing lane {l}"));
        let tangent = tangent.as_ref().expect("a tangent");
        assert!(
            tangent_bits(tangent) == tangent_bits(&single_tangent),
            "Duffing lane {l}: tangent bits"
        );
    }
}
