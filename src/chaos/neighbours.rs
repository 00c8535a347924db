//! The nearest neighbour of every point of a delay embedding outside a Theiler window, by
//! a k-d tree (Friedman, Bentley & Finkel 1977): the points gathered row by row, split at
//! the median of the coordinate of widest spread down to buckets of a few points; a query
//! descends to its own bucket and visits a far side only when the splitting plane is no
//! farther than the best distance found. Exact — the neighbour the brute-force scan finds,
//! ties to the lower index — and on an attractor O(n log n) instead of O(n²) (Rosenstein's
//! λ₁ of a 5,000-sample series: 25 M pairs). kiddo's trees have no query that skips the
//! temporal neighbours, which is what the Theiler window needs, hence this one.
//!
//! Why it is exact in floating point: a distance is Σ_k (a_k − b_k)², summed in k order
//! (the same bits as the scan's), and rounding is monotone, so a point beyond a splitting
//! plane is at least as far as the plane's one-coordinate gap squared, and a partial sum
//! never exceeds the whole: skipping a side or stopping a sum only when it is *greater*
//! than the best keeps every point that could win or tie.

/// Points per bucket: below this a scan is cheaper than another split.
const BUCKET: usize = 8;

/// For each of `points` (time indices, increasing), the time index of its nearest other
/// point among `points` more than `theiler` indices away and at a squared distance > 0,
/// the distance being Σ_k (coordinate(a, k) − coordinate(b, k))² over `dimension`
/// coordinates; `None` when there is none.
pub fn nearest(
    points: &[usize],
    dimension: usize,
    coordinate: impl Fn(usize, usize) -> f64,
    theiler: usize,
) -> Vec<Option<usize>> {
    let tree = Tree::build(points, dimension, &coordinate);
    // The search's per-coordinate offsets, back to zeros after each query.
    let mut offsets = vec![0.0; dimension];
    (0..points.len())
        .map(|q| tree.nearest(q, theiler, &mut offsets).map(|p| points[p]))
        .collect()
}

/// A k-d tree over the points' coordinates (`coords[p * dimension + k]`).
struct Tree<'a> {
    times: &'a [usize],
    dimension: usize,
    coords: Vec<f64>,
    /// The points in tree order: every node holds a contiguous range of it.
    order: Vec<usize>,
    nodes: Vec<Node>,
}

#[derive(Debug, Clone, Copy)]
enum Node {
    /// `order[lo..hi]`.
    Bucket { lo: usize, hi: usize },
    /// The points at or below `value` in coordinate `axis` are under node `below`, those
    /// at or above it under node `above`.
    Split {
        axis: usize,
        value: f64,
        below: usize,
        above: usize,
    },
}

/// The best candidate so far: (point, squared distance).
type Best = Option<(usize, f64)>;

impl<'a> Tree<'a> {
    fn build(
        times: &'a [usize],
        dimension: usize,
        coordinate: &impl Fn(usize, usize) -> f64,
    ) -> Self {
        let coords = times
            .iter()
            .flat_map(|&t| (0..dimension).map(move |k| coordinate(t, k)))
            .collect();
        let mut tree = Tree {
            times,
            dimension,
            coords,
            order: (0..times.len()).collect(),
            nodes: Vec::new(),
        };
        tree.split(0, times.len());
        tree
    }

    fn at(&self, p: usize, k: usize) -> f64 {
        self.coords[p * self.dimension + k]
    }

    /// Builds the node of `order[lo..hi]` and returns its index.
    fn split(&mut self, lo: usize, hi: usize) -> usize {
        let index = self.nodes.len();
        self.nodes.push(Node::Bucket { lo, hi });
        if hi - lo <= BUCKET {
            return index;
        }
        let spread = |k: usize| {
            let (min, max) = self.order[lo..hi]
                .iter()
                .map(|&p| self.at(p, k))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            max - min
        };
        let spreads: Vec<f64> = (0..self.dimension).map(spread).collect();
        let axis = (0..self.dimension)
            .max_by(|&a, &b| spreads[a].total_cmp(&spreads[b]).then(b.cmp(&a)))
            .unwrap_or(0);
        if spreads[axis].is_nan() || spreads[axis] <= 0.0 {
            return index; // all equal (or NaN): one bucket
        }
        let mid = (lo + hi) / 2;
        let (coords, dimension) = (&self.coords, self.dimension);
        self.order[lo..hi].select_nth_unstable_by(mid - lo, |&p, &q| {
            coords[p * dimension + axis].total_cmp(&coords[q * dimension + axis])
        });
        let value = self.at(self.order[mid], axis);
        let below = self.split(lo, mid);
        let above = self.split(mid, hi);
        self.nodes[index] = Node::Split {
            axis,
            value,
            below,
            above,
        };
        index
    }

    /// The nearest valid neighbour of point `q` (an index into `times`); `offsets` holds
    /// `dimension` zeros, and does again on return.
    fn nearest(&self, q: usize, theiler: usize, offsets: &mut [f64]) -> Option<usize> {
        let mut best = None;
        self.visit(0, q, theiler, &mut best, offsets);
        best.map(|(p, _)| p)
    }

    /// Visits `node`, whose cell is at least `offsets[k]` away from q in each coordinate k.
    fn visit(&self, node: usize, q: usize, theiler: usize, best: &mut Best, offsets: &mut [f64]) {
        match self.nodes[node] {
            Node::Bucket { lo, hi } => {
                for &p in &self.order[lo..hi] {
                    self.consider(q, p, theiler, best);
                }
            }
            Node::Split {
                axis,
                value,
                below,
                above,
            } => {
                let gap = self.at(q, axis) - value;
                let (near, far) = if gap < 0.0 {
                    (below, above)
                } else {
                    (above, below)
                };
                self.visit(near, q, theiler, best, offsets);
                // The far cell's distance from q, Σ_k offset_k² in k order: every point
                // there has |a_k − b_k| ≥ |offset_k| in each coordinate, so by monotone
                // rounding its distance (the same sum of larger terms) is at least this.
                let previous = offsets[axis];
                offsets[axis] = gap;
                let far_distance = offsets.iter().fold(0.0, |d, o| d + o * o);
                // NaN gaps (a NaN coordinate) visit both sides, as the scan compares all.
                if !best.is_some_and(|(_, d)| far_distance > d) {
                    self.visit(far, q, theiler, best, offsets);
                }
                offsets[axis] = previous;
            }
        }
    }

    fn consider(&self, q: usize, p: usize, theiler: usize, best: &mut Best) {
        if self.times[q].abs_diff(self.times[p]) <= theiler {
            return;
        }
        let bound = best.map_or(f64::INFINITY, |(_, d)| d);
        let (a, b) = (
            &self.coords[q * self.dimension..(q + 1) * self.dimension],
            &self.coords[p * self.dimension..(p + 1) * self.dimension],
        );
        let mut d = 0.0;
        for (x, y) in a.iter().zip(b) {
            d += (x - y) * (x - y);
            if d > bound {
                return;
            }
        }
        let better = match *best {
            None => true,
            Some((bp, bd)) => d < bd || (d == bd && p < bp),
        };
        if d > 0.0 && better {
            *best = Some((p, d));
        }
    }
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
        // and a constant stretch (distance 0, excluded) — embedded in 1, 3 and 5
        // dimensions, every point and every third.
        let lorenz = crate::reference::lorenz_x(3000).to_vec();
        let quasi: Vec<f64> = (0..3000)
            .map(|i| ((i as f64 * 0.05).sin() * 100.0).round() / 100.0 + (i as f64 * 0.0377).cos())
            .collect();
        let mut flat = quasi.clone();
        flat[1000..1200].fill(0.25);
        for x in [&lorenz, &quasi, &flat] {
            for (dimension, delay, stride, theiler) in [(1, 1, 1, 5), (3, 7, 1, 20), (5, 4, 3, 50)]
            {
                let n = x.len() - (dimension - 1) * delay;
                let points: Vec<usize> = (0..n).step_by(stride).collect();
                let coordinate = |t: usize, k: usize| x[t + k * delay];
                let distance2 = |a: usize, b: usize| {
                    (0..dimension)
                        .map(|k| (coordinate(a, k) - coordinate(b, k)).powi(2))
                        .sum::<f64>()
                };
                let fast = nearest(&points, dimension, coordinate, theiler);
                assert_eq!(fast, brute(&points, distance2, theiler), "d = {dimension}");
                assert!(fast.iter().filter(|b| b.is_some()).count() > n / stride / 2);
            }
        }
    }

    #[test]
    fn handles_no_candidates_and_all_equal_points() {
        // Every pair inside the Theiler window: no neighbour at all.
        let x: Vec<f64> = (0..40).map(|i| i as f64).collect();
        assert!(
            nearest(&(0..20).collect::<Vec<_>>(), 2, |t, k| x[t + k], 100)
                .iter()
                .all(Option::is_none)
        );
        // All points equal: distance 0 is never a neighbour (one bucket, no split).
        assert!(
            nearest(&(0..50).collect::<Vec<_>>(), 3, |_, _| 1.5, 2)
                .iter()
                .all(Option::is_none)
        );
    }
}
