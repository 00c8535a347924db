//! Issue 18, part 2: the lockstep integrator against the scalar one on the same four
//! cases (eq21, diameters 16 and 24 mm × platform masses 36.64 and 60 kg, 0.02 s = 200
//! steps from rest), one core: the four cases in turn on one reused workspace
//! (`scalar_in_turn`) against one batch of W = 4 (`lockstep`), without riders and with the
//! tangent λ₁ (`*_tangent`: one vector, renormalised every 10 steps, as a study's default).
//! The `*_recorded` pair adds the sweep's recorder as each case's observer. Both give the
//! same bits (tests/lockstep.rs). Per case-step = time / (4 × 200).
//! `cargo bench --bench lockstep`.

use std::path::Path;
use std::sync::Arc;

use divan::Bencher;
use kedsweep::case::record::Recorder;
use kedsweep::fem::system::MechanismSystem;
use kedsweep::solve::factor::LltSymbolicCache;
use kedsweep::solve::lockstep::{self, Batch};
use kedsweep::solve::newmark::{self, NoObserver, Observer, Workspace};
use kedsweep::solve::settings::NewmarkSettings;
use kedsweep::solve::system::System;
use kedsweep::solve::tangent::{TangentSettings, Tangents};
use kedsweep::study::{LoadOptions, Study};

const W: usize = 4;

fn main() {
    divan::main();
}

/// The four systems and their settings (`nonlinear` or the linear model).
fn cases(nonlinear: bool) -> ([MechanismSystem; W], NewmarkSettings) {
    let text = format!(
        "name = \"bench\"\n[simulation]\nduration = 0.02\ninitial = \"rest\"\nnonlinear = {nonlinear}\n\
         [[grid]]\ndiameter = [0.016, 0.024]\nplatform_mass = [36.64, 60.0]\n"
    );
    let study = Study::from_text(Path::new("bench.toml"), text, &LoadOptions::default()).unwrap();
    let settings = NewmarkSettings::from_simulation(&study.cases[0].params.simulation);
    let systems = std::array::from_fn(|l| {
        let c = &study.cases[l];
        MechanismSystem::new(&c.mechanism().unwrap(), &c.params.damping).unwrap()
    });
    (systems, settings)
}

/// V workspaces for the systems' structure and their batch.
fn batch_for<const V: usize>(
    system: &MechanismSystem,
    settings: &NewmarkSettings,
) -> ([Workspace; V], Batch<V>) {
    let cache = LltSymbolicCache::default();
    let lanes: [Workspace; V] = std::array::from_fn(|_| {
        let pattern = Arc::new(newmark::pattern_of(system));
        Workspace::new(pattern, settings.solver, &cache)
    });
    let batch = Batch::<V>::for_workspaces(std::array::from_fn(|l| &lanes[l])).unwrap();
    (lanes, batch)
}

const MODELS: [bool; 2] = [true, false];

#[divan::bench(args = MODELS, sample_count = 10, sample_size = 1)]
fn scalar_in_turn(bencher: Bencher, nonlinear: bool) {
    let (mut systems, settings) = cases(nonlinear);
    let cache = LltSymbolicCache::default();
    let pattern = Arc::new(newmark::pattern_of(&systems[0]));
    let mut ws = Workspace::new(pattern, settings.solver, &cache);
    bencher.bench_local(|| {
        for system in systems.iter_mut() {
            newmark::integrate(system, &settings, &mut ws, &mut NoObserver);
        }
    });
}

#[divan::bench(args = MODELS, sample_count = 10, sample_size = 1)]
fn lockstep(bencher: Bencher, nonlinear: bool) {
    let (mut systems, settings) = cases(nonlinear);
    let (mut lanes, mut batch) = batch_for(&systems[0], &settings);
    let mut observers = [NoObserver, NoObserver, NoObserver, NoObserver];
    bencher.bench_local(|| {
        lockstep::integrate(
            &mut batch,
            &settings,
            systems.each_mut(),
            lanes.each_mut(),
            observers.each_mut(),
        )
    });
}

/// The same four cases as batches of V (1: the lockstep machinery alone; 2: half the
/// working set of 4).
#[divan::bench(consts = [1, 2], sample_count = 10, sample_size = 1)]
fn lockstep_narrow<const V: usize>(bencher: Bencher) {
    let (systems, settings) = cases(true);
    let mut systems = Vec::from(systems);
    let (mut lanes, mut batch) = batch_for::<V>(&systems[0], &settings);
    let mut observers: [NoObserver; V] = std::array::from_fn(|_| NoObserver);
    bencher.bench_local(|| {
        for group in systems.chunks_mut(V) {
            let group: &mut [MechanismSystem; V] = group.try_into().unwrap();
            lockstep::integrate(
                &mut batch,
                &settings,
                group.each_mut(),
                lanes.each_mut(),
                observers.each_mut(),
            );
        }
    });
}

/// A case's tangent vector as a study sets it up (seeded by its lane).
fn tangent(system: &MechanismSystem, seed: u64) -> Tangents {
    let settings = TangentSettings {
        renorm_steps: 10,
        transient: 0.01,
        seed,
    };
    Tangents::new(system.n_dof(), 1, settings)
}

/// The four cases in turn with their tangent vectors, each observed by `observer()`.
fn scalar_tangent_with<O: Observer<MechanismSystem>>(bencher: Bencher, observer: fn() -> O) {
    let (mut systems, settings) = cases(true);
    let cache = LltSymbolicCache::default();
    let pattern = Arc::new(newmark::pattern_of(&systems[0]));
    let mut ws = Workspace::new(pattern, settings.solver, &cache);
    bencher.bench_local(|| {
        for (l, system) in systems.iter_mut().enumerate() {
            let mut t = tangent(system, l as u64);
            let mut o = observer();
            newmark::integrate_with_tangents(system, &settings, &mut ws, &mut o, None, &mut t);
        }
    });
}

/// The four cases as one batch with their tangent vectors, each observed by `observer()`.
fn lockstep_tangent_with<O: Observer<MechanismSystem>>(bencher: Bencher, observer: fn() -> O) {
    let (mut systems, settings) = cases(true);
    let (mut lanes, mut batch) = batch_for(&systems[0], &settings);
    bencher.bench_local(|| {
        let mut observers: [O; W] = std::array::from_fn(|_| observer());
        let mut tangents: [Tangents; W] = std::array::from_fn(|l| tangent(&systems[l], l as u64));
        lockstep::integrate_with_tangents(
            &mut batch,
            &settings,
            systems.each_mut(),
            lanes.each_mut(),
            observers.each_mut(),
            tangents.each_mut().map(Some),
        )
    });
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn scalar_in_turn_tangent(bencher: Bencher) {
    scalar_tangent_with(bencher, || NoObserver);
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn lockstep_tangent(bencher: Bencher) {
    lockstep_tangent_with(bencher, || NoObserver);
}

/// The tangent pair again with the sweep's recorder as each case's observer (its series
/// every 2 steps as the paper study's, each limb's force and stress extremes at every
/// step): what a sweep's batch runs.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn scalar_in_turn_tangent_recorded(bencher: Bencher) {
    scalar_tangent_with(bencher, || Recorder::new(2));
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn lockstep_tangent_recorded(bencher: Bencher) {
    lockstep_tangent_with(bencher, || Recorder::new(2));
}
