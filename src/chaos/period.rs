//! The period of a stroboscopic section: the smallest p ≤ [`MAX_PERIOD`] such that, after
//! a transient, every point returns to within [`PERIOD_TOLERANCE`] of the attractor's size
//! p forcing periods later — a period-p orbit. A period-1 window of the Duffing oscillator
//! gives one repeated point, a period-doubled one two, a chaotic band none.

use super::sections::Crossing;

/// The longest period looked for, in forcing periods.
pub const MAX_PERIOD: usize = 16;
/// A point repeats when it returns within this fraction of the section's size (the
/// largest |x| or |ẋ| of the points looked at): far above Newmark's round-off on a
/// periodic orbit (≈ 1e−12), far below the spread of a chaotic or quasi-periodic one.
pub const PERIOD_TOLERANCE: f64 = 1e-6;
/// Repetitions the last points must show: p is accepted only over ≥ 3 p points.
const REPETITIONS: usize = 3;

/// The period of the points after `after` s, looking at their later half (the approach to
/// the orbit has died down there); `None` when no p ≤ `MAX_PERIOD` repeats.
pub fn section_period(points: &[Crossing], after: f64) -> Option<usize> {
    let settled: Vec<&Crossing> = points.iter().filter(|p| p.t >= after).collect();
    let late = &settled[settled.len() / 2..];
    let size = late
        .iter()
        .map(|p| p.x.abs().max(p.v.abs()))
        .fold(0.0, f64::max);
    if size == 0.0 || !size.is_finite() {
        return None;
    }
    let tolerance = PERIOD_TOLERANCE * size;
    (1..=MAX_PERIOD)
        .take_while(|&p| late.len() >= REPETITIONS * p)
        .find(|&p| {
            late.windows(p + 1).all(|w| {
                (w[p].x - w[0].x).abs() <= tolerance && (w[p].v - w[0].v).abs() <= tolerance
            })
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orbit(values: impl Fn(usize) -> (f64, f64), n: usize) -> Vec<Crossing> {
        (0..n)
            .map(|k| {
                let (x, v) = values(k);
                Crossing { t: k as f64, x, v }
            })
            .collect()
    }

    #[test]
    fn repeated_points_give_their_period_and_spread_ones_none() {
        let p1 = orbit(|_| (0.7, -0.2), 100);
        assert_eq!(section_period(&p1, 0.0), Some(1));
        let p2 = orbit(|k| if k % 2 == 0 { (0.7, 0.1) } else { (-0.3, 0.4) }, 100);
        assert_eq!(section_period(&p2, 0.0), Some(2));
        let p3 = orbit(|k| [(1.0, 0.0), (0.2, 0.5), (-0.6, 0.3)][k % 3], 100);
        assert_eq!(section_period(&p3, 0.0), Some(3));
        // An irrational rotation (quasi-periodic) and the logistic map (chaos): none.
        let golden = (5f64.sqrt() - 1.0) / 2.0;
        let rotation = orbit(
            |k| {
                let a = std::f64::consts::TAU * golden * k as f64;
                (a.cos(), a.sin())
            },
            200,
        );
        assert_eq!(section_period(&rotation, 0.0), None);
        let logistic = crate::reference::logistic(4.0, 200);
        let chaos = orbit(|k| (logistic[k], logistic[k + 1] - logistic[k]), 199);
        assert_eq!(section_period(&chaos, 0.0), None);
    }

    #[test]
    fn the_transient_and_the_approach_are_left_out() {
        // A period-2 orbit approached as e^{−k}: the early points differ, the late half
        // repeats to round-off.
        let approach = orbit(
            |k| {
                let e = (-(k as f64)).exp();
                if k % 2 == 0 {
                    (0.5 + e, 0.1)
                } else {
                    (-0.5, 0.1 - e)
                }
            },
            120,
        );
        assert_eq!(section_period(&approach, 10.0), Some(2));
        // Too few points for three repetitions of any period: none.
        assert_eq!(section_period(&p_short(), 0.0), None);
    }

    fn p_short() -> Vec<Crossing> {
        orbit(|k| if k % 2 == 0 { (1.0, 0.0) } else { (0.0, 1.0) }, 4)
    }
}
