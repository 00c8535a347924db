//! Rayleigh damping coefficients of a case (MODEL.md §7): the fixed-frequency default,
//! explicit a_M, a_K, or "modal": ζ at the case's own two lowest natural frequencies
//! above f_min at t = 0.

use super::modal::{self, ModalError};
use super::model::MechanismModel;

/// How damping is given (MODEL.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DampingMode {
    /// ζ at two fixed frequencies (the default: 0.02 at 5 Hz and 200 Hz).
    Rayleigh,
    /// a_M and a_K directly.
    Coefficients,
    /// ζ at the case's own two lowest natural frequencies above `f_min_hz`.
    Modal,
}

/// Rayleigh damping `C = a_M M + a_K K_L`.
#[derive(Debug, Clone, PartialEq)]
pub struct DampingParams {
    pub mode: DampingMode,
    /// ζ (0.02).
    pub ratio: f64,
    /// First fixed frequency, Hz (5).
    pub frequency_a_hz: f64,
    /// Second fixed frequency, Hz (200).
    pub frequency_b_hz: f64,
    /// a_M, 1/s (coefficients mode).
    pub a_m: f64,
    /// a_K, s (coefficients mode).
    pub a_k: f64,
    /// Lowest natural frequency counted in modal mode, Hz (1).
    pub f_min_hz: f64,
}

impl Default for DampingParams {
    fn default() -> Self {
        DampingParams {
            mode: DampingMode::Rayleigh,
            ratio: 0.02,
            frequency_a_hz: 5.0,
            frequency_b_hz: 200.0,
            a_m: 0.0,
            a_k: 0.0,
            f_min_hz: 1.0,
        }
    }
}

impl DampingParams {
    /// (a_M, a_K) for the fixed-frequency and coefficient modes; `None` in modal mode,
    /// whose coefficients depend on the case's natural frequencies.
    pub fn coefficients(&self) -> Option<(f64, f64)> {
        match self.mode {
            DampingMode::Coefficients => Some((self.a_m, self.a_k)),
            DampingMode::Rayleigh => {
                let (wa, wb) = (
                    2.0 * std::f64::consts::PI * self.frequency_a_hz,
                    2.0 * std::f64::consts::PI * self.frequency_b_hz,
                );
                Some((
                    2.0 * self.ratio * wa * wb / (wa + wb),
                    2.0 * self.ratio / (wa + wb),
                ))
            }
            DampingMode::Modal => None,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DampingError {
    #[error(
        "modal damping needs two natural frequencies above {f_min_hz} Hz at t = 0, found {found}"
    )]
    TooFewModes { f_min_hz: f64, found: usize },
    #[error(transparent)]
    Modal(#[from] ModalError),
}

/// (a_M, a_K) for this case (modal damping: from a modal analysis at t = 0).
pub fn coefficients(
    damping: &DampingParams,
    model: &MechanismModel,
) -> Result<(f64, f64), DampingError> {
    if let Some(c) = damping.coefficients() {
        return Ok(c);
    }
    let frozen = model.freeze(&model.pose(0.0));
    let frequencies = modal::frequencies(model, &frozen, None)?;
    coefficients_from(damping, &frequencies)
}

/// (a_M, a_K) for this case from its natural frequencies at t = 0, Hz, ascending (unused
/// by fixed coefficients).
pub fn coefficients_from(
    damping: &DampingParams,
    frequencies_hz: &[f64],
) -> Result<(f64, f64), DampingError> {
    if let Some(c) = damping.coefficients() {
        return Ok(c);
    }
    let above: Vec<f64> = frequencies_hz
        .iter()
        .copied()
        .filter(|&f| f > damping.f_min_hz)
        .take(2)
        .collect();
    let [fa, fb] = above[..] else {
        return Err(DampingError::TooFewModes {
            f_min_hz: damping.f_min_hz,
            found: above.len(),
        });
    };
    let (wa, wb) = (
        2.0 * std::f64::consts::PI * fa,
        2.0 * std::f64::consts::PI * fb,
    );
    let z = damping.ratio;
    Ok((2.0 * z * wa * wb / (wa + wb), 2.0 * z / (wa + wb)))
}

/// The decay rate ζω = (a_M + a_K ω²)/2 of an undamped mode of circular frequency
/// `omega` under C = a_M M + a_K K (it grows with ω: the lowest mode decays slowest).
pub fn modal_decay_rate(a_m: f64, a_k: f64, omega: f64) -> f64 {
    0.5 * (a_m + a_k * omega * omega)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_rayleigh_coefficients_follow_model_md_section_7() {
        // ζ = 0.02 at 5 and 200 Hz: a_M = 2ζ ωa ωb/(ωa+ωb), a_K = 2ζ/(ωa+ωb).
        let (a_m, a_k) = DampingParams::default().coefficients().unwrap();
        let (wa, wb) = (10.0 * std::f64::consts::PI, 400.0 * std::f64::consts::PI);
        assert!((a_m - 0.04 * wa * wb / (wa + wb)).abs() < 1e-15 * a_m);
        assert!((a_k - 0.04 / (wa + wb)).abs() < 1e-15 * a_k);
        assert!(
            (a_m - 1.2261).abs() < 1e-3,
            "a_M ≈ 1.2 1/s as MODEL.md §6 says: {a_m}"
        );
    }
}
