//! Phase-diagram sheets drawn with plotters on a bitmap: one row per case, one panel per
//! recorded coordinate (x, y, z; the Duffing model: x), displacement against velocity in a
//! unit scaled to the data with ticks formatted for their range, the velocity-zero section
//! points marked — or, for a stroboscopic section, the Poincaré map itself (x against ẋ
//! at the section times). Text uses the vendored DejaVu Sans.

use std::path::Path;

use plotters::prelude::*;

use super::DrawError;
use super::canvas::{draw_error, range, register_font, scale, tick};

use crate::output::run::Phase;

/// One row of a sheet: a case's title and its three phase curves.
pub struct Row<'a> {
    pub title: String,
    pub colour: RGBColor,
    pub phases: &'a [Phase; 3],
    /// Per coordinate, a short note under the panel title (its label, K, …).
    pub notes: [String; 3],
}

/// The two colours of a figure's variants (blue and vermilion, colour-blind safe).
pub const COLOURS: [RGBColor; 2] = [RGBColor(0, 114, 178), RGBColor(213, 94, 0)];
const SECTION: RGBColor = RGBColor(0, 0, 0);

/// Draws a sheet of `rows` (each x, y, z) under `title` into a PNG at `path`.
pub fn draw_sheet(path: &Path, title: &str, rows: &[Row]) -> Result<(), DrawError> {
    register_font();
    let (width, row_height) = (1800u32, 560u32);
    let height = 70 + row_height * rows.len() as u32;
    let err = draw_error(path);
    let mut pixels = vec![0u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let (head, body) = root.split_vertically(70);
        head.draw_text(
            title,
            &("sans-serif", 30).into_font().color(&BLACK),
            (20, 20),
        )
        .map_err(&err)?;
        let row_areas = body.split_evenly((rows.len(), 1));
        for (row, area) in rows.iter().zip(row_areas) {
            let (row_head, panels) = area.split_vertically(40);
            row_head
                .draw_text(
                    &row.title,
                    &("sans-serif", 24).into_font().color(&row.colour),
                    (20, 8),
                )
                .map_err(&err)?;
            let recorded: Vec<(usize, &Phase)> = row
                .phases
                .iter()
                .enumerate()
                .filter(|(_, p)| p.recorded())
                .collect();
            let columns = recorded.len().max(1);
            for (&(k, phase), panel) in recorded.iter().zip(panels.split_evenly((1, columns))) {
                draw_panel(
                    &panel,
                    phase,
                    crate::output::run::AXES[k].2,
                    &row.notes[k],
                    row.colour,
                )
                .map_err(&err)?;
            }
        }
        root.present().map_err(&err)?;
    }
    super::indexed_png::write_indexed(path, width, height, &pixels)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    phase: &Phase,
    axis: &str,
    note: &str,
    colour: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // A stroboscopic section is drawn as the Poincaré map it is: its points alone.
    let poincare = phase.section_kind == Some("stroboscopic");
    let points: (Vec<f64>, Vec<f64>);
    let (xs, vs): (&[f64], &[f64]) = if poincare {
        points = phase.sections.iter().copied().unzip();
        (&points.0, &points.1)
    } else {
        (&phase.displacement, &phase.velocity)
    };
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (sx, px) = scale(max_abs(xs));
    let (sv, pv) = scale(max_abs(vs));
    let (x0, x1) = range(xs.iter().map(|x| x * sx));
    let (v0, v1) = range(vs.iter().map(|v| v * sv));
    let caption = if poincare {
        format!(
            "{axis}: {note}; Poincaré map, {} points",
            phase.sections.len()
        )
    } else {
        format!("{axis}: {note}")
    };
    let (x_step, v_step) = ((x1 - x0) / 6.0, (v1 - v0) / 6.0);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, v0..v1)?;
    chart
        .configure_mesh()
        .x_desc(format!("{axis} [{px}m]"))
        .y_desc(format!("d{axis}/dt [{pv}m/s]"))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|x| tick(*x, x_step))
        .y_label_formatter(&|v| tick(*v, v_step))
        .light_line_style(WHITE)
        .draw()?;
    if poincare {
        chart.draw_series(
            phase
                .sections
                .iter()
                .map(|&(x, v)| Circle::new((x * sx, v * sv), 2, colour.filled())),
        )?;
        return Ok(());
    }
    chart.draw_series(LineSeries::new(
        xs.iter().zip(vs).map(|(x, v)| (x * sx, v * sv)),
        colour.stroke_width(1),
    ))?;
    chart.draw_series(
        phase
            .sections
            .iter()
            .map(|&(x, v)| Circle::new((x * sx, v * sv), 3, SECTION.filled())),
    )?;
    Ok(())
}
