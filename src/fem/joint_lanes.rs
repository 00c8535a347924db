//! The second-order joint map's per-end products on W lanes ([`super::joint`] lane by
//! lane): an end's e(z) and H z at a state, (H z)ᵀ f, and the rotations between the limb
//! frame and {A}. W cases of one mesh have ends of one shape (the same variables, the
//! same rows of e), so only H's values differ by lane. Each lane follows the scalar
//! code's operations in its order (sums from −0.0, left to right), so lane l's numbers
//! are bit for bit case l's own (docs/LOCKSTEP.md, rule 2).

use super::joint::{JointQuadratic, MAX_JOINT_VARS};
use crate::solve::lanes::{Lanes, array_of};

/// One end's quadratic part on W lanes.
#[derive(Debug, Clone)]
#[repr(align(64))]
pub struct JointLanes<const W: usize> {
    pub cols: [usize; MAX_JOINT_VARS],
    pub n: usize,
    rows: (usize, usize),
    h: [[[Lanes<W>; MAX_JOINT_VARS]; MAX_JOINT_VARS]; 6],
}

/// An end's e(z) and H z at one state, on lanes ([`super::joint::JointAt`]).
#[derive(Debug, Clone, Copy)]
pub struct JointAtLanes<const W: usize> {
    pub offset: [Lanes<W>; 6],
    pub jacobian: [[Lanes<W>; MAX_JOINT_VARS]; 6],
}

/// `H : f` on lanes (a joint stiffness, [`super::ends::JointStiffness`] per lane).
pub type Contracted<const W: usize> = [[Lanes<W>; MAX_JOINT_VARS]; MAX_JOINT_VARS];

impl<const W: usize> JointAtLanes<W> {
    pub const ZERO: Self = JointAtLanes {
        offset: [[0.0; W]; 6],
        jacobian: [[[0.0; W]; MAX_JOINT_VARS]; 6],
    };

    /// Lane `l` := the scalar `at`.
    pub fn set_lane(&mut self, l: usize, at: &super::joint::JointAt) {
        for r in 0..6 {
            self.offset[r][l] = at.offset[r];
            for j in 0..MAX_JOINT_VARS {
                self.jacobian[r][j][l] = at.jacobian[r][j];
            }
        }
    }
}

impl<const W: usize> JointLanes<W> {
    /// The ends `ends[l]` as lanes; `None` when their shapes differ.
    pub fn of(ends: [&JointQuadratic; W]) -> Option<Self> {
        let first = ends[0];
        let mut lanes = JointLanes {
            cols: first.cols,
            n: first.n,
            rows: first.rows(),
            h: [[[[0.0; W]; MAX_JOINT_VARS]; MAX_JOINT_VARS]; 6],
        };
        lanes.refresh(ends).then_some(lanes)
    }

    /// Writes a new unit's ends into these lanes; false when a shape is not these lanes'.
    pub fn refresh(&mut self, ends: [&JointQuadratic; W]) -> bool {
        let same = ends
            .iter()
            .all(|e| e.cols == self.cols && e.n == self.n && e.rows() == self.rows);
        if !same {
            return false;
        }
        for (l, end) in ends.iter().enumerate() {
            let h = end.h();
            for r in self.rows.0..self.rows.1 {
                for j in 0..self.n {
                    for k in 0..self.n {
                        self.h[r][j][k][l] = h[r][j][k];
                    }
                }
            }
        }
        true
    }

    /// e and H z at the state `q` (`JointQuadratic::at` per lane).
    #[inline(always)]
    pub fn at(&self, q: &[Lanes<W>]) -> JointAtLanes<W> {
        let z: [Lanes<W>; MAX_JOINT_VARS] = array_of(|j| {
            if j < self.n {
                q[self.cols[j]]
            } else {
                [0.0; W]
            }
        });
        let mut at = JointAtLanes::ZERO;
        for r in self.rows.0..self.rows.1 {
            for j in 0..self.n {
                let mut sum = [-0.0; W];
                for k in 0..self.n {
                    for w in 0..W {
                        sum[w] += self.h[r][j][k][w] * z[k][w];
                    }
                }
                at.jacobian[r][j] = sum;
            }
            let mut sum = [-0.0; W];
            for j in 0..self.n {
                for w in 0..W {
                    sum[w] += z[j][w] * at.jacobian[r][j][w];
                }
            }
            at.offset[r] = sum.map(|s| 0.5 * s);
        }
        at
    }

    /// z = `x[cols]` (`JointQuadratic::vars` per lane).
    #[inline(always)]
    pub fn vars(&self, x: &[Lanes<W>]) -> [Lanes<W>; MAX_JOINT_VARS] {
        array_of(|j| {
            if j < self.n {
                x[self.cols[j]]
            } else {
                [0.0; W]
            }
        })
    }

    /// `(H z) x` for a direction x (`JointQuadratic::jacobian_mul` per lane).
    #[inline(always)]
    pub fn jacobian_mul(&self, at: &JointAtLanes<W>, x: &[Lanes<W>]) -> [Lanes<W>; 6] {
        let y = self.vars(x);
        array_of(|r| {
            let mut sum = [-0.0; W];
            for j in 0..self.n {
                for w in 0..W {
                    sum[w] += at.jacobian[r][j][w] * y[j][w];
                }
            }
            sum
        })
    }

    /// `H : f` over z (`JointQuadratic::contract` per lane) into `s`, in place (a
    /// returned value was built on the stack and copied).
    #[inline(always)]
    pub fn contract_into(&self, f: &[Lanes<W>; 6], s: &mut Contracted<W>) {
        *s = [[[0.0; W]; MAX_JOINT_VARS]; MAX_JOINT_VARS];
        for r in self.rows.0..self.rows.1 {
            for j in 0..self.n {
                for k in 0..self.n {
                    for w in 0..W {
                        s[j][k][w] += f[r][w] * self.h[r][j][k][w];
                    }
                }
            }
        }
    }

    /// `(H z)ᵀ f` over the variables (`JointQuadratic::jacobian_transpose` per lane).
    #[inline(always)]
    pub fn jacobian_transpose(
        &self,
        at: &JointAtLanes<W>,
        f: &[Lanes<W>; 6],
    ) -> [Lanes<W>; MAX_JOINT_VARS] {
        array_of(|j| {
            let mut sum = [-0.0; W];
            for r in self.rows.0..self.rows.1 {
                for w in 0..W {
                    sum[w] += at.jacobian[r][j][w] * f[r][w];
                }
            }
            sum
        })
    }
}

/// `joint::to_local` per lane: the limb-frame components of a global node vector.
#[inline(always)]
pub fn to_local<const W: usize>(
    frame: &[[Lanes<W>; 3]; 3],
    global: &[Lanes<W>; 6],
) -> [Lanes<W>; 6] {
    array_of(|i| {
        let (block, r) = (3 * (i / 3), i % 3);
        let mut sum = [-0.0; W];
        for m in 0..3 {
            for w in 0..W {
                sum[w] += frame[r][m][w] * global[block + m][w];
            }
        }
        sum
    })
}

/// `joint::to_global` per lane: the global (u, θ) of a node vector in the limb frame.
#[inline(always)]
pub fn to_global<const W: usize>(
    frame: &[[Lanes<W>; 3]; 3],
    local: &[Lanes<W>; 6],
) -> [Lanes<W>; 6] {
    array_of(|i| {
        let (block, m) = (3 * (i / 3), i % 3);
        let mut sum = [-0.0; W];
        for r in 0..3 {
            for w in 0..W {
                sum[w] += frame[r][m][w] * local[block + r][w];
            }
        }
        sum
    })
}
