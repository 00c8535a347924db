//! The second-order joint map of one limb end (MODEL.md §5 "Second-order joint map"):
//! the quadratic part `e = ½ H[z, z]` of an end node's global DOFs (u, θ in {A}) in the
//! few system DOFs z it depends on, its Jacobian part `H z` and the joint geometric
//! stiffness `H : f`.
//!
//! Three kinds of end, all with the unit's frozen frame T_i and offset s_i:
//! - node 0 (base Hooke joint, every limb): `e_θ = ½ a b x_i`, z = (a, b);
//! - node N, spherical joint (UPS): `e_u = ½ θ_0 × (θ_0 × s_i)`, z = θ_0;
//! - node N, Hooke joint (UPU): `e_u` as above and `e_θ = ½ (θ_0 × w + a′ b′ x_1)` with
//!   `a′ = a − y_1·θ_0`, `b′ = b − z_1·θ_0`, `w = a′ y_1 + b′ z_1`; z = (a, b, θ_0).
//!
//! H is built from these formulas by polarisation (exact for a quadratic form), so the
//! formulas above are written once, here.

use crate::vec3::{V3, cross, dot, scale};

/// Most system DOFs one end's quadratic part depends on: (a, b, θ_0) at the UPU tip.
pub const MAX_JOINT_VARS: usize = 5;

type Square = [[f64; MAX_JOINT_VARS]; MAX_JOINT_VARS];

/// `e = ½ H[z, z]` of one end node, z = q[cols[..n]].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointQuadratic {
    pub cols: [usize; MAX_JOINT_VARS],
    pub n: usize,
    /// The rows of (u, θ) in which e is not zero: `rows.0..rows.1`.
    rows: (usize, usize),
    /// `h[r] = ∂²e_r/∂z²`, symmetric.
    h: [Square; 6],
}

/// An end's quadratic part evaluated at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAt {
    /// e(z), global (u, θ).
    pub offset: [f64; 6],
    /// `(H z)[r][j] = ∂e_r/∂z_j`: the part of the map's Jacobian J = R + H z that the
    /// quadratic term adds.
    pub jacobian: [[f64; MAX_JOINT_VARS]; 6],
}

impl JointAt {
    /// Zero offset and Jacobian (what an end without variables gives).
    pub const ZERO: JointAt = JointAt {
        offset: [0.0; 6],
        jacobian: [[0.0; MAX_JOINT_VARS]; 6],
    };
}

impl JointQuadratic {
    /// From the quadratic `e` on z = (z_0 … z_{n−1}) by polarisation:
    /// `H_jk = e(u_j + u_k) − e(u_j) − e(u_k)`, `H_jj = 2 e(u_j)`.
    fn from_quadratic(
        cols: &[usize],
        rows: (usize, usize),
        e: impl Fn(&[f64; MAX_JOINT_VARS]) -> [f64; 6],
    ) -> Self {
        let n = cols.len();
        let unit = |j: usize| std::array::from_fn(|i| if i == j { 1.0 } else { 0.0 });
        let single: Vec<[f64; 6]> = (0..n).map(|j| e(&unit(j))).collect();
        let mut h = [[[0.0; MAX_JOINT_VARS]; MAX_JOINT_VARS]; 6];
        for j in 0..n {
            for k in j..n {
                let both: [f64; MAX_JOINT_VARS] =
                    std::array::from_fn(|i| if i == j || i == k { 1.0 } else { 0.0 });
                let pair = if j == k { single[j] } else { e(&both) };
                for r in 0..6 {
                    let v = if j == k {
                        2.0 * single[j][r]
                    } else {
                        pair[r] - single[j][r] - single[k][r]
                    };
                    (h[r][j][k], h[r][k][j]) = (v, v);
                }
            }
        }
        let mut padded = [0; MAX_JOINT_VARS];
        padded[..n].copy_from_slice(cols);
        JointQuadratic {
            cols: padded,
            n,
            rows,
            h,
        }
    }

    /// Node 0, the base Hooke joint: `e_θ = ½ a b x` (a, b about the limb's y, z).
    pub fn base_hooke(a: usize, b: usize, x: V3) -> Self {
        Self::from_quadratic(&[a, b], (3, 6), |z| {
            let t = scale(0.5 * z[0] * z[1], x);
            [0.0, 0.0, 0.0, t[0], t[1], t[2]]
        })
    }

    /// Node N, a spherical joint: `e_u = ½ θ_0 × (θ_0 × s)`, `theta` the θ_0 columns.
    pub fn spherical(theta: [usize; 3], s: V3) -> Self {
        Self::from_quadratic(&theta, (0, 3), |z| {
            let t = [z[0], z[1], z[2]];
            let u = scale(0.5, cross(t, cross(t, s)));
            [u[0], u[1], u[2], 0.0, 0.0, 0.0]
        })
    }

    /// Node N, the platform Hooke joint of limb 1 (frame x, y, z): `e_u` as
    /// [`Self::spherical`] and `e_θ = ½ (θ_0 × w + a′ b′ x)`.
    pub fn platform_hooke(a: usize, b: usize, theta: [usize; 3], s: V3, frame: [V3; 3]) -> Self {
        let [x, y, zf] = frame;
        let cols = [a, b, theta[0], theta[1], theta[2]];
        Self::from_quadratic(&cols, (0, 6), |z| {
            let t = [z[2], z[3], z[4]];
            let u = scale(0.5, cross(t, cross(t, s)));
            let a1 = z[0] - dot(y, t);
            let b1 = z[1] - dot(zf, t);
            let w = [
                a1 * y[0] + b1 * zf[0],
                a1 * y[1] + b1 * zf[1],
                a1 * y[2] + b1 * zf[2],
            ];
            let tw = cross(t, w);
            let r: V3 = std::array::from_fn(|i| 0.5 * (tw[i] + a1 * b1 * x[i]));
            [u[0], u[1], u[2], r[0], r[1], r[2]]
        })
    }

    /// The rows of (u, θ) in which e is not zero, `rows.0..rows.1`.
    pub(super) fn rows(&self) -> (usize, usize) {
        self.rows
    }

    /// H: `h[r][j][k] = ∂²e_r/∂z_j∂z_k`.
    pub(super) fn h(&self) -> &[Square; 6] {
        &self.h
    }

    /// z = `q[cols]`.
    pub fn vars(&self, q: &[f64]) -> [f64; MAX_JOINT_VARS] {
        std::array::from_fn(|j| if j < self.n { q[self.cols[j]] } else { 0.0 })
    }

    /// e and H z at the state q.
    pub fn at(&self, q: &[f64]) -> JointAt {
        let mut at = JointAt::ZERO;
        self.write_at_vars(&self.vars(q), &mut at);
        at
    }

    /// e and H z at the variables z (`vars` of a state) into `at` (in place: the lane
    /// kernels keep W × 2 of them, which returned values would copy).
    pub fn write_at_vars(&self, z: &[f64; MAX_JOINT_VARS], at: &mut JointAt) {
        *at = JointAt::ZERO;
        for r in self.rows.0..self.rows.1 {
            for j in 0..self.n {
                at.jacobian[r][j] = (0..self.n).map(|k| self.h[r][j][k] * z[k]).sum();
            }
            at.offset[r] = 0.5 * (0..self.n).map(|j| z[j] * at.jacobian[r][j]).sum::<f64>();
        }
    }

    /// `(H z) x`: the quadratic part's share of J x for a direction x (system vector).
    pub fn jacobian_mul(&self, at: &JointAt, x: &[f64]) -> [f64; 6] {
        let y = self.vars(x);
        std::array::from_fn(|r| (0..self.n).map(|j| at.jacobian[r][j] * y[j]).sum())
    }

    /// `out[cols] += (H z)ᵀ f` for a global node vector f.
    pub fn add_jacobian_transpose(&self, at: &JointAt, f: &[f64; 6], out: &mut [f64]) {
        let terms = self.jacobian_transpose(at, f);
        for j in 0..self.n {
            out[self.cols[j]] += terms[j];
        }
    }

    /// `(H z)ᵀ f` over the variables, for `out[cols[j]] += [j]` (lanes add it one by one).
    pub fn jacobian_transpose(&self, at: &JointAt, f: &[f64; 6]) -> [f64; MAX_JOINT_VARS] {
        std::array::from_fn(|j| {
            (self.rows.0..self.rows.1)
                .map(|r| at.jacobian[r][j] * f[r])
                .sum::<f64>()
        })
    }

    /// `H : f = Σ_r f_r H_r` over z (symmetric), for the node's net force f (global).
    pub fn contract(&self, f: &[f64; 6]) -> Square {
        let mut s = [[0.0; MAX_JOINT_VARS]; MAX_JOINT_VARS];
        for r in self.rows.0..self.rows.1 {
            for j in 0..self.n {
                for k in 0..self.n {
                    s[j][k] += f[r] * self.h[r][j][k];
                }
            }
        }
        s
    }

    /// `out[cols] += S x[cols]` for S = [`Self::contract`]'s matrix.
    pub fn add_contracted_mul(&self, s: &Square, x: &[f64], out: &mut [f64]) {
        let y = self.vars(x);
        for j in 0..self.n {
            out[self.cols[j]] += (0..self.n).map(|k| s[j][k] * y[k]).sum::<f64>();
        }
    }
}

/// Global (u, θ) of a node vector given in the limb frame (columns x, y, z): Tᵀ per block.
pub fn to_global(frame: &[V3; 3], local: &[f64]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let (block, m) = (3 * (i / 3), i % 3);
        (0..3).map(|r| frame[r][m] * local[block + r]).sum()
    })
}

/// The limb-frame components of a global node vector (u, θ): T per block.
pub fn to_local(frame: &[V3; 3], global: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let (block, r) = (3 * (i / 3), i % 3);
        (0..3).map(|m| frame[r][m] * global[block + m]).sum()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> [V3; 3] {
        // An orthonormal frame away from the axes.
        let x = crate::vec3::normalise([0.3, -0.5, 0.8]);
        let y = crate::vec3::normalise(cross(x, [0.0, 0.0, 1.0]));
        [x, y, cross(x, y)]
    }

    #[test]
    fn half_h_of_z_z_is_the_formula_of_model_md() {
        // e = ½ H[z, z] must equal the explicit formula at any z (polarisation is exact
        // for a quadratic form up to rounding: 1e−15 relative).
        let [x, y, zf] = frame();
        let s = [0.0, 0.2 * 0.7, -0.2 * 0.3];
        let joint = JointQuadratic::platform_hooke(0, 1, [2, 3, 4], s, [x, y, zf]);
        let q = [0.013, -0.021, 0.017, -0.009, 0.031];
        let at = joint.at(&q);
        let t = [q[2], q[3], q[4]];
        let u = scale(0.5, cross(t, cross(t, s)));
        let (a1, b1) = (q[0] - dot(y, t), q[1] - dot(zf, t));
        let w: V3 = std::array::from_fn(|i| a1 * y[i] + b1 * zf[i]);
        let tw = cross(t, w);
        let expected = [
            u[0],
            u[1],
            u[2],
            0.5 * (tw[0] + a1 * b1 * x[0]),
            0.5 * (tw[1] + a1 * b1 * x[1]),
            0.5 * (tw[2] + a1 * b1 * x[2]),
        ];
        let scale_e = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for r in 0..6 {
            assert!(
                (at.offset[r] - expected[r]).abs() <= 1e-15 * scale_e.max(1e-300),
                "row {r}: {} vs {}",
                at.offset[r],
                expected[r]
            );
        }
        // And H z is the gradient of e: central differences, exact for a quadratic up to
        // rounding of e's size over the step (1e−9 relative here).
        for j in 0..5 {
            let h = 1e-4;
            let (mut p, mut m) = (q, q);
            p[j] += h;
            m[j] -= h;
            let (ep, em) = (joint.at(&p).offset, joint.at(&m).offset);
            for r in 0..6 {
                let fd = (ep[r] - em[r]) / (2.0 * h);
                assert!(
                    (fd - at.jacobian[r][j]).abs() <= 1e-9 * scale_e / 0.03,
                    "∂e_{r}/∂z_{j}: {fd} vs {}",
                    at.jacobian[r][j]
                );
            }
        }
    }

    #[test]
    fn the_joint_stiffness_of_a_spherical_end_is_sym_f_cross_s_cross() {
        // MODEL.md §5: (θ_0, θ_0) += ½(f sᵀ + s fᵀ) − (f·s) I, exactly.
        let s = [0.01, 0.15, -0.12];
        let joint = JointQuadratic::spherical([0, 1, 2], s);
        let f = [3.0, -7.0, 11.0, 0.0, 0.0, 0.0];
        let k = joint.contract(&f);
        let fs = f[0] * s[0] + f[1] * s[1] + f[2] * s[2];
        for j in 0..3 {
            for l in 0..3 {
                let expected = 0.5 * (f[j] * s[l] + s[j] * f[l]) - if j == l { fs } else { 0.0 };
                assert!((k[j][l] - expected).abs() <= 1e-15 * 11.0, "({j}, {l})");
            }
        }
    }

    #[test]
    fn local_and_global_are_inverse_rotations() {
        let f = frame();
        let v = [1.0, -2.0, 0.5, 0.25, 3.0, -1.5];
        let back = to_global(&f, &to_local(&f, &v));
        for i in 0..6 {
            assert!((back[i] - v[i]).abs() <= 1e-15 * 3.0);
        }
    }
}
