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
