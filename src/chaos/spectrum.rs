//! The dominant frequency of a uniformly sampled series: the mean removed, a Hann window,
//! the FFT (rustfft), the largest bin above DC refined by a parabola through the
//! log-magnitudes of it and its neighbours (exact for a Gaussian peak; a Hann-windowed
//! sinusoid is close to one).

use ndarray::ArrayView1;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// The FFT of `x` with its mean removed and a Hann window, or `None` for fewer than 8
/// samples, a bad dt or non-finite values.
pub(super) fn windowed_spectrum(x: ArrayView1<f64>, dt: f64) -> Option<Vec<Complex<f64>>> {
    let n = x.len();
    if n < 8 || !dt.is_finite() || dt <= 0.0 || x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buffer: Vec<Complex<f64>> = x
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
            Complex::new((v - mean) * w, 0.0)
        })
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);
    Some(buffer)
}

/// The dominant frequency in Hz of samples spaced `dt` seconds apart (at least 8
/// samples, not all equal), else `None`.
pub fn dominant_frequency(x: ArrayView1<f64>, dt: f64) -> Option<f64> {
    let n = x.len();
    let buffer = windowed_spectrum(x, dt)?;
    let magnitude: Vec<f64> = buffer[..n / 2 + 1].iter().map(|c| c.norm()).collect();
    let (k, peak) = magnitude
        .iter()
        .enumerate()
        .skip(1)
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    if *peak <= 0.0 {
        return None;
    }
    let delta = if k + 1 < magnitude.len() {
        peak_offset(magnitude[k - 1], *peak, magnitude[k + 1])
    } else {
        0.0
    };
    Some((k as f64 + delta) / (n as f64 * dt))
}

/// Where the peak of a log-parabola through three bin magnitudes lies, in bins from the
/// middle one, within ±½. Only around a local maximum: bin 0 (a trend's leakage) may
/// exceed the peak, and a parabola through a non-maximum points anywhere — below 0 Hz.
pub(super) fn peak_offset(before: f64, peak: f64, after: f64) -> f64 {
    if !(before > 0.0 && after > 0.0 && before <= peak && after <= peak) {
        return 0.0;
    }
    let (a, b, c) = (before.ln(), peak.ln(), after.ln());
    let denominator = a - 2.0 * b + c;
    if denominator < 0.0 {
        (0.5 * (a - c) / denominator).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

/// The power-weighted mean frequency Σ f P(f) / Σ P(f) in Hz (mean removed, Hann window):
/// Rosenstein et al.'s "mean period" is its inverse.
pub fn mean_frequency(x: ArrayView1<f64>, dt: f64) -> Option<f64> {
    let n = x.len();
    let buffer = windowed_spectrum(x, dt)?;
    let (mut weighted, mut total) = (0.0, 0.0);
    for (k, c) in buffer[1..n / 2 + 1].iter().enumerate() {
        let power = c.norm_sqr();
        weighted += (k + 1) as f64 * power;
        total += power;
    }
    (total > 0.0).then(|| weighted / total / (n as f64 * dt))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array1;

    #[test]
    fn finds_a_sinusoid_between_the_bins() {
        // 2 s at 1 kHz: bins 0.5 Hz apart. The log-parabola on a Hann window leaves a
        // bias of up to ~2 % of a bin (seen: 1.2 % at 7.3 Hz): 0.01 Hz.
        for f in [4.26, 7.3, 17.2] {
            let x = Array1::from_iter(
                (0..2000)
                    .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 * 1e-3 + 0.4).sin() + 0.3),
            );
            let found = dominant_frequency(x.view(), 1e-3).unwrap();
            assert!((found - f).abs() < 0.01, "{f} Hz: found {found}");
        }
    }

    #[test]
    fn the_peak_offset_stays_within_half_a_bin() {
        // Bin 0 above the peak (a drift's leakage, as a 10 s mechanism series gave): the
        // unguarded parabola through (100, 50, 24) put the peak 17.5 bins below, at a
        // negative frequency. Now: no offset. A true maximum: the exact log-parabola
        // vertex (a Gaussian peak at +0.25 bin is recovered exactly).
        assert_eq!(peak_offset(100.0, 50.0, 24.0), 0.0);
        let g = |x: f64| (-(x - 0.25f64).powi(2)).exp();
        assert!((peak_offset(g(-1.0), g(0.0), g(1.0)) - 0.25).abs() < 1e-12);
        assert!(peak_offset(1.0, 1.0 + 1e-12, 1.0).abs() <= 0.5);
    }

    #[test]
    fn picks_the_stronger_of_two_tones_and_refuses_flat_input() {
        let x = Array1::from_iter((0..4000).map(|i| {
            let t = i as f64 * 1e-3;
            0.3 * (2.0 * std::f64::consts::PI * 3.0 * t).sin()
                + (2.0 * std::f64::consts::PI * 11.0 * t).sin()
        }));
        let f = dominant_frequency(x.view(), 1e-3).unwrap();
        assert!((f - 11.0).abs() < 0.01, "{f}");
        assert_eq!(
            dominant_frequency(Array1::from_elem(100, 2.0).view(), 1e-3),
            None
        );
    }
}
