//! One case from its parameters to its integrated motion: the same path for a single
//! run, the tests and the sweep. Builds the case's system (mechanism or Duffing) from a
//! model built once, a workspace for its structure (the symbolic factorisation from a
//! shared cache), and integrates it, handing each step to an observer.

use crate::chaos::convergence;
use crate::duffing::DuffingSystem;
use crate::fem::buckling::ModeSplit;
use crate::fem::damping::{self, DampingError};
use crate::fem::modal::{self, ModalError};
use crate::fem::model::MechanismModel;
use crate::fem::system::MechanismSystem;
use crate::mechanism::trajectory::KinematicsCache;
use crate::solve::factor::LltSymbolicCache;
use crate::solve::newmark::{self, Observer, Outcome, Workspace};
use crate::solve::rider::Rider;
use crate::solve::settings::{Initial, NewmarkSettings};
use crate::solve::stats::IntegrationStats;
use crate::solve::system::System;
use crate::solve::tangent::Tangents;
use crate::solve::twin::Twin;
use crate::study::{ModelKind, ResolvedCase};
use std::sync::Arc;

/// The result of integrating one case.
#[derive(Debug, Clone)]
pub struct CaseRun {
    pub outcome: Outcome,
    pub stats: IntegrationStats,
    pub n_dof: usize,
    /// Rayleigh coefficients used (mechanism).
    pub a_m: f64,
    pub a_k: f64,
    /// Where the buckling mode lives, when the static start found the mechanism buckled.
    pub buckling_mode: Option<ModeSplit>,
}

/// The workspace for `system`'s structure: `workspace` itself when it fits, else a new one.
pub(super) fn workspace_for<'w, S: System>(
    system: &S,
    settings: &NewmarkSettings,
    workspace: &'w mut Option<Workspace>,
    cache: &LltSymbolicCache,
) -> &'w mut Workspace {
    let pattern = newmark::pattern_of(system);
    if !workspace
        .as_ref()
        .is_some_and(|w| w.fits(&pattern, settings.solver))
    {
        *workspace = Some(Workspace::new(Arc::new(pattern), settings.solver, cache));
    }
    workspace.as_mut().expect("workspace just set")
}

/// Integrates `system` in `workspace` (replaced when it does not fit the structure).
pub fn integrate_system<S: System, O: Observer<S>>(
    system: &mut S,
    settings: &NewmarkSettings,
    workspace: &mut Option<Workspace>,
    cache: &LltSymbolicCache,
    observer: &mut O,
) -> (Outcome, IntegrationStats) {
    let ws = workspace_for(system, settings, workspace, cache);
    newmark::integrate(system, settings, ws, observer)
}

impl CaseRun {
    /// A case that could not be integrated at all.
    pub fn failed(message: String) -> Self {
        CaseRun {
            outcome: Outcome::Failed { message },
            stats: IntegrationStats::default(),
            n_dof: 0,
            a_m: f64::NAN,
            a_k: f64::NAN,
            buckling_mode: None,
        }
    }
}

/// What rides along a case's integration for λ₁ (MODEL.md §9): its tangent vectors and
/// its twin, each when asked for.
#[derive(Default)]
pub struct Riders<'a> {
    pub tangents: Option<&'a mut Tangents>,
    pub twin: Option<&'a mut Twin>,
}

impl<'a> Riders<'a> {
    /// The riders of a system of type `S`, in the order they step.
    fn of<S: System>(self) -> Vec<&'a mut dyn Rider<S>> {
        let mut list: Vec<&'a mut dyn Rider<S>> = Vec::with_capacity(2);
        if let Some(t) = self.tangents {
            list.push(t);
        }
        if let Some(t) = self.twin {
            list.push(t);
        }
        list
    }
}

/// What the cases of a sweep share read-only: symbolic factorisations by structure and
/// trajectory jet tables by (trajectory, dt, steps).
#[derive(Debug, Default)]
pub struct Shared {
    pub symbolic: LltSymbolicCache,
    pub kinematics: KinematicsCache,
}

/// Integrates one case of a study.
pub fn integrate<O: Observer<MechanismSystem> + Observer<DuffingSystem>>(
    case: &ResolvedCase,
    workspace: &mut Option<Workspace>,
    shared: &Shared,
    observer: &mut O,
) -> CaseRun {
    integrate_with(case, None, workspace, shared, observer, Riders::default())
}

/// The mechanism model of a case (`None` for a Duffing case).
pub fn model_of(case: &ResolvedCase) -> Option<MechanismModel> {
    case.mechanism().map(|inputs| MechanismModel::new(&inputs))
}

/// The natural frequencies at t = 0 a case reports (`f1_hz` … `f6_hz`).
pub const REPORTED_MODES: usize = 6;

/// A mechanism case's model and its Rayleigh coefficients, each computed once per case;
/// the error is the case's failure. Modal damping runs the modal analysis at t = 0 for
/// them, and keeps the frequencies for the case to report (one eigen-solve per case, of
/// the eigenvalues alone: a case reports no mode shapes).
pub struct MechanismSetup {
    pub model: MechanismModel,
    pub rayleigh: Result<(f64, f64), DampingError>,
    /// Every natural frequency at t = 0, Hz, ascending, when the damping computed them.
    pub frequencies_at_t0: Option<Vec<f64>>,
}

impl MechanismSetup {
    /// `None` for a Duffing case.
    pub fn of(case: &ResolvedCase) -> Option<Self> {
        let model = model_of(case)?;
        let d = &case.params.damping;
        let (rayleigh, frequencies_at_t0) = match d.coefficients() {
            Some(c) => (Ok(c), None),
            None => {
                let frozen = model.freeze(&model.pose(0.0));
                match modal::frequencies(&model, &frozen, None) {
                    Ok(frequencies) => (
                        damping::coefficients_from(d, &frequencies),
                        Some(frequencies),
                    ),
                    Err(e) => (Err(e.into()), None),
                }
            }
        };
        Some(MechanismSetup {
            model,
            rayleigh,
            frequencies_at_t0,
        })
    }

    /// The lowest [`REPORTED_MODES`] natural frequencies at t = 0, Hz: those the setup
    /// kept, else computed (fewer only when the model has fewer DOFs).
    pub fn lowest_frequencies(&self) -> Result<std::borrow::Cow<'_, [f64]>, ModalError> {
        let lowest = |f: &[f64]| f.len().min(REPORTED_MODES);
        if let Some(frequencies) = &self.frequencies_at_t0 {
            return Ok(frequencies[..lowest(frequencies)].into());
        }
        let frozen = self.model.freeze(&self.model.pose(0.0));
        let mut frequencies = modal::frequencies(&self.model, &frozen, None)?;
        frequencies.truncate(lowest(&frequencies));
        Ok(frequencies.into())
    }
}

/// Integrates one case with its mechanism `setup` when already built (else it is built
/// here), and the tangent vectors and the twin (MODEL.md §9) when given.
pub fn integrate_with<O: Observer<MechanismSystem> + Observer<DuffingSystem>>(
    case: &ResolvedCase,
    setup: Option<MechanismSetup>,
    workspace: &mut Option<Workspace>,
    shared: &Shared,
    observer: &mut O,
    riders: Riders,
) -> CaseRun {
    let settings = NewmarkSettings::from_simulation(&case.params.simulation);
    match case.params.model {
        ModelKind::Duffing => {
            let p = &case.params.duffing;
            let mut system = DuffingSystem {
                params: p.clone(),
                nonlinear: case.params.simulation.nonlinear,
            };
            let ws = workspace_for(&system, &settings, workspace, &shared.symbolic);
            // "rest" for the Duffing model is its given state (x(0), x'(0)), default 0.
            let (x0, v0) = ([p.initial_displacement], [p.initial_velocity]);
            let given = (settings.initial == Initial::Rest).then_some((&x0[..], &v0[..]));
            let (outcome, stats) = newmark::integrate_with_riders(
                &mut system,
                &settings,
                ws,
                observer,
                given,
                &mut riders.of(),
            );
            CaseRun {
                outcome,
                stats,
                n_dof: 1,
                a_m: p.damping / p.mass,
                a_k: 0.0,
                buckling_mode: None,
            }
        }
        ModelKind::Mechanism => {
            let mut system = match mechanism_system(case, setup, shared, &settings) {
                Ok(system) => system,
                Err(message) => return CaseRun::failed(message),
            };
            let ws = workspace_for(&system, &settings, workspace, &shared.symbolic);
            let (outcome, stats) = newmark::integrate_with_riders(
                &mut system,
                &settings,
                ws,
                observer,
                None,
                &mut riders.of(),
            );
            CaseRun::of(outcome, stats, &system)
        }
    }
}

/// A mechanism case's system, from its `setup` when already built (else built here),
/// with the shared trajectory jets for its dt and steps; why the case fails when it has
/// no 4-UPS-UPU model or its damping could not be set up.
pub fn mechanism_system(
    case: &ResolvedCase,
    setup: Option<MechanismSetup>,
    shared: &Shared,
    settings: &NewmarkSettings,
) -> Result<MechanismSystem, String> {
    match setup.or_else(|| MechanismSetup::of(case)) {
        None => Err(format!("case {} is not a 4-ups-upu case", case.label)),
        Some(MechanismSetup {
            rayleigh: Err(e), ..
        }) => Err(e.to_string()),
        Some(MechanismSetup {
            model,
            rayleigh: Ok(rayleigh),
            ..
        }) => {
            let mut system = MechanismSystem::with_rayleigh(model, rayleigh);
            let table =
                shared
                    .kinematics
                    .get(&system.model.trajectory, settings.dt, settings.steps);
            system.model.jets = Some(table);
            Ok(system)
        }
    }
}

impl CaseRun {
    /// The run of a mechanism `system` integrated to `outcome`.
    pub fn of(outcome: Outcome, stats: IntegrationStats, system: &MechanismSystem) -> Self {
        let buckling_mode = match &outcome {
            Outcome::Buckled { mode, .. } => Some(ModeSplit::of(&system.model, mode)),
            _ => None,
        };
        CaseRun {
            outcome,
            stats,
            n_dof: system.n_dof(),
            a_m: system.a_m,
            a_k: system.a_k,
            buckling_mode,
        }
    }
}

/// ζ₁ω₁, the slowest modal decay rate at t = 0 in 1/s, of a mechanism with Rayleigh
/// coefficients `rayleigh` whose lowest natural frequency is `f1_hz`: (a_M + a_K ω₁²)/2
/// (Rayleigh: the lowest mode decays slowest); the Duffing model's c/2m. None when the
/// damping could not be set up (the integration reports why).
pub fn decay_rate_at(
    case: &ResolvedCase,
    rayleigh: Option<(f64, f64)>,
    f1_hz: Option<f64>,
) -> Option<f64> {
    match case.params.model {
        ModelKind::Duffing => Some(0.5 * case.params.duffing.damping / case.params.duffing.mass),
        ModelKind::Mechanism => {
            let (a_m, a_k) = rayleigh?;
            Some(damping::modal_decay_rate(
                a_m,
                a_k,
                2.0 * std::f64::consts::PI * f1_hz?,
            ))
        }
    }
}

/// The same, building the model and its lowest mode (`plan`).
pub fn slowest_decay_rate(case: &ResolvedCase) -> Option<f64> {
    if case.params.model == ModelKind::Duffing {
        return decay_rate_at(case, None, None);
    }
    let setup = MechanismSetup::of(case)?;
    let f1 = *setup.lowest_frequencies().ok()?.first()?;
    decay_rate_at(case, setup.rayleigh.ok(), Some(f1))
}

/// The λ₁ transient of a case: the study's `lyapunov.transient`, else
/// min(2/(ζ₁ω₁), duration/2) (MODEL.md §9).
pub fn transient_of(
    case: &ResolvedCase,
    study_transient: Option<f64>,
    decay_rate: Option<f64>,
) -> f64 {
    study_transient.unwrap_or_else(|| {
        convergence::default_transient(decay_rate.unwrap_or(0.0), case.params.simulation.duration)
    })
}
