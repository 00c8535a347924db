//! The bifurcation diagram of a one-parameter sweep: the section values of every case
//! against the parameter, as small dots from a raster (any number of points costs the
//! raster's size), stacked above λ₁ (λ₁…λ_k when written) against the parameter —
//! converged estimates filled, others hollow, coloured by regime, the zero line drawn,
//! the cases outside the model's validity crossed and those that did not run through
//! marked along the bottom.

use std::path::Path;

use plotters::prelude::*;

use super::DrawError;
use super::canvas::{Area, Failure, draw_png, legend, range, scale, xy_chart};
use super::palette::{legend_group, legend_rank, regime_colour};

/// Raster cells of a panel: about one per pixel of its plotting area.
const CELLS: (usize, usize) = (1400, 440);
const INSIDE: u8 = 1;
const OUTSIDE: u8 = 2;

/// Section points binned into pixels: what is drawn, whatever the number of points.
#[derive(Debug, Clone)]
pub struct Raster {
    pub x: (f64, f64),
    pub y: (f64, f64),
    cells: Vec<u8>,
    /// Points added.
    pub points: usize,
}

impl Raster {
    /// An empty raster over the data ranges `x` × `y`.
    pub fn new(x: (f64, f64), y: (f64, f64)) -> Raster {
        Raster {
            x,
            y,
            cells: vec![0; CELLS.0 * CELLS.1],
            points: 0,
        }
    }

    fn cell(&self, x: f64, y: f64) -> Option<usize> {
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        if !(0.0..=1.0).contains(&fx) || !(0.0..=1.0).contains(&fy) {
            return None;
        }
        let i = ((fx * CELLS.0 as f64) as usize).min(CELLS.0 - 1);
        let j = ((fy * CELLS.1 as f64) as usize).min(CELLS.1 - 1);
        Some(j * CELLS.0 + i)
    }

    /// Adds a point of a case inside (or outside) the model's validity.
    pub fn add(&mut self, x: f64, y: f64, valid: bool) {
        if let Some(c) = self.cell(x, y) {
            self.cells[c] |= if valid { INSIDE } else { OUTSIDE };
            self.points += 1;
        }
    }

    /// Whether a case outside the model's validity put a point in.
    pub fn any_outside(&self) -> bool {
        self.cells.iter().any(|c| c & OUTSIDE != 0)
    }

    /// The occupied cells' centres and whether a valid case put a point there.
    fn dots(&self) -> impl Iterator<Item = (f64, f64, bool)> + '_ {
        let (dx, dy) = (
            (self.x.1 - self.x.0) / CELLS.0 as f64,
            (self.y.1 - self.y.0) / CELLS.1 as f64,
        );
        self.cells
            .iter()
            .enumerate()
            .filter(|(_, c)| **c != 0)
            .map(move |(k, c)| {
                let (i, j) = (k % CELLS.0, k / CELLS.0);
                (
                    self.x.0 + (i as f64 + 0.5) * dx,
                    self.y.0 + (j as f64 + 0.5) * dy,
                    c & INSIDE != 0,
                )
            })
    }
}

/// One case in the λ panel.
#[derive(Debug, Clone, PartialEq)]
pub struct LambdaPoint {
    pub x: f64,
    /// λ₁ first, then λ₂ … λ_k when written.
    pub exponents: Vec<f64>,
    pub converged: bool,
    pub valid: bool,
    pub regime: String,
}

/// What a bifurcation figure shows.
pub struct BifurcationFigure<'a> {
    pub title: String,
    /// The parameter and its unit: (`diameter`, `m`).
    pub x_name: (String, String),
    /// Per section: its name, the value's name and unit (`x`, `m`), its raster.
    pub panels: Vec<(String, (String, String), &'a Raster)>,
    pub lambda: &'a [LambdaPoint],
    /// The parameter value and status of each case that did not run through.
    pub not_run: &'a [(f64, String)],
}

/// Draws `figure` into a PNG at `path`.
pub fn draw_bifurcation(path: &Path, figure: &BifurcationFigure) -> Result<(), DrawError> {
    let panel_height = 520u32;
    let height = 70 + panel_height * (figure.panels.len() as u32 + 1);
    draw_png(path, (1600, height), |root| {
        let (head, body) = root.split_vertically(70);
        head.draw_text(
            &figure.title,
            &("sans-serif", 28).into_font().color(&BLACK),
            (20, 20),
        )?;
        let areas = body.split_evenly((figure.panels.len() + 1, 1));
        let x_range = figure
            .panels
            .first()
            .map(|p| p.2.x)
            .unwrap_or_else(|| range(figure.lambda.iter().map(|p| p.x)));
        // A parameter of order 0.1 or more keeps its unit (F = 0.28 N, not 280 mN).
        let x_max = x_range.0.abs().max(x_range.1.abs());
        let (sx, px) = if x_max >= 0.1 {
            (1.0, "")
        } else {
            scale(x_max)
        };
        let x_desc = format!("{} [{px}{}]", figure.x_name.0, figure.x_name.1);
        for ((section, value, raster), area) in figure.panels.iter().zip(&areas) {
            draw_points(area, section, value, raster, (sx, &x_desc))?;
        }
        draw_lambda(&areas[figure.panels.len()], figure, x_range, (sx, &x_desc))
    })
}

fn draw_points(
    area: &Area,
    section: &str,
    (name, unit): &(String, String),
    raster: &Raster,
    (sx, x_desc): (f64, &str),
) -> Result<(), Failure> {
    let (sy, py) = scale(raster.y.0.abs().max(raster.y.1.abs()));
    let (x0, x1) = (raster.x.0 * sx, raster.x.1 * sx);
    let (y0, y1) = (raster.y.0 * sy, raster.y.1 * sy);
    let caption = format!(
        "{section}: {} points{}",
        raster.points,
        if raster.any_outside() {
            " (grey: cases outside the model's validity)"
        } else {
            ""
        }
    );
    let y_desc = format!("{name} at the section [{py}{unit}]");
    let mut chart = xy_chart(
        area,
        &caption,
        ((x0, x1), (y0, y1)),
        (x_desc, &y_desc),
        true,
    )?;
    let grey = RGBColor(150, 150, 150);
    chart.draw_series(raster.dots().map(|(x, y, inside)| {
        let colour = if inside { BLACK } else { grey };
        Circle::new((x * sx, y * sy), 1, colour.filled())
    }))?;
    Ok(())
}

fn draw_lambda(
    area: &Area,
    figure: &BifurcationFigure,
    x_range: (f64, f64),
    (sx, x_desc): (f64, &str),
) -> Result<(), Failure> {
    let (y0, y1) = range(
        figure
            .lambda
            .iter()
            .flat_map(|p| p.exponents.iter().copied())
            .chain([0.0]),
    );
    let (x0, x1) = (x_range.0 * sx, x_range.1 * sx);
    let k = figure
        .lambda
        .iter()
        .map(|p| p.exponents.len())
        .max()
        .unwrap_or(1);
    let what = if k > 1 {
        format!("λ₁ … λ_{k}")
    } else {
        "λ₁".into()
    };
    let caption = format!(
        "{what}: ● converged, ○ not converged, × outside validity{}",
        match figure.not_run.len() {
            0 => String::new(),
            n => format!("; × along the bottom: {n} cases that did not run through"),
        }
    );
    let y_desc = format!("{what} [1/s]");
    let mut chart = xy_chart(
        area,
        &caption,
        ((x0, x1), (y0, y1)),
        (x_desc, &y_desc),
        true,
    )?;
    chart.draw_series(LineSeries::new(
        [(x0, 0.0), (x1, 0.0)],
        BLACK.stroke_width(1),
    ))?;
    let grey = RGBColor(140, 140, 140);
    chart.draw_series(figure.lambda.iter().flat_map(|p| {
        p.exponents
            .iter()
            .skip(1)
            .filter(|l| l.is_finite())
            .map(move |&l| {
                let style = if p.converged {
                    grey.filled()
                } else {
                    grey.stroke_width(1)
                };
                Circle::new((p.x * sx, l), 2, style)
            })
    }))?;
    let mut groups: Vec<String> = figure
        .lambda
        .iter()
        .map(|p| legend_group(&p.regime))
        .collect();
    groups.sort_by_key(|r| legend_rank(r));
    groups.dedup();
    for group in groups {
        let colour = regime_colour(&group);
        let points = figure
            .lambda
            .iter()
            .filter(|p| legend_group(&p.regime) == group);
        chart
            .draw_series(points.filter_map(|p| {
                let l = *p.exponents.first()?;
                l.is_finite().then(|| {
                    let style = if p.converged {
                        colour.filled()
                    } else {
                        colour.stroke_width(2)
                    };
                    Circle::new((p.x * sx, l), 5, style)
                })
            }))?
            .label(group)
            .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
    }
    chart.draw_series(figure.lambda.iter().filter(|p| !p.valid).filter_map(|p| {
        let l = *p.exponents.first()?;
        l.is_finite()
            .then(|| Cross::new((p.x * sx, l), 6, BLACK.stroke_width(2)))
    }))?;
    let bottom = y0 + 0.03 * (y1 - y0);
    chart.draw_series(
        figure
            .not_run
            .iter()
            .map(|(x, _)| Cross::new((x * sx, bottom), 6, BLACK.stroke_width(2))),
    )?;
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}
