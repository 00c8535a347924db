//! What every figure shares: the vendored font, a bitmap drawn with plotters and written
//! as an indexed PNG, unit prefixes scaled to the data, padded ranges and tick labels
//! formatted for their spacing.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::DrawError;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The vendored file is a valid TrueType font; failing here is a build defect.
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the vendored DejaVu Sans does not load"));
    });
}

/// The drawing area of a figure.
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
/// A failure to draw on it.
pub type Failure = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// A chart of plain numbers on both axes.
pub type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A captioned chart over `x` × `y` (already in display units) with its axis names and
/// tick labels formatted for 8 x and 6 y steps; `grid` draws the light grid lines.
pub fn xy_chart<'a, 'b>(
    area: &'a Area<'b>,
    caption: &str,
    (x, y): ((f64, f64), (f64, f64)),
    (x_desc, y_desc): (&str, &str),
    grid: bool,
) -> Result<Chart<'a, 'b>, Failure> {
    let (xs, ys) = ((x.1 - x.0) / 8.0, (y.1 - y.0) / 6.0);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    let (x_tick, y_tick) = (|v: &f64| tick(*v, xs), |v: &f64| tick(*v, ys));
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .light_line_style(WHITE);
    if !grid {
        mesh.disable_mesh();
    }
    mesh.draw()?;
    Ok(chart)
}

/// The chart's series legend at `position`, on a near-white box.
pub fn legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    position: SeriesLabelPosition,
) -> Result<(), Failure> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
}

/// A figure of `width` × `height` pixels drawn by `draw` on a white bitmap and written to
/// `path` as an indexed PNG.
pub fn draw_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), Failure>,
) -> Result<(), DrawError> {
    register_font();
    let err = draw_error(path);
    let mut pixels = vec![0u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        draw(&root).map_err(&err)?;
        root.present().map_err(&err)?;
    }
    super::indexed_png::write_indexed(path, width, height, &pixels)
}

/// The unit prefix that puts `max_abs` between 1 and 1000.
pub fn scale(max_abs: f64) -> (f64, &'static str) {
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

pub fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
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

pub fn draw_error<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> DrawError + '_ {
    move |e| DrawError {
        path: path.to_path_buf(),
        why: format!("{e:?}"),
    }
}

/// A tick label with as many decimals as ticks `step` apart need, and no more (no "-0",
/// no trailing zeros: "-300" and "-20", not "-300.0" and "-20.0").
pub fn tick(value: f64, step: f64) -> String {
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
