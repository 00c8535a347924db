//! The platform coordinates' series indicators (the 0–1 test, frequencies, labels of
//! `chaos::series`) and velocity-zero sections, from a case's recorded series.

use ndarray::ArrayView2;

use super::result::{Coordinate, Lyapunov};
use super::sections;
use crate::chaos::convergence::LleStatus;
use crate::chaos::label::Exponent;
use crate::chaos::sections::velocity_zero;
use crate::chaos::series::{LabelExponent, SeriesOptions, analyze_series_with};
use crate::study::ModelKind;

/// Series indicators and velocity-zero sections of the platform coordinates from the
/// recorded series; the labels use the tangent λ₁ only when it converged.
pub(super) fn coordinates_of(
    series: ArrayView2<f64>,
    model: ModelKind,
    c_count: usize,
    rosenstein: bool,
    seed: u64,
    lyapunov: Option<&Lyapunov>,
) -> Vec<Coordinate> {
    let exponent = match lyapunov.and_then(|l| Some((l.lle_per_s?, l.status))) {
        Some((l, LleStatus::Converged)) => Exponent::Converged(l),
        _ => Exponent::None,
    };
    let options = SeriesOptions {
        seed,
        c_count,
        rosenstein,
        exponent: LabelExponent::Given(exponent),
    };
    let names: &[&'static str] = match model {
        ModelKind::Mechanism => &["x", "y", "z"],
        ModelKind::Duffing => &["x"],
    };
    names
        .iter()
        .map(|&name| {
            let (xc, vc) = sections::columns(model, name).expect("a model coordinate");
            let (t, x, v) = (series.column(0), series.column(xc), series.column(vc));
            Coordinate {
                name,
                indicators: analyze_series_with(t, x, Some(v), &options).ok(),
                section: velocity_zero(t, x, v),
            }
        })
        .collect()
}
