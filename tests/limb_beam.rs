//! A limb alone against Euler–Bernoulli closed forms (MODEL.md §11): clamped–free and
//! pinned–pinned natural frequencies with 10 elements, and the static tip deflection.

use faer::{Mat, Side};
use kedsweep::fem::element::{BeamElement, Section};

const LENGTH: f64 = 1.64;

fn element(n: usize) -> BeamElement {
    BeamElement {
        length: LENGTH / n as f64,
        youngs_modulus: 2.1e11,
        shear_modulus: 8.0e10,
        density: 7801.0,
        section: Section::solid_circle(0.02),
    }
}

/// Assembles n equal elements along x; keeps the DOFs `free` (indices into 6(n+1)).
fn chain(n: usize, free: &[usize]) -> (Mat<f64>, Mat<f64>) {
    let e = element(n);
    let (k, m) = (e.linear_stiffness(), e.mass());
    let size = 6 * (n + 1);
    let mut kk = Mat::<f64>::zeros(size, size);
    let mut mm = Mat::<f64>::zeros(size, size);
    for el in 0..n {
        for i in 0..12 {
            for j in 0..12 {
                kk[(6 * el + i, 6 * el + j)] += k[i][j];
                mm[(6 * el + i, 6 * el + j)] += m[i][j];
            }
        }
    }
    let pick = |a: &Mat<f64>| Mat::from_fn(free.len(), free.len(), |i, j| a[(free[i], free[j])]);
    (pick(&kk), pick(&mm))
}

/// Natural frequencies ω (rad/s), ascending.
fn frequencies(k: &Mat<f64>, m: &Mat<f64>) -> Vec<f64> {
    let l = m.llt(Side::Lower).unwrap();
    let l = l.L();
    let mut x = k.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut c = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(c.as_mut());
    let n = c.nrows();
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    c.self_adjoint_eigenvalues(Side::Lower)
        .unwrap()
        .into_iter()
        .map(f64::sqrt)
        .collect()
}

fn bending_scale() -> f64 {
    let e = element(1);
    (e.youngs_modulus * e.section.second_moment / (e.density * e.section.area * LENGTH.powi(4)))
        .sqrt()
}

#[test]
fn clamped_free_bar_matches_euler_bernoulli_within_a_tenth_of_a_percent() {
    let n = 10;
    let free: Vec<usize> = (6..6 * (n + 1)).collect();
    let (k, m) = chain(n, &free);
    let w = frequencies(&k, &m);
    // Circular section: each bending frequency appears twice (v and w planes). The first
    // axial (≈ 8 krad/s) and torsional (≈ 5 krad/s) modes are far above the third pair.
    for (pair, beta_l) in [1.8751041f64, 4.6940911, 7.8547574].iter().enumerate() {
        let exact = beta_l * beta_l * bending_scale();
        for k in [2 * pair, 2 * pair + 1] {
            assert!(
                (w[k] / exact - 1.0).abs() < 1e-3,
                "mode {k}: {} vs {exact} rad/s",
                w[k]
            );
        }
    }
}

#[test]
fn pinned_pinned_bar_matches_n_pi_within_a_tenth_of_a_percent() {
    let n = 10;
    // Pinned: v = w = 0 at both ends; u and θx fixed at the first end only (no rigid
    // axial or torsional motion); all bending rotations free.
    let fixed = [0, 1, 2, 3, 6 * n + 1, 6 * n + 2];
    let free: Vec<usize> = (0..6 * (n + 1)).filter(|i| !fixed.contains(i)).collect();
    let (k, m) = chain(n, &free);
    let w = frequencies(&k, &m);
    for mode in 1..=3 {
        let exact = (mode as f64 * std::f64::consts::PI).powi(2) * bending_scale();
        for k in [2 * (mode - 1), 2 * (mode - 1) + 1] {
            assert!(
                (w[k] / exact - 1.0).abs() < 1e-3,
                "mode {k}: {} vs {exact} rad/s",
                w[k]
            );
        }
    }
}

#[test]
fn static_tip_deflection_is_pl3_over_3ei_to_round_off() {
    // Cubic Hermite elements are exact for end loads, so any mesh gives the closed form.
    for n in [1, 3, 10] {
        let free: Vec<usize> = (6..6 * (n + 1)).collect();
        let (k, _) = chain(n, &free);
        let p = 100.0;
        let tip_v = free.iter().position(|&d| d == 6 * n + 1).unwrap();
        let tip_w = free.iter().position(|&d| d == 6 * n + 2).unwrap();
        let mut f = Mat::<f64>::zeros(free.len(), 2);
        f[(tip_v, 0)] = p;
        f[(tip_w, 1)] = p;
        let llt = k.llt(Side::Lower).unwrap();
        faer::linalg::solvers::Solve::solve_in_place(&llt, f.as_mut());
        let e = element(n);
        let exact = p * LENGTH.powi(3) / (3.0 * e.youngs_modulus * e.section.second_moment);
        // Round-off of a solve with condition ~ (L/h)⁴·(EA/EI): 1e−9 relative is generous.
        assert!(
            (f[(tip_v, 0)] / exact - 1.0).abs() < 1e-9,
            "n = {n}: v {} vs {exact}",
            f[(tip_v, 0)]
        );
        assert!(
            (f[(tip_w, 1)] / exact - 1.0).abs() < 1e-9,
            "n = {n}: w {} vs {exact}",
            f[(tip_w, 1)]
        );
        // θy = −w' at the tip: a load along +w turns the tip about −y.
        let theta_y = free.iter().position(|&d| d == 6 * n + 4).unwrap();
        let slope = p * LENGTH.powi(2) / (2.0 * e.youngs_modulus * e.section.second_moment);
        assert!((f[(theta_y, 1)] / -slope - 1.0).abs() < 1e-9);
    }
}
