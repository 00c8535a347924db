//! What a Lyapunov spectrum says about the attractor's dimension: the Kaplan–Yorke
//! (Lyapunov) dimension D_KY = j + (λ₁ + … + λ_j)/|λ_{j+1}|, j the largest index whose
//! partial sum of the exponents (in descending order) is ≥ 0 (Kaplan & Yorke 1979).

/// D_KY of the exponents (any order; sorted here). 0 when λ₁ < 0 (a stable point); `None`
/// when no exponent is finite, or when the partial sums stay ≥ 0 through all k given
/// (D_KY ≥ k: more exponents are needed to place it).
pub fn kaplan_yorke(exponents: &[f64]) -> Option<f64> {
    let mut sorted: Vec<f64> = exponents
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    if sorted.is_empty() {
        return None;
    }
    sorted.sort_by(|a, b| b.total_cmp(a));
    if sorted[0] < 0.0 {
        return Some(0.0);
    }
    let mut sum = 0.0;
    for (j, &l) in sorted.iter().enumerate() {
        if sum + l < 0.0 {
            return Some(j as f64 + sum / l.abs());
        }
        sum += l;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kaplan_yorke_of_known_attractors() {
        // Lorenz (σ = 10, β = 8/3, ρ = 28): 0.9056, 0, −14.5723 → 2 + 0.9056/14.5723.
        let d = kaplan_yorke(&[0.9056, 0.0, -14.5723]).unwrap();
        assert!((d - 2.06214).abs() < 1e-5, "{d}");
        // Hénon (1.4, 0.3): 0.41922, −1.62319 → 1.2583 (any order).
        let d = kaplan_yorke(&[-1.62319, 0.41922]).unwrap();
        assert!((d - (1.0 + 0.41922 / 1.62319)).abs() < 1e-12, "{d}");
        // A damped linear system: every exponent negative → a point, dimension 0.
        assert_eq!(kaplan_yorke(&[-0.1, -0.3]), Some(0.0));
        // All partial sums ≥ 0 with the k given: D_KY ≥ k is not placed.
        assert_eq!(kaplan_yorke(&[0.2, 0.1]), None);
        assert_eq!(kaplan_yorke(&[]), None);
    }
}
