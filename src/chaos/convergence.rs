//! When a λ₁ estimate is an exponent and how sure it is (MODEL.md §9, revised;
//! docs/INDICATORS.md "When λ₁ is converged"):
//!
//! - `lle_converged` needs **both** (a) a window T ≥ max(10/|λ₁|, 100 renormalisation
//!   intervals) and (b) a running estimate that moved by less than max(5 % of |λ₁|,
//!   0.05 1/s) over the last quarter of the window. When (a) fails the status is
//!   `window_short` (checked first: a short window is a finite-time rate however still
//!   it sits), when (b) fails `drifting`.
//! - the standard error is that of batch means: the window's log-stretches in
//!   B = max(10, ⌊√n⌋) consecutive batches of equal length (the earliest n mod B dropped),
//!   each batch's rate r_b, and SE = sd(r_b)/√B. The 95 % interval is λ₁ ± t_{B−1} SE
//!   (Student's t: the batches estimate their own spread).

use std::fmt;

/// e-folding times the window must span: T ≥ `E_FOLDS`/|λ₁|.
pub const E_FOLDS: f64 = 10.0;
/// Renormalisations the window must span.
pub const MIN_RENORMALISATIONS: usize = 100;
/// The running estimate may move by max(`DRIFT_FRACTION`·|λ₁|, `DRIFT_FLOOR_PER_S`) over
/// the last quarter of the window.
pub const DRIFT_FRACTION: f64 = 0.05;
pub const DRIFT_FLOOR_PER_S: f64 = 0.05;
/// Fewest batches of the standard error.
pub const MIN_BATCHES: usize = 10;

/// Why λ₁ is or is not an exponent (`lle_status`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LleStatus {
    Converged,
    /// The window is shorter than max(10/|λ₁|, 100 renormalisations), or no window
    /// was counted at all.
    WindowShort,
    /// The window is long enough, the running estimate still moves.
    Drifting,
    /// Tangent vectors off (`lyapunov.enabled = false`).
    Off,
}

impl LleStatus {
    pub fn name(self) -> &'static str {
        match self {
            LleStatus::Converged => "converged",
            LleStatus::WindowShort => "window_short",
            LleStatus::Drifting => "drifting",
            LleStatus::Off => "off",
        }
    }
}

impl fmt::Display for LleStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The shortest window in which a rate of size `rate_per_s` can converge, s.
pub fn minimum_window(rate_per_s: f64, renorm_interval_s: f64) -> f64 {
    (E_FOLDS / rate_per_s.abs()).max(MIN_RENORMALISATIONS as f64 * renorm_interval_s)
}

/// The status of λ₁ = `lle` over a window of `renormalisations` intervals of
/// `renorm_interval_s`, with the running estimate `(t, λ₁(t))`.
pub fn status(
    lle: Option<f64>,
    renormalisations: usize,
    renorm_interval_s: f64,
    running: &[(f64, f64)],
) -> LleStatus {
    let Some(lle) = lle else {
        return LleStatus::WindowShort;
    };
    let window = renormalisations as f64 * renorm_interval_s;
    if renormalisations < MIN_RENORMALISATIONS || window < E_FOLDS / lle.abs() {
        return LleStatus::WindowShort;
    }
    match drift(running, window) {
        Some(moved) if moved < (DRIFT_FRACTION * lle.abs()).max(DRIFT_FLOOR_PER_S) => {
            LleStatus::Converged
        }
        _ => LleStatus::Drifting,
    }
}

/// Why `status` is not `converged`, in words with the numbers (none when it is, or off).
pub fn explain(
    status: LleStatus,
    lle: Option<f64>,
    renormalisations: usize,
    renorm_interval_s: f64,
    running: &[(f64, f64)],
) -> Option<String> {
    let window = renormalisations as f64 * renorm_interval_s;
    match (status, lle) {
        (LleStatus::WindowShort, None) => {
            Some("no window counted: the run ended before the transient".to_string())
        }
        (LleStatus::WindowShort, Some(l)) => Some(format!(
            "window {window:.3} s ({renormalisations} renormalisations) is shorter than max(10/|λ₁|, 100 renormalisations) = {:.3} s: a finite-time rate",
            minimum_window(l, renorm_interval_s)
        )),
        (LleStatus::Drifting, Some(l)) => Some(format!(
            "the running λ₁ moved {:.3} 1/s over the last quarter of the window, more than max(5 % of |λ₁|, 0.05 1/s) = {:.3}",
            drift(running, window).unwrap_or(f64::NAN),
            (DRIFT_FRACTION * l.abs()).max(DRIFT_FLOOR_PER_S)
        )),
        _ => None,
    }
}

/// How far the running estimate moved over the last quarter of the window.
pub fn drift(running: &[(f64, f64)], window_s: f64) -> Option<f64> {
    let &(t_end, last) = running.last()?;
    let from = t_end - 0.25 * window_s;
    let &(_, earlier) = running.iter().find(|(t, _)| *t >= from)?;
    Some((last - earlier).abs())
}

/// A rate's batch-means standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandardError {
    /// 1/s.
    pub standard_error: f64,
    pub batches: usize,
    /// Half-width of the 95 % interval, t_{B−1}·SE, 1/s.
    pub half_width_95: f64,
}

/// Batch means of `logs` (one ln-stretch per `interval_s`); none below 2·`MIN_BATCHES` logs
/// (a batch needs two stretches to average anything).
pub fn batch_means(logs: &[f64], interval_s: f64) -> Option<StandardError> {
    let n = logs.len();
    if n < 2 * MIN_BATCHES {
        return None;
    }
    let batches = ((n as f64).sqrt().floor() as usize).max(MIN_BATCHES);
    let size = n / batches;
    let used = &logs[n - batches * size..];
    let rates: Vec<f64> = used
        .chunks_exact(size)
        .map(|b| b.iter().sum::<f64>() / (size as f64 * interval_s))
        .collect();
    let mean = rates.iter().sum::<f64>() / batches as f64;
    let variance = rates.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (batches - 1) as f64;
    let standard_error = (variance / batches as f64).sqrt();
    Some(StandardError {
        standard_error,
        batches,
        half_width_95: student_t_975(batches - 1) * standard_error,
    })
}

/// The 97.5 % quantile of Student's t with `dof` degrees of freedom (table to 30, then
/// the Cornish–Fisher expansion, within 1e−3 beyond).
pub fn student_t_975(dof: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::INFINITY,
        1..=30 => TABLE[dof - 1],
        _ => {
            let (z, n) = (1.959_964_f64, dof as f64);
            z + (z.powi(3) + z) / (4.0 * n)
                + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * n * n)
        }
    }
}

/// The default transient (MODEL.md §9, revised): two decay times of the slowest damped
/// mode at t = 0, 2/(ζ₁ω₁), but at most half the duration; `decay_rate_per_s` = ζ₁ω₁
/// (0: undamped, half the duration).
pub fn default_transient(decay_rate_per_s: f64, duration_s: f64) -> f64 {
    let half = 0.5 * duration_s;
    if decay_rate_per_s > 0.0 {
        (2.0 / decay_rate_per_s).min(half)
    } else {
        half
    }
}
