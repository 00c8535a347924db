//! One case, start to finish: build its model and damping coefficients once (the modes at
//! t = 0, the λ₁ transient and the integrated system all come from them), integrate it
//! with what rides along (tangent vectors, twin), record it, and compute its indicators
//! and sections into a [`CaseResult`]. The sweep and the tests run cases through here; a
//! panic inside becomes a failed row.

pub mod batch;
pub mod coordinates;
pub mod integrate;
pub mod lyapunov;
pub mod record;
pub mod result;
pub mod sections;
pub mod validity;

use std::time::Instant;

use crate::solve::newmark::Workspace;
use crate::study::settings::Indicators;
use crate::study::{ModelKind, ResolvedCase};
pub use integrate::{CaseRun, MechanismSetup, Shared};
use record::Recorder;
use result::{CaseResult, REPORTED_MODES, Status};

/// What the study asks of every case beyond its physics.
#[derive(Debug, Clone, Copy)]
pub struct Asked<'a> {
    pub indicators: &'a Indicators,
    /// Record every this many steps (`output.every`).
    pub every: usize,
    /// A flag that, once non-zero, cuts the case at its next step (the sweep's clean
    /// stop; the cut case is not a result).
    pub cancel: Option<&'static std::sync::atomic::AtomicI32>,
    /// A wall-clock limit per case, s, over the cases' own `simulation.max_wall_time`
    /// (`run --case-timeout`).
    pub time_limit_s: Option<f64>,
}

impl Asked<'_> {
    /// The wall-clock limit of `case`, s.
    pub fn time_limit_of(&self, case: &ResolvedCase) -> Option<f64> {
        self.time_limit_s.or(case.params.simulation.max_wall_time)
    }
}

/// Runs one case into its result, reusing `workspace` (a worker's, replaced when the
/// case's structure differs) and the read-only `shared` caches.
pub fn run(
    case: &ResolvedCase,
    asked: Asked,
    workspace: &mut Option<Workspace>,
    shared: &Shared,
) -> CaseResult {
    let started = Instant::now();
    let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut ready = Ready::of(case, asked, started);
        let run = integrate::integrate_with(
            case,
            ready.setup.take(),
            workspace,
            shared,
            &mut ready.recorder,
            integrate::Riders {
                tangents: ready.tangents.as_mut(),
                twin: ready.twin.as_mut(),
            },
        );
        ready.integrated(run)
    }));
    match attempt {
        Ok(integrated) => finish(case, asked, integrated, started),
        Err(panic) => {
            *workspace = None; // it may be half-updated
            panicked(case, asked, panic, started)
        }
    }
}

/// The failed row of a case whose run panicked.
fn panicked(
    case: &ResolvedCase,
    asked: Asked,
    panic: Box<dyn std::any::Any + Send>,
    started: Instant,
) -> CaseResult {
    let what = panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()));
    CaseResult {
        index: case.index,
        status: Status::Failed,
        message: format!("internal error: {}", what.unwrap_or_else(|| "panic".into())),
        run: CaseRun::failed(String::new()),
        frequencies_hz: None,
        record: Recorder::new(asked.every),
        wall_time_s: started.elapsed().as_secs_f64(),
        lyapunov: None,
        coordinates: Vec::new(),
        sections: Vec::new(),
    }
}

/// A case made ready to integrate: its model and damping (once), its modes at t = 0, its
/// λ₁ transient, what rides along and its recorder.
struct Ready {
    setup: Option<integrate::MechanismSetup>,
    frequencies_hz: Option<[f64; REPORTED_MODES]>,
    transient_s: f64,
    tangents: Option<crate::solve::tangent::Tangents>,
    twin: Option<crate::solve::twin::Twin>,
    recorder: Recorder,
}

impl Ready {
    fn of(case: &ResolvedCase, asked: Asked, started: Instant) -> Self {
        let lyapunov_settings = &asked.indicators.lyapunov;
        faer::set_global_parallelism(faer::Par::Seq);
        let setup = integrate::MechanismSetup::of(case);
        let frequencies_hz = setup.as_ref().and_then(|s| {
            let f = s.lowest_frequencies().ok()?;
            (f.len() == REPORTED_MODES).then(|| std::array::from_fn(|k| f[k]))
        });
        let n_dof = setup.as_ref().map_or(1, |s| s.model.n_dof());
        let f1_hz = frequencies_hz.map(|f: [f64; REPORTED_MODES]| f[0]);
        let rayleigh = setup
            .as_ref()
            .and_then(|s| s.rayleigh.as_ref().ok().copied());
        let rate = integrate::decay_rate_at(case, rayleigh, f1_hz);
        let transient = integrate::transient_of(case, lyapunov_settings.transient, rate);
        let tangents = lyapunov::tangents_for(case, lyapunov_settings, n_dof, transient);
        let twin = lyapunov::twin_for(case, lyapunov_settings, n_dof, transient);
        let recorder = Recorder::new(asked.every)
            .stopping_on_yield(case.params.simulation.stop_on_yield)
            .cancelled_by(asked.cancel)
            .limited_to(
                asked
                    .time_limit_of(case)
                    .map(|s| started + std::time::Duration::from_secs_f64(s.min(1e9))),
            );
        Ready {
            setup,
            frequencies_hz,
            transient_s: transient,
            tangents,
            twin,
            recorder,
        }
    }

    /// What the integration `run` gives the case's indicators.
    fn integrated(self, run: CaseRun) -> Integrated {
        let lyapunov = self
            .tangents
            .as_ref()
            .map(|t| lyapunov::lyapunov_of(t, self.twin.as_ref(), self.transient_s));
        Integrated {
            run,
            frequencies_hz: self.frequencies_hz,
            record: self.recorder,
            lyapunov,
            transient_s: self.transient_s,
        }
    }
}

/// What the integration of a case gives its indicators.
struct Integrated {
    run: CaseRun,
    frequencies_hz: Option<[f64; REPORTED_MODES]>,
    record: Recorder,
    lyapunov: Option<result::Lyapunov>,
    /// The λ₁ transient, s (the study's or the case's default).
    transient_s: f64,
}

/// The status, indicators and sections of an integrated case.
fn finish(
    case: &ResolvedCase,
    asked: Asked,
    integrated: Integrated,
    started: Instant,
) -> CaseResult {
    let Integrated {
        run,
        frequencies_hz,
        record,
        lyapunov,
        transient_s,
    } = integrated;
    let (mut status, mut message) = CaseResult::status_of(&run);
    if let (Status::Ok, true, Some((limb, t))) =
        (status, record.stopped_on_yield(), record.first_yield())
    {
        message = format!(
            "stopped at the first yield (simulation.stop_on_yield): limb {limb} at {t:.4} s"
        );
    }
    if record.timed_out() && status != Status::Failed {
        let sim = &case.params.simulation;
        message = format!(
            "stopped at its wall-clock limit of {} s (simulation.max_wall_time or run --case-timeout) at t = {:.4} s of {} s; `kedsweep run … --resume --retry timeout` with a larger limit runs it again",
            asked.time_limit_of(case).unwrap_or(f64::INFINITY),
            record.end_time_s,
            sim.duration
        );
        status = Status::Timeout;
    }
    let series = record.series();
    let model = case.params.model;
    let forcing_period = (model == ModelKind::Duffing)
        .then(|| 2.0 * std::f64::consts::PI / case.params.duffing.forcing_frequency);
    let sections = sections::configured(
        series.view(),
        &asked.indicators.sections,
        model,
        forcing_period,
    );
    let inputs = coordinates::Inputs {
        model,
        c_count: asked.indicators.zero_one_c_count,
        rosenstein: asked.indicators.lyapunov.series,
        seed: lyapunov::seed_of(case),
        lyapunov: lyapunov.as_ref(),
        stroboscopic: sections
            .iter()
            .filter_map(|s| {
                let coordinate = s.name.strip_prefix(sections::STROBOSCOPIC)?;
                Some((coordinate, &s.points[..]))
            })
            .collect(),
        transient_s,
    };
    let coordinates = coordinates::coordinates_of(series.view(), &inputs);
    CaseResult {
        index: case.index,
        status,
        message,
        run,
        frequencies_hz,
        record,
        wall_time_s: started.elapsed().as_secs_f64(),
        lyapunov,
        coordinates,
        sections,
    }
}
