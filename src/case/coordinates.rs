//! The platform coordinates' series indicators (the 0–1 test, frequencies, labels of
//! `chaos::series`) and velocity-zero sections, from a case's recorded series.

use ndarray::ArrayView2;

use super::result::{Coordinate, Lyapunov};
use super::sections;
use crate::chaos::convergence::LleStatus;
use crate::chaos::label::{Exponent, Label};
use crate::chaos::period::section_period;
use crate::chaos::sections::{Crossing, velocity_zero};
use crate::chaos::series::{LabelExponent, SeriesOptions, analyze_series_with};
use crate::study::ModelKind;

/// The case-wide inputs of the coordinates' indicators.
pub(super) struct Inputs<'a> {
    pub model: ModelKind,
    pub c_count: usize,
    pub rosenstein: bool,
    pub seed: u64,
    pub lyapunov: Option<&'a Lyapunov>,
    /// The case's stroboscopic sections: (coordinate, points), for their periods.
    pub stroboscopic: Vec<(&'a str, &'a [Crossing])>,
    /// Points before this time are left out of the periods, s (the λ₁ transient).
    pub transient_s: f64,
}

/// Series indicators and velocity-zero sections of the platform coordinates from the
/// recorded series; the labels use the tangent λ₁ only when it converged. A coordinate
/// whose stroboscopic section repeats with a period p (`chaos::period`) is periodic with
/// that period, whatever the series' own evidence says (a decaying or growing amplitude
/// keeps its label).
pub(super) fn coordinates_of(series: ArrayView2<f64>, inputs: &Inputs) -> Vec<Coordinate> {
    let Inputs {
        model,
        c_count,
        rosenstein,
        seed,
        lyapunov,
        ..
    } = *inputs;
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
            let period = inputs
                .stroboscopic
                .iter()
                .find(|(c, _)| *c == name)
                .and_then(|(_, points)| section_period(points, inputs.transient_s));
            let mut indicators = analyze_series_with(t, x, Some(v), &options).ok();
            if let (Some(i), Some(_)) = (indicators.as_mut(), period)
                && !matches!(i.label, Some(Label::Decaying | Label::Unstable))
            {
                i.label = Some(Label::Periodic);
            }
            Coordinate {
                name,
                indicators,
                section: velocity_zero(t, x, v),
                period,
            }
        })
        .collect()
}
