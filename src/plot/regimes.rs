//! The maps of a two-parameter sweep, side by side: λ₁ as a heat map (a diverging scale
//! centred on 0, the λ₁ = 0 contour drawn by marching squares through the cell centres,
//! not-converged cells hatched) and the regime of each case (one colour per label, a
//! legend). Cases that did not run through or left the model's validity are marked in
//! both, so that nobody reads them as regular motion.

use std::path::Path;

use plotters::prelude::*;

use super::DrawError;
use super::canvas::{Area, Failure, draw_png, legend, scale, tick, xy_chart};
use super::palette::{STEPS, diverging, legend_group, legend_rank, regime_colour};

/// One case of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub x: f64,
    pub y: f64,
    pub lambda: f64,
    pub converged: bool,
    /// The regime word, or the status when the case did not run through.
    pub regime: String,
    pub ran: bool,
    pub valid: bool,
}

impl Cell {
    /// What the regime map colours it by.
    pub fn category(&self) -> &str {
        if self.ran && !self.valid {
            "outside validity"
        } else {
            &self.regime
        }
    }
}

/// What a regime figure shows.
pub struct RegimeFigure<'a> {
    pub title: String,
    /// Name and unit of each axis.
    pub x_name: (String, String),
    pub y_name: (String, String),
    pub cells: &'a [Cell],
}

/// The distinct sorted values of a coordinate and the cell edges around them (midpoints,
/// half a step beyond the ends).
fn grid(values: impl Iterator<Item = f64>) -> (Vec<f64>, Vec<f64>) {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    let mut edges = Vec::with_capacity(v.len() + 1);
    match v.len() {
        0 => return (v, vec![0.0, 1.0]),
        1 => edges.extend([
            v[0] - 0.5 * v[0].abs().max(1e-9),
            v[0] + 0.5 * v[0].abs().max(1e-9),
        ]),
        n => {
            edges.push(v[0] - 0.5 * (v[1] - v[0]));
            edges.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            edges.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
        }
    }
    (v, edges)
}

/// The λ = 0 contour through the cell centres (marching squares, linear along edges):
/// segments in data coordinates.
pub fn zero_contour(
    xs: &[f64],
    ys: &[f64],
    value: &dyn Fn(usize, usize) -> f64,
) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ys.len().saturating_sub(1) {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v: Vec<f64> = corners.iter().map(|&(a, b)| value(a, b)).collect();
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let mut points = Vec::new();
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if (v[a] < 0.0) != (v[b] < 0.0) {
                    let s = v[a] / (v[a] - v[b]);
                    let (pa, pb) = (corners[a], corners[b]);
                    let at = |p: (usize, usize)| (xs[p.0], ys[p.1]);
                    let (qa, qb) = (at(pa), at(pb));
                    points.push((qa.0 + s * (qb.0 - qa.0), qa.1 + s * (qb.1 - qa.1)));
                }
            }
            for pair in points.chunks_exact(2) {
                out.push([pair[0], pair[1]]);
            }
        }
    }
    out
}

/// Draws `figure` into a PNG at `path`.
pub fn draw_regimes(path: &Path, figure: &RegimeFigure) -> Result<(), DrawError> {
    draw_png(path, (2000, 900), |root| {
        let (head, body) = root.split_vertically(70);
        head.draw_text(
            &figure.title,
            &("sans-serif", 28).into_font().color(&BLACK),
            (20, 20),
        )?;
        let (left, right) = body.split_horizontally(1040);
        let (heat, bar) = left.split_horizontally(900);
        // The scale spans the valid cases' λ₁ (all cases' when none is valid): a case far
        // outside the model's validity (λ₁ = 12.7 1/s at a joint displacement of 500 %)
        // saturates instead of washing the valid ones out.
        let any_valid = figure
            .cells
            .iter()
            .any(|c| c.ran && c.valid && c.lambda.is_finite());
        let limit = figure
            .cells
            .iter()
            .filter(|c| c.ran && c.lambda.is_finite() && (c.valid || !any_valid))
            .fold(0.0f64, |m, c| m.max(c.lambda.abs()));
        let limit = if limit > 0.0 { limit } else { 1.0 };
        draw_map(&heat, figure, Some(limit))?;
        draw_bar(&bar, limit)?;
        draw_map(&right, figure, None)
    })
}

/// The heat map (`limit`: λ₁'s scale) or the regime map (`None`).
fn draw_map(area: &Area, figure: &RegimeFigure, limit: Option<f64>) -> Result<(), Failure> {
    let (xs, x_edges) = grid(figure.cells.iter().map(|c| c.x));
    let (ys, y_edges) = grid(figure.cells.iter().map(|c| c.y));
    let max_abs = |e: &[f64]| e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (sx, px) = scale(max_abs(&x_edges));
    let (sy, py) = scale(max_abs(&y_edges));
    let (x0, x1) = (x_edges[0] * sx, x_edges[x_edges.len() - 1] * sx);
    let (y0, y1) = (y_edges[0] * sy, y_edges[y_edges.len() - 1] * sy);
    let caption = match limit {
        Some(_) => {
            "λ₁ [1/s]: black line λ₁ = 0, /// not converged, × outside validity, black: did not run"
        }
        None => "regime (most complex label of x, y, z)",
    };
    let x_desc = format!("{} [{px}{}]", figure.x_name.0, figure.x_name.1);
    let y_desc = format!("{} [{py}{}]", figure.y_name.0, figure.y_name.1);
    let mut chart = xy_chart(
        area,
        caption,
        ((x0, x1), (y0, y1)),
        (&x_desc, &y_desc),
        false,
    )?;
    let index = |v: &[f64], x: f64| v.binary_search_by(|p| p.total_cmp(&x)).ok();
    let bounds = |c: &Cell| {
        let (i, j) = (index(&xs, c.x)?, index(&ys, c.y)?);
        Some((
            (x_edges[i] * sx, y_edges[j] * sy),
            (x_edges[i + 1] * sx, y_edges[j + 1] * sy),
        ))
    };
    let mut categories: Vec<String> = figure
        .cells
        .iter()
        .map(|c| legend_group(c.category()))
        .collect();
    categories.sort_by_key(|r| legend_rank(r));
    categories.dedup();
    for category in &categories {
        let cells = figure
            .cells
            .iter()
            .filter(|c| legend_group(c.category()) == *category);
        let shapes = cells.filter_map(|c| {
            let (a, b) = bounds(c)?;
            let colour = match limit {
                Some(l) if c.ran && c.lambda.is_finite() => diverging(c.lambda, l),
                Some(_) if c.ran => regime_colour("undecided"),
                _ => regime_colour(if limit.is_some() { &c.regime } else { category }),
            };
            Some(Rectangle::new([a, b], colour.filled()))
        });
        let series = chart.draw_series(shapes)?;
        if limit.is_none() {
            let colour = regime_colour(category);
            series.label(category.as_str()).legend(move |(x, y)| {
                Rectangle::new([(x - 6, y - 6), (x + 6, y + 6)], colour.filled())
            });
        }
    }
    for c in figure.cells {
        let Some(((xa, ya), (xb, yb))) = bounds(c) else {
            continue;
        };
        let (w, h) = (xb - xa, yb - ya);
        if let (Some(l), true, false) = (limit, c.ran, c.converged) {
            // Three strokes across the cell's lower-left corner, "///", black on a light
            // cell and white on a dark one.
            let RGBColor(r, g, b) = diverging(c.lambda, l);
            let light = 0.299 * r as f64 + 0.587 * g as f64 + 0.114 * b as f64 > 140.0;
            let hatch = if light { BLACK } else { WHITE };
            for k in 1..4 {
                let s = 0.15 * k as f64;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(xa + s * w, ya), (xa, ya + s * h)],
                    hatch.stroke_width(2),
                )))?;
            }
        }
        let cross = if !c.ran {
            Some(WHITE)
        } else if !c.valid {
            Some(BLACK)
        } else {
            None
        };
        if let Some(colour) = cross {
            let (cx, cy, rx, ry) = (xa + 0.5 * w, ya + 0.5 * h, 0.3 * w, 0.3 * h);
            for (dx, dy) in [(rx, ry), (rx, -ry)] {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(cx - dx, cy - dy), (cx + dx, cy + dy)],
                    colour.stroke_width(2),
                )))?;
            }
        }
    }
    if limit.is_some() {
        let mut at = vec![f64::NAN; xs.len() * ys.len()];
        for c in figure.cells.iter().filter(|c| c.ran) {
            if let (Some(i), Some(j)) = (index(&xs, c.x), index(&ys, c.y)) {
                at[j * xs.len() + i] = c.lambda;
            }
        }
        let lambda = |i: usize, j: usize| at[j * xs.len() + i];
        for [a, b] in zero_contour(&xs, &ys, &lambda) {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(a.0 * sx, a.1 * sy), (b.0 * sx, b.1 * sy)],
                BLACK.stroke_width(3),
            )))?;
        }
    } else {
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

/// The colour bar of the heat map: the discrete levels of ±`limit`.
fn draw_bar(area: &Area, limit: f64) -> Result<(), Failure> {
    let step = limit / STEPS as f64;
    let mut chart = ChartBuilder::on(area)
        .caption("λ₁ [1/s]", ("sans-serif", 16))
        .margin_top(40)
        .margin_bottom(65)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, -limit..limit)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(9)
        .y_label_formatter(&|y| tick(*y, 2.0 * limit / 8.0))
        .label_style(("sans-serif", 14))
        .draw()?;
    chart.draw_series((0..2 * STEPS).map(|k| {
        let lo = -limit + k as f64 * step;
        let mid = lo + 0.5 * step;
        Rectangle::new(
            [(0.0, lo), (1.0, lo + step)],
            diverging(mid, limit).filled(),
        )
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zero_contour_of_a_plane_is_its_zero_line() {
        // λ = x − 0.5 on a 5 × 4 grid: the contour is the line x = 0.5, exactly (linear
        // interpolation of a linear function), one segment per row of squares.
        let xs = [0.0, 0.25, 0.5, 0.75, 1.0];
        let ys = [0.0, 1.0, 2.0, 3.0];
        let segments = zero_contour(&xs, &ys, &|i, _| xs[i] - 0.5 + 1e-9);
        assert_eq!(segments.len(), 3, "{segments:?}");
        for s in &segments {
            for p in s {
                assert!((p.0 - 0.5).abs() < 1e-6, "{segments:?}");
            }
        }
        let (v, edges) = grid([2.0, 1.0, 2.0, 4.0].into_iter());
        assert_eq!(v, [1.0, 2.0, 4.0]);
        assert_eq!(edges, [0.5, 1.5, 3.0, 5.0]);
    }
}
