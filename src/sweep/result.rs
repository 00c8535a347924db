//! What one finished case contributes to the output: its status, integration statistics,
//! natural frequencies at t = 0 and the recorder's series and extremes.

use super::record::Recorder;
use crate::simulate::CaseRun;
use crate::solve::newmark::Outcome;

/// `ok | diverged | failed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Diverged,
    Failed,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Diverged => "diverged",
            Status::Failed => "failed",
        }
    }
}

/// The tangent-method estimate of one case.
#[derive(Debug, Clone)]
pub struct Lyapunov {
    /// λ₁, 1/s (none if the run ended before a window was counted).
    pub lle_per_s: Option<f64>,
    /// Moved less than max(5 % of |λ₁|, 0.05 1/s) over the last quarter of the window.
    pub converged: Option<bool>,
    pub window_s: f64,
    /// (t, running λ₁).
    pub running: Vec<(f64, f64)>,
    /// The twin-trajectory λ₁, 1/s, when asked for and it ran through.
    pub twin_per_s: Option<f64>,
}

/// The series indicators and velocity-zero section of one platform coordinate.
#[derive(Debug, Clone)]
pub struct Coordinate {
    pub name: &'static str,
    pub indicators: Option<crate::chaos::series::SeriesIndicators>,
    pub section: Vec<crate::chaos::sections::Crossing>,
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
    pub frequencies_hz: Option<[f64; 6]>,
    pub record: Recorder,
    /// The whole case: setup, modes, integration.
    pub wall_time_s: f64,
    pub lyapunov: Option<Lyapunov>,
    /// x, y, z (the Duffing model: x).
    pub coordinates: Vec<Coordinate>,
    /// The study's Poincaré sections (`[indicators] sections`).
    pub sections: Vec<super::sections::Section>,
}

impl CaseResult {
    pub fn status_of(outcome: &Outcome) -> (Status, String) {
        match outcome {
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
