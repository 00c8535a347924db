//! The element's 12 × 12 algebra: its DOF groups (axial, torsion and the two bending
//! planes, within which K_L, M_e, K_b and G have their entries), which DOFs a matrix
//! couples, the products on group-structured matrices, and the dense product, dot and sum.

pub type Mat12 = [[f64; 12]; 12];
pub type Vec12 = [f64; 12];

/// The axial DOFs (u1, u2), the torsion DOFs (θx1, θx2), and the two bending planes
/// v–θz and w–θy: the element's DOF groups, as arrays for the products with their indices
/// known at compile time ([`group_mul_from`]).
const AXIAL: [usize; 2] = [0, 6];
const TORSION: [usize; 2] = [3, 9];
const BENDING_V: [usize; 4] = [1, 5, 7, 11];
const BENDING_W: [usize; 4] = [2, 4, 8, 10];

/// The element's DOF groups: axial (u1, u2), torsion (θx1, θx2), bending v–θz and
/// bending w–θy. K_L, M_e and G have entries only within a group (G only in the two
/// bending ones).
pub const GROUPS: [&[usize]; 4] = [&AXIAL, &TORSION, &BENDING_V, &BENDING_W];

/// The group index of each local DOF in [`GROUPS`].
pub const GROUP_OF: [usize; 12] = [0, 2, 3, 1, 3, 2, 0, 2, 3, 1, 3, 2];

/// Which local DOFs a 12×12 element matrix couples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coupling {
    /// Only within [`GROUPS`]: K_L, M_e, G, K_b.
    Groups,
    /// The nonlinear tangent: the (s_ax + Gδ)(s_ax + Gδ)ᵀ term couples the axial and both
    /// bending groups; torsion stays alone.
    Tangent,
}

const AXIAL_BENDING: [usize; 10] = [0, 1, 2, 4, 5, 6, 7, 8, 10, 11];

impl Coupling {
    /// The rows i with possibly non-zero `m[i][r]`.
    pub fn rows(self, r: usize) -> &'static [usize] {
        match self {
            Coupling::Groups => GROUPS[GROUP_OF[r]],
            Coupling::Tangent if GROUP_OF[r] == 1 => GROUPS[1],
            Coupling::Tangent => &AXIAL_BENDING,
        }
    }
}

/// `m v` for an `m` with entries only within `GROUPS[FIRST..]` (0: M_e, K_L; 1: K_b;
/// 2: G): each entry summed over its group in the group's order from −0.0 (what the lane
/// kernels repeat), the indices known at compile time.
#[inline(always)]
pub fn group_mul_from<const FIRST: usize>(m: &Mat12, v: &Vec12) -> Vec12 {
    let mut out = [0.0; 12];
    if FIRST == 0 {
        group_part(m, AXIAL, v, &mut out);
    }
    if FIRST <= 1 {
        group_part(m, TORSION, v, &mut out);
    }
    group_part(m, BENDING_V, v, &mut out);
    group_part(m, BENDING_W, v, &mut out);
    out
}

/// `out[i] = Σ_j m[i][j] v[j]` over one group's indices, in their order.
#[inline(always)]
fn group_part<const N: usize>(m: &Mat12, group: [usize; N], v: &Vec12, out: &mut Vec12) {
    for i in group {
        let mut sum = -0.0;
        for j in group {
            sum += m[i][j] * v[j];
        }
        out[i] = sum;
    }
}

pub fn mat_vec(m: &Mat12, v: &Vec12) -> Vec12 {
    std::array::from_fn(|i| (0..12).map(|j| m[i][j] * v[j]).sum())
}

pub fn dot(a: &Vec12, b: &Vec12) -> f64 {
    (0..12).map(|i| a[i] * b[i]).sum()
}

pub fn add(a: &Mat12, b: &Mat12) -> Mat12 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

#[cfg(test)]
mod tests {
    use super::{GROUP_OF, Mat12, group_mul_from, mat_vec};
    use crate::rng::SplitMix64;

    /// A matrix with entries only within the groups from `first` on, and a vector.
    fn grouped(first: usize, rng: &mut SplitMix64) -> (Mat12, [f64; 12]) {
        let mut m = [[0.0; 12]; 12];
        for i in 0..12 {
            for j in 0..12 {
                if GROUP_OF[i] == GROUP_OF[j] && GROUP_OF[i] >= first {
                    m[i][j] = 2.0 * rng.next_f64() - 1.0;
                }
            }
        }
        (m, std::array::from_fn(|_| 2.0 * rng.next_f64() - 1.0))
    }

    /// The grouped product is the full product of a grouped matrix: the same nonzero
    /// terms in the same ascending order (a zero term adds nothing), so equal values.
    #[test]
    fn grouped_products_are_the_full_products() {
        let mut rng = SplitMix64::new(3);
        for _ in 0..20 {
            let (m, v) = grouped(0, &mut rng);
            assert_eq!(group_mul_from::<0>(&m, &v), mat_vec(&m, &v));
            let (m, v) = grouped(1, &mut rng);
            assert_eq!(group_mul_from::<1>(&m, &v), mat_vec(&m, &v));
            let (m, v) = grouped(2, &mut rng);
            assert_eq!(group_mul_from::<2>(&m, &v), mat_vec(&m, &v));
        }
    }
}
