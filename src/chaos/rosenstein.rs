//! The largest Lyapunov exponent from a scalar series (Rosenstein, Collins & De Luca
//! 1993): delay embedding, each point's nearest neighbour outside a Theiler window of one
//! mean period (`neighbours`: a k-d tree, exact), the mean log-divergence of the pairs
//! against time (`log_sum`), and the slope of its linear part. The fit region is chosen from the
//! curve itself: from where it has risen 10 % to where it has risen 70 % of the way from
//! its start to its saturation, and is reported (a finite-time slope of a curve that has
//! not saturated is not an exponent).

use ndarray::ArrayView1;

use super::log_sum::{self, LogSums};
use super::spectrum::mean_frequency;

/// What the estimate found.
#[derive(Debug, Clone, PartialEq)]
pub struct Rosenstein {
    /// λ₁, 1/s.
    pub lle_per_s: f64,
    /// The fitted part of the divergence curve, s after the pair's start.
    pub fit_start_s: f64,
    pub fit_end_s: f64,
    pub embedding_dimension: usize,
    /// Delay, samples.
    pub delay: usize,
    /// The mean log-divergence curve, one value per sample of separation.
    pub divergence: Vec<f64>,
}

/// Rosenstein's λ₁ of `x` sampled every `dt` s, embedded in `dimension` dimensions with
/// the delay where the autocorrelation falls below 1 − 1/e, and a Theiler window of one
/// mean period (the inverse of the power spectrum's mean frequency), as Rosenstein et al.
/// `None` when the series is too short (fewer than 10 mean periods or 500 samples) or flat.
pub fn rosenstein(x: ArrayView1<f64>, dt: f64, dimension: usize) -> Option<Rosenstein> {
    let n = x.len();
    let frequency = mean_frequency(x, dt)?;
    let period = ((1.0 / frequency) / dt).round().max(4.0) as usize;
    if n < 500.max(10 * period) {
        return None;
    }
    let delay = autocorrelation_delay(x, period);
    let points = n - (dimension - 1) * delay;
    // At most 6000 reference points, evenly spread (the cap of the O(points²) scan this
    // replaced, kept so that every estimate is what it was).
    let stride = points.div_ceil(6000);
    let coord = |i: usize, k: usize| x[i + k * delay];
    let horizon = (4 * period).min(points / 4);
    let mut logs = LogSums::new(horizon);
    let references: Vec<usize> = (0..points).step_by(stride).collect();
    let neighbours = super::neighbours::nearest(&references, dimension, coord, period);
    // The pair's squared differences sample by sample, once: the distance at separation i
    // is the sum of `dimension` of them `delay` apart — the same terms in the same order
    // as the distance of the points a + i and b + i, so the same bits, without
    // recomputing each term `dimension` times.
    let samples = x.to_vec();
    let (mut squares, mut distances) = (Vec::new(), Vec::new());
    for (pair, (&a, neighbour)) in references.iter().zip(neighbours).enumerate() {
        if pair % log_sum::FACTORS == 0 {
            logs.renormalise();
        }
        let Some(b) = neighbour else {
            continue;
        };
        let len = horizon.min(points - a).min(points - b);
        let span = len + (dimension - 1) * delay;
        squares.clear();
        squares.extend(
            samples[a..a + span]
                .iter()
                .zip(&samples[b..b + span])
                .map(|(p, q)| (p - q).powi(2)),
        );
        // d_i = Σ_k squares[i + k·delay], k in order from −0.0 (the iterator sum's bits),
        // one unit-stride pass per k.
        distances.clear();
        distances.resize(len, -0.0);
        for k in 0..dimension {
            let shifted = &squares[k * delay..k * delay + len];
            for (d, s) in distances.iter_mut().zip(shifted) {
                *d += s;
            }
        }
        logs.add_positive(&distances);
    }
    // The mean of ln(distance) = ½ ln(d) over the pairs at each separation.
    let divergence: Vec<f64> = logs.means().map(|mean| 0.5 * mean).collect();
    let (start, end) = fit_region(&divergence)?;
    let (ts, ys): (Vec<f64>, Vec<f64>) = (start..=end)
        .map(|i| (i as f64 * dt, divergence[i]))
        .unzip();
    Some(Rosenstein {
        lle_per_s: slope(&ts, &ys),
        fit_start_s: start as f64 * dt,
        fit_end_s: end as f64 * dt,
        embedding_dimension: dimension,
        delay,
        divergence,
    })
}

/// The first lag at which the autocorrelation falls below 1 − 1/e (at most one period).
fn autocorrelation_delay(x: ArrayView1<f64>, period: usize) -> usize {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let variance: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
    let threshold = 1.0 - (-1.0f64).exp();
    (1..=period)
        .find(|&lag| {
            let c: f64 = (0..n - lag)
                .map(|i| (x[i] - mean) * (x[i + lag] - mean))
                .sum();
            c / variance < threshold
        })
        .unwrap_or(period)
        .max(1)
}

/// From the first index where the curve has risen 10 % of its total rise to the first
/// where it has risen 70 %; the whole curve if it hardly rises (regular data).
fn fit_region(y: &[f64]) -> Option<(usize, usize)> {
    let finite: Vec<usize> = (0..y.len()).filter(|&i| y[i].is_finite()).collect();
    let (&first, &last) = (finite.first()?, finite.last()?);
    let y0 = y[first];
    let top = finite
        .iter()
        .map(|&i| y[i])
        .fold(f64::NEG_INFINITY, f64::max);
    let rise = top - y0;
    if rise < 0.5 {
        return (last > first + 1).then_some((first, last));
    }
    let at = |fraction: f64| {
        finite
            .iter()
            .copied()
            .find(|&i| y[i] - y0 >= fraction * rise)
    };
    let (start, end) = (at(0.1)?, at(0.7)?);
    (end > start + 1).then_some((start, end))
}

fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let num: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let den: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    num / den
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use ndarray::Array1;

    #[test]
    fn lorenz_x_gives_the_published_exponent_within_fifteen_percent() {
        // Published λ₁ of the Lorenz system: 0.906 (Sprott); the issue allows 15 %, the
        // method's known bias at this length. Seen: 1.028 (+13.5 %), fit 0.32–2.56 s. The
        // curve has no clean linear part at 6000 samples: its local slope rises to ~1.5
        // just after the start (pairs aligning with the unstable direction), falls to
        // ~0.78 and then saturates; the 10–70 % rule averages that, and is not tuned here.
        let r = rosenstein(crate::reference::lorenz_x(6000).view(), 0.01, 5).unwrap();
        println!(
            "λ = {:.3} 1/s, fit {:.2}–{:.2} s, delay {}",
            r.lle_per_s, r.fit_start_s, r.fit_end_s, r.delay
        );
        assert!((r.lle_per_s / 0.906 - 1.0).abs() < 0.15, "{}", r.lle_per_s);
    }

    #[test]
    fn a_periodic_signal_gives_about_zero() {
        let x = Array1::from_iter((0..6000).map(|i| {
            let t = i as f64 * 0.01;
            (2.0 * t).sin() + 0.5 * (6.0 * t).cos()
        }));
        let r = rosenstein(x.view(), 0.01, 5).unwrap();
        assert!(r.lle_per_s.abs() < 0.05, "{}", r.lle_per_s);
    }
}
