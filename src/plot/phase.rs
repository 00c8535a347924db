//! Phase-diagram sheets drawn with plotters on a bitmap: one row per case, one panel per
//! recorded coordinate (x, y, z; the Duffing model: x), displacement against velocity in a
//! unit scaled to the data with ticks formatted for their range, the velocity-zero section
//! points marked — or, for a stroboscopic section, the Poincaré map itself (x against ẋ
//! at the section times). Text uses the vendored DejaVu Sans.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

use super::DrawError;

use crate::output::run::Phase;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The vendored file is a valid TrueType font; failing here is a build defect.
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the vendored DejaVu Sans does not load"));
    });
}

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

/// The unit prefix that puts `max_abs` between 1 and 1000.
fn scale(max_abs: f64) -> (f64, &'static str) {
    if max_abs.is_nan() || max_abs <= 0.0 || max_abs >= 1.0 {
        (1.0, "")
    } else if max_abs >= 1e-3 {
        (1e3, "m")
    } else if max_abs >= 1e-6 {
        (1e6, "µ")
    } else {
        (1e9, "n")
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

fn draw_error<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> DrawError + '_ {
    move |e| DrawError {
        path: path.to_path_buf(),
        why: format!("{e:?}"),
    }
}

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

/// A tick label with as many decimals as ticks `step` apart need, and no more (no "-0",
/// no trailing zeros: "-300" and "-20", not "-300.0" and "-20.0").
fn tick(value: f64, step: f64) -> String {
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).max(0.0) as usize
    } else {
        0
    };
    let text = format!("{value:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" { "0".into() } else { text }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_show_the_decimals_their_spacing_needs() {
        assert_eq!(tick(-300.0, 50.0), "-300");
        assert_eq!(tick(-20.0, 50.0), "-20");
        assert_eq!(tick(2.5, 0.5), "2.5");
        assert_eq!(tick(2.0, 0.5), "2");
        assert_eq!(tick(0.15, 0.025), "0.15");
        assert_eq!(tick(-0.0001, 0.5), "0");
    }

    #[test]
    fn scales_put_the_largest_value_between_1_and_1000() {
        assert_eq!(scale(0.5), (1e3, "m"));
        assert_eq!(scale(2e-5), (1e6, "µ"));
        assert_eq!(scale(3.0), (1.0, ""));
        assert_eq!(scale(0.0), (1.0, ""));
        let (lo, hi) = range([1.0, 3.0].into_iter());
        assert!((lo - 0.9).abs() < 1e-12 && (hi - 3.1).abs() < 1e-12);
    }
}
