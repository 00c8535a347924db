//! The nearest neighbour of every point of a delay embedding outside a Theiler window, by
//! a sorted-projection search (Friedman, Baskett & Shustek 1975): the points sorted by
//! their first coordinate; from each point's place in that order the search walks both
//! ways and stops on a side once the first coordinate's gap alone is farther than the best
//! found. Exact — the neighbour the brute-force scan finds, ties to the lower index — and
//! on an attractor O(n log n + n·k) for the k points within the best distance's slab,
//! instead of O(n²) (Rosenstein's λ₁ of a 5,000-sample series: 25 M pairs).

/// For each of `points` (indices, increasing), the index of its nearest other point
/// (squared distance `distance2`, which must be ≥ the square of the gap in `first`, the
/// first coordinate) among `points` more than `theiler` indices away and at a distance
/// > 0; `None` when there is none.
pub fn nearest(
    points: &[usize],
    first: impl Fn(usize) -> f64,
    distance2: impl Fn(usize, usize) -> f64,
    theiler: usize,
) -> Vec<Option<usize>> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    // total_cmp: a NaN coordinate sorts last and is compared like any other value.
    order.sort_by(|&i, &j| {
        first(points[i])
            .total_cmp(&first(points[j]))
            .then(i.cmp(&j))
    });
    let keys: Vec<f64> = order.iter().map(|&i| first(points[i])).collect();
    let mut out = vec![None; points.len()];
    for (place, &i) in order.iter().enumerate() {
        let a = points[i];
        let mut best: Option<(usize, f64)> = None;
        let better = |best: &Option<(usize, f64)>, b: usize, d: f64| match best {
            None => true,
            Some((bb, bd)) => d < *bd || (d == *bd && b < *bb),
        };
        let visit = |j: usize, best: &mut Option<(usize, f64)>| -> bool {
            let gap = keys[j] - keys[place];
            if best.is_some_and(|(_, bd)| gap * gap > bd) {
                return false; // this side holds no closer point
            }
            let b = points[order[j]];
            if a.abs_diff(b) > theiler {
                let d = distance2(a, b);
                if d > 0.0 && better(best, b, d) {
                    *best = Some((b, d));
                }
            }
            true
        };
        for j in (place + 1)..order.len() {
            if !visit(j, &mut best) {
                break;
            }
        }
        for j in (0..place).rev() {
            if !visit(j, &mut best) {
                break;
            }
        }
        out[i] = best.map(|(b, _)| b);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The brute-force scan the search replaces (Rosenstein's loop before it).
    fn brute(
        points: &[usize],
        distance2: impl Fn(usize, usize) -> f64,
        theiler: usize,
    ) -> Vec<Option<usize>> {
        points
            .iter()
            .map(|&a| {
                let mut best = (usize::MAX, f64::INFINITY);
                for &b in points {
                    if a.abs_diff(b) <= theiler {
                        continue;
                    }
                    let d = distance2(a, b);
                    if d > 0.0 && d < best.1 {
                        best = (b, d);
                    }
                }
                (best.0 != usize::MAX).then_some(best.0)
            })
            .collect()
    }

    #[test]
    fn finds_exactly_the_neighbours_of_the_brute_force_scan() {
        // A chaotic series (Lorenz x), a quasi-periodic one with repeated values (ties),
        // and a constant stretch (distance 0, excluded) — embedded in 3 and 5 dimensions,
        // every point and every third.
        let lorenz = crate::reference::lorenz_x(3000).to_vec();
        let quasi: Vec<f64> = (0..3000)
            .map(|i| ((i as f64 * 0.05).sin() * 100.0).round() / 100.0 + (i as f64 * 0.0377).cos())
            .collect();
        let mut flat = quasi.clone();
        flat[1000..1200].fill(0.25);
        for x in [&lorenz, &quasi, &flat] {
            for (dimension, delay, stride, theiler) in [(3, 7, 1, 20), (5, 4, 3, 50)] {
                let n = x.len() - (dimension - 1) * delay;
                let points: Vec<usize> = (0..n).step_by(stride).collect();
                let distance2 = |a: usize, b: usize| {
                    (0..dimension)
                        .map(|k| (x[a + k * delay] - x[b + k * delay]).powi(2))
                        .sum::<f64>()
                };
                let fast = nearest(&points, |i| x[i], distance2, theiler);
                assert_eq!(fast, brute(&points, distance2, theiler), "d = {dimension}");
                assert!(fast.iter().filter(|b| b.is_some()).count() > n / stride / 2);
            }
        }
    }
}
