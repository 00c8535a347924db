//! Rayleigh damping coefficients of a case (MODEL.md §7): the fixed-frequency default,
//! explicit a_M, a_K, or "modal": ζ at the case's own two lowest natural frequencies
//! above f_min at t = 0.

use super::modal::{self, ModalError};
use super::model::MechanismModel;
use crate::study::params::DampingParams;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DampingError {
    #[error(
        "modal damping needs two natural frequencies above {f_min_hz} Hz at t = 0, found {found}"
    )]
    TooFewModes { f_min_hz: f64, found: usize },
    #[error(transparent)]
    Modal(#[from] ModalError),
}

/// (a_M, a_K) for this case.
pub fn coefficients(
    damping: &DampingParams,
    model: &MechanismModel,
) -> Result<(f64, f64), DampingError> {
    if let Some(c) = damping.coefficients() {
        return Ok(c);
    }
    let frozen = model.freeze(&model.pose(0.0));
    let modes = modal::modes(model, &frozen, None, model.n_dof())?;
    let above: Vec<f64> = modes
        .iter()
        .map(|m| m.frequency_hz)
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
