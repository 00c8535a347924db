//! The line spectrum of a series: is its oscillation a few sharp lines, and are they
//! harmonics of one fundamental (periodic) or not (quasi-periodic)? The evidence of the
//! labels' spectral rules (docs/INDICATORS.md, "Labels").
//!
//! Lines are taken greedily from the Hann-windowed power spectrum (mean removed): the
//! strongest remaining local maximum and its ±`LINE_HALF_WIDTH` neighbours (a Hann line's
//! main lobe is ±2 bins), until the next is weaker than `WEAKEST_LINE` of the first or
//! `MAX_LINES` are taken. Only bins of at least `MIN_CYCLES` cycles per window count
//! (slower content is a trend, not an oscillation the window can resolve), and only when
//! they hold at least `MIN_OSCILLATION_SHARE` of the power (else the window sees a trend
//! and its leakage). The lines explain the
//! oscillation when they hold at least `LINE_FRACTION` of its power; they are
//! commensurate when every line lies within one bin of a multiple of f₀ = f_low/q for
//! some q ≤ `MAX_DENOMINATOR` (f_low the lowest line).

use ndarray::ArrayView1;

use super::spectrum::{peak_offset, windowed_spectrum};

pub const LINE_HALF_WIDTH: usize = 3;
pub const WEAKEST_LINE: f64 = 1e-3;
pub const MAX_LINES: usize = 12;
pub const MIN_CYCLES: usize = 4;
pub const LINE_FRACTION: f64 = 0.9;
pub const MIN_OSCILLATION_SHARE: f64 = 0.1;
pub const MAX_DENOMINATOR: usize = 4;

/// What the line spectrum shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Lines {
    /// Line frequencies, Hz, strongest first.
    pub frequencies_hz: Vec<f64>,
    /// Each line's share of the oscillation's power (its ±3 bins), in the same order.
    pub shares: Vec<f64>,
    /// Share of the oscillation's power (bins ≥ `MIN_CYCLES`) in the lines.
    pub fraction: f64,
    /// The bin width 1/T, Hz.
    pub resolution_hz: f64,
}

impl Lines {
    /// The lines explain the oscillation.
    pub fn explain(&self) -> bool {
        self.fraction >= LINE_FRACTION && !self.frequencies_hz.is_empty()
    }

    /// The fundamental f₀ when every line is a multiple of it.
    pub fn fundamental_hz(&self) -> Option<f64> {
        let low = self.frequencies_hz.iter().copied().min_by(f64::total_cmp)?;
        (1..=MAX_DENOMINATOR).map(|q| low / q as f64).find(|&f0| {
            self.frequencies_hz.iter().all(|&f| {
                let m = (f / f0).round();
                m >= 1.0 && (f - m * f0).abs() <= self.resolution_hz
            })
        })
    }
}

/// The line spectrum of `x` sampled every `dt` s; none for fewer than 8 samples or no
/// oscillation (no power at `MIN_CYCLES` cycles per window or faster).
pub fn lines(x: ArrayView1<f64>, dt: f64) -> Option<Lines> {
    let n = x.len();
    let buffer = windowed_spectrum(x, dt)?;
    let mut power: Vec<f64> = buffer[..n / 2 + 1].iter().map(|c| c.norm_sqr()).collect();
    let magnitude: Vec<f64> = power.iter().map(|p| p.sqrt()).collect();
    let all: f64 = power[1..].iter().sum();
    for p in power.iter_mut().take(MIN_CYCLES) {
        *p = 0.0;
    }
    let total: f64 = power.iter().sum();
    if !(total > 0.0 && total >= MIN_OSCILLATION_SHARE * all) {
        return None;
    }
    // Candidates: local maxima of the spectrum (a leakage slope is not a line).
    let peak = |k: usize| {
        k >= MIN_CYCLES
            && magnitude[k] >= magnitude[k - 1]
            && magnitude.get(k + 1).is_none_or(|&m| magnitude[k] >= m)
    };
    let mut candidate: Vec<f64> = (0..power.len())
        .map(|k| if peak(k) { power[k] } else { 0.0 })
        .collect();
    let resolution_hz = 1.0 / (n as f64 * dt);
    let (mut frequencies_hz, mut shares, mut captured, mut strongest) =
        (Vec::new(), Vec::new(), 0.0, 0.0);
    while frequencies_hz.len() < MAX_LINES {
        let (k, &p) = candidate
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        if p <= 0.0 || p < WEAKEST_LINE * strongest {
            break;
        }
        strongest = f64::max(strongest, p);
        let (lo, hi) = (
            k.saturating_sub(LINE_HALF_WIDTH),
            (k + LINE_HALF_WIDTH).min(power.len() - 1),
        );
        let line: f64 = power[lo..=hi].iter().sum();
        captured += line;
        shares.push(line / total);
        power[lo..=hi].iter_mut().for_each(|p| *p = 0.0);
        candidate[lo..=hi].iter_mut().for_each(|p| *p = 0.0);
        let delta = if k >= 1 && k + 1 < magnitude.len() {
            peak_offset(magnitude[k - 1], magnitude[k], magnitude[k + 1])
        } else {
            0.0
        };
        frequencies_hz.push((k as f64 + delta) * resolution_hz);
    }
    Some(Lines {
        frequencies_hz,
        shares,
        fraction: captured / total,
        resolution_hz,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array1;
    use std::f64::consts::{PI, SQRT_2};

    fn series(f: impl Fn(f64) -> f64, n: usize, dt: f64) -> Array1<f64> {
        Array1::from_iter((0..n).map(|i| f(i as f64 * dt)))
    }

    #[test]
    fn each_line_carries_its_share_of_the_power() {
        // Amplitudes 1 and 0.5 at 1 and 2.5 Hz: powers 1 and 0.25, shares 0.8 and 0.2 (the
        // Hann window's leakage stays within a line's ±3 bins to < 1e−3 on whole-bin tones).
        let l = lines(
            series(
                |t| (2.0 * PI * t).sin() + 0.5 * (5.0 * PI * t).sin(),
                10_000,
                0.01,
            )
            .view(),
            0.01,
        )
        .unwrap();
        assert!((l.frequencies_hz[0] - 1.0).abs() < 0.01, "{l:?}");
        assert!((l.frequencies_hz[1] - 2.5).abs() < 0.01, "{l:?}");
        assert!((l.shares[0] - 0.8).abs() < 1e-3, "{l:?}");
        assert!((l.shares[1] - 0.2).abs() < 1e-3, "{l:?}");
        assert!((l.shares.iter().sum::<f64>() - l.fraction).abs() < 1e-12);
    }

    #[test]
    fn harmonics_and_subharmonics_share_a_fundamental() {
        // 1 Hz with its 2nd and 3rd harmonics; then a period-doubled 0.5, 1, 1.5 Hz; then
        // a missing fundamental (2 and 3 Hz: f₀ = 1 Hz with q = 2). 100 s at 100 Hz:
        // bins 0.01 Hz apart, the refined peaks within a few % of a bin.
        let cases: [(&dyn Fn(f64) -> f64, f64); 3] = [
            (
                &|t| (2.0 * PI * t).sin() + 0.3 * (4.0 * PI * t).cos() + 0.1 * (6.0 * PI * t).sin(),
                1.0,
            ),
            (
                &|t| (PI * t).sin() + 0.5 * (2.0 * PI * t).sin() + 0.2 * (3.0 * PI * t).cos(),
                0.5,
            ),
            (&|t| (4.0 * PI * t).sin() + 0.5 * (6.0 * PI * t).sin(), 1.0),
        ];
        for (k, (f, f0)) in cases.iter().enumerate() {
            let l = lines(series(f, 10_000, 0.01).view(), 0.01).unwrap();
            assert!(l.explain(), "case {k}: {l:?}");
            let found = l.fundamental_hz().unwrap_or(f64::NAN);
            assert!((found - f0).abs() < 0.01, "case {k}: f₀ {found}, {l:?}");
        }
    }

    #[test]
    fn incommensurate_tones_have_no_fundamental_and_noise_is_not_a_line() {
        let two = lines(
            series(
                |t| (2.0 * t).sin() + 0.7 * (2.0 * SQRT_2 * t).sin(),
                18_000,
                0.01,
            )
            .view(),
            0.01,
        )
        .unwrap();
        assert!(two.explain() && two.fundamental_hz().is_none(), "{two:?}");
        // White noise: no handful of lines holds 90 % of its power.
        let mut rng = crate::rng::SplitMix64::new(3);
        let noise = Array1::from_iter((0..4096).map(|_| rng.next_f64() - 0.5));
        assert!(!lines(noise.view(), 0.01).unwrap().explain());
        // 0.9 cycles of a tone: what lies at ≥ 4 cycles per window is its leakage.
        assert_eq!(
            lines(
                series(|t| (2.0 * PI * 0.3 * t).sin(), 300, 0.01).view(),
                0.01
            ),
            None
        );
    }
}
