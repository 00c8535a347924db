//! Every time-series indicator of one coordinate: the samples after a 10 % transient,
//! the dominant frequency, the velocity-zero section, the 0–1 test on the series
//! down-sampled to an eighth of the mean period, Rosenstein's λ₁, the line spectrum and
//! the label, and a note for each of them that could not be computed.

use ndarray::{Array1, ArrayView1};

use super::label::{Evidence, Exponent, Label, label};
use super::lines::{Lines, lines};
use super::rosenstein::{Rosenstein, rosenstein};
use super::sections::velocity_zero;
use super::spectrum::{dominant_frequency, mean_frequency};
use super::zero_one::{MIN_SAMPLES, zero_one_k};

#[derive(Debug, Clone)]
pub struct SeriesIndicators {
    /// Samples analysed (after the transient).
    pub samples: usize,
    pub dominant_freq_hz: Option<f64>,
    /// Velocity-zero section points (local maxima).
    pub section_points: usize,
    pub k01: Option<f64>,
    pub lle: Option<Rosenstein>,
    pub lines: Option<Lines>,
    pub label: Option<Label>,
    /// Why a value is empty, one sentence each ("k01: needs ≥ 100 samples …").
    pub notes: Vec<String>,
}

fn half_range(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    0.5 * (hi - lo)
}

/// Which exponent the label's "chaotic" rule may use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LabelExponent {
    /// Rosenstein's estimate from this series (`analyze`: the series is all there is).
    Series,
    /// A given one — the sweep's tangent-method λ₁, `Converged` only when
    /// `lle_converged` (MODEL.md §9: labels use λ₁ only then).
    Given(Exponent),
}

/// How to analyse a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesOptions {
    pub seed: u64,
    /// Random c values of the 0–1 test (`indicators.zero_one.c_count`, 100).
    pub c_count: usize,
    pub exponent: LabelExponent,
    /// Estimate λ₁ from the series by Rosenstein's method (`lyapunov.series`, true).
    pub rosenstein: bool,
}

/// Why a series has no indicators at all.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SeriesError {
    #[error("{0} samples: at least 16 are needed")]
    TooShort(usize),
    #[error("the series has non-finite values")]
    NonFinite,
    #[error("the time column is not uniformly increasing (resample it first)")]
    NotUniform,
}

/// Indicators of `x(t)`; `v` its velocity if known (else central differences), with the
/// defaults of `analyze` (100 c values, Rosenstein's exponent in the label).
/// Errors name what is wrong with the series.
pub fn analyze_series(
    t: ArrayView1<f64>,
    x: ArrayView1<f64>,
    v: Option<ArrayView1<f64>>,
    seed: u64,
) -> Result<SeriesIndicators, SeriesError> {
    let options = SeriesOptions {
        seed,
        c_count: 100,
        exponent: LabelExponent::Series,
        rosenstein: true,
    };
    analyze_series_with(t, x, v, &options)
}

/// Indicators of `x(t)` with explicit options.
pub fn analyze_series_with(
    t: ArrayView1<f64>,
    x: ArrayView1<f64>,
    v: Option<ArrayView1<f64>>,
    options: &SeriesOptions,
) -> Result<SeriesIndicators, SeriesError> {
    let n = t.len();
    if n < 16 || x.len() != n {
        return Err(SeriesError::TooShort(n));
    }
    if x.iter().chain(t.iter()).any(|a| !a.is_finite()) {
        return Err(SeriesError::NonFinite);
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    if dt.is_nan()
        || dt <= 0.0
        || (1..n)
            .any(|i| ((t[i] - t[i - 1]) - dt).abs() > 1e-6 * dt.max(1e-300) + 1e-9 * t[i].abs())
    {
        return Err(SeriesError::NotUniform);
    }
    let start = n / 10;
    let (t, x) = (t.slice(ndarray::s![start..]), x.slice(ndarray::s![start..]));
    let v: Array1<f64> = match v {
        Some(v) => v.slice(ndarray::s![start..]).to_owned(),
        None => Array1::from_iter((0..x.len()).map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(x.len() - 1));
            (x[b] - x[a]) / ((b - a) as f64 * dt)
        })),
    };
    let samples = x.len();
    let dominant = dominant_frequency(x, dt);
    let section: Vec<f64> = velocity_zero(t, x, v.view()).iter().map(|c| c.x).collect();
    // The 0–1 test on the series sampled every 1/8 of the mean period (the inverse of the
    // spectrum's mean frequency: a spectral peak may be a slow envelope, as Lorenz x's
    // lobe switching is), inside the 1/10–1/2 MODEL.md §9 asks.
    let mean_hz = mean_frequency(x, dt);
    let mut notes = Vec::new();
    if dominant.is_none() {
        notes.push("dominant_freq: the series is flat".into());
    }
    let k01 = mean_hz.and_then(|f| {
        let stride = ((1.0 / f / 8.0) / dt).round().max(1.0) as usize;
        let down: Array1<f64> = x.iter().step_by(stride).copied().collect();
        let k = zero_one_k(down.view(), options.c_count, options.seed);
        if k.is_none() {
            notes.push(format!(
                "k01: needs ≥ {MIN_SAMPLES} samples at 1/8 of the mean period ({:.4} s), has {}",
                1.0 / f,
                down.len()
            ));
        }
        k
    });
    if mean_hz.is_none() {
        notes.push("k01: the series does not oscillate (no mean frequency)".into());
    }
    let lle = options.rosenstein.then(|| rosenstein(x, dt, 5)).flatten();
    if !options.rosenstein {
        notes.push("lle_series: off (lyapunov.series = false)".into());
    } else if lle.is_none() {
        let periods = mean_hz.map_or(0.0, |f| samples as f64 * dt * f);
        notes.push(format!(
            "lle_series: Rosenstein needs ≥ 10 mean periods and ≥ 500 samples, has {periods:.1} and {samples}"
        ));
    }
    let spectrum = lines(x, dt);
    let values: Vec<f64> = x.to_vec();
    let quarter = samples / 4;
    let range = 2.0 * half_range(&values);
    let speeds: Vec<f64> = v.to_vec();
    let evidence = Evidence {
        first_quarter_half_range: half_range(&values[..quarter.max(1)]),
        last_quarter_half_range: half_range(&values[samples - quarter.max(1)..]),
        first_quarter_velocity_half_range: half_range(&speeds[..quarter.max(1)]),
        last_quarter_velocity_half_range: half_range(&speeds[samples - quarter.max(1)..]),
        section_values: &section,
        range,
        k01,
        lle: match options.exponent {
            LabelExponent::Series => lle
                .as_ref()
                .map_or(Exponent::None, |r| Exponent::Estimate(r.lle_per_s)),
            LabelExponent::Given(l) => l,
        },
        lines: spectrum.as_ref(),
    };
    let label = label(&evidence);
    if label.is_none() {
        notes.push(format!(
            "label: not decidable ({} velocity-zero points, K {}, lines hold {} of the oscillation, λ₁ {})",
            section.len(),
            k01.map_or("—".into(), |k| format!("{k:.2}")),
            spectrum.as_ref().map_or("—".into(), |l| format!("{:.0} %", 100.0 * l.fraction)),
            match evidence.lle {
                Exponent::Converged(l) => format!("{l:.3} 1/s converged"),
                Exponent::Estimate(l) => format!("{l:.3} 1/s (an estimate)"),
                Exponent::None => "not converged".into(),
            }
        ));
    }
    Ok(SeriesIndicators {
        samples,
        dominant_freq_hz: dominant,
        section_points: section.len(),
        k01,
        lle,
        lines: spectrum,
        label,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(f: impl Fn(f64) -> f64, n: usize, dt: f64) -> SeriesIndicators {
        let t = Array1::from_iter((0..n).map(|i| i as f64 * dt));
        let x = t.mapv(&f);
        analyze_series(t.view(), x.view(), None, 1).unwrap()
    }

    #[test]
    fn labels_regular_decaying_and_growing_signals() {
        let periodic = run(|t| (2.0 * t).sin() + 0.3 * (4.0 * t).cos(), 20_000, 0.01);
        assert_eq!(
            periodic.label,
            Some(Label::Periodic),
            "K {:?}, {} section points",
            periodic.k01,
            periodic.section_points
        );
        let quasi = run(
            |t| (2.0 * t).sin() + 0.7 * (2.0 * std::f64::consts::SQRT_2 * t).sin(),
            20_000,
            0.01,
        );
        assert_eq!(
            quasi.label,
            Some(Label::QuasiPeriodic),
            "K {:?}, {} section points",
            quasi.k01,
            quasi.section_points
        );
        assert!(quasi.k01.is_some_and(|k| k < 0.2), "regular motion: K ≈ 0");
        let decaying = run(|t| (-0.05 * t).exp() * (3.0 * t).sin(), 20_000, 0.01);
        assert_eq!(decaying.label, Some(Label::Decaying));
        let unstable = run(|t| (0.05 * t).exp() * (3.0 * t).sin(), 20_000, 0.01);
        assert_eq!(unstable.label, Some(Label::Unstable));
    }

    #[test]
    fn labels_lorenz_x_chaotic() {
        let x = crate::reference::lorenz_x(8000);
        let t = Array1::from_iter((0..x.len()).map(|i| i as f64 * 0.01));
        let r = analyze_series(t.view(), x.view(), None, 1).unwrap();
        assert_eq!(r.label, Some(Label::Chaotic), "K {:?}", r.k01);
        assert!(
            r.k01.is_some_and(|k| k > 0.8) && r.lle.as_ref().is_some_and(|l| l.lle_per_s > 0.5)
        );
    }

    #[test]
    fn refuses_unevenly_sampled_or_short_series() {
        let t = Array1::from_iter((0..100).map(|i| (i as f64).powf(1.1)));
        assert_eq!(
            analyze_series(t.view(), t.view(), None, 1).unwrap_err(),
            SeriesError::NotUniform
        );
        let t = Array1::from_iter((0..5).map(|i| i as f64));
        let short = analyze_series(t.view(), t.view(), None, 1).unwrap_err();
        assert_eq!(short, SeriesError::TooShort(5));
        assert!(short.to_string().contains("at least 16"), "{short}");
    }
}
