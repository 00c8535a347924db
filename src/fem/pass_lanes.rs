//! The internal-force element pass of W limbs of one structure at once, each value a lane
//! (`[f64; W]`): W cases that share a mesh (element counts, hence node maps of the same
//! shape) run [`super::pass::element_pass`] with the element kernel
//! [`super::element::ElementMatrices::internal_force`] (nonlinear, the first-order joint
//! map) as one pass whose every scalar operation is done on W lanes. Each lane follows the
//! scalar code's order of operations (sums from −0.0, left to right), so lane k's force
//! is bit for bit the scalar pass's force of limb k. Issue 18's go/no-go kernel, with
//! [`crate::solve::row_llt::lanes`] (`benches/lanes.rs`, docs/PERFORMANCE.md).

use super::element::{AXIAL_SELECTOR, GROUPS};
use super::limb::FrozenLimb;
use super::pass::{LocalNode, MAX_NODE_COLS};
use crate::solve::lanes::Lanes;

type Vec12<const W: usize> = [Lanes<W>; 12];

/// One node's map on W lanes (on a cache line, as the other lane types: see
/// `solve::lanes::LaneVec`).
#[derive(Debug, Clone)]
#[repr(align(64))]
enum NodeLanes<const W: usize> {
    Free {
        start: usize,
    },
    Joint {
        cols: [usize; MAX_NODE_COLS],
        n: usize,
        r: [[Lanes<W>; MAX_NODE_COLS]; 6],
    },
}

/// One element's K_b and G on W lanes, and EA, L.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
struct ElementLanes<const W: usize> {
    k_b: [[Lanes<W>; 12]; 12],
    g: [[Lanes<W>; 12]; 12],
    length: Lanes<W>,
    axial_rigidity: Lanes<W>,
}

/// W frozen limbs of one shape, lane by lane.
#[derive(Debug, Clone)]
#[repr(align(64))]
pub struct LimbLanes<const W: usize> {
    frame: [[Lanes<W>; 3]; 3],
    nodes: Vec<NodeLanes<W>>,
    elements: Vec<ElementLanes<W>>,
}

/// `lanes(|w| value of lane w)`.
fn lanes<const W: usize>(f: impl Fn(usize) -> f64) -> Lanes<W> {
    std::array::from_fn(f)
}

impl<const W: usize> LimbLanes<W> {
    /// The limbs `limbs[w]` as lanes; `None` when their shapes differ (element counts,
    /// node kinds or joint columns).
    pub fn of(limbs: [&FrozenLimb; W]) -> Option<Self> {
        let first = limbs[0];
        let same = limbs.iter().all(|l| {
            l.elements.len() == first.elements.len()
                && l.nodes.iter().zip(&first.nodes).all(|pair| match pair {
                    (LocalNode::Free { start: a }, LocalNode::Free { start: b }) => a == b,
                    (
                        LocalNode::Joint { cols: a, n: m, .. },
                        LocalNode::Joint { cols: b, n, .. },
                    ) => a == b && m == n,
                    _ => false,
                })
        });
        if !same {
            return None;
        }
        let nodes = (0..first.nodes.len())
            .map(|i| match &first.nodes[i] {
                LocalNode::Free { start } => NodeLanes::Free { start: *start },
                LocalNode::Joint { cols, n, .. } => NodeLanes::Joint {
                    cols: *cols,
                    n: *n,
                    r: std::array::from_fn(|row| {
                        std::array::from_fn(|c| {
                            lanes(|w| match &limbs[w].nodes[i] {
                                LocalNode::Joint { r, .. } => r[row][c],
                                LocalNode::Free { .. } => unreachable!("same shape"),
                            })
                        })
                    }),
                },
            })
            .collect();
        let elements = (0..first.elements.len())
            .map(|e| {
                let m = |w: usize| &limbs[w].elements[e].matrices;
                ElementLanes {
                    k_b: std::array::from_fn(|i| {
                        std::array::from_fn(|j| lanes(|w| m(w).k_b[i][j]))
                    }),
                    g: std::array::from_fn(|i| std::array::from_fn(|j| lanes(|w| m(w).g[i][j]))),
                    length: lanes(|w| m(w).element.length),
                    axial_rigidity: lanes(|w| m(w).element.axial_rigidity()),
                }
            })
            .collect();
        Some(LimbLanes {
            frame: std::array::from_fn(|row| {
                std::array::from_fn(|k| lanes(|w| limbs[w].frame[row][k]))
            }),
            nodes,
            elements,
        })
    }

    #[inline(always)]
    fn gather(&self, node: &NodeLanes<W>, q: &[Lanes<W>]) -> [Lanes<W>; 6] {
        let f = &self.frame;
        match node {
            NodeLanes::Free { start } => {
                let u = &q[*start..*start + 6];
                let mut out = [[0.0; W]; 6];
                for row in 0..3 {
                    for w in 0..W {
                        out[row][w] = f[row][0][w] * u[0][w]
                            + f[row][1][w] * u[1][w]
                            + f[row][2][w] * u[2][w];
                        out[3 + row][w] = f[row][0][w] * u[3][w]
                            + f[row][1][w] * u[4][w]
                            + f[row][2][w] * u[5][w];
                    }
                }
                out
            }
            NodeLanes::Joint { cols, n, r } => std::array::from_fn(|row| {
                let mut sum = [-0.0; W];
                for c in 0..*n {
                    for w in 0..W {
                        sum[w] += r[row][c][w] * q[cols[c]][w];
                    }
                }
                sum
            }),
        }
    }

    #[inline(always)]
    fn scatter(&self, node: &NodeLanes<W>, f: &[Lanes<W>; 6], out: &mut [Lanes<W>]) {
        let fr = &self.frame;
        match node {
            NodeLanes::Free { start } => {
                let o = &mut out[*start..*start + 6];
                for m in 0..3 {
                    for w in 0..W {
                        o[m][w] +=
                            fr[0][m][w] * f[0][w] + fr[1][m][w] * f[1][w] + fr[2][m][w] * f[2][w];
                        o[3 + m][w] +=
                            fr[0][m][w] * f[3][w] + fr[1][m][w] * f[4][w] + fr[2][m][w] * f[5][w];
                    }
                }
            }
            NodeLanes::Joint { cols, n, r } => {
                for c in 0..*n {
                    let mut sum = [-0.0; W];
                    for row in 0..6 {
                        for w in 0..W {
                            sum[w] += r[row][c][w] * f[row][w];
                        }
                    }
                    for w in 0..W {
                        out[cols[c]][w] += sum[w];
                    }
                }
            }
        }
    }

    /// `out += Σ_e A_eᵀ f_int,e(A_e q)` on every lane (nonlinear internal force). On
    /// x86-64 with AVX2 the loops are compiled for it (no FMA: the bits stay the scalar
    /// code's).
    pub fn add_internal_force(&self, q: &[Lanes<W>], out: &mut [Lanes<W>]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.add_internal_force_avx2(q, out) };
        }
        self.add_internal_force_any(q, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn add_internal_force_avx2(&self, q: &[Lanes<W>], out: &mut [Lanes<W>]) {
        self.add_internal_force_any(q, out)
    }

    #[inline(always)]
    fn add_internal_force_any(&self, q: &[Lanes<W>], out: &mut [Lanes<W>]) {
        let mut left = self.gather(&self.nodes[0], q);
        let mut carry = [[0.0; W]; 6];
        for (e, element) in self.elements.iter().enumerate() {
            let right = self.gather(&self.nodes[e + 1], q);
            let mut d = [[0.0; W]; 12];
            d[..6].copy_from_slice(&left);
            d[6..].copy_from_slice(&right);
            let f = element.internal_force(&d);
            let node_force: [Lanes<W>; 6] =
                std::array::from_fn(|i| std::array::from_fn(|w| carry[i][w] + f[i][w]));
            self.scatter(&self.nodes[e], &node_force, out);
            carry.copy_from_slice(&f[6..]);
            left = right;
        }
        self.scatter(&self.nodes[self.elements.len()], &carry, out);
    }
}

/// `m v` on the entries within `groups`, per lane (the scalar `group_mul`'s order).
#[inline(always)]
fn group_mul<const W: usize>(
    m: &[[Lanes<W>; 12]; 12],
    groups: &[&[usize]],
    v: &Vec12<W>,
) -> Vec12<W> {
    let mut out = [[0.0; W]; 12];
    for group in groups {
        for &i in *group {
            let mut sum = [-0.0; W];
            for &j in *group {
                for w in 0..W {
                    sum[w] += m[i][j][w] * v[j][w];
                }
            }
            out[i] = sum;
        }
    }
    out
}

impl<const W: usize> ElementLanes<W> {
    /// f_int(δ) = K_b δ + N (s_ax + Gδ), N = EA (ε_lin + δᵀGδ / 2L), per lane.
    #[inline(always)]
    fn internal_force(&self, delta: &Vec12<W>) -> Vec12<W> {
        let mut f = group_mul(&self.k_b, &GROUPS[1..], delta);
        let gd = group_mul(&self.g, &GROUPS[2..], delta);
        let mut dot = [-0.0; W];
        for i in 0..12 {
            for w in 0..W {
                dot[w] += delta[i][w] * gd[i][w];
            }
        }
        for w in 0..W {
            let length = self.length[w];
            let linear_strain = (delta[6][w] - delta[0][w]) / length;
            let strain = linear_strain + dot[w] / (2.0 * length);
            let n = self.axial_rigidity[w] * strain;
            for i in 0..12 {
                f[i][w] += n * (AXIAL_SELECTOR[i] + gd[i][w]);
            }
        }
        f
    }
}
