//! The study's Poincaré sections (`[indicators] sections`) of one case, computed from its
//! recorded series (columns: t, the coordinates, their velocities) with the Hermite
//! interpolation of `chaos::sections`: velocity-zero and hyperplane sections of one
//! coordinate, stroboscopic sections of every coordinate.

use crate::chaos::sections::{self, Crossing};
use crate::study::ModelKind;
use crate::study::settings::{SectionSetting, SectionSpec, coordinates};

use ndarray::ArrayView2;

/// The name of a stroboscopic section before its coordinate ("stroboscopic x").
pub const STROBOSCOPIC: &str = "stroboscopic ";

/// One section's points, named as the sections table writes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// "velocity-zero x", "hyperplane z=0.001 up", "stroboscopic x".
    pub name: String,
    pub points: Vec<Crossing>,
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
                    out.push(Section {
                        name: format!("velocity-zero {coordinate}"),
                        points: sections::velocity_zero(t, series.column(x), series.column(v)),
                    });
                }
            }
            SectionSpec::Hyperplane {
                coordinate,
                level,
                direction,
            } => {
                if let Some((x, v)) = columns(model, coordinate) {
                    out.push(Section {
                        name: format!("hyperplane {coordinate}={level} {}", direction.word()),
                        points: sections::hyperplane(
                            t,
                            series.column(x),
                            series.column(v),
                            *level,
                            *direction,
                        ),
                    });
                }
            }
            SectionSpec::Stroboscopic { period } => {
                let Some(period) = period.or(forcing_period) else {
                    continue;
                };
                for coordinate in coordinates(model) {
                    let (x, v) = columns(model, coordinate).expect("a model coordinate");
                    out.push(Section {
                        name: format!("{STROBOSCOPIC}{coordinate}"),
                        points: sections::stroboscopic(
                            t,
                            series.column(x),
                            series.column(v),
                            period,
                            0.0,
                        ),
                    });
                }
            }
        }
        if let Some(after) = setting.after {
            for section in &mut out[first..] {
                section.points.retain(|p| p.t >= after);
            }
        }
    }
    out
}
