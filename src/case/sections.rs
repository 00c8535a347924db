//! The study's Poincaré sections (`[indicators] sections`) of one case, computed from its
//! recorded series (columns: t, the coordinates, their velocities) with the Hermite
//! interpolation of `chaos::sections`: velocity-zero and hyperplane sections of one
//! coordinate, stroboscopic sections of every coordinate.

use super::record::{SERIES_COLUMNS, VELOCITY_OFFSET};
use crate::chaos::sections::{self, Crossing};
use crate::study::ModelKind;
use crate::study::settings::{SectionSetting, SectionSpec, coordinates};

use ndarray::ArrayView2;

/// The name of a stroboscopic section before its coordinate ("stroboscopic x").
pub const STROBOSCOPIC: &str = "stroboscopic ";

/// The recorded state at a section point: every series column after t (x … wz).
pub type PointState = [f64; SERIES_COLUMNS - 1];

/// One section's points, named as the sections table writes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// "velocity-zero x", "hyperplane z=0.001 up", "stroboscopic x".
    pub name: String,
    pub points: Vec<Crossing>,
    /// Per point, every recorded coordinate and velocity interpolated at its time (so
    /// y against ẏ can be drawn at the x-crossings).
    pub states: Vec<PointState>,
}

impl Section {
    fn new(name: String, points: Vec<Crossing>, series: ArrayView2<f64>) -> Section {
        let t = series.column(0);
        let states = points
            .iter()
            .map(|p| {
                let mut state = [f64::NAN; SERIES_COLUMNS - 1];
                for i in 0..VELOCITY_OFFSET {
                    let (x, v) = super::record::recorded_columns(i);
                    let (xi, vi) = sections::state_at(t, series.column(x), series.column(v), p.t);
                    (state[x - 1], state[v - 1]) = (xi, vi);
                }
                state
            })
            .collect();
        Section {
            name,
            points,
            states,
        }
    }
}

/// The series columns of a coordinate: (displacement, velocity), after the time column.
pub(super) fn columns(model: ModelKind, coordinate: &str) -> Option<(usize, usize)> {
    let names = coordinates(model);
    let i = names.iter().position(|c| *c == coordinate)?;
    Some(super::record::recorded_columns(i))
}

/// Every configured section of a case; `forcing_period` is the Duffing model's 2π/Ω, the
/// default stroboscopic period.
pub fn configured(
    series: ArrayView2<f64>,
    settings: &[SectionSetting],
    model: ModelKind,
    forcing_period: Option<f64>,
) -> Vec<Section> {
    if series.nrows() < 2 {
        return Vec::new();
    }
    let t = series.column(0);
    let mut out = Vec::new();
    for setting in settings {
        let first = out.len();
        match &setting.spec {
            SectionSpec::VelocityZero { coordinate } => {
                if let Some((x, v)) = columns(model, coordinate) {
                    out.push(Section::new(
                        format!("velocity-zero {coordinate}"),
                        sections::velocity_zero(t, series.column(x), series.column(v)),
                        series,
                    ));
                }
            }
            SectionSpec::Hyperplane {
                coordinate,
                level,
                direction,
            } => {
                if let Some((x, v)) = columns(model, coordinate) {
                    out.push(Section::new(
                        format!("hyperplane {coordinate}={level} {}", direction.word()),
                        sections::hyperplane(
                            t,
                            series.column(x),
                            series.column(v),
                            *level,
                            *direction,
                        ),
                        series,
                    ));
                }
            }
            SectionSpec::Stroboscopic { period } => {
                let Some(period) = period.or(forcing_period) else {
                    continue;
                };
                for coordinate in coordinates(model) {
                    let (x, v) = columns(model, coordinate).expect("a model coordinate");
                    out.push(Section::new(
                        format!("{STROBOSCOPIC}{coordinate}"),
                        sections::stroboscopic(t, series.column(x), series.column(v), period, 0.0),
                        series,
                    ));
                }
            }
        }
        if let Some(after) = setting.after {
            for section in &mut out[first..] {
                let keep = section.points.partition_point(|p| p.t < after);
                section.points.drain(..keep);
                section.states.drain(..keep);
            }
        }
    }
    out
}
