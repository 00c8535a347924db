//! Lyapunov exponents of a discrete map by the tangent method (MODEL.md §9 for maps):
//! k tangent vectors through the map's Jacobian, re-orthonormalised by modified
//! Gram–Schmidt at every iterate, the logarithms summed after a transient. The same
//! algorithm as `solve::tangent` without the Newmark step, so that its renormalisation
//! and QR bookkeeping are checked against maps with published exponents (logistic r = 4:
//! ln 2; Hénon (1.4, 0.3): 0.419 and −1.623, summing to ln 0.3).

/// A map x ↦ f(x) of R^n with its Jacobian.
pub trait Map {
    fn dim(&self) -> usize;
    fn apply(&self, x: &[f64], out: &mut [f64]);
    /// J(x) row-major, n × n.
    fn jacobian(&self, x: &[f64], out: &mut [f64]);
}

/// The first `k` exponents (per iterate, natural log) from `x0`, over `iterates` after
/// `transient` iterates; vectors start as the first k unit vectors.
pub fn map_exponents<M: Map>(
    map: &M,
    x0: &[f64],
    k: usize,
    transient: usize,
    iterates: usize,
) -> Vec<f64> {
    let n = map.dim();
    let mut x = x0.to_vec();
    let mut next = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    let mut vectors: Vec<Vec<f64>> = (0..k)
        .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    let mut sums = vec![0.0; k];
    let mut w = vec![0.0; n];
    for it in 0..transient + iterates {
        map.jacobian(&x, &mut jac);
        for v in vectors.iter_mut() {
            for (r, wr) in w.iter_mut().enumerate() {
                *wr = (0..n).map(|c| jac[r * n + c] * v[c]).sum();
            }
            v.copy_from_slice(&w);
        }
        for (i, sum) in sums.iter_mut().enumerate() {
            let (done, rest) = vectors.split_at_mut(i);
            let v = &mut rest[0];
            for u in done.iter() {
                let p: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
                for (a, b) in v.iter_mut().zip(u) {
                    *a -= p * b;
                }
            }
            let r = v.iter().map(|a| a * a).sum::<f64>().sqrt();
            for a in v.iter_mut() {
                *a /= r;
            }
            if it >= transient {
                *sum += r.ln();
            }
        }
        map.apply(&x, &mut next);
        std::mem::swap(&mut x, &mut next);
    }
    sums.iter().map(|s| s / iterates as f64).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Logistic(f64);
    impl Map for Logistic {
        fn dim(&self) -> usize {
            1
        }
        fn apply(&self, x: &[f64], out: &mut [f64]) {
            out[0] = self.0 * x[0] * (1.0 - x[0]);
        }
        fn jacobian(&self, x: &[f64], out: &mut [f64]) {
            out[0] = self.0 * (1.0 - 2.0 * x[0]);
        }
    }

    struct Henon {
        a: f64,
        b: f64,
    }
    impl Map for Henon {
        fn dim(&self) -> usize {
            2
        }
        fn apply(&self, x: &[f64], out: &mut [f64]) {
            out[0] = 1.0 - self.a * x[0] * x[0] + x[1];
            out[1] = self.b * x[0];
        }
        fn jacobian(&self, x: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[-2.0 * self.a * x[0], 1.0, self.b, 0.0]);
        }
    }

    #[test]
    fn logistic_map_at_r_4_has_exponent_ln_2() {
        // Exact: ln 2 = 0.693147 (the map is conjugate to the doubling map). 10^6 iterates
        // of a chaotic orbit: statistical error ~1e-3; asked 0.5 %.
        let l = map_exponents(&Logistic(4.0), &[0.3], 1, 1000, 1_000_000)[0];
        assert!((l / std::f64::consts::LN_2 - 1.0).abs() < 5e-3, "{l}");
        // r = 3.5: a stable period-4 orbit, negative exponent.
        assert!(map_exponents(&Logistic(3.5), &[0.3], 1, 1000, 100_000)[0] < -0.1);
    }

    #[test]
    fn henon_map_has_the_published_exponents_summing_to_ln_b() {
        // Published (Sprott, Chaos and Time-Series Analysis, 2003): λ1 = 0.41922,
        // λ2 = −1.62319. The sum is exactly ln|det J| = ln 0.3 at every iterate, so it
        // holds to round-off; λ1 within 1 % (statistical, 10^6 iterates).
        let h = Henon { a: 1.4, b: 0.3 };
        let l = map_exponents(&h, &[0.1, 0.1], 2, 1000, 1_000_000);
        assert!((l[0] / 0.41922 - 1.0).abs() < 0.01, "λ1 = {}", l[0]);
        assert!(
            (l[0] + l[1] - 0.3f64.ln()).abs() < 1e-10,
            "sum {}",
            l[0] + l[1]
        );
        assert!((l[1] / -1.62319 - 1.0).abs() < 0.01, "λ2 = {}", l[1]);
    }
}
