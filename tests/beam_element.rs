//! The beam element against independent constructions (MODEL.md §4, §11): Gauss
//! quadrature of the shape functions, rigid-body modes, total mass, and the internal
//! force and tangent against finite differences of the strain energy.

use faer::{Mat, Side};
use kedsweep::fem::element::{BeamElement, ElementMatrices, Mat12, Section, Vec12};
use kedsweep::rng::SplitMix64;

fn element() -> BeamElement {
    BeamElement {
        length: 0.29,
        youngs_modulus: 2.1e11,
        shear_modulus: 8.0e10,
        density: 7801.0,
        section: Section::solid_circle(0.02),
    }
}

/// Shape-function rows at ξ = x/L: (N_u, N_v, N_w, N_θx) and their x-derivatives
/// up to the second, as 12-vectors, with θz = v' and θy = −w'.
struct Shapes {
    u: Vec12,
    du: Vec12,
    v: Vec12,
    dv: Vec12,
    ddv: Vec12,
    w: Vec12,
    dw: Vec12,
    ddw: Vec12,
    tx: Vec12,
    dtx: Vec12,
}

fn shapes(xi: f64, l: f64) -> Shapes {
    let h = [
        1.0 - 3.0 * xi * xi + 2.0 * xi.powi(3),
        l * (xi - 2.0 * xi * xi + xi.powi(3)),
        3.0 * xi * xi - 2.0 * xi.powi(3),
        l * (-xi * xi + xi.powi(3)),
    ];
    let dh = [
        (-6.0 * xi + 6.0 * xi * xi) / l,
        1.0 - 4.0 * xi + 3.0 * xi * xi,
        (6.0 * xi - 6.0 * xi * xi) / l,
        -2.0 * xi + 3.0 * xi * xi,
    ];
    let ddh = [
        (-6.0 + 12.0 * xi) / (l * l),
        (-4.0 + 6.0 * xi) / l,
        (6.0 - 12.0 * xi) / (l * l),
        (-2.0 + 6.0 * xi) / l,
    ];
    let z = [0.0; 12];
    let mut s = Shapes {
        u: z,
        du: z,
        v: z,
        dv: z,
        ddv: z,
        w: z,
        dw: z,
        ddw: z,
        tx: z,
        dtx: z,
    };
    s.u[0] = 1.0 - xi;
    s.u[6] = xi;
    s.du[0] = -1.0 / l;
    s.du[6] = 1.0 / l;
    s.tx[3] = 1.0 - xi;
    s.tx[9] = xi;
    s.dtx[3] = -1.0 / l;
    s.dtx[9] = 1.0 / l;
    // v = H1 v1 + H2 θz1 + H3 v2 + H4 θz2; w = H1 w1 − H2 θy1 + H3 w2 − H4 θy2.
    for (k, (iv, iw, sign_w)) in [(1, 2, 1.0), (5, 4, -1.0), (7, 8, 1.0), (11, 10, -1.0)]
        .into_iter()
        .enumerate()
    {
        s.v[iv] = h[k];
        s.dv[iv] = dh[k];
        s.ddv[iv] = ddh[k];
        s.w[iw] = sign_w * h[k];
        s.dw[iw] = sign_w * dh[k];
        s.ddw[iw] = sign_w * ddh[k];
    }
    s
}

fn outer_add(m: &mut Mat12, a: &Vec12, b: &Vec12, c: f64) {
    for i in 0..12 {
        for j in 0..12 {
            m[i][j] += c * a[i] * b[j];
        }
    }
}

/// 4-point Gauss–Legendre on [0, 1]: exact for polynomials of degree 7 (the integrands
/// are products of cubics, degree ≤ 6).
fn gauss(mut f: impl FnMut(f64, f64)) {
    let a = (3.0 / 7.0 - 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt();
    let b = (3.0 / 7.0 + 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt();
    let wa = (18.0 + 30f64.sqrt()) / 36.0;
    let wb = (18.0 - 30f64.sqrt()) / 36.0;
    for (x, w) in [(-b, wb), (-a, wa), (a, wa), (b, wb)] {
        f(0.5 * (x + 1.0), 0.5 * w);
    }
}

fn assert_close(a: &Mat12, b: &Mat12, what: &str) {
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..12 {
        for j in 0..12 {
            // Quadrature is exact, so only round-off separates the two.
            assert!(
                (a[i][j] - b[i][j]).abs() <= 1e-12 * scale,
                "{what}[{i}][{j}]: {} vs {}",
                a[i][j],
                b[i][j]
            );
        }
    }
}

#[test]
fn element_matrices_equal_gauss_quadrature_of_the_shape_functions() {
    let e = element();
    let (l, s) = (e.length, e.section);
    let (ea, ei, gj) = (
        e.youngs_modulus * s.area,
        e.youngs_modulus * s.second_moment,
        e.shear_modulus * s.polar_moment,
    );
    let (ra, rj) = (e.density * s.area, e.density * s.polar_moment);
    let (mut k, mut m, mut g) = ([[0.0; 12]; 12], [[0.0; 12]; 12], [[0.0; 12]; 12]);
    gauss(|xi, w| {
        let n = shapes(xi, l);
        let dx = w * l;
        outer_add(&mut k, &n.du, &n.du, ea * dx);
        outer_add(&mut k, &n.ddv, &n.ddv, ei * dx);
        outer_add(&mut k, &n.ddw, &n.ddw, ei * dx);
        outer_add(&mut k, &n.dtx, &n.dtx, gj * dx);
        for f in [&n.u, &n.v, &n.w] {
            outer_add(&mut m, f, f, ra * dx);
        }
        outer_add(&mut m, &n.tx, &n.tx, rj * dx);
        outer_add(&mut g, &n.dv, &n.dv, dx);
        outer_add(&mut g, &n.dw, &n.dw, dx);
    });
    assert_close(&e.linear_stiffness(), &k, "K_L");
    assert_close(&e.mass(), &m, "M_e");
    assert_close(&e.geometric(), &g, "G");
}

fn to_mat(m: &Mat12) -> Mat<f64> {
    Mat::from_fn(12, 12, |i, j| m[i][j])
}

#[test]
fn stiffness_has_six_rigid_body_modes_and_mass_is_positive_definite_with_total_mass() {
    let e = element();
    let k = e.linear_stiffness();
    let m = e.mass();
    for i in 0..12 {
        for j in 0..12 {
            assert_eq!(k[i][j], k[j][i]);
            assert_eq!(m[i][j], m[j][i]);
            assert_eq!(e.geometric()[i][j], e.geometric()[j][i]);
        }
    }
    let eig = to_mat(&k).self_adjoint_eigenvalues(Side::Lower).unwrap();
    let largest = eig[11];
    // Zero to round-off of the largest (ε·λmax·n) — and the seventh clearly not zero.
    let zeros = eig.iter().filter(|l| l.abs() <= 1e-12 * largest).count();
    assert_eq!(zeros, 6, "eigenvalues {eig:?}");
    assert!(eig[6] > 1e-6 * largest);
    assert!(to_mat(&m).llt(Side::Lower).is_ok(), "M_e positive definite");
    // A unit rigid translation along each local axis carries the element's mass ρAL.
    let mass = e.density * e.section.area * e.length;
    for axis in 0..3 {
        let mut t = [0.0; 12];
        t[axis] = 1.0;
        t[6 + axis] = 1.0;
        let carried: f64 = (0..12)
            .map(|i| (0..12).map(|j| t[i] * m[i][j] * t[j]).sum::<f64>())
            .sum();
        assert!(
            (carried - mass).abs() <= 1e-14 * mass,
            "axis {axis}: {carried} vs {mass}"
        );
    }
}

fn random_delta(rng: &mut SplitMix64, scale: f64) -> Vec12 {
    std::array::from_fn(|_| scale * (2.0 * rng.next_f64() - 1.0))
}

#[test]
fn internal_force_and_tangent_match_finite_differences_of_the_energy() {
    let e = element();
    let mats = ElementMatrices::new(e);
    let mut rng = SplitMix64::new(11);
    for nonlinear in [true, false] {
        for trial in 0..5 {
            // Displacements of a few mm and rotations of a few mrad, as in the mechanism.
            let delta = random_delta(&mut rng, 5e-3);
            let (f, _) = mats.internal_force(&delta, nonlinear);
            let kt = mats.tangent(&delta, nonlinear);
            // Central differences, h = 1e−7 of the displacement scale: truncation
            // O(h²) and round-off ε|U|/h both ≈ 1e−9 relative, below the 1e−6 asked.
            let h = 1e-7 * 5e-3;
            let f_scale = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let k_scale = kt.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..12 {
                let mut plus = delta;
                let mut minus = delta;
                plus[i] += h;
                minus[i] -= h;
                let fd = (e.strain_energy(&plus, nonlinear) - e.strain_energy(&minus, nonlinear))
                    / (2.0 * h);
                assert!(
                    (f[i] - fd).abs() <= 1e-6 * f_scale,
                    "trial {trial} nonlinear {nonlinear}: f[{i}] {} vs {fd}",
                    f[i]
                );
                let (fp, _) = mats.internal_force(&plus, nonlinear);
                let (fm, _) = mats.internal_force(&minus, nonlinear);
                for j in 0..12 {
                    let fd = (fp[j] - fm[j]) / (2.0 * h);
                    assert!(
                        (kt[j][i] - fd).abs() <= 1e-6 * k_scale,
                        "K_T[{j}][{i}] {} vs {fd}",
                        kt[j][i]
                    );
                }
            }
        }
    }
    // At δ = 0 the tangent is K_L: exact in exact arithmetic, but K_b + (EA/L) s sᵀ and K_L
    // form 12EI/L³ by different expressions, which the release profile rounds 1 ulp apart;
    // 4 ulps of each entry (any wrong term would be far larger).
    let (kt0, kl) = (mats.tangent(&[0.0; 12], true), e.linear_stiffness());
    for i in 0..12 {
        for j in 0..12 {
            let (a, b) = (kt0[i][j], kl[i][j]);
            assert!(
                (a - b).abs() <= 4.0 * f64::EPSILON * b.abs(),
                "K_T(0)[{i}][{j}] {a} vs K_L {b}"
            );
        }
    }
}
