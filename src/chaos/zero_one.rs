//! The 0–1 test for chaos (Gottwald & Melbourne 2004, 2009: the correlation method with
//! the oscillatory term removed), median over seeded random c ∈ (π/5, 4π/5): K ≈ 1 for
//! chaotic data, K ≈ 0 for regular data. Feed it section samples or a series down-sampled
//! to 1/10–1/2 of the dominant period (MODEL.md §9): oversampled chaos looks regular.

use ndarray::ArrayView1;

use crate::rng::SplitMix64;

/// K of one c: the correlation of n with the modified mean-square displacement D_c(n),
/// n = 1..N/10.
fn k_of(phi: &[f64], mean: f64, c: f64) -> f64 {
    let n_total = phi.len();
    let n_cut = (n_total / 10).max(2);
    // Translation variables p(n) = Σ φ(j) cos(jc), q(n) = Σ φ(j) sin(jc).
    let (mut p, mut q) = (Vec::with_capacity(n_total), Vec::with_capacity(n_total));
    let (mut ps, mut qs) = (0.0, 0.0);
    for (j, &x) in phi.iter().enumerate() {
        let arg = (j + 1) as f64 * c;
        ps += x * arg.cos();
        qs += x * arg.sin();
        p.push(ps);
        q.push(qs);
    }
    let d: Vec<f64> = (1..=n_cut)
        .map(|n| {
            let m: f64 = (0..n_total - n)
                .map(|j| (p[j + n] - p[j]).powi(2) + (q[j + n] - q[j]).powi(2))
                .sum::<f64>()
                / (n_total - n) as f64;
            m - mean * mean * (1.0 - (n as f64 * c).cos()) / (1.0 - c.cos())
        })
        .collect();
    let xi: Vec<f64> = (1..=n_cut).map(|n| n as f64).collect();
    correlation(&xi, &d)
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    if va == 0.0 || vb == 0.0 {
        0.0
    } else {
        cov / (va * vb).sqrt()
    }
}

/// The fewest samples the test takes.
pub const MIN_SAMPLES: usize = 100;

/// The 0–1 test's K of `phi` (at least `MIN_SAMPLES`), the median over `c_count` values of
/// c drawn from `seed`. `None` for too short or non-finite input.
pub fn zero_one_k(phi: ArrayView1<f64>, c_count: usize, seed: u64) -> Option<f64> {
    let phi: Vec<f64> = phi.iter().copied().collect();
    if phi.len() < MIN_SAMPLES || phi.iter().any(|x| !x.is_finite()) || c_count == 0 {
        return None;
    }
    let mean = phi.iter().sum::<f64>() / phi.len() as f64;
    let mut rng = SplitMix64::new(seed);
    let pi = std::f64::consts::PI;
    let mut ks: Vec<f64> = (0..c_count)
        .map(|_| k_of(&phi, mean, pi / 5.0 + rng.next_f64() * 3.0 * pi / 5.0))
        .collect();
    ks.sort_by(f64::total_cmp);
    let mid = ks.len() / 2;
    Some(if ks.len() % 2 == 1 {
        ks[mid]
    } else {
        0.5 * (ks[mid - 1] + ks[mid])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array1;

    #[test]
    fn logistic_map_is_chaotic_at_r_4_and_regular_at_r_3_5() {
        // Gottwald & Melbourne (2009): K → 1 for chaos, → 0 for regular dynamics, with
        // finite-N scatter of a few percent at N = 2000.
        let chaotic = zero_one_k(crate::reference::logistic(4.0, 2000).view(), 100, 1).unwrap();
        let periodic = zero_one_k(crate::reference::logistic(3.5, 2000).view(), 100, 1).unwrap();
        assert!(chaotic > 0.9, "r = 4: K = {chaotic}");
        assert!(periodic.abs() < 0.1, "r = 3.5: K = {periodic}");
    }

    #[test]
    fn the_seed_fixes_k_and_short_input_is_refused() {
        let x = crate::reference::logistic(4.0, 500);
        assert_eq!(zero_one_k(x.view(), 20, 7), zero_one_k(x.view(), 20, 7));
        assert_eq!(zero_one_k(Array1::zeros(50).view(), 20, 7), None);
    }
}
