//! What one finished case contributes to the output: its status, integration statistics,
//! natural frequencies at t = 0 and the recorder's series and extremes.

use super::integrate::CaseRun;
use super::record::Recorder;
use crate::chaos::convergence::{LleStatus, StandardError};
use crate::solve::newmark::Outcome;

pub use super::integrate::REPORTED_MODES;

/// `ok | buckled | diverged | failed | timeout`. `buckled` is a physical finding, not an error:
/// the static start found the tangent stiffness indefinite under the t = 0 load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Buckled,
    Diverged,
    Failed,
    /// Over its wall-clock limit (`simulation.max_wall_time`, `run --case-timeout`): cut
    /// at the simulated time it reached; `run --retry timeout` runs it again.
    Timeout,
}

/// Whether a status read back from a run counts as done right (`ok`, or `buckled`: a
/// finding); any other is a case to look at (and to retry).
pub fn ended_fine(status: &str) -> bool {
    matches!(status, "ok" | "buckled")
}

impl Status {
    /// Ok or buckled (see [`ended_fine`]).
    pub fn is_fine(self) -> bool {
        ended_fine(self.name())
    }

    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Buckled => "buckled",
            Status::Diverged => "diverged",
            Status::Failed => "failed",
            Status::Timeout => "timeout",
        }
    }
}

/// The tangent-method estimate of one case.
#[derive(Debug, Clone)]
pub struct Lyapunov {
    /// λ₁, 1/s (none if the run ended before a window was counted).
    pub lle_per_s: Option<f64>,
    /// The rule of `chaos::convergence` (MODEL.md §9): window and drift.
    pub status: LleStatus,
    /// Batch means of the window's log-stretches (none below 20 renormalisations).
    pub standard_error: Option<StandardError>,
    /// Why the status is not `converged`, in words with the numbers.
    pub note: Option<String>,
    /// The transient this case used, s (the study's or the case's default).
    pub transient_s: f64,
    pub window_s: f64,
    /// (t, running λ₁).
    pub running: Vec<(f64, f64)>,
    /// The k exponents λ₁…λ_k in 1/s (`lyapunov.vectors = k`), in QR order (descending
    /// up to the estimates' noise); none if no window was counted.
    pub spectrum: Option<Vec<f64>>,
    /// With k > 1: all k running exponents at each entry of `running`.
    pub running_spectrum: Vec<Vec<f64>>,
    /// The twin-trajectory λ₁, 1/s, when asked for and it ran through.
    pub twin_per_s: Option<f64>,
}

/// The series indicators and velocity-zero section of one platform coordinate.
#[derive(Debug, Clone)]
pub struct Coordinate {
    pub name: &'static str,
    pub indicators: Option<crate::chaos::series::SeriesIndicators>,
    pub section: Vec<crate::chaos::sections::Crossing>,
    /// The period of its stroboscopic section in forcing periods (`chaos::period`), when
    /// the case has one and it repeats.
    pub period: Option<usize>,
}

/// One case's results.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub index: usize,
    pub status: Status,
    /// Empty when ok; what happened otherwise.
    pub message: String,
    pub run: CaseRun,
    /// f1…f6 at t = 0 (mechanism).
    pub frequencies_hz: Option<[f64; REPORTED_MODES]>,
    pub record: Recorder,
    /// The whole case: setup, modes, integration.
    pub wall_time_s: f64,
    pub lyapunov: Option<Lyapunov>,
    /// x, y, z (the Duffing model: x).
    pub coordinates: Vec<Coordinate>,
    /// The study's Poincaré sections (`[indicators] sections`).
    pub sections: Vec<super::sections::Section>,
}

impl Lyapunov {
    /// `lle_converged`: none without an estimate.
    pub fn converged(&self) -> Option<bool> {
        self.lle_per_s.map(|_| self.status == LleStatus::Converged)
    }
}

impl CaseResult {
    pub fn status_of(run: &CaseRun) -> (Status, String) {
        match &run.outcome {
            Outcome::Buckled {
                lowest_eigenvalue, ..
            } => (
                Status::Buckled,
                format!(
                    "buckled under the t = 0 load: the static tangent stiffness is indefinite (lowest eigenvalue {lowest_eigenvalue:.4e}); the mode: {}",
                    run.buckling_mode
                        .as_ref()
                        .map_or("not located".into(), |m| m.words())
                ),
            ),
            Outcome::Completed => (Status::Ok, String::new()),
            Outcome::Diverged {
                time,
                residual,
                reason,
            } => (
                Status::Diverged,
                format!("diverged at t = {time} s (residual {residual:.3e}): {reason}"),
            ),
            Outcome::Failed { message } => (Status::Failed, message.clone()),
        }
    }
}
