//! The 12-DOF Euler–Bernoulli beam element in limb-local coordinates (MODEL.md §4):
//! node DOFs (u, v, w, θx, θy, θz), θz = v', θy = −w'. Linear stiffness K_L, consistent
//! mass M_e, geometric matrix G (Przemieniecki), and the von Kármán internal force and
//! tangent with one axial strain per element.
#![allow(non_snake_case)]

pub use super::algebra::{
    Coupling, GROUP_OF, GROUPS, Mat12, Vec12, add, dot, group_mul_from, mat_vec,
};

/// A solid circular section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// A = πd²/4, m².
    pub area: f64,
    /// I_y = I_z = πd⁴/64, m⁴.
    pub second_moment: f64,
    /// J = I_p = πd⁴/32, m⁴.
    pub polar_moment: f64,
}

impl Section {
    pub fn solid_circle(diameter: f64) -> Self {
        let pi = std::f64::consts::PI;
        Section {
            area: pi * diameter.powi(2) / 4.0,
            second_moment: pi * diameter.powi(4) / 64.0,
            polar_moment: pi * diameter.powi(4) / 32.0,
        }
    }

    /// c = d/2 of the solid circle of this area, m.
    pub fn outer_radius(&self) -> f64 {
        (self.area / std::f64::consts::PI).sqrt()
    }
}

/// One beam element: its length, material and section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamElement {
    /// L, m.
    pub length: f64,
    /// E, Pa.
    pub youngs_modulus: f64,
    /// G, Pa.
    pub shear_modulus: f64,
    /// ρ, kg/m³.
    pub density: f64,
    pub section: Section,
}

fn sym(m: &mut Mat12, i: usize, j: usize, v: f64) {
    m[i][j] = v;
    m[j][i] = v;
}

/// Fills a bending block: `pair` = (first node translation, first node rotation) index
/// pairs; `sign` = +1 for v–θz, −1 for w–θy (every translation–rotation coupling flips).
/// Entries are [t1t1, t1r1, t1t2, t1r2, r1r1, r1t2, r1r2, t2t2, t2r2, r2r2].
fn bending_block(m: &mut Mat12, t: usize, r: usize, sign: f64, e: [f64; 10]) {
    let (t1, r1, t2, r2) = (t, r, t + 6, r + 6);
    sym(m, t1, t1, e[0]);
    sym(m, t1, r1, sign * e[1]);
    sym(m, t1, t2, e[2]);
    sym(m, t1, r2, sign * e[3]);
    sym(m, r1, r1, e[4]);
    sym(m, r1, t2, sign * e[5]);
    sym(m, r1, r2, e[6]);
    sym(m, t2, t2, e[7]);
    sym(m, t2, r2, sign * e[8]);
    sym(m, r2, r2, e[9]);
}

/// The axial selector s_ax = e₆ − e₀.
pub const AXIAL_SELECTOR: Vec12 = [-1.0, 0., 0., 0., 0., 0., 1.0, 0., 0., 0., 0., 0.];

impl BeamElement {
    /// K_L split into its axial, bending and torsion parts (disjoint DOF sets), whose
    /// sum is K_L.
    pub fn stiffness_parts(&self) -> [Mat12; 3] {
        let L = self.length;
        let s = &self.section;
        let (E, G) = (self.youngs_modulus, self.shear_modulus);
        let mut axial = [[0.0; 12]; 12];
        let k = E * s.area / L;
        sym(&mut axial, 0, 0, k);
        sym(&mut axial, 0, 6, -k);
        sym(&mut axial, 6, 6, k);
        let mut torsion = [[0.0; 12]; 12];
        let k = G * s.polar_moment / L;
        sym(&mut torsion, 3, 3, k);
        sym(&mut torsion, 3, 9, -k);
        sym(&mut torsion, 9, 9, k);
        let mut bending = [[0.0; 12]; 12];
        let ei = E * s.second_moment;
        let b = [
            12.0 * ei / L.powi(3),
            6.0 * ei / L.powi(2),
            -12.0 * ei / L.powi(3),
            6.0 * ei / L.powi(2),
            4.0 * ei / L,
            -6.0 * ei / L.powi(2),
            2.0 * ei / L,
            12.0 * ei / L.powi(3),
            -6.0 * ei / L.powi(2),
            4.0 * ei / L,
        ];
        bending_block(&mut bending, 1, 5, 1.0, b);
        bending_block(&mut bending, 2, 4, -1.0, b);
        [axial, bending, torsion]
    }

    /// Linear stiffness K_L.
    pub fn linear_stiffness(&self) -> Mat12 {
        let [a, b, t] = self.stiffness_parts();
        add(&add(&a, &b), &t)
    }

    /// K_b: K_L without its axial block.
    pub fn bending_torsion_stiffness(&self) -> Mat12 {
        let [_, b, t] = self.stiffness_parts();
        add(&b, &t)
    }

    /// Consistent mass M_e (no bending rotary inertia; torsional inertia ρ I_p L).
    pub fn mass(&self) -> Mat12 {
        let L = self.length;
        let s = &self.section;
        let c = self.density * s.area * L / 420.0;
        let mut m = [[0.0; 12]; 12];
        sym(&mut m, 0, 0, 140.0 * c);
        sym(&mut m, 0, 6, 70.0 * c);
        sym(&mut m, 6, 6, 140.0 * c);
        let b = [
            156.0 * c,
            22.0 * L * c,
            54.0 * c,
            -13.0 * L * c,
            4.0 * L * L * c,
            13.0 * L * c,
            -3.0 * L * L * c,
            156.0 * c,
            -22.0 * L * c,
            4.0 * L * L * c,
        ];
        bending_block(&mut m, 1, 5, 1.0, b);
        bending_block(&mut m, 2, 4, -1.0, b);
        let j = self.density * s.polar_moment * L;
        sym(&mut m, 3, 3, j / 3.0);
        sym(&mut m, 3, 9, j / 6.0);
        sym(&mut m, 9, 9, j / 3.0);
        m
    }

    /// Geometric matrix G = ∫ (N_v'ᵀ N_v' + N_w'ᵀ N_w') dx.
    pub fn geometric(&self) -> Mat12 {
        let L = self.length;
        let c = 1.0 / (30.0 * L);
        let mut g = [[0.0; 12]; 12];
        let b = [
            36.0 * c,
            3.0 * L * c,
            -36.0 * c,
            3.0 * L * c,
            4.0 * L * L * c,
            -3.0 * L * c,
            -L * L * c,
            36.0 * c,
            -3.0 * L * c,
            4.0 * L * L * c,
        ];
        bending_block(&mut g, 1, 5, 1.0, b);
        bending_block(&mut g, 2, 4, -1.0, b);
        g
    }

    /// EA.
    pub fn axial_rigidity(&self) -> f64 {
        self.youngs_modulus * self.section.area
    }

    /// Mean axial strain ε̄ = s_axᵀδ/L (+ δᵀGδ/(2L) when nonlinear).
    pub fn axial_strain(&self, delta: &Vec12, g: &Mat12, nonlinear: bool) -> f64 {
        let L = self.length;
        let linear = (delta[6] - delta[0]) / L;
        if nonlinear {
            linear + dot(delta, &mat_vec(g, delta)) / (2.0 * L)
        } else {
            linear
        }
    }

    /// Strain energy U(δ) = ½δᵀK_bδ + ½EAL ε̄².
    pub fn strain_energy(&self, delta: &Vec12, nonlinear: bool) -> f64 {
        let g = self.geometric();
        let eps = self.axial_strain(delta, &g, nonlinear);
        0.5 * dot(delta, &mat_vec(&self.bending_torsion_stiffness(), delta))
            + 0.5 * self.axial_rigidity() * self.length * eps * eps
    }
}

/// The element matrices that stay fixed within a time unit, for the force and tangent.
#[derive(Debug, Clone)]
pub struct ElementMatrices {
    pub element: BeamElement,
    /// K_L.
    pub k_l: Mat12,
    /// K_b = K_L without the axial block.
    pub k_b: Mat12,
    pub g: Mat12,
}

/// `f + N (s_ax + Gδ)`: the nonlinear internal force's axial part added to a group
/// product (K_b δ, or (K_b + D_e) δ with D pre-summed).
#[inline]
pub fn plus_axial_part(mut f: Vec12, n: f64, gd: &Vec12) -> Vec12 {
    for i in 0..12 {
        f[i] += n * (AXIAL_SELECTOR[i] + gd[i]);
    }
    f
}

impl ElementMatrices {
    /// K_b = bending + torsion, K_L = K_b + axial and G of `element`, written in place (a
    /// unit's refreeze of an element whose length changed: no 4.6 kB temporary moved in).
    pub fn refill(&mut self, element: BeamElement) {
        let [axial, bending, torsion] = element.stiffness_parts();
        for i in 0..12 {
            for j in 0..12 {
                self.k_b[i][j] = bending[i][j] + torsion[i][j];
                self.k_l[i][j] = self.k_b[i][j] + axial[i][j];
            }
        }
        self.g = element.geometric();
        self.element = element;
    }

    pub fn new(element: BeamElement) -> Self {
        let mut matrices = ElementMatrices {
            element,
            k_l: [[0.0; 12]; 12],
            k_b: [[0.0; 12]; 12],
            g: [[0.0; 12]; 12],
        };
        matrices.refill(element);
        matrices
    }

    /// Axial force N = EA ε̄, N (tension positive); the same arithmetic as
    /// [`Self::internal_force`]'s N.
    pub fn axial_force(&self, delta: &Vec12, nonlinear: bool) -> f64 {
        if nonlinear {
            self.axial_force_and_g_delta(delta).0
        } else {
            self.element.axial_rigidity() * ((delta[6] - delta[0]) / self.element.length)
        }
    }

    /// (N, Gδ) of the nonlinear strain ε̄ = (δ_7 − δ_1)/L + δᵀGδ/(2L), Gδ formed once
    /// within G's DOF groups (for N and b = s_ax + Gδ together).
    pub fn axial_force_and_g_delta(&self, delta: &Vec12) -> (f64, Vec12) {
        let gd = group_mul_from::<2>(&self.g, delta);
        let linear_strain = (delta[6] - delta[0]) / self.element.length;
        let strain = linear_strain + dot(delta, &gd) / (2.0 * self.element.length);
        (self.element.axial_rigidity() * strain, gd)
    }

    /// f_int(δ) = K_b δ + N (s_ax + Gδ) (nonlinear) or K_L δ (linear), and N. K_b and G
    /// act within the DOF groups of [`GROUPS`], so only those blocks are multiplied.
    pub fn internal_force(&self, delta: &Vec12, nonlinear: bool) -> (Vec12, f64) {
        if nonlinear {
            let (n, gd) = self.axial_force_and_g_delta(delta);
            return (self.nonlinear_internal_force(delta, n, &gd), n);
        }
        let mut f = group_mul_from::<1>(&self.k_b, delta);
        let n = self.axial_force(delta, false);
        for i in 0..12 {
            f[i] += n * AXIAL_SELECTOR[i];
        }
        (f, n)
    }

    /// The nonlinear f_int(δ) = K_b δ + N (s_ax + Gδ) from N and Gδ already computed
    /// ([`Self::axial_force_and_g_delta`]): the same numbers as [`Self::internal_force`].
    pub fn nonlinear_internal_force(&self, delta: &Vec12, n: f64, gd: &Vec12) -> Vec12 {
        plus_axial_part(group_mul_from::<1>(&self.k_b, delta), n, gd)
    }

    /// K_T(δ) y = K_b y + (EA/L) b (bᵀy) + N G y, b = s_ax + Gδ, without forming K_T.
    pub fn tangent_mul(&self, delta: &Vec12, y: &Vec12, nonlinear: bool) -> Vec12 {
        let mut out = group_mul_from::<1>(&self.k_b, y);
        let ea_l = self.element.axial_rigidity() / self.element.length;
        if nonlinear {
            let (n, gd) = self.axial_force_and_g_delta(delta);
            let gy = group_mul_from::<2>(&self.g, y);
            let b: Vec12 = std::array::from_fn(|i| AXIAL_SELECTOR[i] + gd[i]);
            let by = dot(&b, y);
            for i in 0..12 {
                out[i] += ea_l * b[i] * by + n * gy[i];
            }
        } else {
            let by = y[6] - y[0];
            out[0] -= ea_l * by;
            out[6] += ea_l * by;
        }
        out
    }

    /// K_T(δ) split as (K_b + N G, (EA/L, b)) with b = s_ax + Gδ, so that
    /// K_T = K_b + N G + (EA/L) b bᵀ; the first part is group-structured. Linear: (K_L, none).
    pub fn tangent_parts(&self, delta: &Vec12, nonlinear: bool) -> (Mat12, Option<(f64, Vec12)>) {
        if !nonlinear {
            return (self.k_l, None);
        }
        let (n, gd) = self.axial_force_and_g_delta(delta);
        let k = std::array::from_fn(|i| std::array::from_fn(|j| self.k_b[i][j] + n * self.g[i][j]));
        let b = std::array::from_fn(|i| AXIAL_SELECTOR[i] + gd[i]);
        (
            k,
            Some((self.element.axial_rigidity() / self.element.length, b)),
        )
    }

    /// K_T(δ) = K_b + (EA/L)(s_ax + Gδ)(s_ax + Gδ)ᵀ + N G (nonlinear) or K_L (linear).
    pub fn tangent(&self, delta: &Vec12, nonlinear: bool) -> Mat12 {
        let (mut k, rank_one) = self.tangent_parts(delta, nonlinear);
        if let Some((ea_l, b)) = rank_one {
            for i in 0..12 {
                for j in 0..12 {
                    k[i][j] += ea_l * b[i] * b[j];
                }
            }
        }
        k
    }
}
