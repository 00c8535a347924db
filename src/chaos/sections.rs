//! Poincaré sections of a sampled trajectory (MODEL.md §9): crossings of a hyperplane
//! `x = level` in a direction, the velocity-zero section (the local maxima of x), and the
//! stroboscopic section at a period. Between two samples the coordinate is the cubic
//! Hermite through (x, ẋ) at both ends — Newmark's own interpolant when the samples are
//! its steps — so crossing times and states are interpolated, not snapped to samples.

use ndarray::ArrayView1;

/// One section point: the time and the interpolated coordinate and velocity there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    pub t: f64,
    pub x: f64,
    pub v: f64,
}

/// Which crossings of a hyperplane count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Up,
    Down,
    Both,
}

impl Direction {
    /// The study file's word for it.
    pub fn word(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
            Direction::Both => "both",
        }
    }
}

/// The cubic Hermite on [t0, t1]: value and derivative at t.
fn hermite(t0: f64, t1: f64, x0: f64, v0: f64, x1: f64, v1: f64, t: f64) -> (f64, f64) {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let (s2, s3) = (s * s, s * s * s);
    let x = (2.0 * s3 - 3.0 * s2 + 1.0) * x0
        + (s3 - 2.0 * s2 + s) * h * v0
        + (-2.0 * s3 + 3.0 * s2) * x1
        + (s3 - s2) * h * v1;
    let v = ((6.0 * s2 - 6.0 * s) * x0 + (-6.0 * s2 + 6.0 * s) * x1) / h
        + (3.0 * s2 - 4.0 * s + 1.0) * v0
        + (3.0 * s2 - 2.0 * s) * v1;
    (x, v)
}

/// A root of `f` in [a, b] where f(a), f(b) differ in sign, by bisection to round-off.
fn bisect(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let fa_negative = f(a) < 0.0;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if (f(m) < 0.0) == fa_negative {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The crossing in sample interval i: the root of `f(x, ẋ)` on the interval's Hermite
/// cubic, found by bisection, with the interpolated state there.
fn interpolate(
    t: &ArrayView1<f64>,
    x: &ArrayView1<f64>,
    v: &ArrayView1<f64>,
    i: usize,
    f: impl Fn((f64, f64)) -> f64,
) -> Crossing {
    let at = |s: f64| hermite(t[i], t[i + 1], x[i], v[i], x[i + 1], v[i + 1], s);
    let tc = bisect(t[i], t[i + 1], |s| f(at(s)));
    let (xc, vc) = at(tc);
    Crossing {
        t: tc,
        x: xc,
        v: vc,
    }
}

fn check(t: &ArrayView1<f64>, x: &ArrayView1<f64>, v: &ArrayView1<f64>) -> bool {
    t.len() == x.len() && t.len() == v.len() && t.len() >= 2
}

/// Crossings of `x = level` in `direction`.
pub fn hyperplane(
    t: ArrayView1<f64>,
    x: ArrayView1<f64>,
    v: ArrayView1<f64>,
    level: f64,
    direction: Direction,
) -> Vec<Crossing> {
    let mut out = Vec::new();
    if !check(&t, &x, &v) {
        return out;
    }
    for i in 0..t.len() - 1 {
        let (a, b) = (x[i] - level, x[i + 1] - level);
        let up = a < 0.0 && b >= 0.0;
        let down = a > 0.0 && b <= 0.0;
        let wanted = match direction {
            Direction::Up => up,
            Direction::Down => down,
            Direction::Both => up || down,
        };
        if wanted {
            out.push(interpolate(&t, &x, &v, i, |p| p.0 - level));
        }
    }
    out
}

/// The velocity-zero section: where ẋ crosses zero downwards (the local maxima of x).
pub fn velocity_zero(t: ArrayView1<f64>, x: ArrayView1<f64>, v: ArrayView1<f64>) -> Vec<Crossing> {
    let mut out = Vec::new();
    if !check(&t, &x, &v) {
        return out;
    }
    for i in 0..t.len() - 1 {
        if v[i] > 0.0 && v[i + 1] <= 0.0 {
            out.push(interpolate(&t, &x, &v, i, |p| p.1));
        }
    }
    out
}

/// The Hermite-interpolated (value, velocity) of a sampled coordinate at time `at` inside
/// the samples (`t` ascending): how a section point carries every other coordinate.
pub fn state_at(t: ArrayView1<f64>, x: ArrayView1<f64>, v: ArrayView1<f64>, at: f64) -> (f64, f64) {
    let n = t.len();
    if n < 2 {
        return (f64::NAN, f64::NAN);
    }
    // The interval [t[i], t[i+1]] holding `at` (the last one for `at` = t[n-1]).
    let i = t
        .as_slice()
        .map_or_else(
            || t.iter().position(|&s| s > at).unwrap_or(n),
            |s| s.partition_point(|&s| s <= at),
        )
        .clamp(1, n - 1)
        - 1;
    hermite(t[i], t[i + 1], x[i], v[i], x[i + 1], v[i + 1], at)
}

/// The stroboscopic section: the state at t = t_first + k·period inside the samples.
pub fn stroboscopic(
    t: ArrayView1<f64>,
    x: ArrayView1<f64>,
    v: ArrayView1<f64>,
    period: f64,
    t_first: f64,
) -> Vec<Crossing> {
    let mut out = Vec::new();
    if !(check(&t, &x, &v) && period.is_finite() && period > 0.0) {
        return out;
    }
    let mut i = 0;
    let mut k = 0u64;
    loop {
        let tk = t_first + k as f64 * period;
        if tk > t[t.len() - 1] {
            break;
        }
        if tk >= t[0] {
            while i + 2 < t.len() && t[i + 1] < tk {
                i += 1;
            }
            let (xc, vc) = hermite(t[i], t[i + 1], x[i], v[i], x[i + 1], v[i + 1], tk);
            out.push(Crossing {
                t: tk,
                x: xc,
                v: vc,
            });
        }
        k += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array1;

    fn sine(h: f64, n: usize, w: f64) -> (Array1<f64>, Array1<f64>, Array1<f64>) {
        let t = Array1::from_iter((0..n).map(|i| i as f64 * h));
        (
            t.clone(),
            t.mapv(|s| (w * s).sin()),
            t.mapv(|s| w * (w * s).cos()),
        )
    }

    #[test]
    fn sine_maxima_converge_at_the_order_of_the_cubic() {
        // x = sin(ωt): maxima at (π/2 + 2πk)/ω. The Hermite cubic's derivative has an
        // O(h³) error, so the time of ẋ = 0 converges at third order: halving h divides
        // the worst error by ≈ 8 (at least 6 allowed for the pre-asymptotic range).
        let w = 2.0 * std::f64::consts::PI * 1.7;
        let mut errors = Vec::new();
        for h in [0.02, 0.01, 0.005] {
            let n = (10.0 / h) as usize;
            let (t, x, v) = sine(h, n, w);
            let maxima = velocity_zero(t.view(), x.view(), v.view());
            assert_eq!(maxima.len(), 17, "17 maxima in 10 s at 1.7 Hz");
            let err = maxima
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    (c.t - (std::f64::consts::FRAC_PI_2 + 2.0 * std::f64::consts::PI * k as f64)
                        / w)
                        .abs()
                })
                .fold(0.0, f64::max);
            errors.push(err);
            assert!(
                maxima
                    .iter()
                    .all(|c| (c.x - 1.0).abs() < 1e-4 && c.v.abs() < 1e-9)
            );
        }
        for pair in errors.windows(2) {
            assert!(pair[0] / pair[1] > 6.0, "third order: {errors:?}");
        }
    }

    #[test]
    fn hyperplane_crossings_respect_the_direction_and_strobes_hit_their_times() {
        let w = 2.0 * std::f64::consts::PI;
        let (t, x, v) = sine(0.01, 500, w); // 5 s at 1 Hz
        let up = hyperplane(t.view(), x.view(), v.view(), 0.5, Direction::Up);
        let down = hyperplane(t.view(), x.view(), v.view(), 0.5, Direction::Down);
        let both = hyperplane(t.view(), x.view(), v.view(), 0.5, Direction::Both);
        assert_eq!((up.len(), down.len(), both.len()), (5, 5, 10));
        // sin(2πt) = 0.5 upwards at t = 1/12 + k.
        for (k, c) in up.iter().enumerate() {
            assert!((c.t - (1.0 / 12.0 + k as f64)).abs() < 1e-6, "{c:?}");
            assert!(c.v > 0.0 && (c.x - 0.5).abs() < 1e-12);
        }
        let strobe = stroboscopic(t.view(), x.view(), v.view(), 1.0, 0.25);
        assert_eq!(strobe.len(), 5);
        assert!(
            strobe.iter().all(|c| (c.x - 1.0).abs() < 1e-6),
            "{strobe:?}"
        );
    }

    #[test]
    fn a_crossing_carries_the_other_coordinates_at_its_time() {
        // At the maxima of sin(ωt) (t = (π/2 + 2πk)/ω), cos(ωt) = 0 and its rate is −ω;
        // the cubic Hermite is O(h⁴) in value, O(h³) in rate: ≤ 1e−5 at h = 0.01 s,
        // ω = 2π. At its own crossing a coordinate gives back the crossing's state.
        let w = 2.0 * std::f64::consts::PI;
        let (t, x, v) = sine(0.01, 500, w);
        let (c, cv) = (t.mapv(|s| (w * s).cos()), t.mapv(|s| -w * (w * s).sin()));
        let maxima = velocity_zero(t.view(), x.view(), v.view());
        assert_eq!(maxima.len(), 5);
        for m in &maxima {
            let (other, rate) = state_at(t.view(), c.view(), cv.view(), m.t);
            assert!(
                other.abs() < 1e-5 && (rate + w).abs() < 1e-4,
                "{other} {rate}"
            );
            let (own, own_rate) = state_at(t.view(), x.view(), v.view(), m.t);
            assert!((own - m.x).abs() < 1e-14 && (own_rate - m.v).abs() < 1e-12);
        }
        let (end, _) = state_at(t.view(), x.view(), v.view(), t[t.len() - 1]);
        assert_eq!(end, x[x.len() - 1]);
    }
}
